//! `brdfkit fit`, `brdfkit export` and `brdfkit list --templates` from outside: output formats,
//! the ranking table, the report picture, and one-line errors with exit status 2 for bad input.

use brdfkit::material::MaterialDesc;
use brdfkit::{TransportMode, geometry::spherical_direction};
use std::path::Path;

mod common;
use common::*;

const PLASTIC: &str = r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":[0.4,0.2,0.1]}},{"weight":1,"bsdf":{"type":"microfacet","reflectance":0.6,"distribution":{"type":"ggx","alpha":0.15},"fresnel":{"type":"dielectric","eta":1.5}}}]}"#;

/// An angle CSV of a material on a grid of directions (theta up to 80 degrees).
fn write_csv(path: &Path, material: &str) {
    let b = MaterialDesc::from_json_str(material).unwrap().build().unwrap();
    let mut text = String::from("theta_i,phi_i,theta_o,phi_o,r,g,b\n");
    for ti in (0..=80).step_by(10) {
        for to in (0..=80).step_by(10) {
            for po in (0..=180).step_by(30) {
                let (ti, to, po) = ((ti as f64).to_radians(), (to as f64).to_radians(), (po as f64).to_radians());
                let f = b.f(spherical_direction(to, po), spherical_direction(ti, 0.0), TransportMode::Radiance);
                text.push_str(&format!("{ti},0,{to},{po},{},{},{}\n", f[0], f[1], f[2]));
            }
        }
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn fit_prints_the_material_then_the_error() {
    let dir = temp_dir("plain");
    let data = dir.join("plastic.csv");
    write_csv(&data, PLASTIC);
    let s = ok(&brdfkit(&["fit", data.to_str().unwrap(), "--model", "ggx", "-q"]));
    let lines: Vec<&str> = s.lines().collect();
    let last = lines.last().unwrap();
    assert!(last.starts_with("error: "), "{s}");
    let e: f64 = last["error: ".len()..].parse().unwrap();
    assert!(e.is_finite() && e < 1e-4, "the template contains the material: {e}");
    assert!(lines[lines.len() - 2].starts_with("samples: 567 valid of 567"), "{s}");
    // Everything before those two lines is the material.
    let json = lines[..lines.len() - 2].join("\n");
    let m = MaterialDesc::from_json_str(&json).unwrap();
    m.build().unwrap();
    let alpha = m.to_value()["components"][1]["bsdf"]["distribution"]["alpha"].as_f64().unwrap();
    assert!((alpha - 0.15).abs() < 0.003, "{alpha}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fit_json_out_report_and_export() {
    let dir = temp_dir("json");
    let data = dir.join("plastic.csv");
    write_csv(&data, PLASTIC);
    let out = dir.join("fitted.json");
    let report = dir.join("report.png");
    let s = ok(&brdfkit(&[
        "fit",
        data.to_str().unwrap(),
        "--model",
        "beckmann",
        "--metric",
        "log",
        "--starts",
        "1",
        "--seed",
        "3",
        "--json",
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "-q",
    ]));
    assert_eq!(s.lines().count(), 1, "one JSON object: {s}");
    let j: serde_json::Value = serde_json::from_str(&s).unwrap();
    for k in ["material", "metric", "error", "error_per_channel", "start_error", "evaluations", "seconds"] {
        assert!(!j[k].is_null(), "{k} missing: {s}");
    }
    assert_eq!(j["metric"], "log");
    assert_eq!(j["error_per_channel"].as_array().unwrap().len(), 3);
    assert!(j["evaluations"].as_u64().unwrap() > 10);
    assert!(j["error"].as_f64().unwrap() <= j["start_error"].as_f64().unwrap());
    // The file holds the same material, which `check` passes.
    let written: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(written, j["material"]);
    let c = ok(&brdfkit(&["check", "--quick", "--quiet", out.to_str().unwrap()]));
    assert!(c.contains("1 of 1 materials passed"), "{c}");
    // The report is a PNG of three rows of 3 cells of 240 pixels plus labels.
    let png = std::fs::read(&report).unwrap();
    let (w, h, _) = brdfkit_render::image::decode_png_rgb8(&png).unwrap();
    assert_eq!(w, 720);
    assert!(h > 3 * 240 && h < 1400, "{h}");
    // Export of the fit: Beckmann with Smith masking goes to Mitsuba, not to pbrt-v4.
    let x = ok(&brdfkit(&["export", out.to_str().unwrap(), "--to", "mitsuba"]));
    assert!(x.starts_with("<bsdf version=\"3.0.0\" type=\"blendbsdf\""), "{x}");
    assert!(x.contains("<string name=\"distribution\" value=\"beckmann\"/>"), "{x}");
    let d = ok(&brdfkit(&["export", out.to_str().unwrap(), "--to", "mitsuba-dict"]));
    let d: serde_json::Value = serde_json::from_str(&d).unwrap();
    assert_eq!(d["type"], "blendbsdf");
    one_line_error(&brdfkit(&["export", out.to_str().unwrap(), "--to", "pbrt-v4"]), "pbrt-v4 has no");
    let xml = dir.join("fitted.xml");
    ok(&brdfkit(&["export", out.to_str().unwrap(), "--to", "mitsuba", "--out", xml.to_str().unwrap()]));
    assert_eq!(std::fs::read_to_string(&xml).unwrap(), x);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn all_models_ranks_a_file_and_a_folder() {
    let dir = temp_dir("rank");
    let db = dir.join("db");
    std::fs::create_dir_all(&db).unwrap();
    write_csv(&db.join("a-plastic.csv"), PLASTIC);
    write_csv(&db.join("b-matte.csv"), r#"{"type":"oren-nayar","reflectance":[0.5,0.4,0.3],"sigma":20}"#);
    std::fs::write(db.join("notes.txt"), "not data").unwrap();
    let s = ok(&brdfkit(&["fit", db.join("a-plastic.csv").to_str().unwrap(), "--all-models", "-q"]));
    let rows: Vec<&str> = s.lines().collect();
    assert_eq!(rows.len(), 11, "header and 10 models: {s}");
    assert!(rows[0].starts_with("rank  model") && rows[0].contains("error (ngan)"), "{s}");
    let errors: Vec<f64> = rows[1..].iter().map(|r| r.split_whitespace().nth(2).unwrap().parse().unwrap()).collect();
    assert!(errors.windows(2).all(|w| w[0] <= w[1]), "sorted by error: {s}");
    let best = rows[1].split_whitespace().nth(1).unwrap();
    assert!(
        ["ggx", "beckmann", "cook-torrance"].contains(&best),
        "a GGX plastic is best fitted by a microfacet lobe: {s}"
    );
    let c = ok(&brdfkit(&["fit", db.to_str().unwrap(), "--all-models", "--csv", "-q"]));
    let lines: Vec<&str> = c.lines().collect();
    assert_eq!(lines[0], "data,rank,model,metric,error,seconds,parameters,material");
    assert_eq!(lines.len(), 1 + 2 * 10, "{c}");
    let matte: Vec<&str> = lines.iter().filter(|l| l.starts_with("b-matte.csv,")).copied().collect();
    assert_eq!(matte.len(), 10);
    assert!(matte[0].starts_with("b-matte.csv,1,oren-nayar,ngan,"), "{}", matte[0]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn list_templates_names_every_built_in_template() {
    let s = ok(&brdfkit(&["list", "--templates"]));
    for t in [
        "lambertian",
        "oren-nayar",
        "blinn-phong",
        "ward",
        "lafortune",
        "cook-torrance",
        "ashikhmin-shirley",
        "ggx",
        "beckmann",
        "ggx-conductor",
    ] {
        assert!(s.lines().any(|l| l.trim_start().starts_with(&format!("{t} "))), "{t}: {s}");
    }
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    let dir = temp_dir("bad");
    let data = dir.join("plastic.csv");
    write_csv(&data, PLASTIC);
    let d = data.to_str().unwrap();
    one_line_error(
        &brdfkit(&["fit", d, "--model", r#"{"type":"lambertian","reflectance":0.5}"#]),
        "the template has nothing to fit",
    );
    one_line_error(
        &brdfkit(&["fit", d, "--model", r#"{"type":"ward","diffuse":0.1,"specular":0.1,"alpha":{"fit":[0,2]}}"#]),
        "alpha: fit bounds [0, 2] lie outside the field's range [0.0001, 10]",
    );
    one_line_error(
        &brdfkit(&["fit", d, "--model", r#"{"type":"lambertian","reflectance":{"fit":[0.5,0.2]}}"#]),
        "are empty",
    );
    one_line_error(
        &brdfkit(&[
            "fit",
            d,
            "--model",
            r#"{"type":"phong","diffuse":0.1,"specular":0.1,"exponent":10,"ambient":"?"}"#,
        ]),
        "ambient",
    );
    one_line_error(&brdfkit(&["fit", d, "--model", "no-such-model"]), "neither a built-in template");
    let missing = dir.join("missing.binary");
    one_line_error(&brdfkit(&["fit", missing.to_str().unwrap(), "--model", "ggx"]), "cannot read");
    // A MERL table with no valid bin.
    let empty = dir.join("empty.binary");
    brdfkit::measured::merl::MerlTable::empty().write(&empty).unwrap();
    one_line_error(&brdfkit(&["fit", empty.to_str().unwrap(), "--model", "ggx"]), "no valid bin");
    // A truncated table.
    let short = dir.join("short.binary");
    std::fs::write(&short, [0u8; 100]).unwrap();
    one_line_error(&brdfkit(&["fit", short.to_str().unwrap(), "--model", "ggx"]), "short.binary");
    one_line_error(&brdfkit(&["fit", d, "--model", "ggx", "--metric", "l3"]), "--metric must be one of");
    one_line_error(&brdfkit(&["fit", dir.to_str().unwrap(), "--model", "ggx"]), "is a folder");
    one_line_error(&brdfkit(&["fit", d, "--model", "ggx", "--csv"]), "--all-models");
    one_line_error(&brdfkit(&["fit", d, "--model", "ggx", "--out", "x.txt"]), "must end in .json");
    one_line_error(&brdfkit(&["fit", d, "--model", "ggx", "--report", "/no/such/dir/r.png"]), "does not exist");
    one_line_error(
        &brdfkit(&["export", r#"{"type":"oren-nayar","reflectance":0.5,"sigma":20}"#, "--to", "mitsuba"]),
        "Mitsuba 3 has no oren-nayar model",
    );
    one_line_error(&brdfkit(&["export", PLASTIC, "--to", "blender"]), "--to must be one of");
    assert!(!dir.join("x.txt").exists());
    std::fs::remove_dir_all(&dir).ok();
}
