//! `brdfkit db map --model MODEL --out F.png [--embedded]`: each material's sphere at its first two
//! coordinates (or embedding coordinates).

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_datadriven::pictures::{SphereStyle, model_map};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    model: String,
    #[arg(long)]
    out: PathBuf,
    /// Place the materials by the embedding's first two coordinates
    #[arg(long)]
    embedded: bool,
    /// Picture size, pixels
    #[arg(long, default_value_t = 1400, value_parser = crate::args::whole(200, 8000), allow_negative_numbers = true)]
    width: usize,
    #[arg(long, default_value_t = 1000, value_parser = crate::args::whole(200, 8000), allow_negative_numbers = true)]
    height: usize,
    /// Size of each sphere, pixels
    #[arg(long, default_value_t = 72, value_parser = crate::args::whole(16, 512), allow_negative_numbers = true)]
    cell: usize,
    #[arg(long, default_value_t = 16, value_parser = crate::args::whole(1, 1 << 16), allow_negative_numbers = true)]
    spp: usize,
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    crate::common::check_output_as(&a.out, "--out", &["png"], &[])?;
    let pic = model_map(&model, a.embedded, (a.width, a.height), SphereStyle { cell: a.cell, spp: a.spp })
        .map_err(|e| anyhow!("'{}': {e}", a.model))?;
    pic.save_png(&a.out).map_err(|e| anyhow!("{e}"))?;
    let mut w = common::stdout();
    writeln!(w, "wrote {}", a.out.display())?;
    common::flush(w)
}
