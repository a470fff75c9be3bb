//! The report picture of a fit: the measured data and the fit side by side.
//!
//! Top row: spheres path traced under the built-in studio environment, measured, fitted, and
//! the absolute difference of the two renders (scaled by [`DIFF_GAIN`]). Middle row: the
//! theta_h x theta_d slices at phi_d = 90 degrees of both, and their difference. Bottom row:
//! polar plots of both lobes in the plane of incidence at theta_i = 0, 30 and 60 degrees (f as
//! luminance, radius logarithmic over three decades). A title and a caption name the data, the
//! template, the metric, the error and the samples.

use crate::FitError;
use crate::data::Data;
use crate::fit::FitResult;
use brdfkit::Bsdf;
use brdfkit::material::MaterialDesc;
use brdfkit_render::compose::{CellLighting, GridLayout, labelled_grid, render_cells};
use brdfkit_render::font;
use brdfkit_render::image::Image;
use brdfkit_render::plot::{Canvas, Curve, PolarPanel, Raster, legend, lobe_curve, nice_ceiling, slice_image};
use brdfkit_render::{EnvMap, Integrator, Settings, ToneMap};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

/// Gain applied to the difference images.
pub const DIFF_GAIN: f32 = 4.0;
/// Side of a sphere or slice cell, in pixels.
pub const CELL: usize = 240;
const BG: [u8; 3] = [24, 24, 24];
const INK: [u8; 3] = [235, 235, 235];
const MEASURED: [u8; 3] = [214, 39, 40];
const FITTED: [u8; 3] = [31, 119, 180];

fn diff(a: &Image, b: &Image, gain: f32) -> Image {
    let mut d = Image::new(a.width, a.height);
    for (o, (p, q)) in d.data.iter_mut().zip(a.data.iter().zip(&b.data)) {
        *o = [0, 1, 2].map(|c| (p[c] - q[c]).abs() * gain);
    }
    d
}

fn side_by_side(images: &[&Image]) -> Image {
    let w: usize = images.iter().map(|i| i.width).sum();
    let h = images.iter().map(|i| i.height).max().unwrap_or(0);
    let mut out = Image::new(w, h);
    let mut x = 0;
    for i in images {
        out.blit(i, x, 0);
        x += i.width;
    }
    out
}

/// The report of `result` (fitted to `data`) as a raster. `progress` counts render tiles.
pub fn report(data: &Data, result: &FitResult, progress: Option<&AtomicUsize>) -> Result<Raster, FitError> {
    if data.desc.is_null() {
        return Err(FitError::new("the data has no description to render"));
    }
    let measured = MaterialDesc::from_value(data.desc.clone())
        .and_then(|d| d.build_with_base(data.base_dir.as_deref()))
        .map_err(|e| FitError::new(format!("data: {e}")))?;
    let fitted = MaterialDesc::from_value(result.material.clone())
        .and_then(|d| d.build())
        .map_err(|e| FitError::new(format!("fitted material: {e}")))?;
    let rows = [spheres(&measured, &fitted, progress)?, slices(&measured, &fitted), plots(&measured, &fitted)];
    let width = rows.iter().map(|r| r.width).max().unwrap_or(0);
    let title = format!(
        "fit of {} to {}",
        result.template,
        Path::new(&data.name).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or(data.name.clone())
    );
    let caption = format!(
        "{} error {:.4e} (per channel {:.3e} {:.3e} {:.3e}); {} valid samples, {}; fitted on {}",
        result.metric.name(),
        result.error,
        result.error_per_channel[0],
        result.error_per_channel[1],
        result.error_per_channel[2],
        result.samples,
        result.skipped.describe(),
        result.fit_samples
    );
    let params = result.params_line();
    let head_h = 14 + 2 * font::line_height(2) + 2 * font::line_height(1) + 10;
    let height = head_h + rows.iter().map(|r| r.height).sum::<usize>();
    let mut out = Raster::new(width, height, BG);
    out.text(&font::fit_text(&title, width - 16, 2), 8, 8, 2, INK);
    let mut y = 8 + font::line_height(2) + 4;
    for line in [caption, params] {
        for l in brdfkit_render::compose::wrap_label(&line, width - 16, 1) {
            out.text(&l, 8, y as i64, 1, INK);
            y += font::line_height(1);
        }
    }
    let mut y = head_h;
    for r in &rows {
        out.blit(r, (width - r.width) / 2, y);
        y += r.height;
    }
    Ok(out)
}

/// Write the report as a PNG (through a temporary file).
pub fn write_report(
    data: &Data,
    result: &FitResult,
    path: &Path,
    progress: Option<&AtomicUsize>,
) -> Result<(), FitError> {
    report(data, result, progress)?.save_png(path).map_err(|e| FitError::new(e.to_string()))
}

/// Render tiles the report's spheres take (for a progress bar).
pub fn tile_count() -> usize {
    brdfkit_render::compose::cells_tile_count(2, CELL)
}

fn spheres(measured: &Bsdf, fitted: &Bsdf, progress: Option<&AtomicUsize>) -> Result<Raster, FitError> {
    let settings =
        Settings { integrator: Integrator::Path, spp: 32, max_depth: 3, seed: 0, stratify: true, clamp: None };
    let lighting = CellLighting {
        env: Some(Arc::new(EnvMap::studio(256))),
        lights: Vec::new(),
        ambient: brdfkit::Rgb::ZERO,
        show_background: true,
    };
    let img = render_cells(&[measured.clone(), fitted.clone()], 2, CELL, &lighting, &settings, progress)
        .map_err(|e| FitError::new(e.to_string()))?;
    let a = img.crop(0, 0, CELL, CELL);
    let b = img.crop(CELL, 0, CELL, CELL);
    let d = diff(&a, &b, DIFF_GAIN);
    let all = side_by_side(&[&a, &b, &d]);
    let labels = vec!["measured".to_string(), "fit".to_string(), format!("|measured - fit| x{DIFF_GAIN}")];
    let layout = GridLayout { cols: 3, rows: 1, cell: CELL, labels: &labels, title: Some("studio environment") };
    Ok(labelled_grid(&all, &layout, 0.0, ToneMap::Aces))
}

fn slices(measured: &Bsdf, fitted: &Bsdf) -> Raster {
    let phi_d = std::f64::consts::FRAC_PI_2;
    let a = slice_image(measured, CELL, phi_d);
    let b = slice_image(fitted, CELL, phi_d);
    let d = diff(&a, &b, DIFF_GAIN);
    let all = side_by_side(&[&a, &b, &d]);
    let labels = vec!["measured".to_string(), "fit".to_string(), format!("|measured - fit| x{DIFF_GAIN}")];
    let layout = GridLayout {
        cols: 3,
        rows: 1,
        cell: CELL,
        labels: &labels,
        title: Some("theta_h (0-90, right) x theta_d (0-90, up), phi_d = 90"),
    };
    labelled_grid(&all, &layout, 0.0, ToneMap::Aces)
}

fn plots(measured: &Bsdf, fitted: &Bsdf) -> Raster {
    let (pw, ph) = (CELL as f64, 165.0);
    let angles = [0.0f64, 30.0, 60.0];
    let mut canvas = Canvas::new((pw * 3.0) as usize, (ph + 40.0) as usize);
    canvas.background = [250, 250, 250];
    let mut all_curves = Vec::new();
    for (i, t) in angles.iter().enumerate() {
        let ti = t.to_radians();
        let curves = vec![
            Curve {
                label: "measured".into(),
                color: MEASURED,
                points: lobe_curve(measured, ti, false, false, 180),
                dashed: false,
            },
            Curve {
                label: "fit".into(),
                color: FITTED,
                points: lobe_curve(fitted, ti, false, false, 180),
                dashed: true,
            },
        ];
        let vmax = nice_ceiling(curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)).fold(0.0, f64::max));
        let title = format!("f, theta_i = {t}°");
        let marks = [(ti, "light")];
        let panel =
            PolarPanel { title: &title, curves: &curves, marks: &marks, log_decades: Some(3.0), max: Some(vmax) };
        panel.draw(&mut canvas, pw * i as f64, 0.0, pw, ph);
        if i == 0 {
            all_curves = curves;
        }
    }
    legend(&mut canvas, 12.0, ph + 4.0, &all_curves);
    canvas.text(
        pw * 1.5,
        ph + 12.0,
        "plane of incidence, radius log over 3 decades",
        1,
        [90, 90, 90],
        brdfkit_render::plot::Anchor::Middle,
    );
    canvas.to_raster()
}
