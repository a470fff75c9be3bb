//! `brdfkit db project TABLE --model MODEL [--components K] [--embedded] [--json]`.

use crate::common;
use anyhow::{Result, anyhow};
use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// A MERL table (.binary)
    table: String,
    #[arg(long)]
    model: String,
    /// Coordinates on the first K components (default: all the model keeps)
    #[arg(long, value_parser = crate::args::whole(1, crate::args::UNBOUNDED as usize), allow_negative_numbers = true)]
    components: Option<usize>,
    /// Print the coordinates in the nonlinear embedding instead (the model needs one)
    #[arg(long)]
    embedded: bool,
    /// One JSON object: {"table", "components", "coordinates": [...]}
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<()> {
    // The model and the table are read at the same time: each is a good part of the command.
    let (model, table) = rayon::join(|| super::load_model(&a.model), || super::read_table(&a.table));
    let model = model?;
    let k = super::components(&model, a.components)?;
    let table = table?;
    let rho = model.values_of_table(&table, &a.table).map_err(|e| anyhow!("{e}"))?;
    let x = model.map(&rho);
    let (coords, what) = if a.embedded {
        let e = model
            .embedding
            .as_ref()
            .ok_or_else(|| anyhow!("'{}' has no embedding (build it with --embed D)", a.model))?;
        let c = model.project_mapped(&x, model.k).map_err(|e| anyhow!("{e}"))?;
        (e.encode(&c[..e.input_dim]), "embedding")
    } else {
        (model.project_mapped(&x, k).map_err(|e| anyhow!("{e}"))?, "components")
    };
    let mut w = common::stdout();
    if a.json {
        let v = serde_json::json!({ "table": a.table, "space": what, "dimensions": coords.len(), "coordinates": super::json_nums(&coords) });
        writeln!(w, "{v}")?;
    } else {
        for (i, c) in coords.iter().enumerate() {
            writeln!(w, "{} {}", i + 1, common::num(*c))?;
        }
    }
    common::flush(w)
}
