//! `brdfkit db build SOURCE --out MODEL [--mapping log|nielsen] [--components K] [--embed D]`.

use super::with_progress;
use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_datadriven::embed::EmbedOptions;
use brdfkit_datadriven::source::Source;
use brdfkit_datadriven::{BuildOptions, Mapping, Model};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A folder of MERL .binary tables, or a .jsonl of {"name", "material"} lines
    source: PathBuf,
    /// The model file to write (safetensors)
    #[arg(long)]
    out: PathBuf,
    /// The mapping applied to every bin and channel before the SVD: log or nielsen
    #[arg(long, default_value = "nielsen")]
    mapping: String,
    /// Components kept (at most the number of tables less one)
    #[arg(long, default_value_t = 45, value_parser = crate::args::whole(1, crate::args::UNBOUNDED as usize), allow_negative_numbers = true)]
    components: usize,
    /// Also learn a nonlinear embedding of D dimensions (charting) with its decoder
    #[arg(long, value_name = "D", value_parser = crate::args::whole(1, crate::args::UNBOUNDED as usize), allow_negative_numbers = true)]
    embed: Option<usize>,
    /// Leave these materials out (comma-separated names), e.g. to hold one out for testing
    #[arg(long, value_delimiter = ',')]
    exclude: Vec<String>,
}

pub fn run(a: Args, quiet: bool) -> Result<()> {
    let mapping = Mapping::from_name(&a.mapping)
        .ok_or_else(|| anyhow!("--mapping '{}': must be one of {}", a.mapping, Mapping::NAMES.join(", ")))?;
    crate::common::check_output(&a.out, &[])?;
    let src = Source::open(&a.source, &a.exclude).map_err(|e| anyhow!("{e}"))?;
    let opts = BuildOptions { mapping, components: a.components, embed: a.embed.map(EmbedOptions::new) };
    if let Some(d) = a.embed
        && (d == 0 || d > a.components.min(src.len() - 1) || d + 2 > src.len())
    {
        return Err(anyhow!(
            "--embed {d}: must be in [1, {}] for {} tables and {} components",
            a.components.min(src.len() - 1).min(src.len().saturating_sub(2)),
            src.len(),
            a.components
        ));
    }
    let t0 = std::time::Instant::now();
    let (model, report) = with_progress(quiet, |p| Model::build(&src, &opts, p)).map_err(|e| anyhow!("{e}"))?;
    model.save(&a.out).map_err(|e| anyhow!("{e}"))?;
    let mut w = common::stdout();
    writeln!(w, "wrote {}", a.out.display())?;
    writeln!(w, "materials: {}", model.n())?;
    writeln!(w, "mapping: {}", model.mapping.name())?;
    writeln!(w, "bins used: {} of {}", report.used, brdfkit::measured::merl::BINS)?;
    writeln!(
        w,
        "bins left out: {} never measured, {} invalid in some table",
        model.left_out.never_measured,
        model.left_out.invalid.len()
    )?;
    for (name, count) in &model.left_out.invalid_per_table {
        writeln!(w, "  {name}: {count} invalid bins")?;
    }
    if !model.left_out.invalid.is_empty() {
        let shown: Vec<String> = model.left_out.invalid.iter().take(20).map(|b| b.to_string()).collect();
        writeln!(
            w,
            "invalid bins (index theta_h*16200 + theta_d*180 + phi_d): {}{}",
            shown.join(" "),
            if model.left_out.invalid.len() > 20 { " ... (all in `db info --json`)" } else { "" }
        )?;
    }
    if report.components_kept < report.components_asked {
        writeln!(
            w,
            "components: {} (asked for {}; {} tables give at most {} after centring)",
            report.components_kept,
            report.components_asked,
            model.n(),
            model.rank()
        )?;
    } else {
        writeln!(w, "components: {}", report.components_kept)?;
    }
    let cum = model.cumulative_variance();
    writeln!(w, "explained variance: {:.4} with {} components", cum[model.k - 1], model.k)?;
    if let Some(e) = &model.embedding {
        writeln!(w, "embedding: {} dimensions, charting over {} charts", e.dim, model.n())?;
    }
    writeln!(w, "seconds: {:.2}", t0.elapsed().as_secs_f64())?;
    common::flush(w)
}
