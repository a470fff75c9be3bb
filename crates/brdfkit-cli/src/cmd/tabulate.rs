//! `brdfkit tabulate MATERIAL --out T.binary`: a MERL table of any material (value at each bin's
//! centre); `brdfkit tabulate --samples FILE --out T.binary`: a MERL table from raw measurements
//! (binned, robust average per bin).

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit::TransportMode;
use brdfkit::measured::tabulate::{TabulateOptions, tabulate_file, tabulate_fn};
use std::io::Write;
use std::path::Path;

#[derive(clap::Args)]
pub struct Args {
    /// Material to tabulate: a .json/.toml file or inline JSON (omit with --samples)
    material: Option<String>,
    /// Raw samples to tabulate: CSV rows wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b or the binary
    /// record format (see docs/measured.md)
    #[arg(long, conflicts_with = "material")]
    samples: Option<String>,
    /// Output MERL table (.binary)
    #[arg(long)]
    out: String,
    /// Memory for sorted runs of samples, in MiB (16 bytes a sample); larger inputs spill
    /// sorted runs to temporary files next to the output
    #[arg(long, default_value_t = 256)]
    memory_mib: usize,
    /// Keep the bins that receive no sample missing, instead of filling those above the horizon
    /// from the nearest bins with data (see docs/measured.md)
    #[arg(long, conflicts_with = "material")]
    no_fill: bool,
    /// No progress bar
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    let out = Path::new(&a.out);
    let dir = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(anyhow!("cannot write '{}': the folder '{}' does not exist", a.out, dir.display()));
    }
    let mut w = common::stdout();
    match (&a.material, &a.samples) {
        (Some(m), None) => {
            let (_, bsdf) = common::material(m)?;
            let pb = common::progress(1, a.quiet, "tabulate");
            let (table, report) = tabulate_fn(&|wo, wi| bsdf.f(wo, wi, TransportMode::Radiance));
            table.write(out).map_err(|e| anyhow!("{e}"))?;
            pb.finish_and_clear();
            writeln!(w, "wrote {} ({} bins)", a.out, brdfkit::measured::merl::BINS)?;
            writeln!(w, "missing bins (centre below the horizon): {}", report.below_horizon_bins)?;
        }
        (None, Some(s)) => {
            let path = Path::new(s);
            let len = std::fs::metadata(path)
                .map_err(|e| anyhow!("cannot read '{s}': {}", brdfkit::material::io_reason(&e)))?
                .len();
            if !(16..=1 << 16).contains(&a.memory_mib) {
                return Err(anyhow!("--memory-mib must be in [16, 65536], got {}", a.memory_mib));
            }
            let opts = TabulateOptions {
                run_records: (a.memory_mib << 20) / 16,
                spill_dir: dir.to_path_buf(),
                fill: !a.no_fill,
            };
            let pb = common::progress(len, a.quiet, "tabulate");
            let (table, report) =
                tabulate_file(path, opts, &mut |done| pb.set_position(done)).map_err(|e| anyhow!("{e}"))?;
            pb.set_message("writing");
            table.write(out).map_err(|e| anyhow!("{e}"))?;
            pb.finish_and_clear();
            writeln!(w, "wrote {}", a.out)?;
            writeln!(w, "records: {}", report.records)?;
            writeln!(w, "binned: {}", report.used)?;
            writeln!(w, "skipped (a direction at or below the surface): {}", report.below_horizon)?;
            writeln!(
                w,
                "empty bins: {} ({} with both centre directions above the surface)",
                report.empty_bins, report.empty_bins_above_horizon
            )?;
            writeln!(
                w,
                "filled from the nearest bins with data: {} (marked missing: {})",
                report.filled_bins,
                report.empty_bins - report.filled_bins
            )?;
            writeln!(w, "most samples in one bin: {}", report.max_per_bin)?;
            writeln!(w, "sorted runs spilled to disk: {}", report.spilled_runs)?;
        }
        _ => return Err(anyhow!("give a MATERIAL to tabulate or --samples FILE (one of them)")),
    }
    common::flush(w)
}
