//! `brdfkit synth --count N --out DIR`: N MERL tables of randomised analytic materials and a
//! manifest of their parameters.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit::measured::synth;
use std::io::Write;
use std::path::Path;

#[derive(clap::Args)]
pub struct Args {
    /// Number of tables, [1, 100000] (35 MB each)
    #[arg(long, value_parser = crate::args::whole(1, 100_000), allow_negative_numbers = true)]
    count: usize,
    /// Output folder (created if needed); tables and manifest.json go there
    #[arg(long)]
    out: String,
    /// Random seed
    #[arg(long, default_value_t = 1, value_parser = crate::args::whole_u64(0, u64::MAX), allow_negative_numbers = true)]
    seed: u64,
    /// No progress bar, no notes on stderr
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    if !a.quiet {
        let bytes = a.count as u64 * brdfkit::measured::merl::FILE_BYTES;
        eprintln!(
            "note: writing {} table{} of {:.1} MB each ({:.2} GB in all) and manifest.json to {}",
            a.count,
            if a.count == 1 { "" } else { "s" },
            brdfkit::measured::merl::FILE_BYTES as f64 / 1e6,
            bytes as f64 / 1e9,
            a.out
        );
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
