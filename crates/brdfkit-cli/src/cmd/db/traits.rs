//! `brdfkit db traits LABELS.csv --model MODEL --out TRAITS.json [--components K] [--c C]`.

use super::with_progress;
use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_datadriven::traits::{Labels, TraitSet};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Header material,trait1,...; one row a material with yes, no or unclear
    labels: String,
    #[arg(long)]
    model: String,
    /// The trained traits (JSON)
    #[arg(long)]
    out: PathBuf,
    /// The SVMs' features: the first K coordinates
    #[arg(long, default_value_t = 5, value_parser = crate::args::whole(1, crate::args::UNBOUNDED as usize), allow_negative_numbers = true)]
    components: usize,
    /// The SVMs' C (soft margin)
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    c: f64,
    /// Accept trait names other than the 16 of Matusik et al. 2003
    #[arg(long)]
    custom_traits: bool,
}

pub fn run(a: Args, quiet: bool) -> Result<()> {
    let model = super::load_model(&a.model)?;
    crate::common::check_output(&a.out, &[])?;
    if a.components == 0 || a.components > model.rank() {
        return Err(anyhow!("--components must be in [1, {}], got {}", model.rank(), a.components));
    }
    let text = std::fs::read_to_string(&a.labels)
        .map_err(|e| anyhow!("cannot read '{}': {}", a.labels, brdfkit::material::io_reason(&e)))?;
    let labels = Labels::parse(&text, &a.labels, &model, a.custom_traits).map_err(|e| anyhow!("{e}"))?;
    let set =
        with_progress(quiet, |p| TraitSet::train(&model, &labels, a.components, a.c, p)).map_err(|e| anyhow!("{e}"))?;
    let json = serde_json::to_string_pretty(&set)?;
    brdfkit_render::image::write_atomic(&a.out, json.as_bytes()).map_err(|e| anyhow!("{e}"))?;
    let mut w = common::stdout();
    writeln!(w, "trait  yes  no  loo_accuracy")?;
    for t in &set.traits {
        match t.loo_accuracy {
            Some(acc) => writeln!(w, "{}  {}  {}  {:.3}", t.name, t.yes, t.no, acc)?,
            None => {
                writeln!(w, "{}  {}  {}  untrained: {}", t.name, t.yes, t.no, t.untrained.as_deref().unwrap_or(""))?
            }
        }
    }
    writeln!(w, "wrote {}", a.out.display())?;
    common::flush(w)
}
