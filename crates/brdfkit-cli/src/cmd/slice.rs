//! `brdfkit slice MATERIAL`: the theta_h x theta_d image of a BRDF at a fixed phi_d (90 degrees
//! by default), as BRDF Explorer shows it.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_render::font;
use brdfkit_render::image::OutputKind;
use brdfkit_render::plot::{Raster, slice_image};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Material: a .json/.toml file or inline JSON
    material: String,
    /// The difference azimuth phi_d in degrees
    #[arg(long, default_value_t = 90.0, allow_hyphen_values = true)]
    phi_d: f64,
    /// Image side in pixels (theta_h across, theta_d up, each from 0 to 90 degrees)
    #[arg(long, default_value_t = 256)]
    size: usize,
    /// Output: .png (tone-mapped, with axes) or .exr (the values of f, linear)
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    output: super::render::OutputArgs,
}

pub fn run(a: Args) -> Result<()> {
    let (_, bsdf) = common::material(&a.material)?;
    super::render::check_output(&a.out, &["png", "exr"])?;
    let ex = a.output.parse(&a.out)?;
    let (exposure, tonemap) = (ex.stops.unwrap_or(0.0), ex.tonemap);
    if a.size < 8 || a.size > 4096 {
        return Err(anyhow!("--size must be in [8, 4096] pixels, got {}", a.size));
    }
    if !a.phi_d.is_finite() {
        return Err(anyhow!("--phi-d must be a finite angle in degrees"));
    }
    let img = slice_image(&bsdf, a.size, a.phi_d.to_radians());
    match brdfkit_render::image::output_kind(&a.out).map_err(|e| anyhow!("{e}"))? {
        OutputKind::Exr => img.save(&a.out, exposure, tonemap).map_err(|e| anyhow!("{e}")),
        OutputKind::Png => {
            // The slice framed by its axes: theta_h along the bottom, theta_d up the left.
            let (ml, mb, mt, mr) = (44usize, 34usize, 26usize, 12usize);
            let ink = [230, 230, 230];
            let mut r = Raster::new(a.size + ml + mr, a.size + mt + mb, [24, 24, 24]);
            r.blit(&Raster::from_image(&img, exposure, tonemap), ml, mt);
            let title = format!("phi_d = {}°", a.phi_d);
            r.text(&title, (ml + a.size) as i64 - font::text_width(&title, 1) as i64, 8, 1, ink);
            let y_axis = (mt + a.size) as i64;
            for (i, label) in ["0", "45", "90"].iter().enumerate() {
                let x = ml as i64 + (i * a.size / 2) as i64 - font::text_width(label, 1) as i64 / 2;
                r.text(label, x, y_axis + 4, 1, ink);
                let y = y_axis - (i * a.size / 2) as i64 - 4;
                r.text(label, ml as i64 - 6 - font::text_width(label, 1) as i64, y, 1, ink);
            }
            let xl = "theta_h (degrees)";
            r.text(xl, (ml + a.size / 2) as i64 - font::text_width(xl, 1) as i64 / 2, y_axis + 18, 1, ink);
            r.text("theta_d", 2, mt as i64 - 12, 1, ink);
            r.save_png(&a.out).map_err(|e| anyhow!("{e}"))
        }
    }
}
