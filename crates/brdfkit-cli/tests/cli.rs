//! The `brdfkit` command line, from outside: output formats, agreement with Mitsuba through
//! `eval`, and one-line errors with non-zero exits for bad input.

use std::process::Output;

mod common;
use common::*;

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}
fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const LAMBERT: &str = r#"{"type":"lambertian","reflectance":[0.2,0.5,0.8]}"#;

#[test]
fn eval_prints_rgb_and_pdf_with_enough_digits() {
    let pairs = "# wo wi\n0 0 1 0 0 1\n0.3,0.2,0.9  -0.3 -0.2 0.9 # trailing comment\n\n0 0 2 0 0 -1\n";
    let o = brdfkit_stdin(&["eval", LAMBERT, "--pairs", "-", "--pdf"], Some(pairs));
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<Vec<f64>> =
        stdout(&o).lines().map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(lines.len(), 3);
    let inv_pi = std::f64::consts::FRAC_1_PI;
    assert!((lines[0][0] - 0.2 * inv_pi).abs() < 1e-9 && (lines[0][2] - 0.8 * inv_pi).abs() < 1e-9);
    assert!((lines[0][3] - inv_pi).abs() < 1e-9, "pdf of cosine sampling at the normal");
    // Unnormalised input is normalised: (0.3, 0.2, 0.9) has cos = 0.9 / |.|.
    let c = 0.9 / (0.3f64 * 0.3 + 0.2 * 0.2 + 0.81).sqrt();
    assert!((lines[1][3] - c * inv_pi).abs() < 1e-9);
    assert_eq!(lines[2], vec![0.0, 0.0, 0.0, 0.0], "below the horizon");
    // At least 7 significant digits.
    let first = stdout(&o).lines().next().unwrap().split_whitespace().next().unwrap().to_string();
    let digits = first.split('e').next().unwrap().chars().filter(|c| c.is_ascii_digit()).count();
    assert!(digits >= 7, "{first}");
}

#[test]
fn eval_agrees_with_mitsuba_through_the_command_line() {
    let text = include_str!("../../brdfkit/tests/data/mitsuba_reference.json");
    let r: serde_json::Value = serde_json::from_str(text).unwrap();
    for case in r["cases"].as_array().unwrap() {
        if case["beckmann_g1"].as_str().is_some() {
            continue; // corrected by formula in the library test
        }
        let material = case["material"].to_string();
        let samples = case["samples"].as_array().unwrap();
        let mut pairs = String::new();
        for s in samples {
            let v: Vec<String> =
                s["wo"].as_array().unwrap().iter().chain(s["wi"].as_array().unwrap()).map(|x| x.to_string()).collect();
            pairs.push_str(&v.join(" "));
            pairs.push('\n');
        }
        let o = brdfkit_stdin(&["eval", &material, "--pairs", "-", "--pdf"], Some(&pairs));
        assert!(o.status.success(), "{}", stderr(&o));
        let out = stdout(&o);
        let mut agree = 0;
        let mut compared = 0;
        for (line, s) in out.lines().zip(samples) {
            let v: Vec<f64> = line.split_whitespace().map(|x| x.parse().unwrap()).collect();
            let m: Vec<f64> = s["f"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            let d: Vec<f64> = s["f_f64"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            for c in 0..3 {
                let scale = v[c].abs().max(m[c].abs());
                if scale < 1e-6 {
                    continue;
                }
                compared += 1;
                let e = (v[c] - m[c]).abs() / scale;
                let e64 = (v[c] - d[c]).abs() / v[c].abs().max(d[c].abs());
                if e <= 1e-4 || e64 <= 1e-4 {
                    agree += 1;
                }
            }
        }
        assert_eq!(out.lines().count(), samples.len());
        assert_eq!(agree, compared, "{}: {agree} of {compared} values within 1e-4", case["name"]);
    }
}

#[test]
fn eval_rejects_bad_pairs_with_one_line() {
    // eval streams: the lines before a bad one are printed, then the error.
    let o = brdfkit_stdin(&["eval", LAMBERT, "--pairs", "-"], Some("0 0 1 0 0 1\n0 0 1 0 0\n"));
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.trim_end().lines().count() == 1 && e.contains("line 2: expected 6 numbers"), "{e}");
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 1);
    let o = brdfkit_stdin(&["eval", LAMBERT, "--pairs", "-"], Some("0 0 1 0 0 abc\n"));
    one_line_error(&o, "'abc' is not a number");
    let o = brdfkit_stdin(&["eval", LAMBERT, "--pairs", "-"], Some("0 0 0 0 0 1\n"));
    one_line_error(&o, "zero length");
    let o = brdfkit_stdin(&["eval", LAMBERT, "--pairs", "-"], Some("nan 0 1 0 0 1\n"));
    one_line_error(&o, "finite");
    let o = brdfkit_stdin(&["eval", LAMBERT, "--pairs", "/no/such/pairs.txt"], None);
    one_line_error(&o, "cannot read pairs file '/no/such/pairs.txt'");
}

#[test]
fn bad_materials_give_one_line() {
    let o = brdfkit_stdin(&["eval", r#"{"type":"lambertian","reflectance":-1}"#, "--pairs", "-"], Some(""));
    one_line_error(&o, "reflectance: must be a non-negative colour");
    let o = brdfkit_stdin(&["eval", r#"{"type":"ggx"}"#, "--pairs", "-"], Some(""));
    one_line_error(&o, "type: unknown variant `ggx`");
    let o = brdfkit_stdin(&["eval", "{not json", "--pairs", "-"], Some(""));
    one_line_error(&o, "invalid JSON");
    let o = brdfkit_stdin(&["eval", "/no/such/material.json", "--pairs", "-"], Some(""));
    one_line_error(&o, "cannot read material file");
    let o = brdfkit_stdin(&["sample", LAMBERT, "--wo", "0,0", "--n", "3"], None);
    one_line_error(&o, "--wo must be three numbers");
    let o = brdfkit_stdin(&["sample", LAMBERT, "--wo", "0,0,1", "--n", "99999999999999"], None);
    one_line_error(&o, "--n");
    let o = brdfkit_stdin(&["frobnicate"], None);
    one_line_error(&o, "frobnicate");
}

#[test]
fn sample_prints_directions_values_and_pdfs() {
    let o = brdfkit_stdin(&["sample", LAMBERT, "--wo", "0,0,1", "--n", "50", "--seed", "3"], None);
    assert!(o.status.success());
    let lines: Vec<Vec<f64>> =
        stdout(&o).lines().map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(lines.len(), 50);
    for v in &lines {
        assert_eq!(v.len(), 7);
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        assert!((len - 1.0).abs() < 1e-8 && v[2] > 0.0);
        assert!((v[3] - 0.2 / std::f64::consts::PI).abs() < 1e-9);
        assert!((v[6] - v[2] / std::f64::consts::PI).abs() < 1e-8, "pdf = cos/pi");
    }
    // Same seed, same samples; another seed, other samples.
    let again = brdfkit_stdin(&["sample", LAMBERT, "--wo", "0,0,1", "--n", "50", "--seed", "3"], None);
    assert_eq!(stdout(&o), stdout(&again));
    let other = brdfkit_stdin(&["sample", LAMBERT, "--wo", "0,0,1", "--n", "50", "--seed", "4"], None);
    assert_ne!(stdout(&o), stdout(&other));
    // Delta lobes print the weight and pdf 0.
    let o = brdfkit_stdin(&["sample", r#"{"type":"dielectric","eta":1.5}"#, "--wo", "0,0.6,0.8", "--n", "20"], None);
    for l in stdout(&o).lines() {
        let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
        assert_eq!(v[6], 0.0);
        let w = v[3];
        assert!((w - 1.0).abs() < 1e-9 || (w - 1.0 / 2.25).abs() < 1e-9, "{l}");
    }
    // A failed sample (wo below a one-sided BRDF) prints zeros.
    let o = brdfkit_stdin(&["sample", LAMBERT, "--wo", "0,0,-1", "--n", "2"], None);
    assert_eq!(stdout(&o), "0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n");
}

#[test]
fn check_passes_good_materials_and_fails_bad_ones() {
    let o = brdfkit_stdin(&["check", "--quick", "--quiet", LAMBERT], None);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("1 of 1 materials passed"));
    let o = brdfkit_stdin(&["check", "--quick", "--quiet", r#"{"type":"lambertian","reflectance":1.3}"#], None);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let out = stdout(&o);
    assert!(out.contains("FAIL") && out.contains("energy"), "{out}");
}

#[test]
fn albedo_csv_and_table() {
    let o = brdfkit_stdin(&["albedo", LAMBERT, "--steps", "4", "--samples", "2000", "--csv"], None);
    assert!(o.status.success());
    let out = stdout(&o);
    let mut lines = out.lines();
    assert_eq!(lines.next().unwrap(), "theta_o_deg,r,g,b,stderr_r,stderr_g,stderr_b");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 4);
    for r in rows {
        assert!((r[1] - 0.2).abs() < 1e-9 && (r[3] - 0.8).abs() < 1e-9);
    }
    let o = brdfkit_stdin(&["albedo", LAMBERT, "--steps", "0"], None);
    one_line_error(&o, "--steps");
}

#[test]
fn list_names_every_model_and_preset() {
    let o = brdfkit_stdin(&["list", "--examples"], None);
    let out = stdout(&o);
    for m in [
        "lambertian",
        "oren-nayar",
        "phong",
        "blinn-phong",
        "microfacet",
        "rough-dielectric",
        "fresnel-blend",
        "lafortune",
        "ward",
        "mix",
    ] {
        assert!(out.contains(m), "{m}");
    }
    for p in ["glass", "diamond", "Au", "seed:steel", "[0.0001, 10]"] {
        assert!(out.contains(p), "{p}");
    }
}

#[test]
fn bench_prints_throughput() {
    let m = r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","material":"Au"}}"#;
    let o = brdfkit_stdin(&["bench", m, "--n", "100000", "--reps", "2"], None);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let rate: f64 = out.lines().find_map(|l| l.strip_prefix("evals_per_second: ")).unwrap().parse().unwrap();
    assert!(rate > 1e5, "{out}");
    assert!(out.lines().any(|l| l.starts_with("simd: ")), "{out}");
    assert!(out.lines().any(|l| l.starts_with("path: ")), "{out}");
}

#[test]
fn bench_rows_layout_computes_the_same_values() {
    // The same pairs as rows of three (the Python module's path) give the same values as the
    // three arrays: equal checksums, up to the order of the sum.
    for m in ["ggx-gold", "plastic-mix", "lambertian"] {
        for op in ["f", "pdf"] {
            let sum = |layout: &str| -> f64 {
                let o =
                    brdfkit_stdin(&["bench", m, "--n", "50000", "--reps", "1", "--op", op, "--layout", layout], None);
                assert!(o.status.success(), "{}", stderr(&o));
                let out = stdout(&o);
                assert!(out.lines().any(|l| l == format!("layout: {layout}")), "{out}");
                out.lines().find_map(|l| l.strip_prefix("checksum: ")).unwrap().parse().unwrap()
            };
            let (a, b) = (sum("soa"), sum("rows"));
            assert!(a > 0.0 && (a - b).abs() <= 1e-6 * a, "{m} {op}: {a} vs {b}");
        }
    }
    let o = brdfkit_stdin(&["bench", "lambertian", "--op", "sample", "--layout", "rows"], None);
    one_line_error(&o, "--layout rows is for --op f and --op pdf");
}
