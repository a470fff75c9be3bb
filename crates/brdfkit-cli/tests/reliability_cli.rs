//! Reliability through the real binary, as a careful and as a hostile user would try it: bounded
//! reads of every kind of input (devices, huge files), `eval` streaming in bounded memory, nothing
//! left behind by SIGINT, SIGTERM or SIGKILL, `synth` all or nothing, outputs that would overwrite
//! an input or cannot be written refused before any work, bounded descriptions with quoted input
//! cut and escaped, duplicate JSON keys refused, and the smaller cases (empty pairs fields, long
//! numbers, colour lengths, kept permissions, extensions).

use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::*;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_brdfkit"))
}

/// Run with a deadline: a run that takes longer is killed and fails the test (a reader that does
/// not stop on an endless input).
fn run_within(args: &[&str], secs: u64) -> Output {
    let mut child =
        bin().args(args).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if start.elapsed() > Duration::from_secs(secs) {
            let _ = child.kill();
            panic!("brdfkit {args:?} did not finish within {secs} s");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// A conductor whose eta and k are the spectrum file `spd`.
fn conductor_with_spd(spd: &Path) -> String {
    format!(
        r#"{{"type":"microfacet","distribution":{{"type":"ggx","alpha":0.2}},"fresnel":{{"type":"conductor","eta":"{0}","k":"{0}"}}}}"#,
        s(spd)
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[cfg(unix)]
fn signal_number(sig: &str) -> i32 {
    match sig {
        "INT" => libc::SIGINT,
        "TERM" => libc::SIGTERM,
        "KILL" => libc::SIGKILL,
        _ => panic!("signal {sig}"),
    }
}

#[cfg(unix)]
fn signal(child: &Child, sig: &str) {
    // SAFETY: kill(2) on the pid of a child this test spawned and has not yet waited for.
    let r = unsafe { libc::kill(child.id() as i32, signal_number(sig)) };
    assert_eq!(r, 0, "kill -{sig}");
}

/// Wait for a child, at most `secs`.
fn wait_within(mut child: Child, secs: u64) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            return st;
        }
        assert!(start.elapsed() < Duration::from_secs(secs), "the process did not end within {secs} s");
        std::thread::sleep(Duration::from_millis(10));
    }
}

// ---------------------------------------------------------------------------------------------
// 1. Unbounded reads

#[test]
#[cfg(unix)]
fn endless_and_huge_inputs_are_refused_at_once() {
    let dir = temp_dir("endless");
    for (name, target) in [("zero.json", "/dev/zero"), ("zero.toml", "/dev/zero"), ("random.json", "/dev/urandom")] {
        std::os::unix::fs::symlink(target, dir.join(name)).unwrap();
        let o = run_within(&["check", s(&dir.join(name))], 10);
        one_line_error(&o, "larger than 16 MiB");
    }
    // A regular file over the cap is refused from its size.
    let big = dir.join("big.json");
    std::fs::write(&big, vec![b' '; (16 << 20) + 1]).unwrap();
    one_line_error(&run_within(&["check", s(&big)], 10), "larger than 16 MiB");
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.spd")).unwrap();
    let spd = conductor_with_spd(&dir.join("zero.spd"));
    one_line_error(&run_within(&["check", &spd], 10), "larger than 16 MiB");
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.exr")).unwrap();
    let o = run_within(&["render", "ggx-gold", "--env", s(&dir.join("zero.exr")), "--out", s(&dir.join("r.png"))], 10);
    one_line_error(&o, "not a file");
    let o = run_within(&["eval", "ggx-gold", "--pairs", "/dev/zero"], 10);
    one_line_error(&o, "line 1 is longer than 4096 bytes");
    let o = run_within(&["tabulate", "--samples", "/dev/zero", "--out", s(&dir.join("t.binary"))], 10);
    one_line_error(&o, "not a regular file");
    assert!(!dir.join("r.png").exists() && !dir.join("t.binary").exists());
}

// ---------------------------------------------------------------------------------------------
// 2. eval streams

/// `eval ggx-gold --pairs -` with every stream piped.
fn spawn_eval_of_stdin() -> Child {
    spawn_piped(&["eval", "ggx-gold", "--pairs", "-"])
}

#[test]
fn eval_streams_in_bounded_memory() {
    let n = 3_000_000usize;
    let mut child = spawn_eval_of_stdin();
    let mut stdout = child.stdout.take().unwrap();
    let counter = std::thread::spawn(move || {
        let mut lines = 0usize;
        let mut buf = vec![0u8; 1 << 16];
        loop {
            let k = stdout.read(&mut buf).unwrap();
            if k == 0 {
                return lines;
            }
            lines += buf[..k].iter().filter(|&&b| b == b'\n').count();
        }
    });
    let mut stdin = child.stdin.take().unwrap();
    let block = "0.1 0.2 0.9 -0.3 0.1 0.8\n".repeat(10_000);
    for _ in 0..n / 10_000 {
        stdin.write_all(block.as_bytes()).unwrap();
    }
    stdin.flush().unwrap();
    let peak = peak_rss(child.id());
    drop(stdin);
    let st = wait_within(child, 120);
    assert!(st.success());
    assert_eq!(counter.join().unwrap(), n, "one line out for each pair in");
    // 3 M pairs are 75 MB of text and 140 MB of output: the command holds two chunks of 4 MiB.
    if let Some(peak) = peak {
        eprintln!("eval of {n} pairs: peak RSS {:.1} MB", peak as f64 / 1e6);
        assert!(peak < 100 << 20, "eval held {peak} bytes for {n} pairs");
    } else {
        eprintln!("SKIPPED the RSS check of eval: no /proc/PID/status on this system");
    }
}

#[test]
fn eval_returns_at_once_when_its_reader_closes() {
    let mut child = spawn_eval_of_stdin();
    let mut stdin = child.stdin.take().unwrap();
    // An endless writer, as `yes ... |`.
    let writer = std::thread::spawn(move || {
        let block = "0 0 1 0.3 0 1\n".repeat(1000);
        while stdin.write_all(block.as_bytes()).is_ok() {}
    });
    let start = Instant::now();
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut first = String::new();
        let _ = BufReader::new(stdout).read_line(&mut first);
        let _ = tx.send(first);
    });
    let Ok(first) = rx.recv_timeout(Duration::from_secs(10)) else {
        let _ = child.kill();
        panic!("no first line within 10 s: eval does not stream");
    };
    assert_eq!(first.split_whitespace().count(), 3, "{first}");
    // `| head -1`: the reader is gone (stdout dropped above); eval ends quietly.
    let st = wait_within(child, 10);
    assert!(st.success(), "a closed pipe ends eval with status 0, got {st}");
    assert!(start.elapsed() < Duration::from_secs(5), "the first line took {:?}", start.elapsed());
    writer.join().unwrap();
}

#[test]
fn eval_prints_the_lines_before_a_bad_one_then_one_error() {
    let o = brdfkit_stdin(&["eval", "lambertian", "--pairs", "-"], Some("0 0 1 0 0 1\n0 0 1 0 0 1\n0 0 1 x 0 1\n"));
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 2);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.starts_with("error: pairs stdin line 3: 'x' is not a number"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// 3, 4. Signals leave nothing; synth is all or nothing

/// A binary sample file of `n` records (see docs/measured.md).
fn write_samples(path: &Path, n: usize) {
    let mut buf = b"BRDFSMP1".to_vec();
    buf.reserve(n * 36);
    let mut x = 0x2545f491u32;
    for _ in 0..n {
        let mut r = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x as f32 / u32::MAX as f32) * 0.8 - 0.4
        };
        let rec = [r(), r(), 1.0, r(), r(), 1.0, 0.3, 0.2, 0.1];
        for v in rec {
            buf.extend_from_slice(&v.to_le_bytes());
        }
    }
    std::fs::write(path, buf).unwrap();
}

#[test]
#[cfg(unix)]
fn signals_during_tabulate_leave_nothing() {
    let dir = temp_dir("sig-tab");
    let raw = dir.join("raw.bin");
    write_samples(&raw, 4_000_000);
    let out = dir.join("t.binary");
    // Uninterrupted, it spills (runs of 2^20 records) and takes a while.
    let start = Instant::now();
    let o = brdfkit(&["tabulate", "--samples", s(&raw), "--out", s(&out), "--memory-mib", "16", "--json"]);
    let report: serde_json::Value = serde_json::from_str(&ok(&o)).unwrap();
    assert!(report["spilled_runs"].as_u64().unwrap() >= 3, "{report}");
    let whole = start.elapsed();
    std::fs::remove_file(&out).unwrap();
    for (sig, at) in [("INT", 0.3), ("TERM", 0.6), ("KILL", 0.5), ("TERM", 0.95)] {
        let child = bin()
            .args(["tabulate", "--samples", s(&raw), "--out", s(&out), "--memory-mib", "16", "-q"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(whole.mul_f64(at));
        signal(&child, sig);
        let st = wait_within(child, 20);
        let left = files_in(&dir);
        let ok_sets = [vec!["raw.bin".to_string()], vec!["raw.bin".to_string(), "t.binary".to_string()]];
        assert!(ok_sets.contains(&left), "SIG{sig} at {at} of the run (status {st}): left {left:?}");
        if left.len() == 2 {
            // It finished before the signal: then the table is whole.
            assert_eq!(std::fs::metadata(&out).unwrap().len(), 12 + 3 * 8 * 90 * 90 * 180);
            std::fs::remove_file(&out).unwrap();
        } else if sig != "KILL" {
            use std::os::unix::process::ExitStatusExt;
            assert_eq!(st.signal().map(|k| k == 2 || k == 15), Some(true), "ended by the signal: {st}");
        }
    }
}

/// Spawn `args`, wait until a temporary (a hidden `.NAME...tmp` file) appears in `dir`, then send
/// `sig`: the signal lands while the output is being written. Returns whether the temporary was
/// seen before the process ended.
#[cfg(unix)]
fn signal_during_write(args: &[&str], dir: &Path, sig: &str) -> bool {
    let child = bin().args(args).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let start = Instant::now();
    let mut seen = false;
    while start.elapsed() < Duration::from_secs(60) {
        let temporary = std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .any(|e| e.file_name().to_str().is_some_and(|f| f.starts_with('.') && f.ends_with(".tmp")));
        if temporary {
            seen = true;
            break;
        }
        if std::fs::metadata(format!("/proc/{}", child.id())).is_err() {
            break;
        }
    }
    signal(&child, sig);
    wait_within(child, 20);
    seen
}

#[test]
#[cfg(unix)]
fn signals_during_render_leave_no_temporary() {
    let dir = temp_dir("sig-render");
    let out = dir.join("big.exr");
    let args = ["render", "lambertian", "--out", s(&out), "--width", "2000", "--height", "2000", "--spp", "1", "-q"];
    ok(&brdfkit(&args));
    let whole = std::fs::metadata(&out).unwrap().len();
    std::fs::remove_file(&out).unwrap();
    let mut caught = 0;
    for sig in ["TERM", "INT", "TERM"] {
        caught += signal_during_write(&args, &dir, sig) as usize;
        let left = files_in(&dir);
        eprintln!("render, SIG{sig} once the temporary appeared: left {left:?}");
        assert!(left.is_empty() || left == ["big.exr"], "SIG{sig} during the write left {left:?}");
        if left.len() == 1 {
            assert_eq!(std::fs::metadata(&out).unwrap().len(), whole, "a whole image or none");
            std::fs::remove_file(&out).unwrap();
        }
    }
    assert!(caught > 0, "no signal landed while the image was being written");
    // The same for the table of `tabulate`.
    let t = dir.join("t.binary");
    let args = ["tabulate", "ggx-gold", "--out", s(&t), "-q"];
    for sig in ["TERM", "INT"] {
        signal_during_write(&args, &dir, sig);
        let left = files_in(&dir);
        assert!(left.is_empty() || left == ["t.binary"], "SIG{sig} during the write left {left:?}");
        let _ = std::fs::remove_file(&t);
    }
}

fn manifest_seed(dir: &Path) -> u64 {
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    m["seed"].as_u64().unwrap()
}

#[test]
#[cfg(unix)]
fn synth_is_all_or_nothing() {
    let root = temp_dir("synth");
    let set = root.join("set");
    ok(&brdfkit(&["synth", "--count", "2", "--out", s(&set), "--seed", "1", "-q"]));
    let old = files_in(&set);
    assert_eq!(old.len(), 3);
    // Interrupted while writing a new set over it: the old set is left whole, nothing else.
    let child = bin()
        .args(["synth", "--count", "8", "--out", s(&set), "--seed", "2", "-q"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1200));
    signal(&child, "INT");
    wait_within(child, 20);
    assert_eq!(files_in(&root), ["set"], "no temporary folder is left beside the set");
    assert_eq!(files_in(&set), old);
    assert_eq!(manifest_seed(&set), 1);
    // Uninterrupted, the new set replaces the old one whole.
    ok(&brdfkit(&["synth", "--count", "3", "--out", s(&set), "--seed", "2", "-q"]));
    assert_eq!(manifest_seed(&set), 2);
    assert_eq!(files_in(&set).len(), 4);
    assert_eq!(files_in(&root), ["set"]);
    // A folder of other files is not replaced.
    let other = root.join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    one_line_error(&brdfkit(&["synth", "--count", "1", "--out", s(&other), "-q"]), "no manifest.json");
    std::fs::write(set.join("extra.txt"), "mine").unwrap();
    one_line_error(&brdfkit(&["synth", "--count", "1", "--out", s(&set), "-q"]), "'extra.txt'");
}

// ---------------------------------------------------------------------------------------------
// 5, 6. Outputs checked before the work

fn digest(p: &Path) -> (u64, Vec<u8>) {
    let b = std::fs::read(p).unwrap();
    (b.len() as u64, b[..b.len().min(4096)].to_vec())
}

#[test]
#[cfg(unix)]
fn an_output_never_overwrites_an_input() {
    let dir = temp_dir("same");
    let env = dir.join("env.exr");
    ok(&brdfkit(&["render", "ggx-gold", "--out", s(&env), "--width", "32", "--height", "16", "--spp", "1", "-q"]));
    let before = digest(&env);
    let o = brdfkit(&["render", "ggx-gold", "--env", s(&env), "--out", s(&env), "--spp", "1", "-q"]);
    one_line_error(&o, "same file as the input");
    let link = dir.join("link.exr");
    std::os::unix::fs::symlink(&env, &link).unwrap();
    let o = brdfkit(&["render", "ggx-gold", "--env", s(&env), "--out", s(&link), "--spp", "1", "-q"]);
    one_line_error(&o, "same file as the input");
    assert_eq!(digest(&env), before);
    let raw = dir.join("raw.binary");
    write_samples(&raw, 1000);
    let before = digest(&raw);
    one_line_error(&brdfkit(&["tabulate", "--samples", s(&raw), "--out", s(&raw), "-q"]), "same file as the input");
    assert_eq!(digest(&raw), before);
    let mat = dir.join("m.json");
    std::fs::write(&mat, r#"{"type":"lambertian","reflectance":0.5}"#).unwrap();
    one_line_error(&brdfkit(&["export", s(&mat), "--to", "mitsuba", "--out", s(&mat)]), "same file as the input");
    one_line_error(
        &brdfkit(&["fit", s(&mat), "--model", "lambertian", "--out", s(&mat), "-q"]),
        "same file as the input",
    );
    assert_eq!(std::fs::read_to_string(&mat).unwrap(), r#"{"type":"lambertian","reflectance":0.5}"#);
}

#[test]
fn unwritable_destinations_are_refused_before_the_work() {
    let dir = temp_dir("dest");
    let folder = dir.join("x.png");
    std::fs::create_dir(&folder).unwrap();
    // A render that would take a minute is refused at once.
    let slow = ["--width", "2048", "--height", "2048", "--spp", "1024", "-q"];
    for out in [folder.clone(), dir.join("missing/x.png"), PathBuf::from("/proc/brdfkit-test.png")] {
        let mut args = vec!["render", "ggx-gold", "--out", s(&out)];
        args.extend(slow);
        let start = Instant::now();
        let o = run_within(&args, 10);
        one_line_error(&o, "cannot write");
        assert!(start.elapsed() < Duration::from_secs(3), "{out:?}: refused after {:?}", start.elapsed());
    }
    let raw = dir.join("raw.bin");
    write_samples(&raw, 1000);
    for out in ["/proc/t.binary", "missing/t.binary"] {
        let out = if out.starts_with('/') { PathBuf::from(out) } else { dir.join(out) };
        one_line_error(&brdfkit(&["tabulate", "--samples", s(&raw), "--out", s(&out), "-q"]), "cannot write");
    }
    one_line_error(&brdfkit(&["tabulate", "ggx-gold", "--out", s(&dir.join("t.png")), "-q"]), "must end in .binary");
    one_line_error(
        &brdfkit(&["export", "ggx-gold", "--to", "mitsuba", "--out", "/proc/brdfkit.xml"]),
        "cannot create a file in '/proc'",
    );
    assert_eq!(files_in(&dir), ["raw.bin", "x.png"], "no probe or temporary left");
}

// ---------------------------------------------------------------------------------------------
// 7, 9. Descriptions: bounded, quoted input cut and escaped, duplicates refused

#[test]
fn descriptions_are_bounded_and_errors_quote_little() {
    let dir = temp_dir("desc");
    // A TOML over its 1 MiB is refused before it is parsed (its parser needs up to 100 times the
    // text in memory).
    let toml = dir.join("big.toml");
    std::fs::write(&toml, format!("type = \"lambertian\"\nx = [{}1]\n", "1,".repeat(1 << 20))).unwrap();
    one_line_error(&run_within(&["check", s(&toml)], 10), "a TOML description is at most 1 MiB");
    // A TOML with one bad line of 900 kB: the error is one short line.
    let toml = dir.join("bad.toml");
    let mut text = String::from("type = \"lambertian\"\nreflectance = 0.5\n");
    text.push_str(&format!("junk = [{}\n", "1, ".repeat(300_000)));
    std::fs::write(&toml, &text).unwrap();
    let o = run_within(&["check", s(&toml)], 30);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{}", &e[..e.len().min(300)]);
    assert!(e.len() < 1200 && e.trim_end().lines().count() == 1, "a {} byte error", e.len());
    // Too many values, under the size cap.
    let many = format!(r#"{{"type":"lambertian","reflectance":[{}0]}}"#, "0,".repeat(1_100_000));
    let f = dir.join("many.json");
    std::fs::write(&f, many).unwrap();
    one_line_error(&run_within(&["check", s(&f)], 30), "no description holds that many");
    // Control characters in quoted input never reach the terminal raw.
    let f = dir.join("esc.json");
    // JSON spells them as escapes; the parsed key holds them raw.
    std::fs::write(&f, r#"{"type":"lambertian","refl\u001b[31m\u0000ectance":0.5}"#).unwrap();
    let o = brdfkit(&["check", s(&f)]);
    one_line_error(&o, "unknown field");
    assert!(
        !o.stderr.iter().any(|&b| b == 0x1b || b == 0),
        "raw control bytes: {:?}",
        String::from_utf8_lossy(&o.stderr)
    );
    let long_key = format!("{{\"type\":\"lambertian\",\"{}\":1}}", "k".repeat(100_000));
    let o = brdfkit(&["check", &long_key]);
    assert!(o.stderr.len() < 1200, "a {} byte error", o.stderr.len());
    // A byte-order mark is skipped, in JSON and in TOML.
    let f = dir.join("bom.json");
    std::fs::write(&f, "\u{feff}{\"type\":\"lambertian\",\"reflectance\":0.5}").unwrap();
    ok(&brdfkit(&["eval", s(&f), "--pairs", "-"]));
    let f = dir.join("bom.toml");
    std::fs::write(&f, "\u{feff}type = \"lambertian\"\nreflectance = 0.5\n").unwrap();
    ok(&brdfkit_stdin(&["eval", s(&f), "--pairs", "-"], Some("0 0 1 0 0 1\n")));
    // Lobes and components are capped.
    let lobe = r#"{"cx":-0.5,"cy":-0.5,"cz":0.5,"exponent":10}"#;
    let lobes = format!(r#"{{"type":"lafortune","diffuse":0.1,"lobes":[{}]}}"#, vec![lobe; 65].join(","));
    one_line_error(&brdfkit(&["check", &lobes]), "lobes");
    let comp = r#"{"weight":0.01,"bsdf":{"type":"lambertian","reflectance":0.5}}"#;
    let mix = format!(r#"{{"type":"mix","components":[{}]}}"#, vec![comp; 65].join(","));
    one_line_error(&brdfkit(&["check", &mix]), "at most 64 BxDFs");
}

#[test]
fn duplicate_json_keys_are_refused_by_name() {
    one_line_error(
        &brdfkit(&["check", r#"{"type":"lambertian","reflectance":0.5,"reflectance":0.9}"#]),
        "duplicate key `reflectance`",
    );
    one_line_error(
        &brdfkit(&["check", r#"{"type":"lambertian","type":"ward","reflectance":0.5}"#]),
        "duplicate key `type`",
    );
    let nested =
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1,"alpha":0.2},"fresnel":{"type":"none"}}"#;
    one_line_error(&brdfkit(&["check", nested]), "duplicate key `alpha`");
}

// ---------------------------------------------------------------------------------------------
// 10. Smaller cases

#[test]
fn smaller_cases() {
    let dir = temp_dir("small");
    // An empty field in a pairs line.
    let o = brdfkit_stdin(&["eval", "ggx-gold", "--pairs", "-"], Some("0,,0,1,0,0,1\n"));
    one_line_error(&o, "empty field");
    // Large numbers print compactly.
    let spd = dir.join("s.spd");
    std::fs::write(&spd, "1e308 1\n400 1\n").unwrap();
    let o = brdfkit(&["check", &conductor_with_spd(&spd)]);
    one_line_error(&o, "1e308");
    assert!(!String::from_utf8_lossy(&o.stderr).contains("0000000000"));
    // A colour of a million numbers says how many it got.
    let mil = format!(r#"{{"type":"lambertian","reflectance":[{}0.1]}}"#, "0.1,".repeat(999_999));
    let f = dir.join("mil.json");
    std::fs::write(&f, mil).unwrap();
    one_line_error(&brdfkit(&["check", s(&f)]), "got 1000000");
    // A replaced output keeps its permissions.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let t = dir.join("t.binary");
        ok(&brdfkit(&["tabulate", "lambertian", "--out", s(&t), "-q"]));
        std::fs::set_permissions(&t, std::fs::Permissions::from_mode(0o640)).unwrap();
        ok(&brdfkit(&["tabulate", "ggx-gold", "--out", s(&t), "-q"]));
        assert_eq!(std::fs::metadata(&t).unwrap().permissions().mode() & 0o777, 0o640);
        let png = dir.join("r.png");
        ok(&brdfkit(&["render", "ggx-gold", "--out", s(&png), "--width", "8", "--height", "8", "--spp", "1", "-q"]));
        std::fs::set_permissions(&png, std::fs::Permissions::from_mode(0o600)).unwrap();
        ok(&brdfkit(&["render", "ggx-gold", "--out", s(&png), "--width", "8", "--height", "8", "--spp", "1", "-q"]));
        assert_eq!(std::fs::metadata(&png).unwrap().permissions().mode() & 0o777, 0o600);
    }
    // Labels for materials that are not there.
    let o = brdfkit(&["plot", "ggx-gold", "--labels", "a,b,c", "--out", s(&dir.join("p.svg"))]);
    one_line_error(&o, "3 labels for 1 material");
}
