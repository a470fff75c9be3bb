//! `brdfkit db ...` from outside: every subcommand on a small database (the first 8 materials of
//! ../shared/data/merl-fits), and the bad inputs of the data-driven model, each one error line
//! and exit status 2.

use std::path::PathBuf;
use std::sync::OnceLock;

mod common;
use common::*;

/// The first 8 materials as a .jsonl, their model (with a 2-dimensional embedding) and the
/// traits.csv rows of those materials.
struct Db {
    dir: PathBuf,
    model: PathBuf,
    labels: PathBuf,
    names: Vec<String>,
}

fn db() -> &'static Db {
    static DB: OnceLock<Db> = OnceLock::new();
    DB.get_or_init(|| {
        let dir = temp_dir("small");
        let text = std::fs::read_to_string(shared("merl-fits/materials.jsonl")).unwrap();
        let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).take(8).collect();
        let jsonl = dir.join("m8.jsonl");
        std::fs::write(&jsonl, lines.join("\n") + "\n").unwrap();
        let names: Vec<String> = lines
            .iter()
            .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["name"].as_str().unwrap().to_string())
            .collect();
        let model = dir.join("m8.safetensors");
        let out = ok(&brdfkit(&["db", "build", s(&jsonl), "--out", s(&model), "--embed", "2", "--quiet"]));
        assert!(out.contains("components: 7 (asked for 45"), "{out}");
        let traits = std::fs::read_to_string(shared("merl-fits/traits.csv")).unwrap();
        let kept: Vec<&str> = traits
            .lines()
            .enumerate()
            .filter(|(i, l)| *i == 0 || names.iter().any(|n| l.split(',').next() == Some(n.as_str())))
            .map(|(_, l)| l)
            .collect();
        let labels = dir.join("labels.csv");
        std::fs::write(&labels, kept.join("\n") + "\n").unwrap();
        // Each material as a table, for the commands that take one.
        for (name, line) in names.iter().zip(&lines) {
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            let m = serde_json::to_string(&v["material"]).unwrap();
            ok(&brdfkit(&["tabulate", &m, "--out", s(&dir.join(format!("{name}.binary"))), "--quiet"]));
        }
        Db { dir, model, labels, names }
    })
}

fn table(name: &str) -> PathBuf {
    db().dir.join(format!("{name}.binary"))
}

#[test]
fn info_project_reconstruct_and_error() {
    let d = db();
    let info: serde_json::Value = serde_json::from_str(&ok(&brdfkit(&["db", "info", s(&d.model), "--json"]))).unwrap();
    assert_eq!(info["materials"].as_array().unwrap().len(), 8);
    assert_eq!(info["singular_values"].as_array().unwrap().len(), 7);
    let cum = info["cumulative_explained_variance"].as_array().unwrap();
    assert!((cum[6].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert_eq!(info["mapping"], "nielsen");
    let text = ok(&brdfkit(&["db", "info", s(&d.model)]));
    assert!(text.contains("bins used: 1096216"), "{text}");

    let t = table(&d.names[2]);
    let proj: serde_json::Value =
        serde_json::from_str(&ok(&brdfkit(&["db", "project", s(&t), "--model", s(&d.model), "--json"]))).unwrap();
    let coords = proj["coordinates"].as_array().unwrap();
    assert_eq!(coords.len(), 7);
    let cfile = d.dir.join("coords.json");
    std::fs::write(&cfile, serde_json::to_string(&proj).unwrap()).unwrap();
    let rec = d.dir.join("rec.binary");
    ok(&brdfkit(&["db", "reconstruct", "--coords", s(&cfile), "--model", s(&d.model), "--out", s(&rec)]));
    // A member reconstructs: the reconstructed table projects to the same coordinates.
    let again: serde_json::Value =
        serde_json::from_str(&ok(&brdfkit(&["db", "project", s(&rec), "--model", s(&d.model), "--json"]))).unwrap();
    for (a, b) in coords.iter().zip(again["coordinates"].as_array().unwrap()) {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        assert!((a - b).abs() < 1e-3 * a.abs().max(1.0), "{a} against {b}");
    }
    ok(&brdfkit(&["db", "reconstruct", s(&t), "--model", s(&d.model), "--components", "3", "--out", s(&rec)]));
    let emb = ok(&brdfkit(&["db", "project", s(&t), "--model", s(&d.model), "--embedded"]));
    assert_eq!(emb.lines().count(), 2, "{emb}");

    let plot = d.dir.join("err.png");
    let err = ok(&brdfkit(&["db", "error", "--model", s(&d.model), s(&t), "--plot", s(&plot)]));
    assert!(plot.exists());
    let last: Vec<&str> = err.lines().filter(|l| l.contains(".binary")).last().unwrap().split_whitespace().collect();
    assert_eq!(last[1], "7");
    assert!(last[2].parse::<f64>().unwrap() < 1e-4, "{err}");

    // Directions, then a reconstruction from samples at them.
    let dirs = d.dir.join("dirs.csv");
    let out = ok(&brdfkit(&["db", "directions", "--model", s(&d.model), "--n", "12", "--out", s(&dirs)]));
    assert!(out.contains("condition number"), "{out}");
    let lines: Vec<String> =
        std::fs::read_to_string(&dirs).unwrap().lines().filter(|l| !l.starts_with('#')).map(String::from).collect();
    assert_eq!(lines.len(), 12);
    let samples = d.dir.join("samples.csv");
    // A constant measured value at every direction: a valid input of the right shape.
    std::fs::write(&samples, lines.iter().map(|l| format!("{l},0.1,0.1,0.1\n")).collect::<String>()).unwrap();
    let out = ok(&brdfkit(&["db", "reconstruct", "--samples", s(&samples), "--model", s(&d.model), "--out", s(&rec)]));
    assert!(out.contains("samples used: 12"), "{out}");
}

#[test]
fn traits_classify_navigate_and_map() {
    let d = db();
    let traits = d.dir.join("traits.json");
    let out = ok(&brdfkit(&["db", "traits", s(&d.labels), "--model", s(&d.model), "--out", s(&traits), "--quiet"]));
    assert!(out.contains("glossiness"), "{out}");
    let t = table(&d.names[1]);
    let cl = ok(&brdfkit(&["db", "classify", s(&t), "--model", s(&d.model), "--traits", s(&traits)]));
    // Of the 8 materials' labels, redness has no 'no': it cannot be trained.
    assert!(out.contains("redness  2  0  untrained"), "{out}");
    let line = cl.lines().find(|l| l.starts_with("specularness ")).expect("a specularness line");
    let f: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(f.len(), 3);
    assert!(f[1].parse::<f64>().is_ok() && (f[2] == "yes" || f[2] == "no"), "{line}");
    let steps = d.dir.join("steps");
    let sweep = d.dir.join("sweep.png");
    let out = ok(&brdfkit(&[
        "db",
        "navigate",
        "--material",
        &d.names[1],
        "--model",
        s(&d.model),
        "--traits",
        s(&traits),
        "--trait",
        "specularness",
        "--amount",
        "1.5",
        "--steps",
        "2",
        "--out",
        s(&steps),
        "--sweep",
        s(&sweep),
        "--cell",
        "32",
        "--spp",
        "2",
    ]));
    assert!(steps.join("step-1.binary").exists() && steps.join("step-2.binary").exists(), "{out}");
    assert!(sweep.exists());
    let map = d.dir.join("map.png");
    ok(&brdfkit(&[
        "db",
        "map",
        "--model",
        s(&d.model),
        "--out",
        s(&map),
        "--width",
        "400",
        "--height",
        "300",
        "--cell",
        "24",
        "--spp",
        "2",
    ]));
    assert!(map.exists());
    let out = ok(&brdfkit(&["db", "compare", "--model", s(&d.model), "--dims", "2", "--random", "3", "--quiet"]));
    assert!(out.contains("charting"), "{out}");
}

#[test]
fn a_folder_with_no_table() {
    let dir = temp_dir("empty");
    std::fs::write(dir.join("notes.txt"), "not a table").unwrap();
    let out = dir.join("m.safetensors");
    one_line_error(&brdfkit(&["db", "build", s(&dir), "--out", s(&out)]), "holds no MERL table");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn tables_of_different_sizes() {
    let dir = temp_dir("sizes");
    let header = |dims: [i32; 3]| dims.iter().flat_map(|d| d.to_le_bytes()).collect::<Vec<u8>>();
    std::fs::write(dir.join("a.binary"), header([90, 90, 180])).unwrap();
    std::fs::write(dir.join("b.binary"), header([90, 90, 360])).unwrap();
    let out = dir.join("m.safetensors");
    one_line_error(&brdfkit(&["db", "build", s(&dir), "--out", s(&out)]), "tables of different sizes");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_label_file_naming_unknown_materials_or_traits() {
    let d = db();
    let out = d.dir.join("bad-traits.json");
    let bad = d.dir.join("bad-material.csv");
    std::fs::write(&bad, format!("material,glossiness\n{},yes\nno-such-material,no\n", d.names[0])).unwrap();
    one_line_error(
        &brdfkit(&["db", "traits", s(&bad), "--model", s(&d.model), "--out", s(&out)]),
        "unknown material 'no-such-material'",
    );
    std::fs::write(&bad, format!("material,shininess\n{},yes\n", d.names[0])).unwrap();
    one_line_error(
        &brdfkit(&["db", "traits", s(&bad), "--model", s(&d.model), "--out", s(&out)]),
        "unknown trait 'shininess'",
    );
    std::fs::write(&bad, format!("material,glossiness\n{},maybe\n", d.names[0])).unwrap();
    one_line_error(
        &brdfkit(&["db", "traits", s(&bad), "--model", s(&d.model), "--out", s(&out)]),
        "must be yes, no or unclear",
    );
    assert!(!out.exists());
}

#[test]
fn an_unknown_trait() {
    let d = db();
    let traits = d.dir.join("traits-for-unknown.json");
    ok(&brdfkit(&["db", "traits", s(&d.labels), "--model", s(&d.model), "--out", s(&traits), "--quiet"]));
    let out = d.dir.join("nav.binary");
    one_line_error(
        &brdfkit(&[
            "db",
            "navigate",
            "--material",
            &d.names[0],
            "--model",
            s(&d.model),
            "--traits",
            s(&traits),
            "--trait",
            "sparkliness",
            "--amount",
            "1",
            "--out",
            s(&out),
        ]),
        "unknown trait 'sparkliness'",
    );
    assert!(!out.exists());
}

#[test]
fn a_corrupt_model_file() {
    let d = db();
    let bytes = std::fs::read(&d.model).unwrap();
    let bad = d.dir.join("corrupt.safetensors");
    std::fs::write(&bad, &bytes[..bytes.len() / 3]).unwrap();
    one_line_error(&brdfkit(&["db", "info", s(&bad)]), "not a valid brdfkit model file");
    std::fs::write(&bad, b"{\"not\": \"a model\"}").unwrap();
    one_line_error(
        &brdfkit(&["db", "project", s(&table(&d.names[0])), "--model", s(&bad)]),
        "not a valid brdfkit model file",
    );
    let missing = d.dir.join("missing.safetensors");
    one_line_error(&brdfkit(&["db", "info", s(&missing)]), "cannot read");
    // A NaN in the basis: refused by the commands that read it, and no table is written.
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
    let at = 8 + n + header["basis"]["data_offsets"][0].as_u64().unwrap() as usize;
    let mut poisoned = bytes.clone();
    poisoned[at + 4096..][..4].copy_from_slice(&f32::NAN.to_le_bytes());
    std::fs::write(&bad, &poisoned).unwrap();
    let out = d.dir.join("from-poisoned.binary");
    for args in [
        vec!["db", "project", s(&table(&d.names[0])), "--model", s(&bad)],
        vec!["db", "reconstruct", s(&table(&d.names[0])), "--model", s(&bad), "--out", s(&out)],
    ] {
        one_line_error(&brdfkit(&args), "non-finite values in the basis");
        assert!(!out.exists(), "{args:?} wrote a table");
    }
}

#[test]
fn other_bad_arguments() {
    let d = db();
    let out = d.dir.join("x.binary");
    one_line_error(
        &brdfkit(&["db", "build", s(&shared("merl-fits/materials.jsonl")), "--out", s(&out), "--mapping", "sqrt"]),
        "--mapping 'sqrt'",
    );
    one_line_error(
        &brdfkit(&[
            "db",
            "reconstruct",
            s(&table(&d.names[0])),
            "--model",
            s(&d.model),
            "--components",
            "99",
            "--out",
            s(&out),
        ]),
        "--components 99",
    );
    let nofolder = d.dir.join("no/such/folder/m.safetensors");
    one_line_error(
        &brdfkit(&["db", "build", s(&shared("merl-fits/materials.jsonl")), "--out", s(&nofolder)]),
        "does not exist",
    );
    let jl = d.dir.join("bad.jsonl");
    std::fs::write(
        &jl,
        "{\"name\": \"x\", \"material\": {\"type\": \"lambertian\", \"reflectance\": 0.5}}\n{\"name\": \"y\"}\n",
    )
    .unwrap();
    one_line_error(&brdfkit(&["db", "build", s(&jl), "--out", s(&out)]), "line 2: needs a \"material\"");
    std::fs::write(&jl, "{\"name\": \"x\", \"material\": {\"type\": \"lambertian\", \"reflectance\": -1}}\n").unwrap();
    one_line_error(&brdfkit(&["db", "build", s(&jl), "--out", s(&out)]), "line 1: material");
}
