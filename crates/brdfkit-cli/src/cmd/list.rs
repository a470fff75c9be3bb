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
    /// One JSON object instead of text: the models with their parameters and ranges, the
    /// presets, the templates and the named materials (with --templates or --materials, that list
    /// only)
    #[arg(long, conflicts_with = "examples")]
    json: bool,
    /// Accepted by every command; this one writes nothing on stderr but errors
    #[arg(long, short)]
    #[allow(dead_code)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    let mut out = common::stdout();
    if a.json {
        let materials: Vec<serde_json::Value> = brdfkit::catalog::GALLERY
            .iter()
            .map(|(name, json)| {
                serde_json::json!({"name": name, "material": serde_json::from_str::<serde_json::Value>(json).unwrap_or_default()})
            })
            .collect();
        let templates: Vec<serde_json::Value> = brdfkit_fit::template::BUILTIN
            .iter()
            .map(|(name, what, json)| {
                serde_json::json!({"name": name, "description": what, "template": serde_json::from_str::<serde_json::Value>(json).unwrap_or_default()})
            })
            .collect();
        let v = if a.materials {
            serde_json::json!({ "materials": materials })
        } else if a.templates {
            serde_json::json!({ "templates": templates })
        } else {
            let models: Vec<serde_json::Value> = MODELS
                .iter()
                .map(|m| {
                    let params: Vec<serde_json::Value> =
                        m.params.iter().map(param_json).collect();
                    serde_json::json!({"name": m.name, "summary": m.summary, "parameters": params, "example": serde_json::from_str::<serde_json::Value>(m.example).unwrap_or_default()})
                })
                .collect();
            let dielectrics: Vec<serde_json::Value> = IOR_PRESETS
                .iter()
                .map(|p| serde_json::json!({"name": p.name, "eta": p.eta, "description": p.description}))
                .collect();
            let conductors: Vec<serde_json::Value> = METALS
                .iter()
                .map(|m| serde_json::json!({"symbol": m.symbol, "name": m.name, "eta": m.eta, "k": m.k}))
                .collect();
            let single: Vec<serde_json::Value> = SEED_CONDUCTORS
                .iter()
                .map(|p| serde_json::json!({"name": p.name, "description": p.description}))
                .collect();
            serde_json::json!({
                "models": models,
                "dielectric_presets": dielectrics,
                "conductor_presets": conductors,
                "single_wavelength_conductors": single,
                "templates": templates,
                "materials": materials,
            })
        };
        writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
        return common::flush(out);
    }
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

/// A parameter as data: its name, kind, range, default, meaning, and the text `list` prints.
fn param_json(p: &brdfkit::catalog::Param) -> serde_json::Value {
    use brdfkit::catalog::Kind;
    use serde_json::json;
    let mut v = match p.kind {
        Kind::Number { what, min, max, default } => {
            json!({"kind": "number", "what": what, "min": min, "max": max, "default": default})
        }
        Kind::Color { what, min, max, default } => {
            json!({"kind": "rgb", "what": what, "min": min, "max": max, "default": default})
        }
        Kind::Bool { default } => json!({"kind": "bool", "default": default}),
        Kind::Eta => json!({"kind": "eta", "min": 0.001, "max": 100.0}),
        Kind::Choice { options, default } => json!({"kind": "choice", "options": options, "default": default}),
        Kind::Object { types } => json!({"kind": "object", "types": types}),
        Kind::List => json!({"kind": "list"}),
        Kind::File => json!({"kind": "file"}),
    };
    v["name"] = json!(p.name);
    v["doc"] = json!(p.doc);
    v["description"] = json!(p.describe());
    v
}
