//! `brdfkit slice MATERIAL`: the theta_h x theta_d image of a BRDF at a fixed phi_d (90 degrees
//! by default), as BRDF Explorer shows it, with a colour bar; linear or logarithmic, in the
//! material's colour or a false-colour map.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_render::image::OutputKind;
use brdfkit_render::plot::{ColorMap, SlicePicture, SliceScale, delta_only, slice_above, slice_image};
use std::path::PathBuf;

/// `--colormap`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Colormap {
    /// The colour of f as light (sRGB)
    Rgb,
    /// The luminance of f as grey levels
    #[value(alias = "gray")]
    Grey,
    /// The luminance of f through viridis
    Viridis,
    /// The luminance of f through inferno
    Inferno,
}

impl From<Colormap> for ColorMap {
    fn from(c: Colormap) -> ColorMap {
        match c {
            Colormap::Rgb => ColorMap::Rgb,
            Colormap::Grey => ColorMap::Grey,
            Colormap::Viridis => ColorMap::Viridis,
            Colormap::Inferno => ColorMap::Inferno,
        }
    }
}

#[derive(clap::Args)]
#[command(
    after_help = "Scale of the PNG: the colour bar beside the slice runs from 0 (or, with --log, DECADES decades \
    below its top) to its top, and says what each colour means. By default the top is the 99.9th percentile of the \
    slice's values (the largest channel for rgb, the luminance for the other maps), so that at most one value in a \
    thousand, such as a specular spike, shows at the top colour; the largest value is written under the bar. \
    --exposure EV puts the top at 2^-EV instead (f times 2^EV reaches 1 there). --tonemap applies to the linear \
    scale only. An .exr output holds the linear values of f, and takes none of these options."
)]
pub struct Args {
    /// Material: a built-in name (brdfkit list --materials), a .json/.toml file or inline JSON
    material: String,
    /// The difference azimuth phi_d in degrees, in [-360, 360]
    #[arg(long, default_value_t = 90.0, value_parser = crate::args::real(-360.0, 360.0), allow_negative_numbers = true)]
    phi_d: f64,
    /// Image side in pixels (theta_h across, theta_d up, each from 0 to 90 degrees)
    #[arg(long, default_value_t = 256, value_parser = crate::args::whole(8, 4096), allow_negative_numbers = true)]
    size: usize,
    /// Colours of the PNG: rgb (the colour of f as light; the default), or the luminance of f
    /// as grey, viridis or inferno
    #[arg(long, value_enum)]
    colormap: Option<Colormap>,
    /// Logarithmic scale over DECADES decades below the top of the colour bar (3 when given
    /// without a number; 0 is linear, the default)
    #[arg(
        long,
        value_name = "DECADES",
        num_args = 0..=1,
        default_missing_value = "3",
        value_parser = crate::args::real(0.0, 12.0),
        allow_negative_numbers = true
    )]
    log: Option<f64>,
    /// Output: .png (with axes and a colour bar) or .exr (the values of f, linear)
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    output: super::render::OutputArgs,
}

pub fn run(a: Args) -> Result<()> {
    let (_, bsdf) = common::material(&a.material)?;
    super::render::check_output(&a.out, &["png", "exr"], &common::material_inputs(&a.material))?;
    let ex = a.output.parse(&a.out)?;
    let kind = brdfkit_render::image::output_kind(&a.out).map_err(|e| anyhow!("{e}"))?;
    if kind == OutputKind::Exr {
        for (given, name) in [(a.log.is_some(), "--log"), (a.colormap.is_some(), "--colormap")] {
            if given {
                return Err(anyhow!(
                    "{name} applies to PNG output only; '{}' is EXR, written as the linear values of f",
                    a.out.display()
                ));
            }
        }
    }
    let decades = a.log.unwrap_or(0.0);
    if decades > 0.0 && a.output.tonemap.is_some() {
        return Err(anyhow!("--tonemap applies to the linear scale only; --log spreads the decades evenly"));
    }
    if delta_only(&bsdf) && !a.output.quiet {
        eprintln!("warning: {} is delta-only (specular): f is 0 off its deltas, so the slice is black", a.material);
    }
    let phi_d = a.phi_d.to_radians();
    let img = slice_image(&bsdf, a.size, phi_d);
    if kind == OutputKind::Exr {
        return img.save(&a.out, 0.0, ex.tonemap).map_err(|e| anyhow!("{e}"));
    }
    let colormap: ColorMap = a.colormap.unwrap_or(Colormap::Rgb).into();
    let above = slice_above(a.size, phi_d);
    let top = match ex.stops {
        Some(ev) => 2f64.powf(-ev),
        None => SlicePicture::auto_top(&img, &above, colormap),
    };
    let scale = if decades > 0.0 { SliceScale::Log(decades) } else { SliceScale::Linear(ex.tonemap) };
    let title = match scale {
        SliceScale::Log(d) => format!("phi_d = {}°, log over {d} decades", a.phi_d),
        SliceScale::Linear(_) => format!("phi_d = {}°, linear", a.phi_d),
    };
    let picture = SlicePicture { image: &img, above: &above, colormap, scale, top, title: &title };
    picture.render().save_png(&a.out).map_err(|e| anyhow!("{e}"))
}
