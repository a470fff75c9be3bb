//! Measured input through the real binary: one validity rule for every reader (values finite and
//! within the range a table stores), inputs with no valid record refused (exit 2, one error line,
//! no output or temporary file left), hole filling in `tabulate --samples` (and `--no-fill`), and
//! a MERL table read from a FIFO.

use std::path::Path;
use std::process::Command;

mod common;
use common::*;

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// `tabulate --samples INPUT` must fail with one line containing `needle` and leave only the
/// input in the folder.
fn tabulate_refused(dir: &Path, name: &str, bytes: &[u8], needle: &str) {
    let input = dir.join(name);
    std::fs::write(&input, bytes).unwrap();
    let out = dir.join("out.binary");
    let o = brdfkit(&["tabulate", "--samples", input.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    one_line_error(&o, needle);
    assert_eq!(files_in(dir), vec![name.to_string()], "{name}: files left behind");
    std::fs::remove_file(&input).unwrap();
}

#[test]
fn sample_inputs_with_no_valid_record_are_refused() {
    let dir = temp_dir("none");
    tabulate_refused(&dir, "empty.csv", b"", "no records");
    tabulate_refused(&dir, "header.csv", b"wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b\n", "no records");
    tabulate_refused(&dir, "comments.csv", b"# nothing\n\n# here\n", "no records");
    // A binary file whose magic is wrong: its bytes read as one header-like line of no record.
    let mut wrong = b"BRDFSMP2".to_vec();
    for x in [0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0, 0.1, 0.1, 0.1] {
        wrong.extend_from_slice(&x.to_le_bytes());
    }
    let o = {
        let input = dir.join("wrong.bin");
        std::fs::write(&input, &wrong).unwrap();
        let out = dir.join("out.binary");
        brdfkit(&["tabulate", "--samples", input.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"])
    };
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(String::from_utf8_lossy(&o.stderr).trim_end().lines().count(), 1);
    assert_eq!(files_in(&dir), vec!["wrong.bin".to_string()]);
    std::fs::remove_file(dir.join("wrong.bin")).unwrap();
    // Only records below the surface.
    tabulate_refused(&dir, "below.csv", b"0,0,-1,0,0,1,0.1,0.1,0.1\n0,0,1,0,0,-1,0.1,0.1,0.1\n", "no valid record");
    // The binary format with its magic and no record.
    tabulate_refused(&dir, "magic-only.bin", b"BRDFSMP1", "no records");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn out_of_range_values_are_refused_by_every_reader() {
    let dir = temp_dir("range");
    // Raw samples: r = 1e300, and 1e39 (beyond f32), and NaN.
    for (tag, v) in [("big", "1e300"), ("f32", "1e39"), ("nan", "NaN"), ("inf", "inf")] {
        let text = format!("0.1,0,1,-0.1,0,1,0.1,0.1,0.1\n0.2,0,1,-0.2,0,1,{v},0.1,0.1\n");
        let needle = if tag == "big" || tag == "f32" { "line 2: red value:" } else { "line 2: red value" };
        tabulate_refused(&dir, &format!("{tag}.csv"), text.as_bytes(), needle);
    }
    // Cornell records: 31 wavelengths, one spectral value of 1e300 or 1e39.
    for (v, shown) in [("1e300", "1e300"), ("1e39", "1e39")] {
        let mut text = String::from("31\n");
        for k in 0..31 {
            text.push_str(&format!("{} ", 400 + 10 * k));
        }
        text.push('\n');
        for (r, value) in [(0, "0.1"), (1, v)] {
            text.push_str(&format!("0.{r} 0 0.5 3.1 "));
            for k in 0..31 {
                text.push_str(if k == 7 { value } else { "0.1" });
                text.push(' ');
            }
            text.push('\n');
        }
        let p = dir.join("big.brdf");
        std::fs::write(&p, text).unwrap();
        let m = format!(r#"{{"type":"measured","file":"{}"}}"#, p.display());
        one_line_error(&brdfkit(&["albedo", &m, "--steps", "2", "--samples", "100"]), "line 4: spectral value");
        one_line_error(&brdfkit(&["albedo", &m, "--steps", "2", "--samples", "100"]), shown);
    }
    // Angle CSV.
    let p = dir.join("big.csv");
    std::fs::write(&p, "0.1,0,0.5,3,0.1,1e300,0.1\n").unwrap();
    let m = format!(r#"{{"type":"measured","file":"{}"}}"#, p.display());
    one_line_error(&brdfkit(&["albedo", &m, "--steps", "2", "--samples", "100"]), "line 1: green");
    std::fs::write(&p, "theta_i,phi_i,theta_o,phi_o,r,g,b\n").unwrap();
    one_line_error(&brdfkit(&["albedo", &m, "--steps", "2", "--samples", "100"]), "no data rows");
    // A MERL table whose every bin is missing.
    let t = dir.join("missing.binary");
    let mut bytes = Vec::with_capacity(brdfkit::measured::merl::FILE_BYTES as usize);
    for d in [90i32, 90, 180] {
        bytes.extend_from_slice(&d.to_le_bytes());
    }
    for _ in 0..3 * brdfkit::measured::merl::BINS {
        bytes.extend_from_slice(&(-1.0f64).to_le_bytes());
    }
    std::fs::write(&t, &bytes).unwrap();
    let m = format!(r#"{{"type":"measured","file":"{}"}}"#, t.display());
    one_line_error(&brdfkit(&["albedo", &m, "--steps", "2", "--samples", "100"]), "no valid bin");
    // One value of 1e300 in it.
    bytes[12..20].copy_from_slice(&1e300f64.to_le_bytes());
    std::fs::write(&t, &bytes).unwrap();
    one_line_error(&brdfkit(&["albedo", &m, "--steps", "2", "--samples", "100"]), "red value #0");
    std::fs::remove_dir_all(&dir).ok();
}

/// f at normal incidence (wo = wi = z) of a table, red channel.
fn normal_incidence(table: &Path, dir: &Path) -> f64 {
    let pairs = dir.join("normal.txt");
    std::fs::write(&pairs, "0 0 1  0 0 1\n").unwrap();
    let m = format!(r#"{{"type":"measured","file":"{}"}}"#, table.display());
    let v = ok(&brdfkit(&["eval", &m, "--pairs", pairs.to_str().unwrap()]));
    v.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn empty_bins_are_filled_unless_no_fill() {
    let dir = temp_dir("fill");
    // A constant BRDF measured at directions 10-60 degrees from the normal: nothing near normal
    // incidence.
    let mut text = String::from("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b\n");
    let mut s = brdfkit::sampling::Sampler::new(3, 1);
    for _ in 0..30_000 {
        let mut dir_at = || {
            let t = (10.0 + 50.0 * s.next_1d()).to_radians();
            let p = 2.0 * std::f64::consts::PI * s.next_1d();
            (t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
        };
        let (a, b) = (dir_at(), dir_at());
        text.push_str(&format!("{},{},{},{},{},{},0.1,0.2,0.3\n", a.0, a.1, a.2, b.0, b.1, b.2));
    }
    let csv = dir.join("s.csv");
    std::fs::write(&csv, text).unwrap();
    let filled = dir.join("filled.binary");
    let s1 =
        ok(&brdfkit(&["tabulate", "--samples", csv.to_str().unwrap(), "--out", filled.to_str().unwrap(), "--json"]));
    let kept = dir.join("kept.binary");
    let s2 = ok(&brdfkit(&[
        "tabulate",
        "--samples",
        csv.to_str().unwrap(),
        "--out",
        kept.to_str().unwrap(),
        "--no-fill",
        "--json",
    ]));
    let count = |s: &str, key: &str| -> u64 {
        let j: serde_json::Value = serde_json::from_str(s).unwrap();
        j[key].as_u64().unwrap_or_else(|| panic!("no '{key}' in {s}"))
    };
    let key = "filled_bins";
    assert!(count(&s1, key) > 0, "{s1}");
    assert_eq!(count(&s2, key), 0, "{s2}");
    assert_eq!(count(&s1, "empty_bins"), count(&s2, "empty_bins"));
    let with = normal_incidence(&filled, &dir);
    let without = normal_incidence(&kept, &dir);
    assert!((with - 0.1).abs() < 1e-4, "filled table at normal incidence: {with}");
    assert_eq!(without, 0.0, "--no-fill table at normal incidence: {without}");
    // The filled table is a valid table with no missing bin above the horizon.
    let t = brdfkit::measured::merl::MerlTable::read(&filled).unwrap();
    let missing = (count(&s1, "empty_bins") - count(&s1, key)) as usize;
    assert_eq!(t.missing_bins(), missing, "{s1}");
    // Only bins below the horizon (361,784 in all, some of which got samples) stay missing.
    assert!(missing <= 361_784, "{s1}");
    assert_eq!(
        brdfkit::measured::merl::MerlTable::read(&kept).unwrap().missing_bins() as u64,
        count(&s2, "empty_bins")
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
#[cfg(unix)]
fn a_merl_table_is_read_from_a_fifo() {
    let dir = temp_dir("fifo");
    let table = dir.join("t.binary");
    ok(&brdfkit(&[
        "tabulate",
        r#"{"type":"lambertian","reflectance":[0.6,0.4,0.2]}"#,
        "--out",
        table.to_str().unwrap(),
        "-q",
    ]));
    let fifo = dir.join("pipe.binary");
    let st = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo runs");
    assert!(st.success());
    let bytes = std::fs::read(&table).unwrap();
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::write(&fifo, bytes))
    };
    let pairs = dir.join("pairs.txt");
    std::fs::write(&pairs, "0 0 1  0.3 0.1 0.9\n").unwrap();
    let m = format!(r#"{{"type":"measured","file":"{}"}}"#, fifo.display());
    let v = ok(&brdfkit(&["eval", &m, "--pairs", pairs.to_str().unwrap()]));
    writer.join().unwrap().unwrap();
    let r: f64 = v.split_whitespace().next().unwrap().parse().unwrap();
    assert!((r - 0.6 / std::f64::consts::PI).abs() < 1e-6, "{v}");
    // A truncated table through a FIFO is still reported as truncated.
    let short = std::fs::read(&table).unwrap()[..1000].to_vec();
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::write(&fifo, short))
    };
    one_line_error(&brdfkit(&["eval", &m, "--pairs", pairs.to_str().unwrap()]), "truncated");
    let _ = writer.join();
    std::fs::remove_dir_all(&dir).ok();
}
