//! `brdfkit export MATERIAL --to mitsuba|mitsuba-dict|pbrt-v4 [--out F]`: the material for
//! another renderer (the mapping is in `brdfkit_fit::export`).

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_fit::export::{Target, export};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Material: a .json/.toml file (such as the output of `brdfkit fit`) or inline JSON
    material: String,
    /// Target: mitsuba (an XML <bsdf> element), mitsuba-dict (the Python dict, as JSON) or
    /// pbrt-v4 (Material statements)
    #[arg(long)]
    to: String,
    /// Output file (stdout when absent)
    #[arg(long)]
    out: Option<PathBuf>,
    /// Accepted by every command; this one writes nothing on stderr but errors
    #[arg(long, short)]
    #[allow(dead_code)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    let target = Target::from_name(&a.to)
        .ok_or_else(|| anyhow!("--to must be one of {}, got '{}'", Target::NAMES.join(", "), a.to))?;
    let (loaded, _) = common::material(&a.material)?;
    if let Some(p) = &a.out {
        let inputs = common::material_inputs(&a.material);
        let inputs: Vec<&std::path::Path> = inputs.iter().map(|p| p.as_path()).collect();
        common::check_output(p, &inputs)?;
    }
    let text = export(&loaded.desc.to_value(), loaded.base.as_deref(), target).map_err(|e| anyhow!("{e}"))?;
    match &a.out {
        Some(p) => brdfkit_render::image::write_atomic(p, text.as_bytes()).map_err(|e| anyhow!("{e}")),
        None => {
            let mut w = common::stdout();
            w.write_all(text.as_bytes())?;
            common::flush(w)
        }
    }
}
