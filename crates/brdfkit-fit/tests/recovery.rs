//! Recovery: a MERL table tabulated (in memory) from a known material, fitted with the template
//! of the same form, gives back every parameter within 2%, with an error at the level of the
//! table's quantisation (the error of the true material against its own table), and a material
//! that passes the validation suite.
//!
//! The known materials: one of each built-in template's form, and Low et al.'s fits of three
//! MERL materials from ../shared/data/merl-fits/materials.jsonl (a diffuse, a glossy and a
//! sharp one), fitted with the `cook-torrance` template they are written in.

use brdfkit::TransportMode;
use brdfkit::material::MaterialDesc;
use brdfkit::measured::tabulate::tabulate_fn;
use brdfkit::validation::{CheckOptions, check_bsdf};
use brdfkit_fit::eval::Evaluator;
use brdfkit_fit::fit::{errors_of, field_value};
use brdfkit_fit::{Data, FitOptions, Metric, Template, fit};
use serde_json::Value;

fn table_of(truth: &Value) -> Data {
    let bsdf = MaterialDesc::from_value(truth.clone()).unwrap().build().unwrap();
    let (table, _) = tabulate_fn(&|wo, wi| bsdf.f(wo, wi, TransportMode::Radiance));
    Data::from_table(&table, "in-memory table").unwrap()
}

fn numbers(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().map(|x| x.as_f64().unwrap()).collect(),
        v => vec![v.as_f64().unwrap()],
    }
}

/// Fit `template` to the table of `truth` and compare every fitted field with the truth.
fn recover(name: &str, truth: &str, template: &str, metric: Metric) {
    let truth: Value = serde_json::from_str(truth).unwrap();
    let data = table_of(&truth);
    let t = Template::load(template).unwrap();
    let opts = FitOptions { metric, fit_samples: 32768, ..FitOptions::default() };
    let r = fit(&data, &t, &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
    let truth_desc = MaterialDesc::from_value(truth.clone()).unwrap().to_value();
    let floor = errors_of(&Evaluator::new(&truth_desc, None).unwrap(), &data.samples, metric).0;
    println!(
        "{name}: error {:.3e} (true material {:.3e}, start {:.3e}), {} evaluations, {:.2} s",
        r.error, floor, r.start_error, r.evaluations, r.seconds
    );
    for f in &t.fields {
        let want = numbers(&field_value(&truth_desc, &f.path));
        let got = numbers(&field_value(&r.material, &f.path));
        for (w, g) in want.iter().zip(&got) {
            let rel = (g - w).abs() / w.abs().max(1e-12);
            println!("  {}: {g:.6} (true {w}, {:.2e} relative)", f.path, rel);
            assert!(rel <= 0.02, "{name}: {} = {got:?}, true {want:?}", f.path);
        }
    }
    // The error of the true material is the table's quantisation (f32 storage) and the f32
    // evaluation; the fit reaches that level.
    assert!(r.error <= 2.0 * floor + 1e-9 * r.start_error, "{name}: error {} vs floor {floor}", r.error);
    let bsdf = MaterialDesc::from_value(r.material.clone()).unwrap().build().unwrap();
    let report = check_bsdf(&bsdf, &CheckOptions::quick());
    assert!(report.passed(), "{name}: the fit fails the validation suite: {report:?}");
}

#[test]
fn lambertian_and_oren_nayar() {
    recover("lambertian", r#"{"type":"lambertian","reflectance":[0.8,0.45,0.12]}"#, "lambertian", Metric::Ngan);
    recover(
        "oren-nayar",
        r#"{"type":"oren-nayar","reflectance":[0.6,0.5,0.3],"sigma":25}"#,
        "oren-nayar",
        Metric::Ngan,
    );
}

#[test]
fn blinn_phong_and_ward() {
    recover(
        "blinn-phong",
        r#"{"type":"blinn-phong","diffuse":[0.3,0.2,0.1],"specular":[0.3,0.35,0.4],"exponent":120,"normalized":true}"#,
        "blinn-phong",
        Metric::Ngan,
    );
    recover(
        "ward",
        r#"{"type":"ward","diffuse":[0.1,0.3,0.5],"specular":[0.08,0.06,0.05],"alpha":0.15}"#,
        "ward",
        Metric::Log,
    );
}

#[test]
fn microfacet_templates() {
    recover(
        "ggx",
        r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":[0.3,0.2,0.1]}},{"weight":1,"bsdf":{"type":"microfacet","reflectance":[0.8,0.7,0.6],"distribution":{"type":"ggx","alpha":0.12},"fresnel":{"type":"dielectric","eta":1.6}}}]}"#,
        "ggx",
        Metric::Ngan,
    );
    recover(
        "beckmann",
        r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":[0.05,0.1,0.2]}},{"weight":1,"bsdf":{"type":"microfacet","reflectance":[0.5,0.5,0.6],"distribution":{"type":"beckmann","alpha":0.25},"fresnel":{"type":"dielectric","eta":1.45}}}]}"#,
        "beckmann",
        Metric::CubeRoot,
    );
    recover(
        "ggx-conductor",
        r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":[0.02,0.03,0.01]}},{"weight":1,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","eta":[0.2,0.9,1.1],"k":[3.9,2.4,2.1]}}}]}"#,
        "ggx-conductor",
        Metric::Ngan,
    );
    recover(
        "ashikhmin-shirley",
        r#"{"type":"fresnel-blend","diffuse":[0.5,0.3,0.2],"specular":[0.05,0.06,0.07],"distribution":{"type":"ashikhmin-shirley","exponent_x":80,"exponent_y":80}}"#,
        "ashikhmin-shirley",
        Metric::Ngan,
    );
}

#[test]
fn merl_fits_with_cook_torrance() {
    let text = std::fs::read_to_string("../../../shared/data/merl-fits/materials.jsonl")
        .expect("../shared/data/merl-fits/materials.jsonl (the shared data beside the repository) is needed");
    let rows: Vec<Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    for name in ["white-paint", "red-plastic", "chrome-steel"] {
        let row = rows.iter().find(|r| r["name"] == name).unwrap_or_else(|| panic!("{name} in materials.jsonl"));
        recover(name, &row["material"].to_string(), "cook-torrance", Metric::Ngan);
    }
}
