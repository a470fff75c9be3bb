//! Whole-renderer checks: the white furnace, local shading against its closed form, and
//! determinism across thread counts.

use brdfkit::material::MaterialDesc;
use brdfkit::{Bsdf, Rgb, Vec3};
use brdfkit_render::{EnvMap, Integrator, Light, Scene, Settings, render};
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
        let out = render(&scene, &settings, None).unwrap();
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
                                (c as f64 - want).abs() <= 1e-5 * want.max(1e-3),
                                "{json}: pixel ({x}, {y}) {c} vs {want}"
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

#[test]
fn vectorised_path_agrees_with_the_scalar_path() {
    // The vectorised integrator (single precision, sixteen samples at a time) draws the same
    // random numbers as the scalar one, so the two images agree pixel by pixel up to rounding
    // (and the rare sample that rounding sends another way).
    let materials = [
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#,
        r#"{"type":"lambertian","reflectance":[0.8,0.5,0.2]}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha_x":0.05,"alpha_y":0.4},"masking":"smith-correlated","fresnel":{"type":"schlick","r0":[0.9,0.6,0.3]}}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.6},"fresnel":{"type":"dielectric","eta":1.5}}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.002},"fresnel":{"type":"none"}}"#,
    ];
    let env = Some(Arc::new(EnvMap::studio(64)));
    let mut scenes: Vec<(String, Scene)> =
        materials.iter().map(|m| (m.to_string(), Scene::single(bsdf(m), env.clone(), 24, 24))).collect();
    scenes.push(("grid".into(), Scene::grid(materials.iter().map(|m| bsdf(m)).collect(), 3, 16, env.clone())));
    for (name, scene) in &scenes {
        for (stratify, spp, depth) in [(true, 64, 3), (false, 20, 6), (true, 7, 3), (true, 1, 2)] {
            let settings = Settings { integrator: Integrator::Path, spp, max_depth: depth, seed: 4, stratify };
            if !brdfkit_render::render::is_vectorised(scene, &settings) {
                eprintln!("no vectorised path on this CPU");
                return;
            }
            let a = render(scene, &settings, None).unwrap();
            let b = brdfkit_render::render::render_scalar(scene, &settings, None).unwrap();
            let (ma, mb) = (a.image.mean(), b.image.mean());
            let mut close = 0;
            for (p, q) in a.image.data.iter().zip(&b.image.data) {
                if (0..3).all(|c| (p[c] - q[c]).abs() <= 1e-4 * q[c].abs().max(1e-2)) {
                    close += 1;
                }
            }
            let n = a.image.data.len();
            for c in 0..3 {
                assert!((ma[c] / mb[c] - 1.0).abs() < 2e-4, "{name}: channel {c} mean {} vs {}", ma[c], mb[c]);
            }
            assert!(close as f64 >= 0.97 * n as f64, "{name} (stratified {stratify}): {close} of {n} pixels agree");
            // The vectorised path is deterministic across thread counts too.
            let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
            assert_eq!(one.install(|| render(scene, &settings, None).unwrap().image), a.image, "{name}");
        }
    }
}

#[test]
fn scenes_outside_the_vectorised_path_are_rendered_by_the_scalar_one() {
    let env = Some(Arc::new(EnvMap::studio(32)));
    let s = Settings::default();
    let gold = r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#;
    let mut lit = Scene::single(bsdf(gold), env.clone(), 8, 8);
    lit.lights = vec![Light::Point { position: Vec3::new(0.0, 3.0, 3.0), intensity: Rgb::ONE }];
    let glass = Scene::single(
        bsdf(r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.3}}"#),
        env.clone(),
        8,
        8,
    );
    let dark = Scene::single(bsdf(gold), None, 8, 8);
    for scene in [&lit, &glass, &dark] {
        assert!(!brdfkit_render::render::is_vectorised(scene, &s));
    }
    let local = Settings { integrator: Integrator::Local, ..s };
    assert!(!brdfkit_render::render::is_vectorised(&Scene::single(bsdf(gold), env, 8, 8), &local));
}
