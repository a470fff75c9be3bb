//! `brdfkit db error --model MODEL TABLE... [--plot F.png|F.svg] [--json]`.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_datadriven::metrics::{Errors, errors_by_components};
use brdfkit_render::plot::{Curve, PALETTE, XyPlot};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    model: String,
    /// MERL tables (.binary)
    #[arg(required = true)]
    tables: Vec<String>,
    /// Also draw the ngan error against the number of components, relative to the mean table's
    /// (0 components), one curve a table (.png or .svg)
    #[arg(long)]
    plot: Option<PathBuf>,
    /// JSON instead of the table
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    if let Some(p) = &a.plot {
        crate::common::check_output_as(p, "--plot", &["png", "svg"], &[])?;
    }
    let mut all: Vec<(String, Vec<Errors>)> = Vec::new();
    for t in &a.tables {
        let table = super::read_table(t)?;
        let rho = model.values_of_table(&table, t).map_err(|e| anyhow!("{e}"))?;
        all.push((t.clone(), errors_by_components(&model, &rho).map_err(|e| anyhow!("{e}"))?));
    }
    let mut w = common::stdout();
    if a.json {
        let v: Vec<serde_json::Value> = all
            .iter()
            .map(|(t, e)| serde_json::json!({"table": t, "errors": e.iter().enumerate().map(|(k, e)| serde_json::json!({"components": k, "mapped": e.mapped, "ngan": e.ngan, "log": e.log})).collect::<Vec<_>>()}))
            .collect();
        writeln!(w, "{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        writeln!(w, "table  components  mapped_rms  ngan  log")?;
        for (t, errs) in &all {
            for (k, e) in errs.iter().enumerate() {
                writeln!(w, "{t}  {k}  {:.6e}  {:.6e}  {:.6e}", e.mapped, e.ngan, e.log)?;
            }
        }
    }
    if let Some(p) = &a.plot {
        let curves: Vec<Curve> = all
            .iter()
            .enumerate()
            .map(|(i, (t, e))| Curve {
                label: std::path::Path::new(t)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                color: PALETTE[i % PALETTE.len()],
                points: e
                    .iter()
                    .enumerate()
                    .map(|(k, x)| (k as f64, if e[0].ngan > 0.0 { x.ngan / e[0].ngan } else { 0.0 }))
                    .collect(),
                dashed: false,
            })
            .collect();
        let step = (model.k as f64 / 9.0).ceil().max(1.0) as usize;
        let ticks: Vec<f64> = (0..=model.k).step_by(step).map(|k| k as f64).collect();
        let plot = XyPlot {
            title: "reconstruction error against components",
            x_label: "components",
            y_label: "ngan error / ngan error of the mean table",
            x_range: (0.0, model.k as f64),
            y_range: None,
            x_ticks: &ticks,
            curves: &curves,
        };
        plot.draw(800, 480).save(p).map_err(|e| anyhow!("{e}"))?;
        writeln!(w, "wrote {}", p.display())?;
    }
    common::flush(w)
}
