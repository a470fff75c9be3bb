//! `brdfkit db classify TABLE --model MODEL --traits TRAITS.json`: `TRAIT SCORE LABEL` lines.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_datadriven::traits::TraitSet;
use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// A MERL table (.binary)
    table: String,
    #[arg(long)]
    model: String,
    #[arg(long)]
    traits: String,
}

pub fn load_traits(path: &str, model: &brdfkit_datadriven::Model) -> Result<TraitSet> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow!("cannot read '{path}': {}", brdfkit::material::io_reason(&e)))?;
    TraitSet::parse(&text, path, model).map_err(|e| anyhow!("{e}"))
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    let set = load_traits(&a.traits, &model)?;
    let table = super::read_table(&a.table)?;
    let rho = model.values_of_table(&table, &a.table).map_err(|e| anyhow!("{e}"))?;
    let mut w = common::stdout();
    for (t, s) in set.classify(&model, &rho).map_err(|e| anyhow!("{e}"))? {
        writeln!(w, "{} {:.6} {}", t.name, s, if s >= 0.0 { "yes" } else { "no" })?;
    }
    common::flush(w)
}
