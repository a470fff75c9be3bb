//! `brdfkit synth --count N --out DIR`: N MERL tables of randomised analytic materials and a
//! manifest of their parameters.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit::measured::synth;
use std::io::Write;
use std::path::Path;

#[derive(clap::Args)]
pub struct Args {
    /// Number of tables
    #[arg(long)]
    count: usize,
    /// Output folder (created if needed); tables and manifest.json go there
    #[arg(long)]
    out: String,
    /// Random seed
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// No progress bar
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    if a.count == 0 || a.count > 100_000 {
        return Err(anyhow!("--count must be in [1, 100000], got {}", a.count));
    }
    let pb = common::progress(a.count as u64, a.quiet, "synth");
    let entries = synth::generate(Path::new(&a.out), a.count, a.seed, &mut |k| pb.set_position(k as u64))
        .map_err(|e| anyhow!("{e}"))?;
    pb.finish_and_clear();
    let mut w = common::stdout();
    for e in &entries {
        writeln!(w, "{}  {}  {}", e.file, e.kind, e.material)?;
    }
    writeln!(w, "wrote {} tables and manifest.json to {}", entries.len(), a.out)?;
    common::flush(w)
}
