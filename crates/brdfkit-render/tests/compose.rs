//! The composite pictures, checked by content: the gallery's spheres where they should be, a
//! sweep's brightness moving the right way, and plots drawing their curves.

use brdfkit::catalog::GALLERY;
use brdfkit::material::MaterialDesc;
use brdfkit::{Bsdf, Rgb, Vec3};
use brdfkit_render::compose::{CELL_FOV, CellLighting, GridLayout, Vary, labelled_grid, render_cells, sweep_materials};
use brdfkit_render::plot::{Canvas, Curve, PALETTE, PolarPanel, lobe_curve};
use brdfkit_render::{Camera, EnvMap, Image, Integrator, Light, Scene, Settings, ToneMap, render};
use std::sync::Arc;

fn bsdf(json: &str) -> Bsdf {
    MaterialDesc::from_json_str(json).unwrap().build().unwrap()
}

/// The projected radius, in pixels, of the unit sphere in a cell of `cell` pixels.
fn silhouette_radius(cell: usize) -> f64 {
    (0.25f64).asin().tan() / (0.5 * CELL_FOV.to_radians()).tan() * cell as f64 / 2.0
}

#[test]
fn gallery_cells_show_each_sphere_inside_its_silhouette() {
    let cell = 40;
    let bsdfs: Vec<Bsdf> = GALLERY.iter().map(|(_, j)| bsdf(j)).collect();
    let env = Some(Arc::new(EnvMap::studio(64)));
    let lighting = CellLighting { env: env.clone(), lights: vec![], ambient: Rgb::ZERO, show_background: true };
    let settings = Settings { integrator: Integrator::Path, spp: 4, max_depth: 4, seed: 5, ..Settings::default() };
    let cols = 6;
    let img = render_cells(&bsdfs, cols, cell, &lighting, &settings, None).unwrap();
    assert_eq!((img.width, img.height), (cols * cell, GALLERY.len().div_ceil(cols) * cell));
    // The background alone, seen by the same camera with the same random numbers.
    let mut empty = Scene::single(bsdfs[0].clone(), env, cell, cell);
    empty.spheres.clear();
    empty.camera = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, CELL_FOV, cell, cell);
    let bg = render(&empty, &settings, None).unwrap().image;
    let r = silhouette_radius(cell);
    for (k, (name, _)) in GALLERY.iter().enumerate() {
        let (x0, y0) = ((k % cols) * cell, (k / cols) * cell);
        let (mut inside, mut differs) = (0, 0);
        for y in 0..cell {
            for x in 0..cell {
                let d = ((x as f64 + 0.5 - cell as f64 / 2.0).powi(2) + (y as f64 + 0.5 - cell as f64 / 2.0).powi(2))
                    .sqrt();
                let p = img.get(x0 + x, y0 + y);
                let b = bg.get(x, y);
                if d > r + 1.0 {
                    // The same up to rounding: the vectorised and the scalar integrators compute
                    // the background in single and double precision.
                    assert!(
                        (0..3).all(|c| (p[c] - b[c]).abs() <= 1e-4 * b[c].abs().max(1e-3)),
                        "{name}: pixel ({x}, {y}) outside the silhouette is not background: {p:?} vs {b:?}"
                    );
                } else if d < r - 1.5 {
                    inside += 1;
                    if (0..3).any(|c| (p[c] - b[c]).abs() > 1e-6) {
                        differs += 1;
                    }
                }
            }
        }
        assert!(differs as f64 > 0.9 * inside as f64, "{name}: only {differs} of {inside} pixels show the sphere");
    }
    // Labels add one band per row, with text in it.
    let labels: Vec<String> = GALLERY.iter().map(|(n, _)| n.to_string()).collect();
    let layout = GridLayout { cols, rows: GALLERY.len().div_ceil(cols), cell, labels: &labels, title: Some("gallery") };
    let raster = labelled_grid(&img, &layout, 0.0, ToneMap::Aces);
    assert!(raster.height > img.height && raster.width == img.width);
    let lit_text = raster.data.iter().filter(|p| **p == [235, 235, 235]).count();
    assert!(lit_text > 500, "label text pixels: {lit_text}");
}

/// Mean luminance of each cell's central disc.
fn cell_means(img: &Image, n: usize, cell: usize) -> Vec<f64> {
    let r = silhouette_radius(cell) * 0.95;
    (0..n)
        .map(|k| {
            let (mut s, mut c) = (0.0, 0);
            for y in 0..cell {
                for x in 0..cell {
                    let d = ((x as f64 + 0.5 - cell as f64 / 2.0).powi(2)
                        + (y as f64 + 0.5 - cell as f64 / 2.0).powi(2))
                    .sqrt();
                    if d < r {
                        let p = img.get(k * cell + x, y);
                        s += 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64;
                        c += 1;
                    }
                }
            }
            s / c as f64
        })
        .collect()
}

#[test]
fn exponent_sweep_darkens_and_reflectance_sweep_brightens() {
    // Unnormalised Blinn-Phong under one point light: a higher exponent narrows the highlight.
    let base: serde_json::Value =
        serde_json::from_str(r#"{"type":"blinn-phong","diffuse":0.2,"specular":0.6,"exponent":1}"#).unwrap();
    let sweep = sweep_materials(&base, &[Vary::parse("exponent=1,4,16,64,256").unwrap()], None).unwrap();
    assert_eq!(sweep.cells.iter().map(|c| c.label.as_str()).collect::<Vec<_>>()[4], "exponent=256");
    let bsdfs: Vec<Bsdf> = sweep.cells.iter().map(|c| c.bsdf.clone()).collect();
    let lighting = CellLighting {
        env: None,
        lights: vec![Light::Point { position: Vec3::new(-3.0, 3.0, 5.0), intensity: Rgb::splat(40.0) }],
        ambient: Rgb::ZERO,
        show_background: false,
    };
    let local = Settings { integrator: Integrator::Local, spp: 1, max_depth: 1, seed: 0, ..Settings::default() };
    let img = render_cells(&bsdfs, bsdfs.len(), 48, &lighting, &local, None).unwrap();
    let m = cell_means(&img, bsdfs.len(), 48);
    assert!(m.windows(2).all(|w| w[1] < w[0]), "brightness along the exponent sweep: {m:?}");
    // A Lambertian reflectance sweep under the studio, path traced: brighter with reflectance.
    let base: serde_json::Value = serde_json::from_str(r#"{"type":"lambertian","reflectance":0.1}"#).unwrap();
    let sweep = sweep_materials(&base, &[Vary::parse("reflectance=0.1,0.3,0.5,0.7,0.9").unwrap()], None).unwrap();
    let bsdfs: Vec<Bsdf> = sweep.cells.iter().map(|c| c.bsdf.clone()).collect();
    let lighting =
        CellLighting { env: Some(Arc::new(EnvMap::studio(64))), show_background: true, ..Default::default() };
    let path = Settings { integrator: Integrator::Path, spp: 8, max_depth: 3, seed: 1, ..Settings::default() };
    let img = render_cells(&bsdfs, bsdfs.len(), 48, &lighting, &path, None).unwrap();
    let m = cell_means(&img, bsdfs.len(), 48);
    assert!(m.windows(2).all(|w| w[1] > w[0]), "brightness along the reflectance sweep: {m:?}");
    // Same random numbers in every cell: the brightness is proportional to the reflectance.
    for (k, r) in [0.1, 0.3, 0.5, 0.7, 0.9].iter().enumerate() {
        assert!((m[k] / m[0] - r / 0.1).abs() < 1e-3 * r / 0.1, "{m:?}");
    }
}

#[test]
fn polar_plot_draws_each_material_and_the_lobe_on_the_mirror_side() {
    let materials = [
        bsdf(r#"{"type":"lambertian","reflectance":0.5}"#),
        bsdf(r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.15},"fresnel":{"type":"none"}}"#),
    ];
    let theta_i = 50f64.to_radians();
    let curves: Vec<Curve> = materials
        .iter()
        .enumerate()
        .map(|(i, b)| Curve {
            label: format!("m{i}"),
            color: PALETTE[i],
            points: lobe_curve(b, theta_i, false, false, 360),
            dashed: false,
        })
        .collect();
    let mut canvas = Canvas::new(500, 360);
    let marks = [(theta_i, "light")];
    let panel = PolarPanel { title: "t", curves: &curves, marks: &marks, log_decades: None, max: None };
    panel.draw(&mut canvas, 0.0, 0.0, 500.0, 360.0);
    let svg = canvas.to_svg();
    for c in &PALETTE[..2] {
        assert!(svg.contains(&format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])));
    }
    let r = canvas.to_raster();
    // The glossy curve's pixels lie on the mirror side (left of the centre, as the light is at
    // +x, drawn to the right); the Lambertian one is symmetric.
    let centre = 250.0;
    let side = |r: &brdfkit_render::plot::Raster, color: [u8; 3]| {
        let (mut left, mut right) = (0usize, 0usize);
        for y in 0..r.height {
            for x in 0..r.width {
                if r.get(x, y) == color {
                    if (x as f64) < centre { left += 1 } else { right += 1 }
                }
            }
        }
        (left, right)
    };
    let (gl, gr) = side(&r, PALETTE[1]);
    assert!(gl > 3 * gr && gl > 50, "glossy lobe pixels left {gl}, right {gr}");
    // Alone (on its own scale), the Lambertian lobe is a half circle.
    let mut alone = Canvas::new(500, 360);
    let panel = PolarPanel { title: "t", curves: &curves[..1], marks: &marks, log_decades: None, max: None };
    panel.draw(&mut alone, 0.0, 0.0, 500.0, 360.0);
    let r = alone.to_raster();
    let (dl, dr) = side(&r, PALETTE[0]);
    assert!(dl > 50 && dr > 50 && (dl as f64 / dr as f64 - 1.0).abs() < 0.2, "diffuse lobe {dl} / {dr}");
}
