//! The README stays true: its set-up commands, one example per model (the catalogue's), and
//! every material shown in it parses and builds.

use brdfkit::catalog::MODELS;
use brdfkit::material::MaterialDesc;

fn readme() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).expect("README.md")
}

#[test]
fn readme_shows_the_two_setup_commands() {
    let r = readme();
    assert!(r.contains("cargo test --workspace --release"));
    let ci = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../.ci/run")).unwrap();
    assert!(ci.contains("cargo test --workspace --release"), "CI runs the README's test command");
}

#[test]
fn readme_has_every_model_example() {
    let r = readme();
    for m in MODELS {
        assert!(r.contains(&format!("`{}`", m.example)), "README lacks the {} example {}", m.name, m.example);
    }
}

#[test]
fn every_material_in_the_readme_builds() {
    let r = readme();
    let mut n = 0;
    for part in r.split('`').skip(1).step_by(2) {
        let is_material = MODELS.iter().any(|m| part.starts_with(&format!("{{\"type\":\"{}\"", m.name)));
        if is_material && !part.contains("..") {
            let root = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
            MaterialDesc::from_json_str(part)
                .and_then(|d| d.build_with_base(Some(root)))
                .unwrap_or_else(|e| panic!("{part}: {e}"));
            n += 1;
        }
    }
    assert!(n >= MODELS.len(), "{n} materials found");
}
