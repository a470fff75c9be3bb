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

/// Generate `count` tables into `dir` with `manifest.json`; `progress` is called after each table.
///
/// All or nothing: the set is written into a hidden folder beside `dir` and renamed into place,
/// so that `dir` holds either its old set or the whole new one (an interrupted run leaves the old
/// set, and its temporary folder is removed). An existing `dir` must be empty or a set written by
/// `synth` (its manifest and the tables it lists, nothing else), since it is replaced whole.
pub fn generate(
    dir: &Path,
    count: usize,
    seed: u64,
    progress: &mut dyn FnMut(usize),
) -> Result<Vec<SynthEntry>, MeasuredError> {
    let shown = dir.display().to_string();
    if dir.exists() {
        replaceable(dir)?;
    }
    let parent = crate::fileio::folder_of(dir);
    std::fs::create_dir_all(parent).map_err(|e| MeasuredError::io(parent, "cannot create the folder", &e))?;
    let staging = crate::fileio::Temporary::beside(dir, "tmp");
    std::fs::create_dir(staging.path()).map_err(|e| MeasuredError::io(dir, "cannot create a folder beside", &e))?;
    let entries = generate_into(staging.path(), count, seed, progress)
        .map_err(|e| MeasuredError { file: e.file.replace(&staging.path().display().to_string(), &shown), ..e })?;
    // Swap: the old set moves aside, the new one into place, then the old one is removed. The
    // old set's name is not a registered temporary, so that a signal between the two renames
    // cannot delete both sets.
    let old = dir.with_file_name(format!(
        ".{}.{}.old",
        dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        std::process::id()
    ));
    let had_old = dir.exists();
    if had_old {
        std::fs::rename(dir, &old).map_err(|e| MeasuredError::io(dir, "cannot replace the folder", &e))?;
    }
    if let Err(e) = staging.persist(dir) {
        if had_old {
            let _ = std::fs::rename(&old, dir);
        }
        return Err(MeasuredError::io(dir, "cannot rename the new set into place", &e));
    }
    if had_old {
        let _ = std::fs::remove_dir_all(&old);
    }
    Ok(entries)
}

/// An existing output folder may be replaced when it is empty or holds only a `synth` set.
fn replaceable(dir: &Path) -> Result<(), MeasuredError> {
    let shown = dir.display().to_string();
    if !dir.is_dir() {
        return Err(MeasuredError::new(shown, "exists and is not a folder"));
    }
    let names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| MeasuredError::io(dir, "cannot read the folder", &e))?
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect();
    if names.is_empty() {
        return Ok(());
    }
    let refuse = |why: &str| {
        MeasuredError::new(
            shown.clone(),
            format!("{why}; synth replaces its folder whole: give a new or empty folder, or one it wrote"),
        )
    };
    let manifest = crate::fileio::read_text_capped(&dir.join("manifest.json"), 64 << 20)
        .map_err(|_| refuse("holds files and no manifest.json of a set written by synth"))?;
    let v: Value = serde_json::from_str(&manifest).map_err(|_| refuse("its manifest.json is not valid JSON"))?;
    if v["generator"] != "brdfkit synth" {
        return Err(refuse("its manifest.json is not one written by synth"));
    }
    let listed: std::collections::HashSet<&str> =
        v["tables"].as_array().into_iter().flatten().filter_map(|t| t["file"].as_str()).collect();
    if let Some(other) = names.iter().find(|n| n.as_str() != "manifest.json" && !listed.contains(n.as_str())) {
        return Err(refuse(&format!("it holds '{}', which its manifest does not list", crate::text::excerpt(other))));
    }
    Ok(())
}

fn generate_into(
    dir: &Path,
    count: usize,
    seed: u64,
    progress: &mut dyn FnMut(usize),
) -> Result<Vec<SynthEntry>, MeasuredError> {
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
