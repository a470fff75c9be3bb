//! `brdfkit check [MATERIAL...]`: the validation suite, as a table; exit 1 if anything fails.

use crate::common::{self, EXIT_CHECK_FAILED, Exit};
use anyhow::Result;
use brdfkit::catalog::GALLERY;
use brdfkit::material::MaterialDesc;
use brdfkit::validation::{CheckOptions, Report, Status, check_bsdf};
use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// Materials (.json/.toml files or inline JSON); the built-in gallery when none is given
    materials: Vec<String>,
    /// Fewer samples: a quick look rather than a verdict
    #[arg(long)]
    quick: bool,
    /// Samples per chi-square test (default 1000000, or 200000 with --quick)
    #[arg(long, value_parser = crate::args::whole(1000, 1_000_000_000), allow_negative_numbers = true)]
    samples: Option<usize>,
    /// Print every check's detail, not only failures
    #[arg(long, short)]
    verbose: bool,
    /// No progress bar
    #[arg(long, short)]
    quiet: bool,
    /// One JSON object on stdout instead of the table: every material's checks with their
    /// status and detail (the exit code is the same)
    #[arg(long, conflicts_with = "verbose")]
    json: bool,
    /// Random seed
    #[arg(long, default_value_t = 1, value_parser = crate::args::whole_u64(0, u64::MAX), allow_negative_numbers = true)]
    seed: u64,
}

pub fn run(a: Args) -> Result<()> {
    let mut items = Vec::new();
    if a.materials.is_empty() {
        for (name, json) in GALLERY {
            let bsdf = MaterialDesc::from_json_str(json)
                .and_then(|d| d.build())
                .map_err(|e| anyhow::anyhow!("gallery material {name}: {e}"))?;
            items.push((name.to_string(), bsdf));
        }
    } else {
        for m in &a.materials {
            let (loaded, bsdf) = common::material(m)?;
            let name = if loaded.source == "inline JSON" {
                loaded.desc.type_name().to_string()
            } else {
                loaded.source.clone()
            };
            items.push((name, bsdf));
        }
    }
    let mut opts = if a.quick { CheckOptions::quick() } else { CheckOptions::default() };
    if let Some(n) = a.samples {
        opts.chi2_samples = n;
    }
    opts.seed = a.seed;
    opts.sidak_tests = items.iter().map(|(_, b)| opts.chi2_tests_for(b)).sum::<usize>().max(1);

    let pb = common::progress(items.len() as u64, a.quiet, "check");
    let mut reports: Vec<(String, Report)> = Vec::new();
    for (name, bsdf) in &items {
        pb.set_message(name.clone());
        reports.push((name.clone(), check_bsdf(bsdf, &opts)));
        pb.inc(1);
    }
    pb.finish_and_clear();

    let mut out = common::stdout();
    let failed = reports.iter().filter(|(_, r)| !r.passed()).count();
    if a.json {
        let materials: Vec<serde_json::Value> = reports
            .iter()
            .map(|(name, r)| {
                let checks: Vec<serde_json::Value> = r
                    .results
                    .iter()
                    .map(|c| serde_json::json!({"name": c.name, "status": c.status.label(), "detail": c.detail}))
                    .collect();
                serde_json::json!({"name": name, "passed": r.passed(), "checks": checks})
            })
            .collect();
        let v = serde_json::json!({
            "materials": materials,
            "passed": reports.len() - failed,
            "total": reports.len(),
            "chi2_tests": opts.sidak_tests,
            "significance": opts.significance,
            "chi2_samples": opts.chi2_samples,
        });
        writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
        common::flush(out)?;
        return if failed > 0 { Err(Exit(EXIT_CHECK_FAILED).into()) } else { Ok(()) };
    }
    let checks: Vec<&str> =
        reports.first().map(|(_, r)| r.results.iter().map(|c| c.name).collect()).unwrap_or_default();
    let width = reports.iter().map(|(n, _)| n.len()).max().unwrap_or(8).max(8);
    write!(out, "{:<width$}", "material")?;
    for c in &checks {
        write!(out, "  {:<w$}", c, w = c.len().max(5))?;
    }
    writeln!(out)?;
    for (name, r) in &reports {
        write!(out, "{name:<width$}")?;
        for (c, res) in checks.iter().zip(&r.results) {
            write!(out, "  {:<w$}", res.status.label(), w = c.len().max(5))?;
        }
        writeln!(out)?;
    }
    for (name, r) in &reports {
        for res in &r.results {
            if a.verbose || res.status == Status::Fail {
                writeln!(out, "  {name}: {} {}: {}", res.name, res.status.label(), res.detail)?;
            }
        }
    }
    writeln!(
        out,
        "{} of {} materials passed ({} chi-square tests at family-wise level {} with Sidak correction, {} samples each)",
        reports.len() - failed,
        reports.len(),
        opts.sidak_tests,
        opts.significance,
        opts.chi2_samples
    )?;
    common::flush(out)?;
    if failed > 0 {
        return Err(Exit(EXIT_CHECK_FAILED).into());
    }
    Ok(())
}
