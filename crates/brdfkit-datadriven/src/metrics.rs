//! Errors between tables, hemispherical albedo of a table, physical validity.
//!
//! Error metrics, over the model's bins, each bin weighted by its solid-angle measure in the
//! half/difference parametrisation (w = sin theta_h sin theta_d dtheta_h dtheta_d dphi_d, the
//! measure of isotropic (wi, wo) pairs; dtheta_h from MERL's square-root spacing), the three
//! channels alike:
//! - `mapped`: the RMS of the mapped values' difference, unweighted (what the SVD minimises);
//! - `ngan` (Ngan et al. 2005): sqrt(sum w ((f - g) cos theta_i)^2 / sum w);
//! - `log` (Löw et al. 2012's E2 form): sqrt(sum w (ln(1 + f cos theta_i) - ln(1 + g cos theta_i))^2 / sum w).
//!
//! Albedo: rho(theta_o) = integral of f(wo, wi) cos theta_i dwi at theta_o = 0, 5, ..., 85, 89
//! degrees, by a 32 x 64 midpoint rule in (cos^2 theta_i, phi_i) (cosine-weighted, so that each
//! point weighs pi / 2048), f looked up in the bin of (wi, wo) as MERL's reader does (bins the
//! model does not use count as 0).

use crate::model::Model;
use brdfkit::Vec3;
use brdfkit::measured::merl::{BINS, Bin, PHI_D_RES, THETA_D_RES, THETA_H_RES, bin_of, directions};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, PI};

/// Values below this (1/sr) count as negative in the validity check (f32 noise above it).
pub const NEGATIVE_TOLERANCE: f64 = 1e-5;
/// Albedo above 1 + this counts as creating energy (quadrature error below it).
pub const ALBEDO_TOLERANCE: f64 = 0.01;

/// Per used bin: the solid-angle weight and cos theta_i at the centre.
pub struct BinGeometry {
    pub weight: Vec<f64>,
    pub cos_i: Vec<f64>,
}

impl BinGeometry {
    pub fn of(bins: &[u32]) -> BinGeometry {
        let (weight, cos_i) = bins
            .par_iter()
            .map(|&b| {
                let bin = Bin::from_index(b as usize);
                let (th, td, pd) = bin.centre();
                let u = (bin.theta_h as f64 + 0.5) / THETA_H_RES as f64;
                let dth = 2.0 * u / THETA_H_RES as f64 * FRAC_PI_2;
                let w = th.sin() * td.sin() * dth * (FRAC_PI_2 / THETA_D_RES as f64) * (PI / PHI_D_RES as f64);
                let (wi, _) = directions(th, td, pd);
                (w, wi.z.max(0.0))
            })
            .unzip();
        BinGeometry { weight, cos_i }
    }
}

/// The errors of one reconstruction.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Errors {
    pub mapped: f64,
    pub ngan: f64,
    pub log: f64,
}

/// The errors of reconstructing a table's BRDF values `rho` (3 a used bin) from its first k
/// coordinates, for k = 0 (the mean table) up to the components the model keeps (`brdfkit db
/// error`): entry k is the reconstruction from k coordinates, its negative values clamped to 0
/// before it is compared in BRDF units.
pub fn errors_by_components(model: &Model, rho: &[f32]) -> crate::Result<Vec<Errors>> {
    let geo = BinGeometry::of(&model.bins);
    let x = model.map(rho);
    let c = model.project_mapped(&x, model.k)?;
    (0..=model.k)
        .map(|k| {
            let xr = model.reconstruct_mapped(&c[..k])?;
            let mut rr = model.unmap(&xr);
            for v in &mut rr {
                *v = v.max(0.0);
            }
            Ok(errors(&geo, rho, &rr, &x, &xr))
        })
        .collect()
}

/// Errors of `rec` against `truth` (BRDF values, 3 a bin) and their mapped values.
pub fn errors(geo: &BinGeometry, truth: &[f32], rec: &[f32], truth_x: &[f32], rec_x: &[f32]) -> Errors {
    let n = geo.weight.len();
    let (sm, sn, sl, sw) = (0..n)
        .into_par_iter()
        .map(|j| {
            let (w, c) = (geo.weight[j], geo.cos_i[j]);
            let mut t = (0.0, 0.0, 0.0, 3.0 * w);
            for ch in 0..3 {
                let m = 3 * j + ch;
                let dx = truth_x[m] as f64 - rec_x[m] as f64;
                let (f, g) = (truth[m] as f64, rec[m] as f64);
                t.0 += dx * dx;
                t.1 += w * ((f - g) * c).powi(2);
                t.2 += w * ((1.0 + f * c).ln() - (1.0 + g * c).ln()).powi(2);
            }
            t
        })
        .reduce(|| (0.0, 0.0, 0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2, a.3 + b.3));
    Errors { mapped: (sm / (3 * n) as f64).sqrt(), ngan: (sn / sw).sqrt(), log: (sl / sw).sqrt() }
}

/// The viewing angles of the albedo check, in degrees.
pub const ALBEDO_THETA_O_DEG: [f64; 19] =
    [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0, 89.0];
const ALBEDO_U: usize = 32;
const ALBEDO_V: usize = 64;

/// The quadrature of the albedo: per viewing angle, the used-bin index of each point (points in
/// bins the model does not use are dropped: they count as 0).
pub struct AlbedoQuadrature {
    points: Vec<Vec<u32>>,
}

impl AlbedoQuadrature {
    pub fn of(model: &Model) -> AlbedoQuadrature {
        let mut index = vec![u32::MAX; BINS];
        for (j, &b) in model.bins.iter().enumerate() {
            index[b as usize] = j as u32;
        }
        let points = ALBEDO_THETA_O_DEG
            .par_iter()
            .map(|&deg| {
                let t = deg.to_radians();
                let wo = Vec3::new(t.sin(), 0.0, t.cos());
                let mut v = Vec::with_capacity(ALBEDO_U * ALBEDO_V);
                for a in 0..ALBEDO_U {
                    let u = (a as f64 + 0.5) / ALBEDO_U as f64;
                    let (st, ct) = (u.sqrt(), (1.0 - u).sqrt());
                    for b in 0..ALBEDO_V {
                        let phi = 2.0 * PI * (b as f64 + 0.5) / ALBEDO_V as f64;
                        let wi = Vec3::new(st * phi.cos(), st * phi.sin(), ct);
                        let j = index[bin_of(wi, wo).index()];
                        if j != u32::MAX {
                            v.push(j);
                        }
                    }
                }
                v
            })
            .collect();
        AlbedoQuadrature { points }
    }

    /// rho(theta_o) per viewing angle and channel of BRDF values at the used bins.
    pub fn albedo(&self, rho: &[f32]) -> Vec<[f64; 3]> {
        let w = PI / (ALBEDO_U * ALBEDO_V) as f64;
        self.points
            .iter()
            .map(|pts| {
                let mut s = [0.0; 3];
                for &j in pts {
                    for (c, sc) in s.iter_mut().enumerate() {
                        *sc += (rho[3 * j as usize + c] as f64).max(0.0);
                    }
                }
                s.map(|v| v * w)
            })
            .collect()
    }

    /// The largest albedo over the viewing angles and channels.
    pub fn max_albedo(&self, rho: &[f32]) -> f64 {
        self.albedo(rho).iter().flat_map(|a| a.iter().copied()).fold(0.0, f64::max)
    }
}

/// Whether BRDF values (unclamped) are physically valid: none below -`NEGATIVE_TOLERANCE`, and
/// albedo at most 1 + `ALBEDO_TOLERANCE` at every viewing angle.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Validity {
    pub non_negative: bool,
    pub max_albedo: f64,
    pub valid: bool,
}

pub fn validity(quad: &AlbedoQuadrature, rho: &[f32]) -> Validity {
    let non_negative = rho.par_iter().all(|&v| v as f64 >= -NEGATIVE_TOLERANCE);
    let max_albedo = quad.max_albedo(rho);
    Validity { non_negative, max_albedo, valid: non_negative && max_albedo <= 1.0 + ALBEDO_TOLERANCE }
}

/// The peak of a table: the mean of its used bins with theta_h in the first bin and theta_d
/// below 10 degrees, per channel (the specular peak near normal incidence).
pub fn peak(model: &Model, rho: &[f32]) -> [f64; 3] {
    region_mean(model, rho, |b| b.theta_h == 0 && b.theta_d < THETA_D_RES / 9)
}

/// The mean of a table far from the peak: theta_h index >= 60 (theta_h above 40 degrees) and
/// theta_d below 45 degrees, per channel (the diffuse level).
pub fn off_peak(model: &Model, rho: &[f32]) -> [f64; 3] {
    region_mean(model, rho, |b| b.theta_h >= 60 && b.theta_d < THETA_D_RES / 2)
}

fn region_mean(model: &Model, rho: &[f32], pick: impl Fn(Bin) -> bool + Sync) -> [f64; 3] {
    let (s, n) = model
        .bins
        .par_iter()
        .enumerate()
        .filter(|(_, b)| pick(Bin::from_index(**b as usize)))
        .map(|(j, _)| ([rho[3 * j] as f64, rho[3 * j + 1] as f64, rho[3 * j + 2] as f64], 1usize))
        .reduce(|| ([0.0; 3], 0), |a, b| ([a.0[0] + b.0[0], a.0[1] + b.0[1], a.0[2] + b.0[2]], a.1 + b.1));
    s.map(|v| v / n.max(1) as f64)
}
