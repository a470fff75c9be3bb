//! brdfkit-render against Mitsuba 3: the environment map's orientation, and renders of the same
//! scenes (a diffuse, a GGX gold and a rough glass sphere under grace_latlong.exr).
//!
//! The references were made by `tools/mitsuba/render_reference.py`; the environment map is read
//! at run time from the shared data folder, and its absence is a failure.

use brdfkit::material::MaterialDesc;
use brdfkit_render::{EnvMap, Image, Integrator, Scene, Settings, render};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn grace() -> EnvMap {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/envmaps/grace_latlong.exr");
    assert!(
        p.is_file(),
        "missing environment map {} (the shared data folder must sit beside the repository)",
        p.display()
    );
    EnvMap::from_exr(&p).expect("grace_latlong.exr loads")
}

fn meta() -> Value {
    let text = std::fs::read_to_string(data("mitsuba_render_reference.json")).expect("reference metadata");
    serde_json::from_str(&text).unwrap()
}

/// The reference image (mean) and its per-pixel standard error.
fn read_reference(path: &Path) -> (Image, Image) {
    use exr::prelude::*;
    let img = read_first_flat_layer_from_file(path).expect("reference EXR");
    let layer = &img.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let chan = |name: &str| -> Vec<f32> {
        let c = layer.channel_data.list.iter().find(|c| c.name == *name).unwrap_or_else(|| panic!("channel {name}"));
        c.sample_data.values_as_f32().collect()
    };
    let (r, g, b) = (chan("R"), chan("G"), chan("B"));
    let (sr, sg, sb) = (chan("stderr.R"), chan("stderr.G"), chan("stderr.B"));
    let mut mean = brdfkit_render::Image::new(w, h);
    let mut se = brdfkit_render::Image::new(w, h);
    for i in 0..w * h {
        mean.data[i] = [r[i], g[i], b[i]];
        se.data[i] = [sr[i], sg[i], sb[i]];
    }
    (mean, se)
}

#[test]
fn environment_orientation_matches_mitsuba() {
    let env = grace();
    let m = meta();
    let probe = m["envmap_probe"].as_array().unwrap();
    assert!(probe.len() > 100);
    let mut worst = 0.0f64;
    for p in probe {
        let d: Vec<f64> = p["d"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        // At the exact poles the azimuth, and so the value, hangs on the signs of zeros.
        if d[1].abs() > 1.0 - 1e-9 {
            continue;
        }
        let want: Vec<f64> = p["radiance"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let got = env.eval(brdfkit::Vec3::new(d[0], d[1], d[2]).normalize());
        for c in 0..3 {
            let err = (got[c] - want[c]).abs() / (want[c].abs() + 1e-3);
            worst = worst.max(err);
        }
    }
    // Mitsuba computes in float32; the inputs are the same half-float pixels.
    assert!(worst < 2e-3, "largest relative difference from Mitsuba's envmap: {worst}");
}

struct Agreement {
    mean_ratio: [f64; 3],
    median_abs_z: f64,
    frac_z3: f64,
    frac_z5: f64,
}

fn compare(name: &str, spp: usize, stratify: bool) -> Agreement {
    let m = meta();
    let scene_meta = m["scenes"].as_array().unwrap().iter().find(|s| s["name"] == name).expect(name);
    let desc = MaterialDesc::from_value(scene_meta["material"].clone()).unwrap();
    let bsdf = desc.build().unwrap();
    let res = m["resolution"].as_u64().unwrap() as usize;
    let depth = scene_meta["max_depth"].as_u64().unwrap() as usize;
    let scene = Scene::single(bsdf, Some(std::sync::Arc::new(grace())), res, res);
    let settings = Settings { integrator: Integrator::Path, spp, max_depth: depth, seed: 7, stratify, clamp: None };
    let out = render(&scene, &settings, None).unwrap();
    if let Ok(dir) = std::env::var("BRDFKIT_DUMP") {
        out.image.save(&Path::new(&dir).join(format!("{name}.exr")), 0.0, Default::default()).unwrap();
        out.variance.save(&Path::new(&dir).join(format!("{name}_var.exr")), 0.0, Default::default()).unwrap();
    }
    let (reference, se) = read_reference(&data(scene_meta["file"].as_str().unwrap()));
    assert_eq!((reference.width, reference.height), (res, res));
    let (mb, mm) = (out.image.mean(), reference.mean());
    // The noise of a pixel: the reference's own (its standard error), plus brdfkit's, taken as
    // the larger of brdfkit's per-pixel sample variance and Mitsuba's per-sample variance scaled
    // to brdfkit's sample count (a sample variance over a few hundred samples underestimates
    // heavy-tailed noise, such as that of light refracted through rough glass).
    let mitsuba_samples = (m["seeds"].as_u64().unwrap() * m["spp_per_seed"].as_u64().unwrap()) as f64;
    let mut zs = Vec::new();
    for i in 0..res * res {
        for c in 0..3 {
            let diff = out.image.data[i][c] as f64 - reference.data[i][c] as f64;
            let se2 = (se.data[i][c] as f64).powi(2);
            let var = (out.variance.data[i][c] as f64).max(se2 * mitsuba_samples / spp as f64) + se2;
            if var > 0.0 {
                zs.push((diff / var.sqrt()).abs());
            } else {
                assert!(diff.abs() < 1e-5, "{name}: pixel {i} differs by {diff} with no noise");
            }
        }
    }
    zs.sort_by(f64::total_cmp);
    let n = zs.len() as f64;
    let a = Agreement {
        mean_ratio: [mb[0] / mm[0], mb[1] / mm[1], mb[2] / mm[2]],
        median_abs_z: zs[zs.len() / 2],
        frac_z3: zs.iter().filter(|z| **z > 3.0).count() as f64 / n,
        frac_z5: zs.iter().filter(|z| **z > 5.0).count() as f64 / n,
    };
    eprintln!(
        "{name} (stratified: {stratify}): mean ratio brdfkit/mitsuba {:.4} {:.4} {:.4}; median |z| {:.3} (0.674 for pure noise); |z|>3: {:.2}%, |z|>5: {:.3}%",
        a.mean_ratio[0],
        a.mean_ratio[1],
        a.mean_ratio[2],
        a.median_abs_z,
        100.0 * a.frac_z3,
        100.0 * a.frac_z5
    );
    a
}

fn check(name: &str, spp: usize) {
    // Independent samples, as Mitsuba's sampler draws them, so that each pixel's sample variance
    // is an estimate of its noise.
    let a = compare(name, spp, false);
    for (c, r) in a.mean_ratio.iter().enumerate() {
        assert!((r - 1.0).abs() < 0.01, "{name}: channel {c} mean differs from Mitsuba's by {:.2}%", 100.0 * (r - 1.0));
    }
    // Differences consistent with noise: z = diff / sigma is distributed about as a standard
    // normal (median |z| = 0.674, P(|z| > 3) = 0.27%, P(|z| > 5) < 1e-6), allowing for the noise
    // of the per-pixel variance estimates themselves.
    assert!((0.5..0.85).contains(&a.median_abs_z), "{name}: median |z| {}", a.median_abs_z);
    assert!(a.frac_z3 < 0.01, "{name}: {:.2}% of pixel channels beyond 3 sigma", 100.0 * a.frac_z3);
    assert!(a.frac_z5 < 0.001, "{name}: {:.3}% of pixel channels beyond 5 sigma", 100.0 * a.frac_z5);
    // The default, stratified samples: the same mean, and errors no larger than the independent
    // samples' noise (smaller in fact, as stratification removes variance).
    let s = compare(name, spp, true);
    for (c, r) in s.mean_ratio.iter().enumerate() {
        assert!((r - 1.0).abs() < 0.01, "{name}, stratified: channel {c} mean differs by {:.2}%", 100.0 * (r - 1.0));
    }
    assert!(s.median_abs_z < a.median_abs_z, "{name}: stratification did not reduce the error");
    assert!(s.frac_z5 < 0.001, "{name}, stratified: {:.3}% beyond 5 sigma", 100.0 * s.frac_z5);
}

#[test]
fn diffuse_sphere_matches_mitsuba() {
    check("diffuse", 256);
}

#[test]
fn ggx_gold_sphere_matches_mitsuba() {
    check("ggx_gold", 256);
}

#[test]
fn rough_glass_sphere_matches_mitsuba() {
    check("rough_glass", 256);
}
