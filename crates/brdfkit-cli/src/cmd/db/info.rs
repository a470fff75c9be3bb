//! `brdfkit db info MODEL [--json]`.

use crate::common;
use anyhow::Result;
use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// The model file
    model: String,
    /// One JSON object instead of text
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<()> {
    let m = super::load_model(&a.model)?;
    let cum = m.cumulative_variance();
    let mut w = common::stdout();
    if a.json {
        let v = serde_json::json!({
            "materials": m.names,
            "mapping": m.mapping.name(),
            "components": m.k,
            "bins_used": m.bins.len(),
            "bins_left_out": {
                "never_measured": m.left_out.never_measured,
                "invalid": m.left_out.invalid,
                "invalid_per_table": m.left_out.invalid_per_table,
            },
            "singular_values": super::json_nums(&m.singular_values),
            "cumulative_explained_variance": super::json_nums(&cum),
            "source": m.source,
            "embedding": m.embedding.as_ref().map(|e| serde_json::to_value(e.meta()).unwrap_or_default()),
        });
        writeln!(w, "{}", serde_json::to_string_pretty(&v)?)?;
        return common::flush(w);
    }
    writeln!(w, "model: {}", a.model)?;
    writeln!(w, "source: {}", m.source)?;
    writeln!(w, "materials: {} ({})", m.n(), m.names.join(", "))?;
    writeln!(w, "mapping: {}", m.mapping.name())?;
    writeln!(w, "bins used: {} ({} values a table)", m.bins.len(), m.columns())?;
    writeln!(
        w,
        "bins left out: {} never measured, {} invalid in some table",
        m.left_out.never_measured,
        m.left_out.invalid.len()
    )?;
    writeln!(w, "components kept: {}", m.k)?;
    match &m.embedding {
        Some(e) => writeln!(w, "embedding: {} dimensions ({})", e.dim, e.meta().method)?,
        None => writeln!(w, "embedding: none")?,
    }
    writeln!(w, "component  singular_value  cumulative_explained_variance")?;
    for (i, (s, c)) in m.singular_values.iter().zip(&cum).enumerate() {
        writeln!(w, "{:>9}  {:>14.6}  {:.6}{}", i + 1, s, c, if i + 1 == m.k { "  <- kept" } else { "" })?;
    }
    common::flush(w)
}
