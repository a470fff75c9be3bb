//! A synthetic MERL-format database: tables tabulated from randomised analytic materials, with a
//! manifest of the generating parameters (a stand-in for the MERL database in tests and for
//! data-driven models).
//!
//! Kinds (isotropic): `diffuse` (Lambert or Oren-Nayar), `plastic` (Ashikhmin-Shirley's coupled
//! diffuse base under a GGX or Beckmann dielectric coat, whose diffuse part loses what the coat
//! reflects, so that no albedo exceeds 1), `metal` (a rough conductor preset), `glossy` (a smooth coloured
//! conductor or coat with a small roughness).

use super::MeasuredError;
use super::merl::MerlTable;
use super::tabulate::tabulate_fn;
use crate::material::MaterialDesc;
use crate::sampling::Sampler;
use serde_json::{Value, json};
use std::path::Path;

/// The kinds of material generated, in rotation.
pub const KINDS: &[&str] = &["diffuse", "plastic", "metal", "glossy"];

const METALS: &[&str] = &["Ag", "Al", "Au", "Cu", "Cr", "Ni", "Rh", "W"];

fn colour(s: &mut Sampler, lo: f64, hi: f64) -> Value {
    let mut c = || (lo + (hi - lo) * s.next_1d() * 1000.0).round() / 1000.0;
    json!([c(), c(), c()])
}

fn round(x: f64) -> f64 {
    (x * 10_000.0).round() / 10_000.0
}

/// A random material description of the given kind.
pub fn random_material(kind: &str, s: &mut Sampler) -> Value {
    let dist = |s: &mut Sampler, lo: f64, hi: f64| {
        let a = round(lo * (hi / lo).powf(s.next_1d()));
        let t = if s.next_1d() < 0.5 { "ggx" } else { "beckmann" };
        json!({"type": t, "alpha": a})
    };
    match kind {
        "diffuse" => {
            if s.next_1d() < 0.5 {
                json!({"type": "lambertian", "reflectance": colour(s, 0.03, 0.9)})
            } else {
                json!({"type": "oren-nayar", "reflectance": colour(s, 0.03, 0.9), "sigma": round(40.0 * s.next_1d())})
            }
        }
        "plastic" => {
            // The coat's normal-incidence reflectance from its index: ((eta - 1) / (eta + 1))^2.
            let eta = 1.3 + 0.4 * s.next_1d();
            let r0 = round(((eta - 1.0) / (eta + 1.0)).powi(2));
            let diffuse = colour(s, 0.02, 0.8);
            json!({"type": "fresnel-blend", "diffuse": diffuse, "specular": r0, "distribution": dist(s, 0.02, 0.5)})
        }
        "metal" => {
            let m = METALS[(s.next_u64() % METALS.len() as u64) as usize];
            json!({"type": "microfacet", "distribution": dist(s, 0.05, 0.6),
                "fresnel": {"type": "conductor", "material": m}})
        }
        _ => {
            if s.next_1d() < 0.5 {
                json!({"type": "microfacet", "distribution": dist(s, 0.01, 0.08),
                    "fresnel": {"type": "conductor", "reflectance": colour(s, 0.3, 0.95)}})
            } else {
                json!({"type": "fresnel-blend", "diffuse": colour(s, 0.02, 0.6), "specular": round(0.02 + 0.06 * s.next_1d()),
                    "distribution": dist(s, 0.01, 0.1)})
            }
        }
    }
}

/// One generated table.
#[derive(Clone, Debug)]
pub struct SynthEntry {
    pub file: String,
    pub kind: &'static str,
    pub material: Value,
    pub missing_bins: usize,
}

/// Generate `count` tables into `dir` (created if needed) with `manifest.json`; `progress` is
/// called after each table.
pub fn generate(
    dir: &Path,
    count: usize,
    seed: u64,
    progress: &mut dyn FnMut(usize),
) -> Result<Vec<SynthEntry>, MeasuredError> {
    std::fs::create_dir_all(dir).map_err(|e| MeasuredError::io(dir, "cannot create the folder", &e))?;
    let mut s = Sampler::new(seed, 0x5917);
    let mut entries = Vec::with_capacity(count);
    for i in 0..count {
        let kind = KINDS[i % KINDS.len()];
        let material = random_material(kind, &mut s);
        let desc = MaterialDesc::from_value(material.clone())
            .and_then(|d| d.build())
            .map_err(|e| MeasuredError::new(dir.display().to_string(), format!("generated material {i}: {e}")))?;
        let (table, report): (MerlTable, _) =
            tabulate_fn(&|wo, wi| desc.f(wo, wi, crate::bxdf::TransportMode::Radiance));
        let file = format!("synth_{i:05}_{kind}.binary");
        table.write(&dir.join(&file))?;
        entries.push(SynthEntry { file, kind, material, missing_bins: report.below_horizon_bins });
        progress(i + 1);
    }
    let manifest = json!({
        "generator": "brdfkit synth",
        "seed": seed,
        "count": count,
        "format": "MERL .binary, 90 x 90 x 180 bins, value at each bin centre; bins whose centre is below the horizon are missing",
        "tables": entries.iter().map(|e| json!({
            "file": e.file, "kind": e.kind, "material": e.material, "missing_bins": e.missing_bins
        })).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string_pretty(&manifest).unwrap_or_default();
    super::write_atomically(&dir.join("manifest.json"), |w| w.write_all(text.as_bytes()))?;
    Ok(entries)
}
