//! Whole-renderer checks: the white furnace, local shading against its closed form, and
//! determinism across thread counts.

use brdfkit::lanes::Level;
use brdfkit::material::MaterialDesc;
use brdfkit::{Bsdf, Rgb, Vec3};
use brdfkit_render::{EnvMap, Integrator, Light, Scene, Settings, render, render_at, render_scalar};
use std::sync::Arc;

fn bsdf(json: &str) -> Bsdf {
    MaterialDesc::from_json_str(json).unwrap().build().unwrap()
}

/// Whether the whole pixel (all four corners) sees the unit sphere at the origin.
fn pixel_inside(scene: &Scene, x: usize, y: usize) -> bool {
    [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)].iter().all(|(dx, dy)| {
        let d = scene.camera.ray_direction(x as f64 + dx, y as f64 + dy);
        scene.intersect(scene.camera.position, d, f64::INFINITY, None).is_some()
    })
}

fn pixel_outside(scene: &Scene, x: usize, y: usize) -> bool {
    [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)].iter().all(|(dx, dy)| {
        let d = scene.camera.ray_direction(x as f64 + dx, y as f64 + dy);
        scene.intersect(scene.camera.position, d, f64::INFINITY, None).is_none()
    })
}

#[test]
fn white_furnace_through_the_whole_renderer() {
    let albedo = Rgb::new(0.8, 0.5, 0.2);
    for integrator in [Integrator::Direct, Integrator::Path] {
        let scene = Scene::single(
            bsdf(r#"{"type":"lambertian","reflectance":[0.8,0.5,0.2]}"#),
            Some(Arc::new(EnvMap::constant(Rgb::ONE))),
            48,
            48,
        );
        let settings = Settings { integrator, spp: 64, max_depth: 4, seed: 3, ..Settings::default() };
        let out = render(&scene, &settings, None).unwrap();
        let (mut inside, mut sum) = (0usize, [0.0f64; 3]);
        for y in 0..48 {
            for x in 0..48 {
                let p = out.image.get(x, y);
                let v = out.variance.get(x, y);
                if pixel_inside(&scene, x, y) {
                    inside += 1;
                    for c in 0..3 {
                        sum[c] += p[c] as f64;
                        let sigma = (v[c] as f64).sqrt().max(1e-4);
                        assert!(
                            (p[c] as f64 - albedo[c]).abs() < 6.0 * sigma,
                            "{integrator:?} pixel ({x}, {y}) channel {c}: {} for albedo {} (sigma {sigma})",
                            p[c],
                            albedo[c]
                        );
                    }
                } else if pixel_outside(&scene, x, y) {
                    assert!(p.iter().all(|c| (c - 1.0).abs() < 1e-5), "background ({x}, {y}) {p:?}");
                }
            }
        }
        assert!(inside > 1000);
        for c in 0..3 {
            let mean = sum[c] / inside as f64;
            assert!(
                (mean / albedo[c] - 1.0).abs() < 0.003,
                "{integrator:?} channel {c}: mean {mean} for {}",
                albedo[c]
            );
        }
    }
}

/// The closed form of local shading at the centre of pixel (x, y): the hit on the unit sphere,
/// and ka Ia + f(wo, wi) (n.l) I / r^2 with the Blinn-Phong (or Lambertian) formula.
fn closed_form(
    scene: &Scene,
    x: usize,
    y: usize,
    light: Vec3,
    intensity: f64,
    ia: f64,
    (kd, ks, n, ka): (f64, f64, f64, f64),
) -> Option<f64> {
    let o = scene.camera.position;
    let d = scene.camera.ray_direction(x as f64 + 0.5, y as f64 + 0.5);
    // |o + t d|^2 = 1.
    let b = o.dot(d);
    let disc = b * b - (o.length_squared() - 1.0);
    if disc < 0.0 {
        return None;
    }
    let p = o + d * (-b - disc.sqrt());
    let nrm = p.normalize();
    let l = (light - p).normalize();
    let r2 = (light - p).length_squared();
    let v = -d;
    let nl = nrm.dot(l);
    let mut out = ka * ia;
    if nl > 0.0 {
        let h = (l + v).normalize();
        let f = kd / std::f64::consts::PI + ks * nrm.dot(h).max(0.0).powf(n);
        out += f * nl * intensity / r2;
    }
    Some(out)
}

#[test]
fn local_shading_matches_the_closed_form() {
    let light = Vec3::new(3.0, 4.0, 5.0);
    let (intensity, ia) = (30.0, 0.5);
    for (json, params) in [
        (r#"{"type":"lambertian","reflectance":0.7}"#, (0.7, 0.0, 1.0, 0.0)),
        (r#"{"type":"blinn-phong","diffuse":0.5,"specular":0.4,"exponent":30,"ambient":0.1}"#, (0.5, 0.4, 30.0, 0.1)),
    ] {
        let mut scene = Scene::single(bsdf(json), None, 40, 40);
        scene.lights = vec![Light::Point { position: light, intensity: Rgb::splat(intensity) }];
        scene.ambient = Rgb::splat(ia);
        let settings = Settings { integrator: Integrator::Local, spp: 1, max_depth: 1, seed: 0, ..Settings::default() };
        // The f64 reference path to 1e-5, every SIMD level (f32 lanes) to 1e-4 relative.
        for level in Level::available_levels() {
            let out = render_at(&scene, &settings, level, None).unwrap();
            let tol = if level == Level::Scalar { 1e-5 } else { 1e-4 };
            let mut lit = 0;
            for y in 0..40 {
                for x in 0..40 {
                    let got = out.image.get(x, y);
                    match closed_form(&scene, x, y, light, intensity, ia, params) {
                        Some(want) => {
                            if want > 0.0 {
                                lit += 1;
                            }
                            for c in got {
                                assert!(
                                    (c as f64 - want).abs() <= tol * want.max(1e-3),
                                    "{json} at {level}: pixel ({x}, {y}) {c} vs {want}"
                                );
                            }
                        }
                        None => assert_eq!(got, [0.0; 3], "background ({x}, {y})"),
                    }
                }
            }
            assert!(lit > 400, "{json}: {lit} lit pixels");
        }
    }
}

#[test]
fn point_and_directional_lights_agree_between_integrators() {
    // Without an environment or ambient light, direct lighting of a convex sphere by delta lights
    // is what local shading computes; the path integrator adds nothing more for a lone sphere.
    let mut scene = Scene::single(
        bsdf(r#"{"type":"blinn-phong","diffuse":[0.6,0.3,0.2],"specular":0.3,"exponent":12}"#),
        None,
        32,
        32,
    );
    scene.lights = vec![
        Light::Point { position: Vec3::new(-3.0, 2.0, 4.0), intensity: Rgb::splat(25.0) },
        Light::Directional { direction: Vec3::new(1.0, 1.0, 0.5).normalize(), irradiance: Rgb::new(0.5, 0.6, 0.7) },
    ];
    let mean = |integrator, spp| {
        let out =
            render(&scene, &Settings { integrator, spp, max_depth: 4, seed: 2, ..Settings::default() }, None).unwrap();
        out.image.mean()
    };
    let local = mean(Integrator::Local, 64);
    for integrator in [Integrator::Direct, Integrator::Path] {
        let m = mean(integrator, 64);
        for c in 0..3 {
            assert!((m[c] / local[c] - 1.0).abs() < 0.01, "{integrator:?} channel {c}: {} vs local {}", m[c], local[c]);
        }
    }
}

#[test]
fn same_seed_same_image_on_one_and_two_threads() {
    let scene = Scene::single(
        bsdf(r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.3}}"#),
        Some(Arc::new(EnvMap::studio(64))),
        40,
        33,
    );
    let settings = Settings { integrator: Integrator::Path, spp: 8, max_depth: 6, seed: 11, ..Settings::default() };
    let run = |threads: usize, seed: u64| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| render(&scene, &Settings { seed, ..settings }, None).unwrap().image)
    };
    let a = run(1, 11);
    let b = run(2, 11);
    assert_eq!(a, b, "the image depends on the thread count");
    let c = run(2, 12);
    assert_ne!(a, c, "the seed changes nothing");
}

#[test]
fn bad_settings_are_rejected() {
    let scene = Scene::single(bsdf(r#"{"type":"lambertian","reflectance":0.5}"#), None, 8, 8);
    for (s, what) in [
        (Settings { spp: 0, ..Settings::default() }, "--spp"),
        (Settings { spp: usize::MAX, ..Settings::default() }, "--spp"),
        (Settings { max_depth: 0, ..Settings::default() }, "--max-depth"),
    ] {
        let e = render(&scene, &s, None).unwrap_err();
        assert!(e.to_string().contains(what), "{e}");
    }
    let empty = Scene::single(bsdf(r#"{"type":"lambertian","reflectance":0.5}"#), None, 0, 8);
    assert!(render(&empty, &Settings::default(), None).unwrap_err().to_string().contains("image size"));
}

/// The materials of the agreement test: every entry of the gallery (every model, the variants
/// of each distribution, masking and Fresnel term, mixes with smooth and delta lobes) and a
/// measured material (the Cornell acrylic, irregular samples in a kd-tree).
fn every_material() -> Vec<(String, Bsdf)> {
    let mut v: Vec<(String, Bsdf)> =
        brdfkit::catalog::GALLERY.iter().map(|(name, json)| (name.to_string(), bsdf(json))).collect();
    let cornell =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/brdfs/cornell/acryl_blue.brdf");
    assert!(
        cornell.is_file(),
        "missing measured data {} (the shared data folder must sit beside the repository)",
        cornell.display()
    );
    let json = serde_json::json!({"type": "measured", "file": cornell.to_str().unwrap()});
    v.push(("measured-cornell".into(), MaterialDesc::from_value(json).unwrap().build().unwrap()));
    v
}

/// How closely two renders agree: the largest relative difference of the image means, and the
/// fraction of pixels whose channels all agree to `tol` relative (with a floor of 1e-2).
fn agreement(a: &brdfkit_render::Image, b: &brdfkit_render::Image, tol: f32) -> (f64, f64) {
    let (ma, mb) = (a.mean(), b.mean());
    let mean = (0..3).map(|c| (ma[c] - mb[c]).abs() / mb[c].abs().max(1e-6)).fold(0.0, f64::max);
    let close = a
        .data
        .iter()
        .zip(&b.data)
        .filter(|(p, q)| (0..3).all(|c| (p[c] - q[c]).abs() <= tol * q[c].abs().max(1e-2)))
        .count();
    (mean, close as f64 / a.data.len() as f64)
}

/// The SIMD levels of this CPU, said loudly, with those it lacks (and so were not tested).
fn simd_levels() -> Vec<Level> {
    let have: Vec<Level> = Level::available_levels().into_iter().filter(|&l| l != Level::Scalar).collect();
    let missing: Vec<&str> = Level::ALL.iter().filter(|l| !l.available()).map(|l| l.name()).collect();
    eprintln!(
        "SIMD levels tested against the scalar path: {:?}; NOT TESTED (this CPU lacks them): {:?}",
        have.iter().map(|l| l.name()).collect::<Vec<_>>(),
        missing
    );
    assert!(!have.is_empty(), "this CPU has no SIMD level: nothing vectorised was tested");
    have
}

#[test]
fn every_level_agrees_with_the_scalar_path_for_every_material() {
    // The vectorised integrator is the scalar one instantiated over f32 lanes: it draws the same
    // random numbers, so the images agree pixel by pixel up to rounding (and the rare sample
    // that rounding sends another way: an alias-table or lobe choice at a boundary, a grazing
    // direction).
    let levels = simd_levels();
    let env = Some(Arc::new(EnvMap::studio(64)));
    let mut worst = (0.0f64, 1.0f64);
    for (name, m) in every_material() {
        let scene = Scene::single(m, env.clone(), 16, 16);
        for (stratify, spp, depth) in [(true, 16, 3), (false, 7, 6)] {
            let settings =
                Settings { integrator: Integrator::Path, spp, max_depth: depth, seed: 4, stratify, clamp: None };
            let want = render_scalar(&scene, &settings, None).unwrap();
            for &level in &levels {
                let got = render_at(&scene, &settings, level, None).unwrap();
                let (mean, close) = agreement(&got.image, &want.image, 1e-3);
                worst = (worst.0.max(mean), worst.1.min(close));
                assert!(mean < 3e-3, "{name} at {level} (spp {spp}, depth {depth}): image means differ by {mean:.2e}");
                assert!(
                    close >= 0.9,
                    "{name} at {level} (spp {spp}, depth {depth}): only {:.1}% of pixels agree",
                    100.0 * close
                );
            }
        }
    }
    eprintln!(
        "every material: worst mean difference {:.2e}, worst fraction of agreeing pixels {:.3}",
        worst.0, worst.1
    );
}

#[test]
fn every_level_agrees_with_the_scalar_path_for_every_integrator_and_light() {
    let levels = simd_levels();
    let lights = vec![
        Light::Point { position: Vec3::new(-3.0, 2.0, 4.0), intensity: Rgb::splat(25.0) },
        Light::Directional { direction: Vec3::new(1.0, 1.0, 0.5), irradiance: Rgb::new(0.5, 0.6, 0.7) },
    ];
    let materials = [
        r#"{"type":"blinn-phong","diffuse":[0.6,0.3,0.2],"specular":0.3,"exponent":12,"ambient":0.05}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#,
        r#"{"type":"mix","components":[{"weight":0.7,"bsdf":{"type":"oren-nayar","reflectance":0.6,"sigma":20}},{"weight":0.3,"bsdf":{"type":"dielectric","eta":1.5}}]}"#,
        r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"beckmann","alpha":0.3}}"#,
    ];
    let studio = Some(Arc::new(EnvMap::studio(32)));
    let mut scenes: Vec<(String, Scene)> = Vec::new();
    for m in materials {
        // Lights alone, lights with an environment.
        for env in [None, studio.clone()] {
            let mut s = Scene::single(bsdf(m), env.clone(), 16, 16);
            s.lights = lights.clone();
            s.ambient = Rgb::splat(0.5);
            scenes.push((format!("{m} (environment: {})", env.is_some()), s));
        }
    }
    // Spheres that shadow and reflect each other, with different materials.
    let mut grid = Scene::grid(materials.iter().map(|m| bsdf(m)).collect(), 2, 12, studio.clone());
    grid.lights = lights.clone();
    scenes.push(("grid".into(), grid));
    for (name, scene) in &scenes {
        for integrator in [Integrator::Local, Integrator::Direct, Integrator::Path] {
            for spp in [9, 1] {
                let settings = Settings { integrator, spp, max_depth: 4, seed: 9, stratify: true, clamp: None };
                let want = render_scalar(scene, &settings, None).unwrap();
                for &level in &levels {
                    let got = render_at(scene, &settings, level, None).unwrap();
                    let tol = if integrator == Integrator::Local { 1e-4 } else { 1e-3 };
                    let (mean, close) = agreement(&got.image, &want.image, tol);
                    assert!(
                        mean < 3e-3,
                        "{name}, {integrator:?}, spp {spp}, at {level}: image means differ by {mean:.2e}"
                    );
                    let need = if integrator == Integrator::Local { 0.99 } else { 0.9 };
                    assert!(
                        close >= need,
                        "{name}, {integrator:?}, spp {spp}, at {level}: {:.1}% of pixels agree",
                        100.0 * close
                    );
                }
            }
        }
    }
}

#[test]
fn every_level_gives_the_same_image_on_one_and_two_threads() {
    let scene = Scene::grid(
        every_material().into_iter().take(6).map(|(_, m)| m).collect(),
        3,
        12,
        Some(Arc::new(EnvMap::studio(32))),
    );
    let settings =
        Settings { integrator: Integrator::Path, spp: 5, max_depth: 5, seed: 2, stratify: true, clamp: None };
    for level in Level::available_levels() {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| render_at(&scene, &settings, level, None).unwrap().image)
        };
        assert_eq!(run(1), run(2), "{level}: the image depends on the thread count");
    }
}
