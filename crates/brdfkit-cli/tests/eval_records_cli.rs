//! `brdfkit eval --format f32` through the real binary: records of float32 in and out by the
//! batch path, equal to the f64 text format within f32 precision at every SIMD level this CPU
//! has, the same from a file as from a pipe, directions normalised, bad and incomplete records
//! refused by number after the output before them, bounded memory, and `| head -c` at once.

use brdfkit::lanes::Level;
use std::io::{Read, Write};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::*;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_brdfkit"))
}

/// `n` direction pairs of a fixed sequence, wo on the upper hemisphere, wi on the whole sphere
/// (transmission included), as f32.
fn pairs(n: usize) -> Vec<[f32; 6]> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut dir = |upper: bool| {
        let z = if upper { 0.02 + 0.98 * next() } else { 2.0 * next() - 1.0 };
        let (r, phi) = ((1.0 - z * z).max(0.0).sqrt(), std::f64::consts::TAU * next());
        [r * phi.cos(), r * phi.sin(), z].map(|v| v as f32)
    };
    (0..n)
        .map(|_| {
            let (o, i) = (dir(true), dir(false));
            [o[0], o[1], o[2], i[0], i[1], i[2]]
        })
        .collect()
}

fn records(p: &[[f32; 6]]) -> Vec<u8> {
    p.iter().flat_map(|r| r.iter().flat_map(|v| v.to_le_bytes())).collect()
}

/// The same pairs as text, each number the exact value of its f32.
fn text(p: &[[f32; 6]]) -> String {
    p.iter().map(|r| r.map(|v| format!("{:e}", v as f64)).join(" ") + "\n").collect()
}

fn floats(bytes: &[u8]) -> Vec<f32> {
    bytes.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect()
}

fn run_at(level: Option<&str>, args: &[&str], stdin: Option<&[u8]>) -> Output {
    let mut c = bin();
    c.args(args).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped());
    if let Some(l) = level {
        c.env("BRDFKIT_SIMD", l);
    }
    let mut child = c.spawn().unwrap();
    let mut input = child.stdin.take().unwrap();
    let data = stdin.map(|d| d.to_vec());
    let writer = std::thread::spawn(move || {
        if let Some(d) = data {
            let _ = input.write_all(&d);
        }
    });
    let o = child.wait_with_output().unwrap();
    writer.join().unwrap();
    o
}

/// The SIMD levels of this CPU, with the ones it lacks said out loud.
fn levels() -> Vec<&'static str> {
    let have: Vec<&'static str> = Level::available_levels().into_iter().map(|l| l.name()).collect();
    let missing: Vec<&str> = Level::ALL.iter().filter(|l| !l.available()).map(|l| l.name()).collect();
    eprintln!("eval --format f32: SIMD levels tested {have:?}; not on this CPU (not tested): {missing:?}");
    assert!(have.len() >= 2, "at least one vectorised level besides scalar");
    have
}

#[test]
fn records_equal_the_f64_text_format_at_every_level_from_a_file_and_a_pipe() {
    let dir = temp_dir("equal");
    let p = pairs(3001);
    let (bin_path, txt_path) = (dir.join("pairs.f32"), dir.join("pairs.txt"));
    std::fs::write(&bin_path, records(&p)).unwrap();
    std::fs::write(&txt_path, text(&p)).unwrap();
    let materials = [
        "lambertian",
        "oren-nayar",
        "ggx-gold",
        "beckmann-gold",
        "ggx-aniso-silver",
        "rough-glass",
        "lafortune",
        "ward-aniso",
        "plastic-mix",
        "varnish-mix",
    ];
    let levels = levels();
    for m in materials {
        for (flags, mode) in [(vec![], "radiance"), (vec!["--pdf"], "radiance"), (vec!["--pdf"], "importance")] {
            let mut args = vec!["eval", m, "--mode", mode];
            args.extend(&flags);
            let width = if flags.is_empty() { 3 } else { 4 };
            let reference: Vec<f64> = {
                let mut a = args.clone();
                a.extend(["--pairs", s(&txt_path)]);
                ok(&run_at(None, &a, None)).split_whitespace().map(|v| v.parse().unwrap()).collect()
            };
            assert_eq!(reference.len(), p.len() * width);
            let scale = reference.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
            for level in &levels {
                let mut a = args.clone();
                a.extend(["--format", "f32", "--pairs", s(&bin_path)]);
                let from_file = run_at(Some(level), &a, None);
                ok(&from_file);
                let a: Vec<&str> = a.iter().map(|x| if *x == s(&bin_path) { "-" } else { x }).collect();
                let from_pipe = run_at(Some(level), &a, Some(&records(&p)));
                ok(&from_pipe);
                assert_eq!(from_file.stdout, from_pipe.stdout, "{m} at {level}: a file and a pipe differ");
                let got = floats(&from_file.stdout);
                assert_eq!(got.len(), reference.len(), "{m} at {level}: one record out for each in");
                for (k, (g, w)) in got.iter().zip(&reference).enumerate() {
                    assert!(
                        g.is_finite() && (*g as f64 - w).abs() <= 1e-4 * w.abs() + 1e-6 * scale + 1e-12,
                        "{m} {mode} {flags:?} at {level}, record {}: f32 {g} against f64 {w}",
                        k / width + 1
                    );
                }
            }
        }
    }
}

#[test]
fn directions_of_any_length_are_normalised() {
    let p = pairs(64);
    let unit = ok_bytes(&run_at(None, &["eval", "ggx-gold", "--format", "f32", "--pairs", "-"], Some(&records(&p))));
    // Lengths whose squares leave f32's normal range (handled in f64) and ordinary ones.
    for scale in [3.0f32, 1e-25, 1e25, 0.5] {
        let scaled: Vec<[f32; 6]> = p.iter().map(|r| r.map(|v| v * scale)).collect();
        let got =
            ok_bytes(&run_at(None, &["eval", "ggx-gold", "--format", "f32", "--pairs", "-"], Some(&records(&scaled))));
        for (g, w) in floats(&got).iter().zip(floats(&unit)) {
            assert!((g - w).abs() <= 1e-5 * w.abs().max(1e-3), "scale {scale}: {g} against {w}");
        }
    }
}

fn ok_bytes(o: &Output) -> Vec<u8> {
    assert!(o.status.success(), "failed: {}", String::from_utf8_lossy(&o.stderr));
    o.stdout.clone()
}

/// A refused run that printed the records before the bad one: status 2, one error line.
fn stopped_after(o: &Output, records_out: usize, width: usize, needle: &str) {
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line: {e:?}");
    assert!(e.starts_with("error: ") && e.contains(needle), "expected '{needle}' in: {e}");
    assert_eq!(o.stdout.len(), records_out * width * 4, "the output of the records before it: {e}");
}

#[test]
fn bad_and_incomplete_records_are_refused_by_number_after_the_output_before_them() {
    let dir = temp_dir("bad");
    // A zero wo deep in the second chunk (a file is read by the cores, a pipe by a thread).
    let mut p = pairs(200_000);
    p[150_000][..3].copy_from_slice(&[0.0; 3]);
    let path = dir.join("zero.f32");
    std::fs::write(&path, records(&p)).unwrap();
    let o = run_at(None, &["eval", "lambertian", "--format", "f32", "--pairs", s(&path)], None);
    stopped_after(&o, 150_000, 3, &format!("pairs '{}' record 150001: wo has zero length", s(&path)));
    let o = run_at(None, &["eval", "lambertian", "--format", "f32", "--pdf", "--pairs", "-"], Some(&records(&p)));
    stopped_after(&o, 150_000, 4, "pairs stdin record 150001: wo has zero length");
    // A NaN and an infinity in wi.
    for bad in [f32::NAN, f32::INFINITY] {
        let mut q = pairs(10);
        q[6][4] = bad;
        let o = run_at(None, &["eval", "ggx-gold", "--format", "f32", "--pairs", "-"], Some(&records(&q)));
        stopped_after(&o, 6, 3, "record 7: wi is not finite");
    }
    // Two records and ten bytes of a third, from a file and from a pipe.
    let mut bytes = records(&pairs(2));
    bytes.extend([0u8; 10]);
    std::fs::write(&path, &bytes).unwrap();
    let o = run_at(None, &["eval", "lambertian", "--format", "f32", "--pairs", s(&path)], None);
    stopped_after(&o, 2, 3, "ends inside record 3: 10 of its 24 bytes");
    let o = run_at(None, &["eval", "lambertian", "--format", "f32", "--pairs", "-"], Some(&bytes));
    stopped_after(&o, 2, 3, "pairs stdin ends inside record 3: 10 of its 24 bytes");
    // No input at all: no output, status 0.
    let o = run_at(None, &["eval", "lambertian", "--format", "f32", "--pairs", "-"], Some(&[]));
    assert!(o.status.success() && o.stdout.is_empty());
    // A format clap does not know.
    let o = brdfkit(&["eval", "lambertian", "--format", "f16", "--pairs", "-"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("f16"));
}

#[test]
fn records_stream_in_bounded_memory_and_a_closed_pipe_ends_at_once() {
    // 4 M records (96 MB) through a pipe, the output counted.
    let n = 4_000_000usize;
    let mut child = spawn_piped(&["eval", "ggx-gold", "--format", "f32", "--pdf", "--pairs", "-"]);
    let mut stdout = child.stdout.take().unwrap();
    let counter = std::thread::spawn(move || {
        let (mut bytes, mut buf) = (0usize, vec![0u8; 1 << 16]);
        loop {
            match stdout.read(&mut buf).unwrap() {
                0 => return bytes,
                k => bytes += k,
            }
        }
    });
    let mut stdin = child.stdin.take().unwrap();
    let block = records(&pairs(10_000));
    for _ in 0..n / 10_000 {
        stdin.write_all(&block).unwrap();
    }
    let peak = peak_rss(child.id());
    drop(stdin);
    assert!(child.wait().unwrap().success());
    assert_eq!(counter.join().unwrap(), n * 16, "one record of four numbers out for each in");
    match peak {
        Some(peak) => {
            eprintln!("eval --format f32 of {n} records: peak RSS {:.1} MB", peak as f64 / 1e6);
            assert!(peak < 64 << 20, "eval held {peak} bytes for {n} records");
        }
        None => eprintln!("SKIPPED the RSS check of eval --format f32: no /proc/PID/status on this system"),
    }

    // An endless writer and a reader that takes 12 bytes and goes, as `| head -c 12`.
    let mut child = spawn_piped(&["eval", "ggx-gold", "--format", "f32", "--pairs", "-"]);
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || while stdin.write_all(&block).is_ok() {});
    let start = Instant::now();
    let mut first = [0u8; 12];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    assert!(floats(&first).iter().all(|v| v.is_finite() && *v >= 0.0));
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            assert!(st.success(), "a closed pipe ends eval with status 0, got {st}");
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(10), "eval did not end when its reader went");
        std::thread::sleep(Duration::from_millis(10));
    }
    writer.join().unwrap();
}

#[test]
fn records_from_a_file_are_read_where_stdin_stands() {
    // stdin redirected from a file whose first record was already read by someone else.
    let dir = temp_dir("offset");
    let p = pairs(5);
    let path = dir.join("p.f32");
    std::fs::write(&path, records(&p)).unwrap();
    let mut f = std::fs::File::open(&path).unwrap();
    let mut skip = [0u8; 24];
    f.read_exact(&mut skip).unwrap();
    let o = bin().args(["eval", "lambertian", "--format", "f32", "--pairs", "-"]).stdin(f).output().unwrap();
    assert_eq!(ok_bytes(&o).len(), 4 * 12, "the four records after the stream's position");
    let all = ok_bytes(&run_at(None, &["eval", "lambertian", "--format", "f32", "--pairs", s(&path)], None));
    assert_eq!(&all[12..], &o.stdout[..]);
}
