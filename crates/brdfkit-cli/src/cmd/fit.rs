//! `brdfkit fit DATA --model TEMPLATE`: fit a template to measured data or a material;
//! `brdfkit fit DATA --all-models`: rank every built-in template (DATA may be a folder). The
//! work is in `brdfkit-fit`.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_fit::data::Data;
use brdfkit_fit::metric::Metric;
use brdfkit_fit::rank::{self, Row};
use brdfkit_fit::{FitOptions, Template};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;

#[derive(clap::Args)]
pub struct Args {
    /// Data: a MERL .binary, Cornell .brdf or angle .csv file, a material description (.json,
    /// .toml or inline JSON), or with --all-models a folder of such files
    data: String,
    /// Template: a built-in name (see `brdfkit list --templates`), or a description (.json or
    /// inline JSON) with the numbers to fit written "?" or {"fit":[lo,hi]}
    #[arg(long, required_unless_present = "all_models", conflicts_with = "all_models")]
    model: Option<String>,
    /// Fit every built-in template and print a table sorted by error
    #[arg(long)]
    all_models: bool,
    /// Error metric: ngan, log, relative or cube-root
    #[arg(long, default_value = "ngan")]
    metric: String,
    /// Random starts, besides the deterministic spread
    #[arg(long, default_value_t = 2, value_parser = crate::args::whole(0, 1000), allow_negative_numbers = true)]
    starts: usize,
    /// Seed of the random starts
    #[arg(long, default_value_t = 0, value_parser = crate::args::whole_u64(0, u64::MAX), allow_negative_numbers = true)]
    seed: u64,
    /// Samples the refinement uses (a systematic subsample; 0 = every valid sample); the error
    /// is always measured on every valid sample
    #[arg(long, default_value_t = 32768, value_parser = max_samples, allow_negative_numbers = true)]
    max_samples: usize,
    /// Write the fitted material here instead of stdout
    #[arg(long, conflicts_with = "all_models")]
    out: Option<PathBuf>,
    /// Write a report picture (PNG): renders, slices and lobes of the data and the fit
    #[arg(long, conflicts_with = "all_models")]
    report: Option<PathBuf>,
    /// Print one JSON object: material, metric, errors, evaluations, seconds
    #[arg(long, conflicts_with = "all_models")]
    json: bool,
    /// With --all-models: the table as CSV
    #[arg(long)]
    csv: bool,
    /// No progress bar
    #[arg(long, short)]
    quiet: bool,
}

/// `--max-samples`: 0 (every valid sample) or at least 64.
fn max_samples(s: &str) -> Result<usize, String> {
    match crate::args::parse_whole(s, 0, crate::args::UNBOUNDED) {
        Ok(v) if v == 0 || v >= 64 => Ok(v as usize),
        _ => Err("must be 0 (every valid sample) or a whole number of at least 64".to_string()),
    }
}

fn check_out(a: &Args, p: &Path, ext: &str, what: &str) -> Result<()> {
    let mut inputs = vec![std::path::PathBuf::from(&a.data)];
    inputs.extend(a.model.as_ref().map(std::path::PathBuf::from));
    inputs.extend(common::material_inputs(&a.data));
    let inputs: Vec<&Path> = inputs.iter().map(|p| p.as_path()).collect();
    common::check_output_as(p, what, &[ext], &inputs).map(|_| ())
}

pub fn run(a: Args) -> Result<()> {
    let metric = Metric::from_name(&a.metric)
        .ok_or_else(|| anyhow!("--metric must be one of {}, got '{}'", Metric::NAMES.join(", "), a.metric))?;
    if a.csv && !a.all_models {
        return Err(anyhow!("--csv is the table format of --all-models (a single fit prints JSON with --json)"));
    }
    let opts =
        FitOptions { metric, random_starts: a.starts, seed: a.seed, fit_samples: a.max_samples, ..Default::default() };
    if let Some(p) = &a.out {
        check_out(&a, p, "json", "--out")?;
    }
    if let Some(p) = &a.report {
        check_out(&a, p, "png", "--report")?;
    }
    if a.all_models {
        return all_models(&a, &opts);
    }
    let template = Template::load(a.model.as_deref().unwrap_or_default()).map_err(|e| anyhow!("{e}"))?;
    if Path::new(&a.data).is_dir() {
        return Err(anyhow!("'{}' is a folder: fit a folder with --all-models", a.data));
    }
    let spinner = common::progress(1, a.quiet, "fit");
    spinner.set_message(format!("loading {}", a.data));
    let data = Data::load(&a.data).map_err(|e| anyhow!("{e}"))?;
    spinner.set_message(format!("fitting {}", template.name));
    let result = brdfkit_fit::fit(&data, &template, &opts).map_err(|e| anyhow!("{e}"))?;
    spinner.finish_and_clear();
    let material = serde_json::to_string_pretty(&result.material)? + "\n";
    if let Some(p) = &a.out {
        brdfkit_render::image::write_atomic(p, material.as_bytes()).map_err(|e| anyhow!("{e}"))?;
    }
    if let Some(p) = &a.report {
        super::render::with_progress(brdfkit_fit::report::tile_count(), a.quiet, "report", |done: &AtomicUsize| {
            brdfkit_fit::report::write_report(&data, &result, p, Some(done)).map_err(|e| anyhow!("{e}"))
        })?;
    }
    let mut w = common::stdout();
    if a.json {
        writeln!(w, "{}", result.to_json())?;
    } else {
        if a.out.is_none() {
            w.write_all(material.as_bytes())?;
        }
        writeln!(
            w,
            "samples: {} valid of {}, {}; fitted on {} ({} starts, {} evaluations, {:.2} s)",
            result.samples,
            result.considered,
            result.skipped.describe(),
            result.fit_samples,
            result.starts,
            result.evaluations,
            result.seconds
        )?;
        writeln!(w, "error: {:e}", result.error)?;
    }
    common::flush(w)
}

fn all_models(a: &Args, opts: &FitOptions) -> Result<()> {
    let path = Path::new(&a.data);
    let folder = path.is_dir();
    let files = if folder { rank::data_files(path).map_err(|e| anyhow!("{e}"))?.len() } else { 1 };
    let pb = common::progress((files * brdfkit_fit::template::BUILTIN.len()) as u64, a.quiet, "fit");
    let rows: Vec<Row> = rank::rank_path(path, opts, &|message, done| {
        pb.set_message(message.to_string());
        pb.inc(done);
    })
    .map_err(|e| anyhow!("{e}"))?;
    pb.finish_and_clear();
    let mut w = common::stdout();
    if a.csv {
        w.write_all(rank::csv(&rows, opts.metric.name()).as_bytes())?;
    } else {
        w.write_all(rank::table(&rows, opts.metric.name(), folder).as_bytes())?;
    }
    common::flush(w)
}
