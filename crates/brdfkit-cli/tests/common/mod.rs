//! What every command-line test needs: run the binary, read a success, check a failure.
#![allow(dead_code)] // each test binary uses its own part

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The binary under test with `args`.
pub fn brdfkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brdfkit")).args(args).output().expect("brdfkit runs")
}

/// The binary with `args` and `stdin` written to its standard input (closed at once if `None`).
pub fn brdfkit_stdin(args: &[&str], stdin: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_brdfkit"));
    c.args(args).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped());
    let mut child = c.spawn().expect("brdfkit runs");
    if let Some(s) = stdin {
        child.stdin.take().unwrap().write_all(s.as_bytes()).unwrap();
    } else {
        drop(child.stdin.take());
    }
    child.wait_with_output().unwrap()
}

/// The binary started with `args` and every stream piped, for a test that feeds and reads it
/// while it runs.
pub fn spawn_piped(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("brdfkit runs")
}

/// The standard output of a run that must succeed.
pub fn ok(o: &Output) -> String {
    assert!(o.status.success(), "failed: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A refused run: exit status 2, exactly one line on stderr, `error: ...` containing `needle`, no
/// panic or backtrace, nothing on stdout.
pub fn one_line_error(o: &Output, needle: &str) {
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line: {e:?}");
    assert!(e.starts_with("error: ") && e.contains(needle), "expected '{needle}' in: {e}");
    assert!(!e.contains("panicked") && !e.contains("backtrace"), "{e}");
    assert!(o.stdout.is_empty(), "no partial output: {}", String::from_utf8_lossy(&o.stdout));
}

/// A fresh, empty folder for one test of this binary, `brdfkit-CRATE-TAG-PID` in the system's
/// temporary folder. The first call of a run removes the folders of earlier runs whose process
/// is gone (`sweep_stale`): a test that fails, or one whose folder another test of the run still
/// reads, leaves its folder, and those must not pile up.
pub fn temp_dir(tag: &str) -> PathBuf {
    static SWEEP: std::sync::Once = std::sync::Once::new();
    SWEEP.call_once(|| sweep_stale(&format!("brdfkit-{}-", env!("CARGO_CRATE_NAME"))));
    let d = std::env::temp_dir().join(format!("brdfkit-{}-{tag}-{}", env!("CARGO_CRATE_NAME"), std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Remove the folders `PREFIX...-PID` of the system's temporary folder whose process has exited
/// (no `/proc/PID`); where there is no `/proc`, nothing.
pub fn sweep_stale(prefix: &str) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else { return };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix(prefix) else { continue };
        let Some(pid) = rest.rsplit('-').next().and_then(|p| p.parse::<u32>().ok()) else { continue };
        if pid != std::process::id() && !Path::new("/proc").join(pid.to_string()).exists() {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

/// A file of the measured data beside the repository (../shared/data); a test that needs it fails
/// when it is missing.
pub fn shared(rel: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data").join(rel);
    assert!(p.exists(), "missing shared data {}", p.display());
    p
}

/// The peak resident memory of a running process, in bytes; None where there is no
/// `/proc/PID/status` (not Linux).
pub fn peak_rss(pid: u32) -> Option<u64> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = text.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kb| kb * 1024)
}

/// A path as the argument it is.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
