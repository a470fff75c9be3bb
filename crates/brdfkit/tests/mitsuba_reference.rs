//! Cross-check against Mitsuba 3, an independent implementation: GGX and Beckmann conductors
//! (isotropic and anisotropic), rough dielectrics and the Lambertian, plus Mitsuba's Fresnel
//! functions. The reference values are in `tests/data/mitsuba_reference.json`, made by
//! `tools/mitsuba/reference.py` with Mitsuba 3's `scalar_rgb` variant (float32).
//!
//! Mitsuba computes Beckmann's Smith G1 with Walter et al. 2007's rational approximation;
//! brdfkit uses the exact erf form. For those cases the reference is corrected by the ratio of the
//! two published formulas before comparing (the rest of the computation is Mitsuba's).

use brdfkit::fresnel::{fr_complex, fr_dielectric};
use brdfkit::material::MaterialDesc;
use brdfkit::{TransportMode, Vec3};
use serde_json::Value;

fn reference() -> Value {
    let text = include_str!("data/mitsuba_reference.json");
    serde_json::from_str(text).expect("reference JSON parses")
}

fn vec3(v: &Value) -> Vec3 {
    let a: Vec<f64> = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    Vec3::new(a[0], a[1], a[2])
}

/// Walter et al. 2007, eq. 27: the rational approximation of Beckmann's G1.
fn g1_walter(w: Vec3, ax: f64, ay: f64) -> f64 {
    let s2 = w.x * w.x + w.y * w.y;
    if s2 == 0.0 {
        return 1.0;
    }
    let alpha = ((ax * ax * w.x * w.x + ay * ay * w.y * w.y) / s2).sqrt();
    let a = w.z.abs() / (alpha * s2.sqrt());
    if a >= 1.6 { 1.0 } else { (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a) }
}

/// The exact Beckmann G1, written out here independently of the library.
fn g1_exact(w: Vec3, ax: f64, ay: f64) -> f64 {
    let s2 = w.x * w.x + w.y * w.y;
    if s2 == 0.0 {
        return 1.0;
    }
    let alpha = ((ax * ax * w.x * w.x + ay * ay * w.y * w.y) / s2).sqrt();
    let a = w.z.abs() / (alpha * s2.sqrt());
    let lambda = 0.5 * ((-a * a).exp() / (a * std::f64::consts::PI.sqrt()) - libm::erfc(a));
    1.0 / (1.0 + lambda.max(0.0))
}

fn alphas(material: &Value) -> (f64, f64) {
    let d = &material["distribution"];
    match d.get("alpha") {
        Some(a) => (a.as_f64().unwrap(), a.as_f64().unwrap()),
        None => (d["alpha_x"].as_f64().unwrap(), d["alpha_y"].as_f64().unwrap()),
    }
}

/// Relative difference against the larger magnitude.
fn rel(a: f64, b: f64) -> f64 {
    let m = a.abs().max(b.abs());
    if m == 0.0 { 0.0 } else { (a - b).abs() / m }
}

/// Values below this (1/sr) are compared absolutely: float32 flushes far tails towards zero.
const FLOOR: f64 = 1e-6;
const TOL: f64 = 1e-4;

#[test]
fn bsdfs_agree_with_mitsuba() {
    let r = reference();
    let mut report = Vec::new();
    let (mut total, mut compared, mut f32_outliers) = (0usize, 0usize, 0usize);
    let mut failures = Vec::new();
    for case in r["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let material = &case["material"];
        let bsdf = MaterialDesc::from_value(material.clone()).unwrap().build().unwrap();
        let beckmann = case["beckmann_g1"].as_str() == Some("walter-rational");
        let (ax, ay) = if material.get("distribution").is_some() { alphas(material) } else { (1.0, 1.0) };
        let mut worst: f64 = 0.0;
        for s in case["samples"].as_array().unwrap() {
            total += 1;
            let (wo, wi) = (vec3(&s["wo"]), vec3(&s["wi"]));
            // Mitsuba's float32 values, and the float64 model of the same formulas.
            let mut refs =
                [(vec3(&s["f"]), s["pdf"].as_f64().unwrap()), (vec3(&s["f_f64"]), s["pdf_f64"].as_f64().unwrap())];
            if beckmann {
                let up = |w: Vec3| if w.z < 0.0 { -w } else { w };
                let ratio = |w: Vec3| g1_exact(up(w), ax, ay) / g1_walter(up(w), ax, ay);
                for (f, p) in refs.iter_mut() {
                    *f *= ratio(wo) * ratio(wi);
                    *p *= ratio(wo);
                }
            }
            let f = bsdf.f(wo, wi, TransportMode::Radiance);
            let pdf = bsdf.pdf(wo, wi);
            let ours = [f[0], f[1], f[2], pdf];
            let (mitsuba, model) = (refs[0], refs[1]);
            let theirs =
                [[mitsuba.0.x, mitsuba.0.y, mitsuba.0.z, mitsuba.1], [model.0.x, model.0.y, model.0.z, model.1]];
            for q in 0..4 {
                let o = ours[q];
                let (m, d) = (theirs[0][q], theirs[1][q]);
                if o.abs().max(m.abs()) < FLOOR {
                    if (o - m).abs() > FLOOR * TOL * 10.0 && (o - m).abs() > 1e-9 {
                        failures.push(format!("{name} wo {wo} wi {wi} [{q}]: {o} vs Mitsuba {m} (near zero)"));
                    }
                    continue;
                }
                compared += 1;
                let e = rel(o, m);
                worst = worst.max(e);
                if e <= TOL {
                    continue;
                }
                // Accept only where Mitsuba's float32 value is itself off the float64 evaluation
                // by more than the tolerance and brdfkit matches the float64 evaluation.
                if rel(m, d) > TOL && rel(o, d) <= TOL {
                    f32_outliers += 1;
                    continue;
                }
                failures
                    .push(format!("{name} wo {wo} wi {wi} [{q}]: {o} vs Mitsuba {m}, float64 model {d} (rel {e:.2e})"));
            }
        }
        report.push(format!("{name}: max relative difference {worst:.1e}"));
    }
    eprintln!(
        "{}\n{compared} values compared, {f32_outliers} where Mitsuba's float32 rounding exceeds 1e-4",
        report.join("\n")
    );
    assert!(total > 3000, "the reference covers {total} pairs");
    assert!(f32_outliers * 200 <= compared, "too many float32 outliers: {f32_outliers} of {compared}");
    assert!(failures.is_empty(), "{} disagreements:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn fresnel_agrees_with_mitsuba() {
    let r = reference();
    let mut n = 0;
    for e in r["fresnel_dielectric"].as_array().unwrap() {
        let (c, eta, f) = (e["cos_theta_i"].as_f64().unwrap(), e["eta"].as_f64().unwrap(), e["F"].as_f64().unwrap());
        let ours = fr_dielectric(c, eta);
        assert!((ours - f).abs() < 2e-6 + 1e-5 * f, "dielectric cos {c} eta {eta}: {ours} vs {f}");
        n += 1;
    }
    for e in r["fresnel_conductor"].as_array().unwrap() {
        let (c, eta, k, f) = (
            e["cos_theta_i"].as_f64().unwrap(),
            e["eta"].as_f64().unwrap(),
            e["k"].as_f64().unwrap(),
            e["F"].as_f64().unwrap(),
        );
        let ours = fr_complex(c, eta, k);
        assert!((ours - f).abs() < 2e-6 + 1e-5 * f, "conductor cos {c} eta {eta} k {k}: {ours} vs {f}");
        n += 1;
    }
    assert!(n > 400);
}
