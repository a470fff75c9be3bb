//! Exported Mitsuba 3 materials evaluate as brdfkit does, within 1e-3 relative.
//!
//! `tests/data/mitsuba_export.json` holds, for each material, brdfkit's XML and dict exports as
//! they were loaded by Mitsuba 3.9.1 (`scalar_rgb`) and Mitsuba's f at fixed direction pairs,
//! made by `python3 tools/mitsuba/export_check.py`. This test checks that brdfkit still exports
//! exactly those texts and that its f matches Mitsuba's. Mitsuba computes Beckmann's Smith G1
//! with Walter et al.'s rational approximation; for Beckmann lobes the test multiplies brdfkit's
//! value by the ratio of that approximation to the exact G1 (both written out below).

use brdfkit::material::MaterialDesc;
use brdfkit::{TransportMode, Vec3};
use brdfkit_fit::export::{Target, export};
use serde_json::Value;

/// Beckmann's exact Smith G1 and Walter et al. 2007's rational approximation of it, at
/// a = 1 / (alpha tan theta).
fn g1_exact(a: f64) -> f64 {
    2.0 / (1.0 + libm::erf(a) + (-a * a).exp() / (a * std::f64::consts::PI.sqrt()))
}
fn g1_walter(a: f64) -> f64 {
    if a >= 1.6 { 1.0 } else { (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a) }
}

/// Walter / exact for one direction and roughness.
fn g1_ratio(w: Vec3, ax: f64, ay: f64) -> f64 {
    let s2 = w.x * w.x + w.y * w.y;
    if s2 <= 0.0 {
        return 1.0;
    }
    let alpha = ((ax * ax * w.x * w.x + ay * ay * w.y * w.y) / s2).sqrt();
    let a = w.z.abs() / (alpha * s2.sqrt());
    g1_walter(a) / g1_exact(a)
}

/// (weight, component) pairs of a description.
fn parts(v: &Value, w: f64, out: &mut Vec<(f64, Value)>) {
    if v["type"] == "mix" {
        for c in v["components"].as_array().unwrap() {
            parts(&c["bsdf"], w * c["weight"].as_f64().unwrap(), out);
        }
    } else {
        out.push((w, v.clone()));
    }
}

/// brdfkit's f with Beckmann's G1 as Mitsuba computes it.
fn brdfkit_f(material: &Value, wo: Vec3, wi: Vec3) -> [f64; 3] {
    let mut ps = Vec::new();
    parts(material, 1.0, &mut ps);
    let mut f = [0.0; 3];
    for (w, p) in ps {
        let b = MaterialDesc::from_value(p.clone()).unwrap().build().unwrap();
        let v = b.f(wo, wi, TransportMode::Radiance);
        let d = &p["distribution"];
        let ratio = if d["type"] == "beckmann" {
            let (ax, ay) = match d["alpha"].as_f64() {
                Some(a) => (a, a),
                None => (d["alpha_x"].as_f64().unwrap(), d["alpha_y"].as_f64().unwrap()),
            };
            g1_ratio(wo, ax, ay) * g1_ratio(wi, ax, ay)
        } else {
            1.0
        };
        for c in 0..3 {
            f[c] += w * v[c] * ratio;
        }
    }
    f
}

fn vec3(v: &Value) -> Vec3 {
    let a = v.as_array().unwrap();
    Vec3::new(a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap())
}

#[test]
fn exported_materials_evaluate_in_mitsuba_as_in_brdfkit() {
    let r: Value = serde_json::from_str(include_str!("data/mitsuba_export.json")).unwrap();
    let cases = r["cases"].as_array().unwrap();
    assert!(cases.len() >= 10);
    let mut compared = 0;
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let m = &case["material"];
        assert_eq!(
            export(m, None, Target::Mitsuba).unwrap(),
            case["xml"].as_str().unwrap(),
            "{name}: XML export changed"
        );
        assert_eq!(
            export(m, None, Target::MitsubaDict).unwrap(),
            case["dict"].as_str().unwrap(),
            "{name}: dict export changed"
        );
        let mut worst: f64 = 0.0;
        for s in case["samples"].as_array().unwrap() {
            let (wo, wi) = (vec3(&s["wo"]), vec3(&s["wi"]));
            let ours = brdfkit_f(m, wo, wi);
            let theirs: Vec<f64> = s["f"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            for c in 0..3 {
                let (a, b) = (ours[c], theirs[c]);
                if a.abs().max(b.abs()) < 1e-6 {
                    continue;
                }
                let rel = (a - b).abs() / a.abs().max(b.abs());
                worst = worst.max(rel);
                assert!(rel <= 1e-3, "{name}: wo {wo} wi {wi} channel {c}: brdfkit {a}, Mitsuba {b} ({rel:.2e})");
                compared += 1;
            }
        }
        println!("{name}: largest relative difference {worst:.2e}");
    }
    assert!(compared > 2000, "{compared} values compared");
}
