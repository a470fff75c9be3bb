//! The material description: every model is reachable, errors name the field and the range,
//! JSON and TOML describe the same thing, and descriptions round-trip.

use brdfkit::catalog::{GALLERY, MODELS};
use brdfkit::material::{MaterialDesc, load_material};

fn error_of(json: &str) -> String {
    match MaterialDesc::from_json_str(json).and_then(|d| d.build().map(|_| ())) {
        Ok(()) => panic!("accepted: {json}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn every_model_example_builds_and_round_trips() {
    // Examples are written for the repository root (measured data lives beside it).
    let root = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    for m in MODELS {
        let d = MaterialDesc::from_json_str(m.example).unwrap_or_else(|e| panic!("{}: {e}", m.name));
        assert_eq!(d.type_name(), m.name);
        d.build_with_base(Some(root)).unwrap_or_else(|e| panic!("{}: {e}", m.name));
        let again = MaterialDesc::from_json_str(&d.to_json()).unwrap();
        assert_eq!(again, d, "{} round trip", m.name);
    }
    for (name, json) in GALLERY {
        MaterialDesc::from_json_str(json).and_then(|d| d.build()).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn unknown_fields_are_named() {
    let e = error_of(r#"{"type":"lambertian","reflectance":0.5,"albedo":1}"#);
    assert!(e.contains("albedo") && e.contains("unknown field"), "{e}");
    let e = error_of(
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1,"beta":2},"fresnel":{"type":"none"}}"#,
    );
    assert!(e.starts_with("distribution.beta:"), "{e}");
    let e = error_of(r#"{"type":"lambertain","reflectance":0.5}"#);
    assert!(e.starts_with("type:") && e.contains("lambertian"), "{e}");
}

#[test]
fn wrong_types_are_named() {
    let e = error_of(r#"{"type":"lambertian","reflectance":"red"}"#);
    assert!(e.starts_with("reflectance:") && e.contains("[r, g, b]"), "{e}");
    let e = error_of(r#"{"type":"lambertian","reflectance":[1,2]}"#);
    assert!(e.starts_with("reflectance:") && e.contains("three"), "{e}");
    let e = error_of(
        r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"phong","specular":0.1,"exponent":"ten"}}]}"#,
    );
    assert!(e.starts_with("components[0].bsdf.exponent:"), "{e}");
}

#[test]
fn out_of_range_values_name_field_and_range() {
    for (json, field, range) in [
        (
            r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":-0.1},"fresnel":{"type":"none"}}"#,
            "distribution.alpha",
            "[0.0001, 10]",
        ),
        (r#"{"type":"phong","specular":0.5,"exponent":-3}"#, "exponent", "[0, 1e6]"),
        (r#"{"type":"dielectric","eta":0}"#, "eta", "[0.001, 100]"),
        (r#"{"type":"dielectric","eta":-1.5}"#, "eta", "[0.001, 100]"),
        (r#"{"type":"oren-nayar","reflectance":0.5,"sigma":120}"#, "sigma", "[0, 90]"),
        (r#"{"type":"lambertian","reflectance":[0.5,-0.1,0.5]}"#, "reflectance", "non-negative"),
        (
            r#"{"type":"fresnel-blend","diffuse":0.5,"specular":2,"distribution":{"type":"ggx","alpha":0.1}}"#,
            "specular",
            "[0, 1]",
        ),
        (r#"{"type":"ward","specular":0.1,"alpha_x":0,"alpha_y":0.1}"#, "alpha_x", "[0.0001, 10]"),
        (
            r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"conductor","eta":-1,"k":3}}"#,
            "fresnel.eta",
            "[0.001, 100]",
        ),
    ] {
        let e = error_of(json);
        assert!(e.starts_with(&format!("{field}:")) && e.contains(range), "{json}: {e}");
    }
    let e = error_of(r#"{"type":"mix","components":[]}"#);
    assert!(e.starts_with("components:") && e.contains("at least one"), "{e}");
    let e = error_of(r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"blinn","exponent":10}}"#);
    assert!(e.contains("beckmann or ggx"), "{e}");
}

#[test]
fn nan_and_infinity_are_rejected() {
    // JSON has no NaN; TOML does.
    let e = MaterialDesc::from_toml_str("type = \"dielectric\"\neta = nan\n").unwrap_err().to_string();
    assert!(e.starts_with("eta:") && e.contains("finite"), "{e}");
    let e =
        MaterialDesc::from_toml_str("type = \"lambertian\"\nreflectance = [0.1, inf, 0.2]\n").unwrap_err().to_string();
    assert!(e.starts_with("reflectance[1]:"), "{e}");
    assert!(MaterialDesc::from_json_str(r#"{"type":"dielectric","eta":1e999}"#).is_err());
}

#[test]
fn toml_and_json_describe_the_same_material() {
    let toml = r#"
type = "mix"

[[components]]
weight = 0.7
bsdf = { type = "lambertian", reflectance = [0.1, 0.3, 0.6] }

[[components]]
weight = 0.3
[components.bsdf]
type = "microfacet"
fresnel = { type = "dielectric", eta = 1.5 }
distribution = { type = "ggx", alpha = 0.1 }
"#;
    let json = r#"{"type":"mix","components":[{"weight":0.7,"bsdf":{"type":"lambertian","reflectance":[0.1,0.3,0.6]}},{"weight":0.3,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"dielectric","eta":1.5}}}]}"#;
    assert_eq!(MaterialDesc::from_toml_str(toml).unwrap(), MaterialDesc::from_json_str(json).unwrap());
}

#[test]
fn presets_and_spectral_files() {
    let d = MaterialDesc::from_json_str(r#"{"type":"dielectric","eta":"diamond"}"#).unwrap();
    assert!(d.build().is_ok());
    let e = error_of(r#"{"type":"dielectric","eta":"adamantium"}"#);
    assert!(e.contains("unknown index-of-refraction preset") && e.contains("diamond"), "{e}");
    let e = error_of(
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"conductor","material":"Xx"}}"#,
    );
    assert!(e.starts_with("fresnel.material:"), "{e}");
    // Spectral files load at run time, resolved against the description's folder.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/spectra/metals");
    assert!(std::path::Path::new(dir).is_dir(), "the measured spectra are missing: expected {dir}");
    let json = format!(
        r#"{{"type":"microfacet","distribution":{{"type":"ggx","alpha":0.1}},"fresnel":{{"type":"conductor","eta":"{dir}/Au.eta.spd","k":"{dir}/Au.k.spd"}}}}"#
    );
    let from_files = MaterialDesc::from_json_str(&json).unwrap().build().unwrap();
    let preset = MaterialDesc::from_json_str(r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"conductor","material":"Au"}}"#)
        .unwrap()
        .build()
        .unwrap();
    let (wo, wi) = (brdfkit::Vec3::new(0.3, 0.1, 0.9).normalize(), brdfkit::Vec3::new(-0.2, 0.0, 0.95).normalize());
    let (a, b) =
        (from_files.f(wo, wi, brdfkit::TransportMode::Radiance), preset.f(wo, wi, brdfkit::TransportMode::Radiance));
    assert!((a - b).max_component().abs() < 1e-9, "{a} vs {b}");
    let e = error_of(
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"conductor","eta":"nope.spd","k":1}}"#,
    );
    assert!(e.starts_with("fresnel.eta:") && e.contains("nope.spd"), "{e}");
}

#[test]
fn loading_from_files() {
    let dir = std::env::temp_dir().join(format!("brdfkit-desc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("m.json");
    std::fs::write(&json, r#"{"type":"lambertian","reflectance":0.5}"#).unwrap();
    assert!(load_material(json.to_str().unwrap()).unwrap().build().is_ok());
    let toml = dir.join("m.toml");
    std::fs::write(&toml, "type = \"lambertian\"\nreflectance = 0.5\n").unwrap();
    assert!(load_material(toml.to_str().unwrap()).unwrap().build().is_ok());
    let bad = dir.join("m.toml");
    std::fs::write(&bad, "type = \"lambertian\"\nreflectance = \n").unwrap();
    let e = load_material(bad.to_str().unwrap()).unwrap_err().to_string();
    assert!(e.contains("m.toml") && !e.contains('\n'), "{e}");
    let e = load_material("/no/such/file.json").unwrap_err().to_string();
    assert!(e.contains("cannot read") && e.contains("/no/such/file.json"), "{e}");
    let e = load_material(dir.to_str().unwrap()).unwrap_err().to_string();
    assert!(e.contains("is a folder, not a file"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
