//! `brdfkit db map --model MODEL --out F.png [--embedded]`: each material's sphere at its first two
//! coordinates (or embedding coordinates).

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_datadriven::pictures::{SphereStyle, bsdf_of, map_picture};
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
    #[arg(long, default_value_t = 1400, value_parser = crate::args::whole(0, crate::args::UNBOUNDED as usize), allow_negative_numbers = true)]
    width: usize,
    #[arg(long, default_value_t = 1000, value_parser = crate::args::whole(0, crate::args::UNBOUNDED as usize), allow_negative_numbers = true)]
    height: usize,
    /// Size of each sphere, pixels
    #[arg(long, default_value_t = 72, value_parser = crate::args::whole(0, crate::args::UNBOUNDED as usize), allow_negative_numbers = true)]
    cell: usize,
    #[arg(long, default_value_t = 16, value_parser = crate::args::whole(0, crate::args::UNBOUNDED as usize), allow_negative_numbers = true)]
    spp: usize,
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    super::check_out_dir(&a.out)?;
    if a.out.extension().and_then(|e| e.to_str()) != Some("png") {
        return Err(anyhow!("--out '{}' must end in .png", a.out.display()));
    }
    if !(200..=8000).contains(&a.width) || !(200..=8000).contains(&a.height) || !(16..=512).contains(&a.cell) {
        return Err(anyhow!("--width and --height must be in [200, 8000] and --cell in [16, 512]"));
    }
    let (points, axes): (Vec<(f64, f64)>, (&str, &str)) = if a.embedded {
        let e = model
            .embedding
            .as_ref()
            .ok_or_else(|| anyhow!("'{}' has no embedding (build it with --embed D)", a.model))?;
        if e.dim < 2 {
            return Err(anyhow!("the embedding has one dimension; a map needs two"));
        }
        ((0..model.n()).map(|i| (e.points[(i, 0)], e.points[(i, 1)])).collect(), ("embedding 1", "embedding 2"))
    } else {
        if model.rank() < 2 {
            return Err(anyhow!("the model has one component; a map needs two"));
        }
        (
            (0..model.n()).map(|i| (model.coords_of(i)[0], model.coords_of(i)[1])).collect(),
            ("component 1", "component 2"),
        )
    };
    let bsdfs: Vec<_> =
        (0..model.n()).map(|i| bsdf_of(&model, &model.decode(&model.coords_of(i)[..model.k]))).collect();
    let title = format!("{} materials, {} mapping", model.n(), model.mapping.name());
    let pic = map_picture(
        &points,
        &bsdfs,
        &model.names,
        axes,
        (a.width, a.height),
        SphereStyle { cell: a.cell, spp: a.spp },
        &title,
    )
    .map_err(|e| anyhow!("{e}"))?;
    pic.save_png(&a.out).map_err(|e| anyhow!("{e}"))?;
    let mut w = common::stdout();
    writeln!(w, "wrote {}", a.out.display())?;
    common::flush(w)
}
