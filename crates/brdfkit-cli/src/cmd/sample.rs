//! `brdfkit sample MATERIAL --wo X,Y,Z --n N [--seed S]`: importance samples of wi given wo.

use crate::common::{self, num};
use anyhow::Result;
use brdfkit::TransportMode;
use brdfkit::sampling::Sampler;
use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// Material: a .json/.toml file or inline JSON
    material: String,
    /// Outgoing direction x,y,z (normalised by the tool)
    #[arg(long, allow_hyphen_values = true)]
    wo: String,
    /// Number of samples, [0, 1e9]
    #[arg(long, default_value_t = 16, value_parser = crate::args::whole_u64(0, MAX_SAMPLES), allow_negative_numbers = true)]
    n: u64,
    /// Random seed
    #[arg(long, default_value_t = 0, value_parser = crate::args::whole_u64(0, u64::MAX), allow_negative_numbers = true)]
    seed: u64,
    /// Transport mode
    #[arg(long, value_enum, default_value_t = crate::cmd::eval::Mode::Radiance)]
    mode: crate::cmd::eval::Mode,
    /// Accepted by every command; this one writes nothing on stderr but errors
    #[arg(long, short)]
    #[allow(dead_code)]
    quiet: bool,
}

/// The most samples one call prints.
const MAX_SAMPLES: u64 = 1_000_000_000;

pub fn run(a: Args) -> Result<()> {
    let (_, bsdf) = common::material(&a.material)?;
    let wo = common::parse_vec3(&a.wo, "--wo")?;
    let mode: TransportMode = a.mode.into();
    let mut s = Sampler::new(a.seed, 0);
    let mut out = common::stdout();
    for _ in 0..a.n {
        let uc = s.next_1d();
        let u = s.next_2d();
        match bsdf.sample_f(wo, uc, u, mode) {
            Some(smp) if smp.is_specular() => {
                let w = smp.weight();
                writeln!(
                    out,
                    "{} {} {} {} {} {} 0",
                    num(smp.wi.x),
                    num(smp.wi.y),
                    num(smp.wi.z),
                    num(w[0]),
                    num(w[1]),
                    num(w[2])
                )?;
            }
            Some(smp) => {
                writeln!(
                    out,
                    "{} {} {} {} {} {} {}",
                    num(smp.wi.x),
                    num(smp.wi.y),
                    num(smp.wi.z),
                    num(smp.f[0]),
                    num(smp.f[1]),
                    num(smp.f[2]),
                    num(smp.pdf)
                )?;
            }
            None => writeln!(out, "0 0 0 0 0 0 0")?,
        }
    }
    common::flush(out)
}
