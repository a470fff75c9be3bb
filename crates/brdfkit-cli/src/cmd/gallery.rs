//! `brdfkit gallery`: every model of the built-in gallery on a sphere under the studio
//! environment, labelled, in one PNG.

use super::render::{check_output, load_env, with_progress};
use anyhow::{Result, anyhow};
use brdfkit::Rgb;
use brdfkit::catalog::GALLERY;
use brdfkit::material::MaterialDesc;
use brdfkit_render::compose::{
    CellLighting, GridLayout, NoiseTarget, cells_tile_count, labelled_grid, render_cells_to_noise,
};
use brdfkit_render::image::OutputKind;
use brdfkit_render::{Integrator, Settings, ToneMap};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Output file: .png (labelled) or .exr (linear radiance, no labels)
    #[arg(long, default_value = "gallery.png")]
    out: PathBuf,
    /// Spheres per row
    #[arg(long, default_value_t = 6, value_parser = crate::args::whole(1, GALLERY.len()), allow_negative_numbers = true)]
    cols: usize,
    /// Size of each sphere's cell in pixels, [16, 2048]
    #[arg(long, default_value_t = 160, value_parser = crate::args::whole(16, 2048), allow_negative_numbers = true)]
    cell: usize,
    /// Samples per pixel of every cell (a noisy cell gets more: --noise)
    #[arg(long, default_value_t = 64, value_parser = crate::args::whole(1, brdfkit_render::render::MAX_SPP), allow_negative_numbers = true)]
    spp: usize,
    /// The relative noise a cell may have: a number in (0, 1], `median` (the default: that of
    /// the median cell at --spp, so that no sphere is grainier than most) or `off` (every cell
    /// --spp samples). A cell noisier than this at --spp (the rough refraction of glass) gets
    /// (noise / NOISE)^2 times the samples, up to --max-spp
    #[arg(long, default_value = "median", value_parser = noise_target, allow_negative_numbers = true)]
    noise: Noise,
    /// The most samples per pixel a noisy cell gets
    #[arg(long, default_value_t = 256, value_parser = crate::args::whole(1, brdfkit_render::render::MAX_SPP), allow_negative_numbers = true)]
    max_spp: usize,
    /// Longest path in segments (enough for light to pass through glass)
    #[arg(long, default_value_t = 6, value_parser = crate::args::whole(1, brdfkit_render::render::MAX_DEPTH), allow_negative_numbers = true)]
    max_depth: usize,
    /// Environment: studio, none or a lat-long .exr file
    #[arg(long, default_value = "studio")]
    env: String,
    /// Random seed
    #[arg(long, default_value_t = 0, value_parser = crate::args::whole_u64(0, u64::MAX), allow_negative_numbers = true)]
    seed: u64,
    /// Exposure in stops for PNG output (0 by default: the studio is made to be seen at 0)
    #[arg(long, value_parser = crate::args::real(-64.0, 64.0), allow_negative_numbers = true)]
    exposure: Option<f64>,
    /// Tone mapping for PNG output: clamp, reinhard or aces (default)
    #[arg(long)]
    tonemap: Option<String>,
    /// No progress bar, no notes on stderr
    #[arg(long, short)]
    quiet: bool,
    /// Scale down any camera sample whose radiance has a channel above this value (a biased
    /// preview without fireflies, as pbrt-v4's maxcomponentvalue); unbiased by default
    #[arg(long, value_parser = crate::args::real(1e-6, 1e30), allow_negative_numbers = true)]
    clamp: Option<f64>,
    /// A measured material to show too (MERL .binary, Cornell .brdf or angle .csv), repeatable.
    /// By default the gallery fills its last row with the Cornell measurements of
    /// ../shared/data/brdfs/cornell (or $BRDFKIT_DATA/brdfs/cornell) when they are there
    #[arg(long, value_name = "FILE")]
    measured: Vec<String>,
}

/// `--noise`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Noise {
    Off,
    Median,
    Relative(f64),
}

fn noise_target(s: &str) -> Result<Noise, String> {
    match s {
        "off" => Ok(Noise::Off),
        "median" => Ok(Noise::Median),
        _ => match s.parse::<f64>() {
            Ok(v) if v > 0.0 && v <= 1.0 => Ok(Noise::Relative(v)),
            _ => Err("must be a relative noise in (0, 1], median or off".to_string()),
        },
    }
}

/// The Cornell measurements the gallery shows by default, in this order.
const CORNELL: &[&str] = &["garnet_red.brdf", "acryl_blue.brdf", "krylon_blue.brdf"];

/// The measured files to show: those given, else as many Cornell files as fill the last row
/// (at least one), from the data folder when it exists.
fn measured_files(given: &[String], analytic: usize, cols: usize, quiet: bool) -> Vec<String> {
    if !given.is_empty() {
        return given.to_vec();
    }
    let root = std::env::var_os("BRDFKIT_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::PathBuf::from("../shared/data"));
    let dir = root.join("brdfs").join("cornell");
    let found: Vec<String> =
        CORNELL.iter().map(|f| dir.join(f)).filter(|p| p.is_file()).map(|p| p.display().to_string()).collect();
    if found.is_empty() {
        if !quiet {
            eprintln!(
                "note: no measured data in {}: the gallery shows the analytic models only (--measured FILE adds one)",
                dir.display()
            );
        }
        return Vec::new();
    }
    let fill = match (cols - analytic % cols) % cols {
        0 => 1,
        n => n,
    };
    found.into_iter().take(fill).collect()
}

pub fn run(a: Args) -> Result<()> {
    let mut inputs: Vec<std::path::PathBuf> = a.measured.iter().map(std::path::PathBuf::from).collect();
    inputs.extend(std::path::Path::new(&a.env).is_file().then(|| std::path::PathBuf::from(&a.env)));
    check_output(&a.out, &["png", "exr"], &inputs)?;
    // A given --exposure or --tonemap is refused for EXR; the default tone map is ACES.
    let ex =
        super::render::OutputArgs { exposure: a.exposure, tonemap: a.tonemap.clone(), quiet: a.quiet }.parse(&a.out)?;
    let tonemap = if a.tonemap.is_some() { ex.tonemap } else { ToneMap::Aces };
    let mut bsdfs = Vec::new();
    let mut labels = Vec::new();
    for (name, json) in GALLERY {
        let b = MaterialDesc::from_json_str(json)
            .and_then(|d| d.build())
            .map_err(|e| anyhow!("gallery material {name}: {e}"))?;
        bsdfs.push(b);
        labels.push(name.to_string());
    }
    for f in measured_files(&a.measured, bsdfs.len(), a.cols, a.quiet) {
        let desc = serde_json::json!({"type": "measured", "file": f}).to_string();
        let (_, b) = crate::common::material(&desc).map_err(|e| anyhow!("--measured {f}: {e}"))?;
        let stem = std::path::Path::new(&f).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or(f.clone());
        bsdfs.push(b);
        labels.push(format!("{} (measured)", stem.replace('_', " ")));
    }
    let rows = bsdfs.len().div_ceil(a.cols);
    let settings = Settings {
        integrator: Integrator::Path,
        spp: a.spp,
        max_depth: a.max_depth,
        seed: a.seed,
        clamp: a.clamp,
        ..Settings::default()
    };
    settings.validate(a.cell, a.cell).map_err(|e| anyhow!("{e}"))?;
    let cells = CellLighting { env: load_env(&a.env)?, lights: Vec::new(), ambient: Rgb::ZERO, show_background: true };
    // The same rule as render and sweep: a map file is exposed from its mean luminance.
    let lit = super::render::Lighting {
        env: cells.env.clone(),
        lights: Vec::new(),
        ambient: Rgb::ZERO,
        settings,
        show_background: true,
    };
    let exposure = lit.exposure(ex.stops, &a.out, a.quiet);
    let max_spp = a.max_spp.max(a.spp);
    let target = match a.noise {
        Noise::Off => None,
        Noise::Median => Some(NoiseTarget { relative: None, max_spp }),
        Noise::Relative(v) => Some(NoiseTarget { relative: Some(v), max_spp }),
    };
    let (image, spp) = with_progress(cells_tile_count(bsdfs.len(), a.cell), a.quiet, "gallery", |done| {
        render_cells_to_noise(&bsdfs, a.cols, a.cell, &cells, &settings, target, Some(done)).map_err(|e| anyhow!("{e}"))
    })?;
    if !a.quiet {
        let more: Vec<String> =
            labels.iter().zip(&spp).filter(|(_, n)| **n > a.spp).map(|(l, n)| format!("{l} {n}")).collect();
        if !more.is_empty() {
            eprintln!("note: more samples per pixel for the noisiest cells (--noise): {}", more.join(", "));
        }
    }
    match brdfkit_render::image::output_kind(&a.out).map_err(|e| anyhow!("{e}"))? {
        OutputKind::Exr => image.save(&a.out, exposure, tonemap).map_err(|e| anyhow!("{e}")),
        OutputKind::Png => {
            let layout =
                GridLayout { cols: a.cols, rows, cell: a.cell, labels: &labels, title: Some("brdfkit gallery") };
            labelled_grid(&image, &layout, exposure, tonemap).save_png(&a.out).map_err(|e| anyhow!("{e}"))
        }
    }
}
