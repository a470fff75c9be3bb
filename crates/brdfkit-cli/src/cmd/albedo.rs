//! `brdfkit albedo MATERIAL`: rho(theta_o) as a table or CSV.

use crate::common::{self, num};
use anyhow::{Result, anyhow};
use brdfkit::geometry::spherical_direction;
use brdfkit::validation::albedo_estimate;
use rayon::prelude::*;
use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// Material: a .json/.toml file or inline JSON
    material: String,
    /// Number of theta_o values from 0 to 90 degrees (exclusive of 90)
    #[arg(long, default_value_t = 10, value_parser = crate::args::whole(1, 100_000), allow_negative_numbers = true)]
    steps: usize,
    /// Monte Carlo samples per direction
    #[arg(long, default_value_t = 100_000, value_parser = crate::args::whole(1, 1_000_000_000), allow_negative_numbers = true)]
    samples: usize,
    /// Azimuth of wo in degrees (for anisotropic models)
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    phi: f64,
    /// Print CSV instead of a table
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// One JSON object instead of a table: the transport mode, samples, and each theta_o's rho
    /// and standard error per channel
    #[arg(long)]
    json: bool,
    /// Accepted by every command; this one writes nothing on stderr but errors
    #[arg(long, short)]
    #[allow(dead_code)]
    quiet: bool,
    /// Random seed
    #[arg(long, default_value_t = 1, value_parser = crate::args::whole_u64(0, u64::MAX), allow_negative_numbers = true)]
    seed: u64,
    /// Transport mode (importance gives the energy-conservation albedo of transmissive models)
    #[arg(long, value_enum, default_value_t = crate::cmd::eval::Mode::Radiance)]
    mode: crate::cmd::eval::Mode,
    /// Also plot rho against theta_o to this file (.svg or .png)
    #[arg(long, value_name = "FILE")]
    plot: Option<std::path::PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let (_, bsdf) = common::material(&a.material)?;
    if !a.phi.is_finite() {
        return Err(anyhow!("--phi must be a finite angle in degrees"));
    }
    if let Some(p) = &a.plot {
        super::render::check_output(p, &["svg", "png"], &[])?;
    }
    let mode = a.mode.into();
    let rows: Vec<(f64, brdfkit::Rgb, brdfkit::Rgb)> = (0..a.steps)
        .into_par_iter()
        .map(|i| {
            let t = 90.0 * i as f64 / a.steps as f64;
            let wo = spherical_direction(t.to_radians(), a.phi.to_radians());
            let (m, e) = albedo_estimate(&bsdf, wo, mode, a.samples, a.seed + i as u64);
            (t, m, e)
        })
        .collect();
    if let Some(p) = &a.plot {
        crate::cmd::plot::albedo_plot(&rows, &format!("rho(theta_o) of {}", a.material), mode, a.samples, p)?;
    }
    let mut out = common::stdout();
    if a.json {
        let rows: Vec<serde_json::Value> = rows
            .iter()
            .map(|(t, m, e)| serde_json::json!({"theta_o_deg": t, "rho": [m[0], m[1], m[2]], "stderr": [e[0], e[1], e[2]]}))
            .collect();
        let mode = match a.mode {
            crate::cmd::eval::Mode::Radiance => "radiance",
            crate::cmd::eval::Mode::Importance => "importance",
        };
        let v = serde_json::json!({"material": a.material, "mode": mode, "phi_deg": a.phi, "samples": a.samples, "seed": a.seed, "rows": rows});
        writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
        return common::flush(out);
    }
    if a.csv {
        writeln!(out, "theta_o_deg,r,g,b,stderr_r,stderr_g,stderr_b")?;
        for (t, m, e) in rows {
            writeln!(out, "{t},{},{},{},{},{},{}", num(m[0]), num(m[1]), num(m[2]), num(e[0]), num(e[1]), num(e[2]))?;
        }
    } else {
        writeln!(out, "{:>9}  {:>9} {:>9} {:>9}  {:>9}", "theta_o", "rho_r", "rho_g", "rho_b", "+-")?;
        for (t, m, e) in rows {
            writeln!(out, "{t:>8.2}°  {:>9.5} {:>9.5} {:>9.5}  {:>9.5}", m[0], m[1], m[2], e.max_component())?;
        }
    }
    common::flush(out)
}
