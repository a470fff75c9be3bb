//! What every subcommand shares: loading materials, one-line errors, output that survives a
//! closed pipe, progress bars.

use anyhow::{Result, anyhow};
use brdfkit::material::{LoadedMaterial, load_material};
use brdfkit::{Bsdf, Vec3};
use std::io::Write;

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

pub fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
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
    if v == 0.0 {
        return "0".to_string();
    }
    format!("{v:.9e}")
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
