//! `brdfkit gallery`: every model of the built-in gallery on a sphere under the studio
//! environment, labelled, in one PNG.

use super::render::{check_output, load_env, with_progress};
use anyhow::{Result, anyhow};
use brdfkit::Rgb;
use brdfkit::catalog::GALLERY;
use brdfkit::material::MaterialDesc;
use brdfkit_render::compose::{CellLighting, GridLayout, cells_tile_count, labelled_grid, render_cells};
use brdfkit_render::{Integrator, Settings, ToneMap};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Output file: .png (labelled) or .exr (linear radiance, no labels)
    #[arg(long, default_value = "gallery.png")]
    out: PathBuf,
    /// Spheres per row
    #[arg(long, default_value_t = 6)]
    cols: usize,
    /// Size of each sphere's cell in pixels
    #[arg(long, default_value_t = 160)]
    cell: usize,
    /// Samples per pixel
    #[arg(long, default_value_t = 64)]
    spp: usize,
    /// Longest path in segments (enough for light to pass through glass)
    #[arg(long, default_value_t = 6)]
    max_depth: usize,
    /// Environment: studio, none or a lat-long .exr file
    #[arg(long, default_value = "studio")]
    env: String,
    /// Random seed
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Exposure in stops
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    exposure: f64,
    /// Tone mapping: clamp, reinhard or aces
    #[arg(long, default_value = "aces")]
    tonemap: String,
    /// No progress bar
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    check_output(&a.out, &["png", "exr"])?;
    if a.cols == 0 || a.cols > GALLERY.len() {
        return Err(anyhow!("--cols must be in [1, {}], got {}", GALLERY.len(), a.cols));
    }
    if a.cell < 16 || a.cell > 2048 {
        return Err(anyhow!("--cell must be in [16, 2048] pixels, got {}", a.cell));
    }
    let tonemap = ToneMap::from_name(&a.tonemap)
        .ok_or_else(|| anyhow!("--tonemap must be one of {}, got '{}'", ToneMap::NAMES.join(", "), a.tonemap))?;
    if !a.exposure.is_finite() {
        return Err(anyhow!("--exposure must be a finite number of stops"));
    }
    let mut bsdfs = Vec::new();
    let mut labels = Vec::new();
    for (name, json) in GALLERY {
        let b = MaterialDesc::from_json_str(json)
            .and_then(|d| d.build())
            .map_err(|e| anyhow!("gallery material {name}: {e}"))?;
        bsdfs.push(b);
        labels.push(name.to_string());
    }
    let rows = bsdfs.len().div_ceil(a.cols);
    let settings = Settings {
        integrator: Integrator::Path,
        spp: a.spp,
        max_depth: a.max_depth,
        seed: a.seed,
        ..Settings::default()
    };
    settings.validate(a.cell, a.cell).map_err(|e| anyhow!("{e}"))?;
    let cells = CellLighting { env: load_env(&a.env)?, lights: Vec::new(), ambient: Rgb::ZERO, show_background: true };
    let image = with_progress(cells_tile_count(bsdfs.len(), a.cell), a.quiet, "gallery", |done| {
        render_cells(&bsdfs, a.cols, a.cell, &cells, &settings, Some(done)).map_err(|e| anyhow!("{e}"))
    })?;
    match brdfkit_render::image::output_kind(&a.out).map_err(|e| anyhow!("{e}"))? {
        brdfkit_render::image::OutputKind::Exr => image.save(&a.out, a.exposure, tonemap).map_err(|e| anyhow!("{e}")),
        brdfkit_render::image::OutputKind::Png => {
            let layout =
                GridLayout { cols: a.cols, rows, cell: a.cell, labels: &labels, title: Some("brdfkit gallery") };
            labelled_grid(&image, &layout, a.exposure, tonemap).save_png(&a.out).map_err(|e| anyhow!("{e}"))
        }
    }
}
