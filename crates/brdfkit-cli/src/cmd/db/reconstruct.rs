//! `brdfkit db reconstruct (TABLE | --coords FILE.json | --samples FILE.csv) --model MODEL
//! [--components K] [--embedded] --out T.binary`.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_datadriven::sparse;
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A MERL table to project and reconstruct
    table: Option<String>,
    #[arg(long)]
    model: String,
    /// Coordinates: a JSON array of numbers, or an object with "coordinates" (as `db project
    /// --json` prints)
    #[arg(long, conflicts_with_all = ["table", "samples"])]
    coords: Option<String>,
    /// Scattered measurements, lines `wi_x wi_y wi_z wo_x wo_y wo_z r g b`: the whole table is
    /// fitted by regularised least squares on the basis
    #[arg(long, conflicts_with = "table")]
    samples: Option<String>,
    /// Components used (default: all the model keeps)
    #[arg(long, value_parser = crate::args::whole(1, crate::args::UNBOUNDED as usize), allow_negative_numbers = true)]
    components: Option<usize>,
    /// With --coords: the coordinates are in the nonlinear embedding
    #[arg(long)]
    embedded: bool,
    /// Regularisation of --samples: the variance of a measurement's misfit in mapped units
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    lambda: f64,
    /// The reconstructed table (.binary)
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    // The model and the table are read at the same time: each is a good part of the command.
    let (model, table) =
        rayon::join(|| super::load_model(&a.model), || a.table.as_deref().map(super::read_table).transpose());
    let model = model?;
    let k = super::components(&model, a.components)?;
    let mut inputs = vec![std::path::Path::new(&a.model)];
    inputs.extend([&a.table, &a.coords, &a.samples].into_iter().flatten().map(std::path::Path::new));
    crate::common::check_output(&a.out, &inputs)?;
    let mut w = common::stdout();
    let coords: Vec<f64> = match (&a.table, &a.coords, &a.samples) {
        (Some(t), None, None) => {
            let table = table?.expect("a table was read");
            let rho = model.values_of_table(&table, t).map_err(|e| anyhow!("{e}"))?;
            let x = model.map(&rho);
            if a.embedded {
                let e = model
                    .embedding
                    .as_ref()
                    .ok_or_else(|| anyhow!("'{}' has no embedding (build it with --embed D)", a.model))?;
                let full = model.project_mapped(&x, model.k).map_err(|e| anyhow!("{e}"))?;
                e.decode(&e.encode(&full[..e.input_dim]))
            } else {
                model.project_mapped(&x, k).map_err(|e| anyhow!("{e}"))?
            }
        }
        (None, Some(f), None) => {
            let text = std::fs::read_to_string(f)
                .map_err(|e| anyhow!("cannot read '{f}': {}", brdfkit::material::io_reason(&e)))?;
            let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| anyhow!("'{f}': invalid JSON: {e}"))?;
            let arr = v
                .get("coordinates")
                .unwrap_or(&v)
                .as_array()
                .ok_or_else(|| anyhow!("'{f}': expected an array of numbers or {{\"coordinates\": [...]}}"))?;
            let c: Vec<f64> = arr
                .iter()
                .map(|x| x.as_f64().filter(|v| v.is_finite()))
                .collect::<Option<_>>()
                .ok_or_else(|| anyhow!("'{f}': the coordinates must be finite numbers"))?;
            if a.embedded {
                let e = model
                    .embedding
                    .as_ref()
                    .ok_or_else(|| anyhow!("'{}' has no embedding (build it with --embed D)", a.model))?;
                if c.len() != e.dim {
                    return Err(anyhow!("'{f}': {} coordinates, the embedding has {}", c.len(), e.dim));
                }
                e.decode(&c)
            } else {
                if c.is_empty() || c.len() > model.k {
                    return Err(anyhow!("'{f}': {} coordinates, the model has 1 to {}", c.len(), model.k));
                }
                c[..c.len().min(k)].to_vec()
            }
        }
        (None, None, Some(s)) => {
            if !(a.lambda > 0.0 && a.lambda.is_finite()) {
                return Err(anyhow!("--lambda must be a positive number, got {}", a.lambda));
            }
            let text = std::fs::read_to_string(s)
                .map_err(|e| anyhow!("cannot read '{s}': {}", brdfkit::material::io_reason(&e)))?;
            let samples = sparse::parse_samples(&text, s).map_err(|e| anyhow!("{e}"))?;
            let fit = sparse::fit_samples(&model, &samples, k, a.lambda).map_err(|e| anyhow!("{e}"))?;
            writeln!(w, "samples used: {} (skipped {})", fit.used, fit.skipped)?;
            writeln!(w, "condition number: {:.3e}", fit.condition)?;
            fit.coords
        }
        _ => return Err(anyhow!("give one of TABLE, --coords FILE or --samples FILE")),
    };
    let rho = model.decode(&coords).map_err(|e| anyhow!("{e}"))?;
    let table = model.to_table(&rho);
    // The model is unmapped (25 ms for 620 MB) while the table is written.
    let (written, ()) = rayon::join(|| table.write(&a.out), move || drop(model));
    written.map_err(|e| anyhow!("{e}"))?;
    writeln!(w, "wrote {} ({} components)", a.out.display(), coords.len())?;
    common::flush(w)
}
