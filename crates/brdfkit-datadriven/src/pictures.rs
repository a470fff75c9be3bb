//! Pictures: tables as rendered spheres, in a labelled row (navigation sweeps) or placed on a 2D
//! map of the database.

use crate::model::Model;
use crate::{Error, Result};
use brdfkit::measured::{Measured, TableBxdf};
use brdfkit::{Bsdf, Bxdf, Rgb};
use brdfkit_render::compose::{CellLighting, GridLayout, labelled_grid, render_cells};
use brdfkit_render::plot::Raster;
use brdfkit_render::{EnvMap, Integrator, Settings, ToneMap};
use std::sync::Arc;

/// Height of the studio environment's table.
const STUDIO_HEIGHT: usize = 256;

/// The BSDF of BRDF values at the model's bins (a MERL table, nearest-bin lookups).
pub fn bsdf_of(model: &Model, rho: &[f32]) -> Bsdf {
    let table = Arc::new(model.to_table(rho));
    Bsdf::single(Bxdf::Measured(Measured::Table(TableBxdf::new(table, false))))
}

/// How spheres are rendered: path traced under the built-in studio environment.
#[derive(Clone, Copy, Debug)]
pub struct SphereStyle {
    pub cell: usize,
    pub spp: usize,
}

fn lighting() -> CellLighting {
    CellLighting {
        env: Some(Arc::new(EnvMap::studio(STUDIO_HEIGHT))),
        lights: Vec::new(),
        ambient: Rgb::ZERO,
        show_background: true,
    }
}

fn settings(style: SphereStyle) -> Settings {
    Settings { integrator: Integrator::Path, spp: style.spp, max_depth: 3, seed: 0, ..Settings::default() }
}

/// A labelled row of spheres (`cols` a row), with an optional title.
pub fn sphere_row(
    bsdfs: &[Bsdf],
    labels: &[String],
    cols: usize,
    style: SphereStyle,
    title: Option<&str>,
) -> Result<Raster> {
    let s = settings(style);
    s.validate(style.cell, style.cell).map_err(|e| Error::new(e.to_string()))?;
    let cols = cols.clamp(1, bsdfs.len().max(1));
    let img = render_cells(bsdfs, cols, style.cell, &lighting(), &s, None).map_err(|e| Error::new(e.to_string()))?;
    let layout = GridLayout { cols, rows: bsdfs.len().div_ceil(cols), cell: style.cell, labels, title };
    Ok(labelled_grid(&img, &layout, 0.0, ToneMap::Aces))
}

/// The map of a model's materials (`brdfkit db map`): each material's sphere, rendered from its
/// reconstruction, at its first two coordinates, or at its first two embedding coordinates with
/// `embedded`.
pub fn model_map(model: &Model, embedded: bool, size: (usize, usize), style: SphereStyle) -> Result<Raster> {
    let (points, axes): (Vec<(f64, f64)>, (&str, &str)) = if embedded {
        let e = model
            .embedding
            .as_ref()
            .ok_or_else(|| Error::new("the model has no embedding (build it with --embed D)"))?;
        if e.dim < 2 {
            return Err(Error::new("the embedding has one dimension; a map needs two"));
        }
        ((0..model.n()).map(|i| (e.points[(i, 0)], e.points[(i, 1)])).collect(), ("embedding 1", "embedding 2"))
    } else {
        if model.rank() < 2 {
            return Err(Error::new("the model has one component; a map needs two"));
        }
        (
            (0..model.n()).map(|i| (model.coords_of(i)[0], model.coords_of(i)[1])).collect(),
            ("component 1", "component 2"),
        )
    };
    let bsdfs: Vec<_> = (0..model.n())
        .map(|i| Ok(bsdf_of(model, &model.decode(&model.coords_of(i)[..model.k])?)))
        .collect::<Result<_>>()?;
    let title = format!("{} materials, {} mapping", model.n(), model.mapping.name());
    map_picture(&points, &bsdfs, &model.names, axes, size, style, &title)
}

/// A map: each material's sphere at its 2D position (scaled to the picture), its name under it,
/// the axes named at the edges.
pub fn map_picture(
    points: &[(f64, f64)],
    bsdfs: &[Bsdf],
    names: &[String],
    axes: (&str, &str),
    size: (usize, usize),
    style: SphereStyle,
    title: &str,
) -> Result<Raster> {
    let s = settings(style);
    s.validate(style.cell, style.cell).map_err(|e| Error::new(e.to_string()))?;
    let cell = style.cell;
    let (w, h) = size;
    let margin = cell as f64 * 0.75 + 30.0;
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in points {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let sx = if x1 > x0 { (w as f64 - 2.0 * margin) / (x1 - x0) } else { 0.0 };
    let sy = if y1 > y0 { (h as f64 - 2.0 * margin - 30.0) / (y1 - y0) } else { 0.0 };
    let img = render_cells(bsdfs, bsdfs.len(), cell, &lighting(), &s, None).map_err(|e| Error::new(e.to_string()))?;
    let spheres = Raster::from_image(&img, 0.0, ToneMap::Aces);
    let bg = [236u8, 236, 236];
    let mut out = Raster::new(w, h, bg);
    let ink = [40u8, 40, 40];
    out.text(title, 10, 8, 2, ink);
    out.text(&format!("x: {}", axes.0), 10, h as i64 - 18, 1, ink);
    out.text(&format!("y: {} (up)", axes.1), (w / 2) as i64, h as i64 - 18, 1, ink);
    for (i, &(x, y)) in points.iter().enumerate() {
        let cx = margin + (x - x0) * sx;
        let cy = h as f64 - margin - (y - y0) * sy;
        let (px, py) = ((cx - cell as f64 / 2.0).round() as i64, (cy - cell as f64 / 2.0).round() as i64);
        // Copy the sphere's disc only (its background stays the map's).
        let r = cell as f64 * 0.5 * 0.83;
        for yy in 0..cell {
            for xx in 0..cell {
                let (dx, dy) = (xx as f64 + 0.5 - cell as f64 / 2.0, yy as f64 + 0.5 - cell as f64 / 2.0);
                if dx * dx + dy * dy <= r * r {
                    let c = spheres.get(i * cell + xx, yy);
                    out.blend(px + xx as i64, py + yy as i64, c, 1.0);
                }
            }
        }
        let label = &names[i];
        let lw = brdfkit_render::font::text_width(label, 1) as i64;
        out.text(label, (cx as i64) - lw / 2, py + cell as i64 - 2, 1, ink);
    }
    Ok(out)
}
