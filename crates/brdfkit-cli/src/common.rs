//! What every subcommand shares: loading materials, one-line errors, output that survives a
//! closed pipe, progress bars.

use anyhow::{Result, anyhow};
use brdfkit::material::{LoadedMaterial, load_material};
use brdfkit::{Bsdf, Vec3};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Exit code for failed checks (the command ran, the material did not pass).
pub const EXIT_CHECK_FAILED: i32 = 1;
/// Exit code for bad input or usage.
pub const EXIT_ERROR: i32 = 2;

/// An error that has already been reported, carrying the exit code.
#[derive(Debug)]
pub struct Exit(pub i32);

impl std::fmt::Display for Exit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "exit {}", self.0)
    }
}
impl std::error::Error for Exit {}

pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let msg = if let Some(s) = info.payload().downcast_ref::<&str>() {
            s.to_string()
        } else if let Some(s) = info.payload().downcast_ref::<String>() {
            s.clone()
        } else {
            "unknown panic".to_string()
        };
        let loc = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        eprintln!("error: internal error: {}{loc}", one_line(&msg));
        std::process::exit(70);
    }));
}

pub use brdfkit::text::one_line;

/// On SIGINT or SIGTERM, remove every temporary file and folder of the process
/// (`brdfkit::fileio::remove_temporaries`) and end as the signal would (exit status 130 or 143 in
/// a shell). Temporaries that need no name (spill runs) cannot be left behind at all, even by
/// SIGKILL.
#[cfg(unix)]
pub fn install_signal_handlers() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            brdfkit::fileio::remove_temporaries();
            let _ = signal_hook::low_level::emulate_default_handler(sig);
            std::process::exit(128 + sig);
        }
    });
}

#[cfg(not(unix))]
pub fn install_signal_handlers() {}

/// Before any work: `out` can be written (not a folder, its folder exists and takes a new file)
/// and is not the same file as one of `inputs` (through links too).
pub fn check_output(out: &Path, inputs: &[&Path]) -> Result<()> {
    brdfkit::fileio::check_output(out, inputs).map_err(|e| anyhow!("{e}"))
}

/// [`check_output`] for an output whose format is its extension: `out` must end in one of
/// `exts` (any case), else "WHAT 'OUT' must end in .A or .B". Returns the extension, lowercase.
pub fn check_output_as(out: &Path, what: &str, exts: &[&str], inputs: &[&Path]) -> Result<String> {
    let ext = out.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).unwrap_or_default();
    if !exts.contains(&ext.as_str()) {
        let list: Vec<String> = exts.iter().map(|e| format!(".{e}")).collect();
        return Err(anyhow!("{what} '{}' must end in {}", out.display(), list.join(" or ")));
    }
    check_output(out, inputs)?;
    Ok(ext)
}

/// The files a material description reads (its own file, measured data, spectra): the inputs an
/// output must not overwrite.
pub fn material_inputs(arg: &str) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let p = Path::new(arg);
    if !arg.trim_start().starts_with('{') && p.is_file() {
        files.push(p.to_path_buf());
    }
    if let Ok(m) = load_material(arg) {
        collect_files(&m.desc.to_value(), m.base.as_deref(), &mut files);
    }
    files
}

fn collect_files(v: &serde_json::Value, base: Option<&Path>, out: &mut Vec<PathBuf>) {
    match v {
        serde_json::Value::String(s) => {
            let p = brdfkit::material::resolve_path(s, base);
            if p.is_file() {
                out.push(p);
            }
        }
        serde_json::Value::Array(a) => a.iter().for_each(|v| collect_files(v, base, out)),
        serde_json::Value::Object(m) => m.values().for_each(|v| collect_files(v, base, out)),
        _ => {}
    }
}

/// Report a usage error from clap as one line.
pub fn fail_usage(rendered: &str) -> ! {
    let first = rendered.lines().find(|l| !l.trim().is_empty()).unwrap_or("invalid arguments");
    let first = first.trim().trim_start_matches("error:").trim();
    eprintln!("error: {first} (see brdfkit --help)");
    std::process::exit(EXIT_ERROR);
}

/// Print the outcome of a subcommand and exit with the right code.
pub fn finish(result: Result<()>) -> ! {
    match result {
        Ok(()) => std::process::exit(0),
        Err(e) => {
            if let Some(Exit(code)) = e.downcast_ref::<Exit>() {
                std::process::exit(*code);
            }
            if let Some(io) = e.downcast_ref::<std::io::Error>()
                && io.kind() == std::io::ErrorKind::BrokenPipe
            {
                std::process::exit(0);
            }
            let chain: Vec<String> = e.chain().map(|c| one_line(&c.to_string())).collect();
            eprintln!("error: {}", chain.join(": "));
            std::process::exit(EXIT_ERROR);
        }
    }
}

/// Load and build a material from a path or inline JSON.
pub fn material(arg: &str) -> Result<(LoadedMaterial, Bsdf)> {
    let m = load_material(arg).map_err(|e| anyhow!("{e}"))?;
    let b = m.build().map_err(|e| anyhow!("{e}"))?;
    Ok((m, b))
}

/// Parse "x,y,z" into a direction.
pub fn parse_vec3(s: &str, what: &str) -> Result<Vec3> {
    let parts: Vec<&str> = s.split(|c: char| c == ',' || c.is_whitespace()).filter(|p| !p.is_empty()).collect();
    if parts.len() != 3 {
        return Err(anyhow!("{what} must be three numbers x,y,z, got '{s}'"));
    }
    let mut v = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = p.parse::<f64>().map_err(|_| anyhow!("{what}: '{p}' is not a number"))?;
        if !v[i].is_finite() {
            return Err(anyhow!("{what}: '{p}' is not a finite number"));
        }
    }
    let d = Vec3::from_array(v);
    brdfkit::geometry::try_normalize(d).ok_or_else(|| anyhow!("{what} has zero length and cannot be normalised"))
}

/// Buffered stdout.
pub fn stdout() -> std::io::BufWriter<std::io::StdoutLock<'static>> {
    std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock())
}

/// Format a value with 10 significant digits.
pub fn num(v: f64) -> String {
    Num(v).to_string()
}

/// [`num`] without an allocation: `write!(w, "{}", Num(v))`.
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0 == 0.0 { f.write_str("0") } else { write!(f, "{:.9e}", self.0) }
    }
}

pub fn flush(mut w: impl Write) -> Result<()> {
    w.flush()?;
    Ok(())
}

/// A progress bar on stderr, hidden when quiet or when stderr is not a terminal.
pub fn progress(len: u64, quiet: bool, what: &str) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg} ({eta} left)")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_prefix(what.to_string());
    pb
}
