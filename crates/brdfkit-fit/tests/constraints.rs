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
