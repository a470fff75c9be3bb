//! `brdfkit tabulate` and `brdfkit synth` from outside, and measured materials through `eval`,
//! `check` and `albedo`; bad input gives one line on stderr and a non-zero exit.

mod common;
use common::*;

#[test]
fn tabulate_a_material_then_use_the_table() {
    let dir = temp_dir("mat");
    let out = dir.join("t.binary");
    let s = ok(&brdfkit(&[
        "tabulate",
        r#"{"type":"lambertian","reflectance":[0.6,0.4,0.2]}"#,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]));
    // The report is on stderr; with --quiet nothing is printed at all.
    assert!(s.is_empty(), "{s}");
    let j: serde_json::Value = serde_json::from_str(&ok(&brdfkit(&[
        "tabulate",
        r#"{"type":"lambertian","reflectance":[0.6,0.4,0.2]}"#,
        "--out",
        out.to_str().unwrap(),
        "--json",
    ])))
    .unwrap();
    assert!(j["missing_bins_below_horizon"].as_u64().unwrap() > 0, "{j}");
    let other = dir.join("other.binary");
    let o = brdfkit(&["tabulate", r#"{"type":"lambertian","reflectance":0.5}"#, "--out", other.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing bins"), "the report goes to stderr");
    assert!(o.stdout.is_empty());
    assert_eq!(std::fs::metadata(&out).unwrap().len(), brdfkit::measured::merl::FILE_BYTES);
    let m = format!(r#"{{"type":"measured","file":"{}"}}"#, out.display());
    let pairs = dir.join("pairs.txt");
    std::fs::write(&pairs, "0 0 1  0.3 0.1 0.9\n").unwrap();
    let v = ok(&brdfkit(&["eval", &m, "--pairs", pairs.to_str().unwrap()]));
    let r: f64 = v.split_whitespace().next().unwrap().parse().unwrap();
    assert!((r - 0.6 / std::f64::consts::PI).abs() < 1e-6, "{v}");
    let a = ok(&brdfkit(&["albedo", &m, "--steps", "3", "--samples", "20000", "--csv"]));
    let first: f64 = a.lines().nth(1).unwrap().split(',').nth(1).unwrap().parse().unwrap();
    assert!((first - 0.6).abs() < 0.02, "{a}");
    let c = ok(&brdfkit(&["check", "--quick", "--quiet", &m]));
    assert!(c.contains("1 of 1 materials passed"), "{c}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn tabulate_samples_and_synth() {
    let dir = temp_dir("samples");
    let csv = dir.join("s.csv");
    let mut text = String::from("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b\n");
    for k in 0..2000 {
        let t = k as f64 * 0.0007;
        text.push_str(&format!("{},{},{},{},{},{},0.1,0.2,0.3\n", t.sin(), 0.0, t.cos(), -t.sin(), 0.0, t.cos()));
    }
    text.push_str("0,0,-1,0,0,1,1,1,1\n");
    std::fs::write(&csv, text).unwrap();
    let out = dir.join("s.binary");
    let s = ok(&brdfkit(&["tabulate", "--samples", csv.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"]));
    let j: serde_json::Value = serde_json::from_str(&s).unwrap();
    assert_eq!(
        (j["records"].as_u64(), j["binned"].as_u64(), j["skipped_below_horizon"].as_u64()),
        (Some(2001), Some(2000), Some(1)),
        "{s}"
    );
    assert!(j["empty_bins"].as_u64().unwrap() > 0 && j["filled_bins"].as_u64().unwrap() > 0, "{s}");
    let db = dir.join("db");
    let s = ok(&brdfkit(&["synth", "--count", "2", "--out", db.to_str().unwrap(), "--quiet", "--seed", "3"]));
    assert!(s.contains("wrote 2 tables"), "{s}");
    assert!(db.join("manifest.json").is_file());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn measured_errors_are_one_line() {
    let dir = temp_dir("err");
    let bad = dir.join("bad.binary");
    std::fs::write(&bad, [0u8; 20]).unwrap();
    let m = format!(r#"{{"type":"measured","file":"{}"}}"#, bad.display());
    one_line_error(&brdfkit(&["albedo", &m]), "dimension 1 is 0");
    one_line_error(
        &brdfkit(&["tabulate", "--samples", "/nonexistent.csv", "--out", dir.join("o.binary").to_str().unwrap()]),
        "cannot read '/nonexistent.csv'",
    );
    one_line_error(&brdfkit(&["tabulate", "--out", dir.join("o.binary").to_str().unwrap()]), "give a MATERIAL");
    one_line_error(
        &brdfkit(&["tabulate", r#"{"type":"lambertian","reflectance":0.5}"#, "--out", "/nonexistent/dir/o.binary"]),
        "does not exist",
    );
    let csv = dir.join("b.csv");
    std::fs::write(&csv, "0,0,1,0,0,1,0.1,0.1\n").unwrap();
    one_line_error(
        &brdfkit(&["tabulate", "--samples", csv.to_str().unwrap(), "--out", dir.join("o.binary").to_str().unwrap()]),
        "line 1: 8 fields",
    );
    assert!(!dir.join("o.binary").exists());
    one_line_error(&brdfkit(&["synth", "--count", "0", "--out", dir.to_str().unwrap()]), "--count");
    std::fs::remove_dir_all(&dir).ok();
}
