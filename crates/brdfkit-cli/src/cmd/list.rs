//! `brdfkit list`: models, their parameters and ranges, and the presets.

use crate::common;
use anyhow::Result;
use brdfkit::catalog::MODELS;
use brdfkit::fresnel::{IOR_PRESETS, SEED_CONDUCTORS, metals_rgb::METALS};
use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// Also print an example description of each model
    #[arg(long)]
    examples: bool,
    /// Print the built-in templates of `brdfkit fit` instead
    #[arg(long, conflicts_with = "examples")]
    templates: bool,
    /// Print the built-in named materials (accepted wherever a MATERIAL is) instead: one line
    /// each, the name then its description
    #[arg(long, conflicts_with_all = ["examples", "templates"])]
    materials: bool,
}

pub fn run(a: Args) -> Result<()> {
    let mut out = common::stdout();
    if a.materials {
        for (name, json) in brdfkit::catalog::GALLERY {
            writeln!(out, "{name} {json}")?;
        }
        return common::flush(out);
    }
    if a.templates {
        writeln!(
            out,
            "Templates of `brdfkit fit --model NAME` (\"?\": fitted over the field's range; {{\"fit\":[lo,hi]}}: within bounds):"
        )?;
        for (name, what, json) in brdfkit_fit::template::BUILTIN {
            writeln!(out, "  {name:<18} {what}")?;
            writeln!(out, "      {json}")?;
        }
        return common::flush(out);
    }
    writeln!(out, "Models (the \"type\" of a material description):")?;
    for m in MODELS {
        writeln!(out, "  {:<22} {}", m.name, m.summary)?;
        for p in m.params {
            writeln!(out, "      {:<18} {}", p.name, p.describe())?;
        }
        if a.examples {
            writeln!(out, "      example: {}", m.example)?;
        }
    }
    writeln!(out, "\nDielectric presets (\"eta\": NAME):")?;
    for p in IOR_PRESETS {
        writeln!(out, "  {:<22} {:<8} {}", p.name, p.eta, p.description)?;
    }
    writeln!(out, "\nConductor presets ({{\"type\":\"conductor\",\"material\":NAME}}), RGB from measured spectra:")?;
    for m in METALS {
        writeln!(
            out,
            "  {:<4} {:<12} eta ({:.3}, {:.3}, {:.3})  k ({:.3}, {:.3}, {:.3})",
            m.symbol, m.name, m.eta[0], m.eta[1], m.eta[2], m.k[0], m.k[1], m.k[2]
        )?;
    }
    writeln!(out, "\nSingle-wavelength conductor presets:")?;
    for p in SEED_CONDUCTORS {
        writeln!(out, "  {:<17} {}", p.name, p.description)?;
    }
    common::flush(out)
}
