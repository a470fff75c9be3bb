//! What a fit guarantees whatever the data: parameters inside the template's bounds, a material
//! that conserves energy, and a Jacobian whose grouped finite differences equal one-by-one ones.

use brdfkit::material::MaterialDesc;
use brdfkit::validation::{CheckOptions, check_energy};
use brdfkit_fit::solve::{CentralDifferences, JacobianMethod, Mode, Problem};
use brdfkit_fit::{Data, FitOptions, Metric, Template, fit};
use serde_json::json;

fn data_of(m: serde_json::Value) -> Data {
    let bsdf = MaterialDesc::from_value(m.clone()).unwrap().build().unwrap();
    Data::from_material(&bsdf, m, None, "material".into())
}

#[test]
fn bounds_hold_when_the_data_lies_outside_them() {
    let data = data_of(json!({"type":"ward","diffuse":[0.2,0.3,0.4],"specular":0.05,"alpha":0.3}));
    let t = Template::load(r#"{"type":"ward","diffuse":{"fit":[0,0.25]},"specular":"?","alpha":{"fit":[0.01,0.1]}}"#)
        .unwrap();
    let r = fit(&data, &t, &FitOptions::default()).unwrap();
    let m = &r.material;
    let alpha = m["alpha"].as_f64().unwrap();
    assert!((0.01..=0.1).contains(&alpha), "{alpha}");
    assert!(alpha > 0.09, "pushed to the bound: {alpha}");
    for c in m["diffuse"].as_array().unwrap() {
        let c = c.as_f64().unwrap();
        assert!((0.0..=0.25).contains(&c), "{c}");
    }
}

#[test]
fn a_fit_to_data_that_creates_energy_still_conserves_it() {
    // Reflectance 1.3 is a valid description but reflects more than it receives; the fit over
    // the whole range [0, 1e6] stops below 1 and passes brdfkit check's energy test.
    let data = data_of(json!({"type":"lambertian","reflectance":[1.3,0.5,0.2]}));
    let t = Template::load(r#"{"type":"lambertian","reflectance":"?"}"#).unwrap();
    let r = fit(&data, &t, &FitOptions::default()).unwrap();
    let refl: Vec<f64> = r.material["reflectance"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(refl[0] < 1.0 && refl[0] > 0.9, "{refl:?}");
    assert!((refl[1] - 0.5).abs() < 1e-3 && (refl[2] - 0.2).abs() < 1e-3, "{refl:?}");
    let bsdf = MaterialDesc::from_value(r.material.clone()).unwrap().build().unwrap();
    let e = check_energy(&bsdf, &CheckOptions::default());
    assert_eq!(e.status, brdfkit::validation::Status::Pass, "{}", e.detail);
    // The same in a joint fit with a shared parameter.
    let data = data_of(json!({"type":"oren-nayar","reflectance":[1.2,0.5,0.2],"sigma":10}));
    let t = Template::load(r#"{"type":"oren-nayar","reflectance":"?","sigma":"?"}"#).unwrap();
    let r = fit(&data, &t, &FitOptions::default()).unwrap();
    let bsdf = MaterialDesc::from_value(r.material.clone()).unwrap().build().unwrap();
    assert_eq!(check_energy(&bsdf, &CheckOptions::default()).status, brdfkit::validation::Status::Pass);
    assert!(r.max_albedo <= 1.0, "{}", r.max_albedo);
}

#[test]
fn grouped_finite_differences_equal_one_parameter_at_a_time() {
    let data = data_of(json!({"type":"mix","components":[
        {"weight":1,"bsdf":{"type":"lambertian","reflectance":[0.3,0.2,0.1]}},
        {"weight":1,"bsdf":{"type":"microfacet","reflectance":[0.7,0.6,0.5],"distribution":{"type":"beckmann","alpha":0.2},"fresnel":{"type":"dielectric","eta":1.5}}}]}));
    let s = data.samples.subsample(3000);
    let t = Template::builtin("beckmann").unwrap();
    let mut p = Problem::new(&t, &s, Metric::Log, Mode::Joint);
    p.penalty = 1.0; // the penalty rows too
    let x = t.start_point(&[0.3, 0.6, 0.4, 0.7]);
    let u = p.u_of(&x);
    let grouped = CentralDifferences::default().jacobian(&p, &u).unwrap();
    let n = p.n_params();
    assert_eq!(p.groups.len(), 4, "two colours and two numbers");
    p.groups = (0..n).map(|i| vec![i]).collect();
    let single = CentralDifferences::default().jacobian(&p, &u).unwrap();
    let scale = single.amax();
    assert!(scale > 0.0);
    assert!((grouped - single).amax() <= 1e-9 * scale);
}

/// The exact Jacobian (dual numbers through the models) equals central differences for every
/// built-in template, jointly and channel by channel, the energy penalty rows (the albedo
/// estimate at fixed canonical samples) included.
#[test]
fn dual_number_jacobian_equals_central_differences() {
    use brdfkit_fit::exact::DualNumbers;
    let data = data_of(json!({"type":"mix","components":[
        {"weight":1,"bsdf":{"type":"lambertian","reflectance":[0.3,0.2,0.1]}},
        {"weight":1,"bsdf":{"type":"microfacet","reflectance":[0.7,0.6,0.5],"distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"dielectric","eta":1.5}}}]}));
    let s = data.samples.subsample(2000);
    let mut compared = 0;
    for name in brdfkit_fit::template::builtin_names() {
        let t = Template::builtin(name).unwrap();
        let mut modes = vec![Mode::Joint];
        if !t.has_shared() {
            modes.push(Mode::Channel(1));
        }
        for (mode, metric) in modes.into_iter().zip([Metric::Ngan, Metric::Log]) {
            let mut p = Problem::new(&t, &s, metric, mode);
            p.penalty = 2.0;
            p.energy_limit = 0.05; // active at every direction
            let x = t.start_point(&vec![0.35; t.fields.len()]);
            let x = match mode {
                Mode::Joint => x,
                Mode::Channel(c) => {
                    let mut k = 0;
                    t.fields
                        .iter()
                        .map(|f| {
                            k += f.len();
                            x[k - f.len() + if f.spec.rgb { c } else { 0 }]
                        })
                        .collect()
                }
            };
            let u = p.u_of(&x);
            let exact = DualNumbers.jacobian(&p, &u).unwrap();
            // The reference perturbs one parameter at a time over every row: a colour's channel
            // also moves the other channels' penalty rows, through a two-lobe model's lobe
            // probability (the luminance of its colours).
            p.groups = (0..p.n_params()).map(|i| vec![i]).collect();
            p.channel_of = vec![None; p.n_params()];
            // Data rows come from f rounded to f32, whose differences carry that rounding over
            // the step: a wide step, and the rounding as a noise floor. Penalty rows are f64
            // estimates with steps where a sample's lobe choice flips: a narrow step, so that
            // none is straddled.
            let step = 1e-3;
            let fd = CentralDifferences { step }.jacobian(&p, &u).unwrap();
            let fd_fine = CentralDifferences { step: 1e-6 }.jacobian(&p, &u).unwrap();
            let data_rows = p.samples.len() * if mode == Mode::Joint { 3 } else { 1 };
            let rmax = p.residuals(&x).unwrap().iter().fold(0.0f64, |m, r| m.max(r.abs()));
            let noise = 4.0 * f32::EPSILON as f64 * rmax / (2.0 * step);
            for i in 0..p.n_params() {
                for (rows, reference, noise) in [(0..data_rows, &fd, noise), (data_rows..p.n_rows(), &fd_fine, 0.0)] {
                    let scale = rows.clone().map(|r| reference[(r, i)].abs()).fold(0.0, f64::max);
                    let worst = rows.clone().map(|r| (exact[(r, i)] - reference[(r, i)]).abs()).fold(0.0, f64::max);
                    assert!(
                        worst <= 2e-3 * scale + noise + 1e-9,
                        "{name} {mode:?} parameter {i}, rows {rows:?}: {worst:e} off at column scale {scale:e} (noise {noise:e})"
                    );
                }
                let scale = (0..data_rows).map(|r| fd[(r, i)].abs()).fold(0.0, f64::max);
                assert!(scale > 0.0, "{name} {mode:?}: column {i} is zero");
                compared += 1;
            }
        }
    }
    eprintln!("{compared} Jacobian columns compared");
}
