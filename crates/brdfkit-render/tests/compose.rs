//! The composite pictures, checked by content: the gallery's spheres where they should be, a
//! sweep's brightness moving the right way, and plots drawing their curves.

use brdfkit::catalog::GALLERY;
use brdfkit::material::MaterialDesc;
use brdfkit::{Bsdf, Rgb, Vec3};
use brdfkit_render::compose::{
    CELL_FOV, CellLighting, GridLayout, NoiseTarget, Vary, labelled_grid, relative_noise, render_cells,
    render_cells_to_noise, sweep_materials,
};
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
        assert!(svg.contains(&format!("#{:02X}{:02X}{:02X}", c[0], c[1], c[2])));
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

/// A cell's scene as `render_cells` builds it, for measuring its noise.
fn cell_scene(b: &Bsdf, env: Option<Arc<EnvMap>>, cell: usize) -> Scene {
    let mut scene = Scene::single(b.clone(), env, cell, cell);
    scene.camera = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, CELL_FOV, cell, cell);
    scene
}

#[test]
fn noisy_cells_get_the_samples_that_bring_them_to_the_target() {
    let cell = 48;
    let env = Some(Arc::new(EnvMap::studio(64)));
    let lighting = CellLighting { env: env.clone(), lights: vec![], ambient: Rgb::ZERO, show_background: true };
    let glass = bsdf(r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.2}}"#);
    let gold = bsdf(
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","material":"Au"}}"#,
    );
    let bsdfs = [glass, gold];
    let target = NoiseTarget { relative: Some(0.05), max_spp: 2048 };
    // The noise of one image: that of the mean of two independent ones times sqrt(2).
    let noise_of = |b: &Bsdf, seeds: [u64; 2], t: Option<NoiseTarget>| -> (f64, usize) {
        let mut imgs = Vec::new();
        let mut spp = 0;
        for seed in seeds {
            let s = Settings { integrator: Integrator::Path, spp: 32, max_depth: 6, seed, ..Settings::default() };
            let (img, n) = render_cells_to_noise(std::slice::from_ref(b), 1, cell, &lighting, &s, t, None).unwrap();
            imgs.push(img);
            spp = n[0];
        }
        (relative_noise(&cell_scene(b, env.clone(), cell), &imgs[0], &imgs[1]) * 2f64.sqrt(), spp)
    };
    let (glass_plain, n) = noise_of(&bsdfs[0], [1, 2], None);
    assert_eq!(n, 32);
    assert!(glass_plain > 0.15, "rough glass at 32 spp is grainy: {glass_plain}");
    let (glass_more, n) = noise_of(&bsdfs[0], [1, 2], Some(target));
    assert!(n > 8 * 32 && n <= 2048, "rough glass gets many more samples: {n}");
    assert!(glass_more < 0.065, "and reaches the target: {glass_more} at {n} spp");
    let loose = NoiseTarget { relative: Some(0.5), max_spp: 2048 };
    let (gold_noise, n) = noise_of(&bsdfs[1], [1, 2], Some(loose));
    assert!(gold_noise < 0.5, "{gold_noise}");
    assert_eq!(n, 32, "a cell already below the target keeps its samples");
    // The grid reports the samples of each cell; against the median cell (of glass, gold and
    // a Lambertian), the glass gets more and the others keep theirs.
    let lambert = bsdf(r#"{"type":"lambertian","reflectance":0.5}"#);
    let three = [bsdfs[0].clone(), bsdfs[1].clone(), lambert];
    let s = Settings { integrator: Integrator::Path, spp: 32, max_depth: 6, seed: 3, ..Settings::default() };
    let (_, spp) = render_cells_to_noise(&bsdfs, 2, cell, &lighting, &s, Some(target), None).unwrap();
    assert!(spp[0] > 8 * 32 && spp[0] > spp[1], "the glass needs more than the gold: {spp:?}");
    let median = NoiseTarget { relative: None, max_spp: 2048 };
    let (_, spp) = render_cells_to_noise(&three, 3, cell, &lighting, &s, Some(median), None).unwrap();
    assert!(spp[0] > 2 * 32 && spp[1..].iter().filter(|n| **n == 32).count() >= 1, "{spp:?}");
}
