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
    /// Output MERL table (.binary; other extensions are refused)
    #[arg(long)]
    out: String,
    /// Memory for sorted runs of samples, in MiB (16 bytes a sample); larger inputs spill
    /// sorted runs to temporary files next to the output
    #[arg(long, default_value_t = 256, value_parser = crate::args::whole(16, 65536), allow_negative_numbers = true)]
    memory_mib: usize,
    /// Keep the bins that receive no sample missing, instead of filling those above the horizon
    /// from the nearest bins with data (see docs/measured.md)
    #[arg(long, conflicts_with = "material")]
    no_fill: bool,
    /// No progress bar and no report
    #[arg(long, short)]
    quiet: bool,
    /// The report as one JSON object on stdout (by default it is `key: value` lines on stderr)
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<()> {
    let out = Path::new(&a.out);
    let mut inputs: Vec<std::path::PathBuf> = a.samples.iter().map(std::path::PathBuf::from).collect();
    inputs.extend(a.material.iter().flat_map(|m| common::material_inputs(m)));
    let input_paths: Vec<&Path> = inputs.iter().map(|p| p.as_path()).collect();
    // Tabulate writes MERL tables only.
    common::check_output_as(out, "--out", &["binary"], &input_paths)?;
    let dir = brdfkit::fileio::folder_of(out);
    // The report: `key: value` lines on stderr (unless --quiet), or one JSON object on stdout.
    let report: serde_json::Value = match (&a.material, &a.samples) {
        (Some(m), None) => {
            let (_, bsdf) = common::material(m)?;
            let pb = common::progress(1, a.quiet, "tabulate");
            let (table, report) = tabulate_fn(&|wo, wi| bsdf.f(wo, wi, TransportMode::Radiance));
            table.write(out).map_err(|e| anyhow!("{e}"))?;
            pb.finish_and_clear();
            serde_json::json!({
                "wrote": a.out,
                "bins": brdfkit::measured::merl::BINS,
                "missing_bins_below_horizon": report.below_horizon_bins,
            })
        }
        (None, Some(s)) => {
            let path = Path::new(s);
            let len = std::fs::metadata(path)
                .map_err(|e| anyhow!("cannot read '{s}': {}", brdfkit::material::io_reason(&e)))?
                .len();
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
            serde_json::json!({
                "wrote": a.out,
                "records": report.records,
                "binned": report.used,
                "skipped_below_horizon": report.below_horizon,
                "empty_bins": report.empty_bins,
                "empty_bins_above_horizon": report.empty_bins_above_horizon,
                "filled_bins": report.filled_bins,
                "missing_bins": report.empty_bins - report.filled_bins,
                "max_samples_per_bin": report.max_per_bin,
                "spilled_runs": report.spilled_runs,
            })
        }
        _ => return Err(anyhow!("give a MATERIAL to tabulate or --samples FILE (one of them)")),
    };
    if a.json {
        let mut w = common::stdout();
        writeln!(w, "{}", serde_json::to_string_pretty(&report)?)?;
        return common::flush(w);
    }
    if !a.quiet {
        let r = &report;
        let mut e = std::io::stderr().lock();
        writeln!(e, "wrote {}", a.out)?;
        if a.material.is_some() {
            writeln!(e, "bins: {}", r["bins"])?;
            writeln!(e, "missing bins (centre below the horizon): {}", r["missing_bins_below_horizon"])?;
        } else {
            writeln!(e, "records: {}", r["records"])?;
            writeln!(e, "binned: {}", r["binned"])?;
            writeln!(e, "skipped (a direction at or below the surface): {}", r["skipped_below_horizon"])?;
            writeln!(
                e,
                "empty bins: {} ({} with both centre directions above the surface)",
                r["empty_bins"], r["empty_bins_above_horizon"]
            )?;
            writeln!(
                e,
                "filled from the nearest bins with data: {} (marked missing: {})",
                r["filled_bins"], r["missing_bins"]
            )?;
            writeln!(e, "most samples in one bin: {}", r["max_samples_per_bin"])?;
            writeln!(e, "sorted runs spilled to disk: {}", r["spilled_runs"])?;
        }
    }
    Ok(())
}
