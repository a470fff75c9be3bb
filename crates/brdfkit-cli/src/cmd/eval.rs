//! `brdfkit eval MATERIAL --pairs FILE [--pdf]`: f(wo, wi) for each pair, one line each.

use crate::common::{self, num};
use anyhow::{Context, Result, anyhow};
use brdfkit::geometry::try_normalize;
use brdfkit::{TransportMode, Vec3};
use clap::ValueEnum;
use std::io::{BufRead, Write};

#[derive(clap::Args)]
pub struct Args {
    /// Material: a .json/.toml file or inline JSON
    material: String,
    /// File of pairs `wo_x wo_y wo_z wi_x wi_y wi_z` (spaces or commas, # comments); - for stdin
    #[arg(long)]
    pairs: String,
    /// Also print the solid-angle pdf of sampling wi given wo
    #[arg(long)]
    pdf: bool,
    /// Transport mode (only transmission differs)
    #[arg(long, value_enum, default_value_t = Mode::Radiance)]
    mode: Mode,
    /// Accepted by every command; this one writes nothing on stderr but errors
    #[arg(long, short)]
    #[allow(dead_code)]
    quiet: bool,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Mode {
    Radiance,
    Importance,
}

impl From<Mode> for TransportMode {
    fn from(m: Mode) -> TransportMode {
        match m {
            Mode::Radiance => TransportMode::Radiance,
            Mode::Importance => TransportMode::Importance,
        }
    }
}

/// Parse one line of a pairs file; `None` for blank and comment lines.
pub fn parse_pair(line: &str) -> Result<Option<(Vec3, Vec3)>> {
    let content = line.split('#').next().unwrap_or("");
    let fields: Vec<&str> = content.split(|c: char| c == ',' || c.is_whitespace()).filter(|f| !f.is_empty()).collect();
    if fields.is_empty() {
        return Ok(None);
    }
    if fields.len() != 6 {
        return Err(anyhow!("expected 6 numbers (wo_x wo_y wo_z wi_x wi_y wi_z), found {}", fields.len()));
    }
    let mut v = [0.0f64; 6];
    for (i, f) in fields.iter().enumerate() {
        v[i] = f.parse::<f64>().map_err(|_| anyhow!("'{f}' is not a number"))?;
        if !v[i].is_finite() {
            return Err(anyhow!("'{f}' is not a finite number"));
        }
    }
    let wo = try_normalize(Vec3::new(v[0], v[1], v[2])).ok_or_else(|| anyhow!("wo has zero length"))?;
    let wi = try_normalize(Vec3::new(v[3], v[4], v[5])).ok_or_else(|| anyhow!("wi has zero length"))?;
    Ok(Some((wo, wi)))
}

pub fn run(a: Args) -> Result<()> {
    let (_, bsdf) = common::material(&a.material)?;
    let mode: TransportMode = a.mode.into();
    let reader: Box<dyn BufRead> = if a.pairs == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let f = std::fs::File::open(&a.pairs)
            .map_err(|e| anyhow!("cannot read pairs file '{}': {}", a.pairs, brdfkit::material::io_reason(&e)))?;
        Box::new(std::io::BufReader::new(f))
    };
    let name = if a.pairs == "-" { "stdin".to_string() } else { format!("'{}'", a.pairs) };
    // Parse everything first, so that a bad line produces no partial output.
    let mut pairs = Vec::new();
    for (i, line) in reader.lines().enumerate() {
        let line = line.with_context(|| format!("reading pairs {name} line {}", i + 1))?;
        if let Some(p) = parse_pair(&line).with_context(|| format!("pairs {name} line {}", i + 1))? {
            pairs.push(p);
        }
    }
    let mut out = common::stdout();
    for (wo, wi) in pairs {
        let f = bsdf.f(wo, wi, mode);
        if a.pdf {
            writeln!(out, "{} {} {} {}", num(f[0]), num(f[1]), num(f[2]), num(bsdf.pdf(wo, wi)))?;
        } else {
            writeln!(out, "{} {} {}", num(f[0]), num(f[1]), num(f[2]))?;
        }
    }
    common::flush(out)
}
