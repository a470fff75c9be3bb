//! Data to fit: measured files or any material, turned into a set of samples (a direction pair,
//! the measured RGB value, a weight), with the invalid samples counted and left out.
//!
//! - A MERL table gives one sample per bin with data, at the bin's centre (the directions from
//!   its theta_h, theta_d, phi_d centre). Its weight is the bin's share of the four-dimensional
//!   measure dwi dwo = 4 cos theta_d dw_h dw_d (Rusinkiewicz 1998): proportional to
//!   (cos theta_h,lo - cos theta_h,hi) (sin^2 theta_d,hi - sin^2 theta_d,lo), integrated exactly
//!   over the bin (theta_h through MERL's square-root mapping); phi_d bins are equal. The half
//!   vector's azimuth, which a table of an isotropic material does not record, is spread over
//!   [0, 2 pi) from bin to bin (a golden-ratio sequence), so that an anisotropic template sees
//!   every azimuth.
//! - Irregular samples (Cornell `.brdf`, angle CSV) weigh the same. brdfkit keeps them as the
//!   points (sin theta_i sin theta_o, delta phi / pi, cos theta_i cos theta_o) of its isotropic
//!   lookup; the polar angles follow from cos(theta_i -+ theta_o) = p2 +- p0, and the pair is
//!   placed with wi delta phi from wo (the same value for an isotropic, reciprocal BRDF), the
//!   pair's azimuth spread from sample to sample as for tables.
//! - A material description is sampled like a MERL table, at the bin centres, in double
//!   precision.
//!
//! Skipped: MERL bins marked missing (negative), pairs with a direction at or below the horizon,
//! values that are NaN or infinite (and, from a material, negative). A negative channel of an
//! irregular sample is kept: it is a measured colour outside the RGB gamut (the Cornell spectra
//! of saturated materials give some), not a marker.

use crate::FitError;
use brdfkit::measured::merl::{self, Bin, MerlTable, PHI_D_RES, SCALE, THETA_D_RES, THETA_H_RES};
use brdfkit::measured::{IrregularSamples, Measured, MeasuredFormat, MeasuredOptions};
use brdfkit::{Bsdf, Rgb, TransportMode, Vec3};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Why samples were left out.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Skipped {
    /// MERL bins marked missing.
    pub missing: usize,
    /// A direction at or below the horizon.
    pub below_horizon: usize,
    /// A value NaN or infinite (or negative, from a material).
    pub invalid_value: usize,
}

impl Skipped {
    pub fn total(&self) -> usize {
        self.missing + self.below_horizon + self.invalid_value
    }

    /// "N skipped (a missing, b below the horizon, c NaN or negative)".
    pub fn describe(&self) -> String {
        format!(
            "{} skipped ({} missing, {} below the horizon, {} NaN or infinite)",
            self.total(),
            self.missing,
            self.below_horizon,
            self.invalid_value
        )
    }
}

/// Samples in structure-of-arrays form: f32 directions (what `Bsdf::f_batch` takes), measured
/// values, cos theta_i, and square roots of the weights (which sum to 1).
#[derive(Clone, Debug, Default)]
pub struct SampleSet {
    pub wo: [Vec<f32>; 3],
    pub wi: [Vec<f32>; 3],
    pub value: [Vec<f64>; 3],
    pub cos_i: Vec<f64>,
    pub sqrt_w: Vec<f64>,
}

impl SampleSet {
    pub fn len(&self) -> usize {
        self.cos_i.len()
    }
    pub fn is_empty(&self) -> bool {
        self.cos_i.is_empty()
    }

    fn push(&mut self, wo: Vec3, wi: Vec3, v: Rgb, w: f64) {
        for k in 0..3 {
            self.wo[k].push(wo[k] as f32);
            self.wi[k].push(wi[k] as f32);
            self.value[k].push(v[k]);
        }
        self.cos_i.push(wi.z);
        self.sqrt_w.push(w);
    }

    /// Turn weights into square roots of weights that sum to 1.
    fn normalise(&mut self) {
        let total: f64 = self.sqrt_w.iter().sum();
        if total > 0.0 {
            self.sqrt_w.iter_mut().for_each(|w| *w = (*w / total).sqrt());
        }
    }

    /// At most `max` samples, taken evenly through the set (systematic sampling: sample
    /// floor((j + 1/2) n / max) for j < max), with their weights renormalised. All of them
    /// when `max` is 0 or at least the size.
    pub fn subsample(&self, max: usize) -> SampleSet {
        let n = self.len();
        if max == 0 || max >= n {
            return self.clone();
        }
        let mut out = SampleSet::default();
        for j in 0..max {
            let i = (((j as f64 + 0.5) * n as f64 / max as f64) as usize).min(n - 1);
            for k in 0..3 {
                out.wo[k].push(self.wo[k][i]);
                out.wi[k].push(self.wi[k][i]);
                out.value[k].push(self.value[k][i]);
            }
            out.cos_i.push(self.cos_i[i]);
            out.sqrt_w.push(self.sqrt_w[i] * self.sqrt_w[i]);
        }
        out.normalise();
        out
    }
}

/// Data ready to fit.
#[derive(Clone, Debug)]
pub struct Data {
    /// What the data is (the file, or "inline JSON").
    pub name: String,
    /// The data as a material description (a `measured` one for files), with `base_dir`: what
    /// the report renders.
    pub desc: Value,
    pub base_dir: Option<PathBuf>,
    /// What the data is: `merl`, `cornell`, `csv` or `material`.
    pub kind: &'static str,
    pub samples: SampleSet,
    /// Samples considered (valid + skipped).
    pub considered: usize,
    pub skipped: Skipped,
}

impl Data {
    /// Load data from a command-line argument: a measured file (`.binary`, `.brdf`, `.csv`), or a
    /// material description (`.json`, `.toml` or inline JSON), `measured` ones included.
    pub fn load(arg: &str) -> Result<Data, FitError> {
        let p = Path::new(arg);
        if !arg.trim_start().starts_with('{') && MeasuredFormat::from_path(p).is_some() {
            return Data::from_file(p, None);
        }
        let loaded = brdfkit::material::load_material(arg).map_err(|e| FitError::new(format!("data: {e}")))?;
        let v = loaded.desc.to_value();
        if v["type"] == "measured" {
            let file = v["file"].as_str().unwrap_or_default();
            let path = match &loaded.base {
                Some(b) if Path::new(file).is_relative() => b.join(file),
                _ => PathBuf::from(file),
            };
            let format = match v["format"].as_str() {
                Some(f) => Some(MeasuredFormat::from_name(f).ok_or_else(|| {
                    FitError::new(format!("data: format: unknown format `{f}` (known: merl, cornell, csv)"))
                })?),
                None => None,
            };
            return Data::from_file(&path, format);
        }
        let bsdf = loaded.build().map_err(|e| FitError::new(format!("data: {e}")))?;
        Ok(Data::from_material(&bsdf, v, loaded.base, loaded.source))
    }

    /// Load a measured file.
    pub fn from_file(path: &Path, format: Option<MeasuredFormat>) -> Result<Data, FitError> {
        let m = Measured::load(path, format, MeasuredOptions::default()).map_err(|e| FitError::new(e.to_string()))?;
        let name = path.display().to_string();
        let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        let mut desc = json!({"type":"measured","file": abs.display().to_string()});
        if let Some(f) = format {
            desc["format"] = json!(match f {
                MeasuredFormat::Merl => "merl",
                MeasuredFormat::Cornell => "cornell",
                MeasuredFormat::AngleCsv => "csv",
            });
        }
        let fmt = format.or_else(|| MeasuredFormat::from_path(path));
        let (kind, samples, considered, skipped) = match &m {
            Measured::Table(t) => {
                let (s, c, k) = from_table(t.table());
                ("merl", s, c, k)
            }
            Measured::Irregular(i) => {
                let (s, c, k) = from_irregular(i.data());
                (if fmt == Some(MeasuredFormat::AngleCsv) { "csv" } else { "cornell" }, s, c, k)
            }
        };
        let d = Data { name, desc, base_dir: None, kind, samples, considered, skipped };
        d.require_samples()?;
        Ok(d)
    }

    /// A MERL table in memory.
    pub fn from_table(table: &MerlTable, name: &str) -> Result<Data, FitError> {
        let (samples, considered, skipped) = from_table(table);
        let d = Data {
            name: name.to_string(),
            desc: Value::Null,
            base_dir: None,
            kind: "merl",
            samples,
            considered,
            skipped,
        };
        d.require_samples()?;
        Ok(d)
    }

    /// A material, sampled at the MERL bin centres.
    pub fn from_material(bsdf: &Bsdf, desc: Value, base_dir: Option<PathBuf>, name: String) -> Data {
        let f = |wo: Vec3, wi: Vec3| bsdf.f(wo, wi, TransportMode::Radiance);
        let (samples, considered, skipped) = bins(&|_, wo, wi| Some(f(wo, wi)));
        Data { name, desc, base_dir, kind: "material", samples, considered, skipped }
    }

    fn require_samples(&self) -> Result<(), FitError> {
        if self.samples.is_empty() {
            return Err(FitError::new(format!(
                "'{}': no valid sample to fit: {} of {} {}",
                self.name,
                self.skipped.describe(),
                self.considered,
                if self.kind == "merl" { "bins" } else { "samples" }
            )));
        }
        Ok(())
    }
}

/// The half-vector azimuth given to bin `i`: a golden-ratio sequence over [0, 2 pi).
fn phi_h(i: usize) -> f64 {
    const GOLDEN: f64 = 0.618_033_988_749_894_8;
    2.0 * PI * (i as f64 * GOLDEN).fract()
}

/// The measure of a bin, up to a constant: (cos theta_h,lo - cos theta_h,hi) times
/// (sin^2 theta_d,hi - sin^2 theta_d,lo) / 2.
fn bin_weight(bin: Bin) -> f64 {
    let th = |i: usize| {
        let u = i as f64 / THETA_H_RES as f64;
        u * u * FRAC_PI_2
    };
    let td = |i: usize| i as f64 / THETA_D_RES as f64 * FRAC_PI_2;
    let wh = th(bin.theta_h).cos() - th(bin.theta_h + 1).cos();
    let (s0, s1) = (td(bin.theta_d).sin(), td(bin.theta_d + 1).sin());
    wh * 0.5 * (s1 * s1 - s0 * s0)
}

fn rotate_z(v: Vec3, phi: f64) -> Vec3 {
    let (s, c) = phi.sin_cos();
    Vec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
}

enum Outcome {
    Sample(Vec3, Vec3, Rgb, f64),
    Missing,
    Below,
    Invalid,
}

/// Samples at every MERL bin centre: `value` gives the bin's value (None: missing).
fn bins(value: &(dyn Fn(Bin, Vec3, Vec3) -> Option<Rgb> + Sync)) -> (SampleSet, usize, Skipped) {
    let n = THETA_H_RES * THETA_D_RES * PHI_D_RES;
    let outcomes: Vec<Outcome> = (0..n)
        .into_par_iter()
        .map(|i| {
            let bin = Bin::from_index(i);
            let (th, td, pd) = bin.centre();
            let (wi, wo) = merl::directions(th, td, pd);
            let (wi, wo) = (rotate_z(wi, phi_h(i)), rotate_z(wo, phi_h(i)));
            if !(wi.z > 0.0 && wo.z > 0.0) {
                return Outcome::Below;
            }
            match value(bin, wo, wi) {
                None => Outcome::Missing,
                Some(v) if !(v.0.iter().all(|c| c.is_finite() && *c >= 0.0)) => Outcome::Invalid,
                Some(v) => Outcome::Sample(wo, wi, v, bin_weight(bin)),
            }
        })
        .collect();
    collect(outcomes, n)
}

fn collect(outcomes: Vec<Outcome>, n: usize) -> (SampleSet, usize, Skipped) {
    let mut s = SampleSet::default();
    let mut k = Skipped::default();
    for o in outcomes {
        match o {
            Outcome::Sample(wo, wi, v, w) => s.push(wo, wi, v, w),
            Outcome::Missing => k.missing += 1,
            Outcome::Below => k.below_horizon += 1,
            Outcome::Invalid => k.invalid_value += 1,
        }
    }
    s.normalise();
    (s, n, k)
}

fn from_table(t: &MerlTable) -> (SampleSet, usize, Skipped) {
    bins(&|bin, _, _| {
        let s = t.stored(bin);
        if s.iter().any(|&c| c < 0.0) {
            // MERL's marker of a bin without data (NaN is not negative: it counts as invalid).
            return None;
        }
        Some(Rgb::new(s[0] as f64 * SCALE[0], s[1] as f64 * SCALE[1], s[2] as f64 * SCALE[2]))
    })
}

fn from_irregular(d: &Arc<IrregularSamples>) -> (SampleSet, usize, Skipped) {
    let outcomes: Vec<Outcome> = d
        .points()
        .iter()
        .zip(d.values())
        .enumerate()
        .map(|(i, (p, v))| {
            let Some((wo, wi)) = directions_of_point(*p) else { return Outcome::Below };
            let (wo, wi) = (rotate_z(wo, phi_h(i)), rotate_z(wi, phi_h(i)));
            // A negative channel is a measured colour outside the RGB gamut, not a marker.
            if !v.is_finite() {
                return Outcome::Invalid;
            }
            Outcome::Sample(wo, wi, *v, 1.0)
        })
        .collect();
    let n = outcomes.len();
    collect(outcomes, n)
}

/// (wo, wi) of a remapped point (sin ti sin to, dphi / pi, cos ti cos to), None if a
/// direction is at or below the horizon.
pub fn directions_of_point(p: [f64; 3]) -> Option<(Vec3, Vec3)> {
    if !(p[2] > 0.0) {
        return None;
    }
    let diff = (p[2] + p[0]).clamp(-1.0, 1.0).acos(); // |theta_i - theta_o|
    let sum = (p[2] - p[0]).clamp(-1.0, 1.0).acos(); // theta_i + theta_o
    let (ti, to) = (0.5 * (sum + diff), 0.5 * (sum - diff));
    if !(ti < FRAC_PI_2 && (0.0..FRAC_PI_2).contains(&to)) {
        return None;
    }
    let dphi = p[1] * PI;
    let wo = Vec3::new(to.sin(), 0.0, to.cos());
    let wi = Vec3::new(ti.sin() * dphi.cos(), ti.sin() * dphi.sin(), ti.cos());
    if wi.z <= 0.0 || wo.z <= 0.0 {
        return None;
    }
    Some((wo, wi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use brdfkit::measured::irregular::remap;

    #[test]
    fn irregular_points_give_back_their_directions() {
        let cases = [(0.3, 0.0, 1.1, 2.0), (1.2, 0.4, 0.2, -2.5), (0.7, 1.0, 0.7, 1.0), (0.0, 0.0, 0.9, 3.0)];
        for (ti, pi_, to, po) in cases {
            let wi = brdfkit::geometry::spherical_direction(ti, pi_);
            let wo = brdfkit::geometry::spherical_direction(to, po);
            let (a, b) = directions_of_point(remap(wo, wi)).unwrap();
            let p = remap(a, b);
            let q = remap(wo, wi);
            for k in 0..3 {
                assert!((p[k] - q[k]).abs() < 1e-9, "{p:?} {q:?}");
            }
        }
    }

    #[test]
    fn bin_weights_sum_to_the_measure_of_the_domain() {
        // Sum over theta_h, theta_d bins of the weights = (1 - cos(pi/2)) * (1/2) = 1/2.
        let mut total = 0.0;
        for th in 0..THETA_H_RES {
            for td in 0..THETA_D_RES {
                total += bin_weight(Bin { theta_h: th, theta_d: td, phi_d: 0 });
            }
        }
        assert!((total - 0.5).abs() < 1e-12, "{total}");
    }

    #[test]
    fn tables_count_missing_and_below_horizon_bins() {
        let mut t = MerlTable::from_fn(|_| Some(Rgb::splat(0.1)));
        t.set(Bin { theta_h: 3, theta_d: 4, phi_d: 5 }, None);
        let d = Data::from_table(&t, "t").unwrap();
        assert_eq!(d.considered, merl::BINS);
        assert!(d.skipped.below_horizon > 0);
        assert_eq!(d.skipped.missing, 1);
        assert_eq!(d.samples.len() + d.skipped.total(), merl::BINS);
        let sum: f64 = d.samples.sqrt_w.iter().map(|w| w * w).sum();
        assert!((sum - 1.0).abs() < 1e-9);
        let empty = MerlTable::empty();
        let e = Data::from_table(&empty, "empty.binary").unwrap_err();
        assert!(e.0.contains("no valid sample"), "{}", e.0);
    }
}
