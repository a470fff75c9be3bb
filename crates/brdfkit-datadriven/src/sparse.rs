//! A whole table from a handful of scattered measurements (Nielsen et al. 2015), and the
//! measurement directions that condition that problem best.
//!
//! Each measurement (wi, wo, rgb) falls in a bin j (MERL's lookup) and gives three equations, one
//! a channel: u_m . c = map(rho) - mean_m for m = 3j + channel, u_m the basis row. The
//! coordinates c (the first k components) solve the Tikhonov-regularised least squares
//!   min |Q c - b|^2 + lambda sum_i c_i^2 / v_i,
//! v_i = s_i^2 / (N - 1) the database's variance along component i: a Gaussian prior on the
//! coordinates, with lambda the variance of a measurement's misfit in mapped units.
//!
//! Directions: a greedy D-optimal design (the determinant of Q^T Q + lambda V^-1 is what the
//! regularised problem's conditioning depends on): from a fixed pseudo-random set of candidate
//! bins, add at each step the bin whose three rows raise log det most (a rank-3 update), as a
//! stand-in for Nielsen et al.'s condition-number search.

use crate::linalg;
use crate::model::Model;
use crate::{Error, Result};
use brdfkit::measured::merl::{BINS, Bin, bin_of, directions};
use brdfkit::{Rgb, Vec3};
use faer::Mat;
use rand_core::Rng;
use rayon::prelude::*;

/// One scattered measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub wi: Vec3,
    pub wo: Vec3,
    pub value: Rgb,
}

/// Parse `wi_x wi_y wi_z wo_x wo_y wo_z r g b` lines (spaces or commas; `#` comments; a header
/// line of words is skipped).
pub fn parse_samples(text: &str, name: &str) -> Result<Vec<Sample>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let parts: Vec<&str> = line.split(|c: char| c == ',' || c.is_whitespace()).filter(|p| !p.is_empty()).collect();
        if out.is_empty()
            && parts.iter().any(|p| p.parse::<f64>().is_err())
            && parts.iter().all(|p| p.parse::<f64>().is_err())
        {
            continue; // a header
        }
        let at = || format!("'{name}' line {}", i + 1);
        if parts.len() != 9 {
            return Err(Error::new(format!(
                "{}: expected 9 numbers (wi_x wi_y wi_z wo_x wo_y wo_z r g b), got {}",
                at(),
                parts.len()
            )));
        }
        let mut v = [0.0; 9];
        for (k, p) in parts.iter().enumerate() {
            v[k] = p
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| Error::new(format!("{}: '{p}' is not a finite number", at())))?;
        }
        let wi = brdfkit::geometry::try_normalize(Vec3::new(v[0], v[1], v[2]));
        let wo = brdfkit::geometry::try_normalize(Vec3::new(v[3], v[4], v[5]));
        let (Some(wi), Some(wo)) = (wi, wo) else {
            return Err(Error::new(format!("{}: a direction of zero length", at())));
        };
        if v[6] < 0.0 || v[7] < 0.0 || v[8] < 0.0 {
            return Err(Error::new(format!("{}: negative BRDF value", at())));
        }
        out.push(Sample { wi, wo, value: Rgb::new(v[6], v[7], v[8]) });
    }
    if out.is_empty() {
        return Err(Error::new(format!("'{name}' holds no sample")));
    }
    Ok(out)
}

fn used_index(model: &Model) -> Vec<u32> {
    let mut index = vec![u32::MAX; BINS];
    for (j, &b) in model.bins.iter().enumerate() {
        index[b as usize] = j as u32;
    }
    index
}

/// The prior variances v_i of the first k components.
fn prior(model: &Model, k: usize) -> Vec<f64> {
    let n = model.n() as f64;
    model.singular_values[..k].iter().map(|s| (s * s / (n - 1.0)).max(1e-12)).collect()
}

/// The result of a fit from samples.
pub struct SampleFit {
    pub coords: Vec<f64>,
    /// Samples used and skipped (a direction below the surface, or a bin the model does not use).
    pub used: usize,
    pub skipped: usize,
    /// The condition number of the regularised normal matrix.
    pub condition: f64,
}

/// Fit the first k coordinates to scattered samples (see the module docs).
pub fn fit_samples(model: &Model, samples: &[Sample], k: usize, lambda: f64) -> Result<SampleFit> {
    model.check_basis()?;
    let index = used_index(model);
    let kk = model.k;
    let basis = model.basis();
    let mut ata = Mat::<f64>::zeros(k, k);
    let mut atb = Mat::<f64>::zeros(k, 1);
    let (mut used, mut skipped) = (0, 0);
    for s in samples {
        if s.wi.z <= 0.0 || s.wo.z <= 0.0 {
            skipped += 1;
            continue;
        }
        let j = index[bin_of(s.wi, s.wo).index()];
        if j == u32::MAX {
            skipped += 1;
            continue;
        }
        used += 1;
        let j = j as usize;
        for (c, rho) in [s.value.r(), s.value.g(), s.value.b()].into_iter().enumerate() {
            let m = 3 * j + c;
            let med = if model.median.is_empty() { 0.0 } else { model.median[m] as f64 };
            let b = model.mapping.forward(rho, model.cos[j] as f64, med) - model.mean[m] as f64;
            let row = &basis[m * kk..m * kk + k];
            for a in 0..k {
                atb[(a, 0)] += row[a] as f64 * b;
                for bb in 0..k {
                    ata[(a, bb)] += row[a] as f64 * row[bb] as f64;
                }
            }
        }
    }
    if used == 0 {
        return Err(Error::new("no sample falls in a bin the model uses (directions below the surface?)"));
    }
    let v = prior(model, k);
    for a in 0..k {
        ata[(a, a)] += lambda / v[a];
    }
    let condition = condition_number(&ata);
    let x = linalg::solve_spd(&ata, &atb).ok_or_else(|| Error::new("the regularised system is singular"))?;
    Ok(SampleFit { coords: (0..k).map(|a| x[(a, 0)]).collect(), used, skipped, condition })
}

/// sqrt of the ratio of the extreme eigenvalues of a symmetric positive matrix... as the ratio
/// itself: the 2-norm condition number of the normal matrix.
pub fn condition_number(a: &Mat<f64>) -> f64 {
    match linalg::sym_eigen_desc(a) {
        Some((v, _)) => {
            let (hi, lo) = (v[0], *v.last().unwrap_or(&0.0));
            if lo > 0.0 { hi / lo } else { f64::INFINITY }
        }
        None => f64::INFINITY,
    }
}

/// The condition number of the regularised normal matrix of measurements at `bins` (all three
/// channels of each).
pub fn design_condition(model: &Model, bins: &[u32], k: usize, lambda: f64) -> f64 {
    let index = used_index(model);
    let kk = model.k;
    let basis = model.basis();
    let mut ata = Mat::<f64>::zeros(k, k);
    for &b in bins {
        let j = index[b as usize];
        if j == u32::MAX {
            continue;
        }
        for c in 0..3 {
            let m = 3 * j as usize + c;
            let row = &basis[m * kk..m * kk + k];
            for a in 0..k {
                for bb in 0..k {
                    ata[(a, bb)] += row[a] as f64 * row[bb] as f64;
                }
            }
        }
    }
    let v = prior(model, k);
    for a in 0..k {
        ata[(a, a)] += lambda / v[a];
    }
    condition_number(&ata)
}

/// `count` used bins chosen pseudo-randomly (seeded), distinct.
pub fn random_bins(model: &Model, count: usize, seed: u64) -> Vec<u32> {
    let mut rng = rand_pcg::Pcg64Mcg::new(0x5eed_0000_0000_0000u128 ^ seed as u128);
    let n = model.bins.len();
    let count = count.min(n);
    let mut chosen = std::collections::BTreeSet::new();
    while chosen.len() < count {
        chosen.insert((rng.next_u64() % n as u64) as usize);
    }
    chosen.into_iter().map(|j| model.bins[j]).collect()
}

/// Greedy D-optimal choice of `count` measurement bins for the first k components, among
/// `candidates` pseudo-random used bins (see the module docs).
pub fn choose_bins(model: &Model, count: usize, k: usize, lambda: f64, candidates: usize, seed: u64) -> Vec<u32> {
    let cands = random_bins(model, candidates.max(count), seed);
    let index = used_index(model);
    let kk = model.k;
    let basis = model.basis();
    let rows: Vec<[Vec<f64>; 3]> = cands
        .iter()
        .map(|&b| {
            let j = index[b as usize] as usize;
            [0, 1, 2].map(|c| basis[(3 * j + c) * kk..(3 * j + c) * kk + k].iter().map(|&v| v as f64).collect())
        })
        .collect();
    // The inverse of the information matrix, from the prior alone.
    let v = prior(model, k);
    let mut inv = Mat::from_fn(k, k, |a, b| if a == b { v[a] / lambda } else { 0.0 });
    let mut taken = vec![false; cands.len()];
    let mut out = Vec::with_capacity(count);
    for _ in 0..count {
        let best = (0..cands.len())
            .into_par_iter()
            .filter(|&i| !taken[i])
            .map(|i| {
                // log det(I + Q inv Q^T) for the bin's 3 x k block Q.
                let q = &rows[i];
                let y: Vec<Vec<f64>> =
                    q.iter().map(|r| (0..k).map(|a| (0..k).map(|b| inv[(a, b)] * r[b]).sum()).collect()).collect();
                let mut m = [[0.0; 3]; 3];
                for a in 0..3 {
                    for b in 0..3 {
                        m[a][b] = (a == b) as u8 as f64 + q[a].iter().zip(&y[b]).map(|(x, z)| x * z).sum::<f64>();
                    }
                }
                let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                    - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                    + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
                (i, det)
            })
            .reduce(
                || (usize::MAX, f64::NEG_INFINITY),
                |a, b| if b.1 > a.1 || (b.1 == a.1 && b.0 < a.0) { b } else { a },
            );
        if best.0 == usize::MAX {
            break;
        }
        let i = best.0;
        taken[i] = true;
        out.push(cands[i]);
        // Woodbury, one row at a time: inv -= inv q q^T inv / (1 + q^T inv q).
        for r in &rows[i] {
            let y: Vec<f64> = (0..k).map(|a| (0..k).map(|b| inv[(a, b)] * r[b]).sum()).collect();
            let d = 1.0 + r.iter().zip(&y).map(|(x, z)| x * z).sum::<f64>();
            for a in 0..k {
                for b in 0..k {
                    inv[(a, b)] -= y[a] * y[b] / d;
                }
            }
        }
    }
    out
}

/// Measurement directions for the first `k` components (`brdfkit db directions`).
pub struct Proposal {
    /// The chosen bins' centre directions (wi, wo).
    pub directions: Vec<(Vec3, Vec3)>,
    /// The condition number of the chosen design.
    pub condition: f64,
    /// The condition number of as many bins drawn at random, for comparison.
    pub random_condition: f64,
}

/// `count` measurement directions chosen by `choose_bins`, with the design's condition number
/// and that of as many random bins (seeded with `seed + 1`); an error when the basis is not
/// finite.
pub fn propose(model: &Model, count: usize, k: usize, lambda: f64, candidates: usize, seed: u64) -> Result<Proposal> {
    model.check_basis()?;
    let bins = choose_bins(model, count, k, lambda, candidates, seed);
    let condition = design_condition(model, &bins, k, lambda);
    let random_condition = design_condition(model, &random_bins(model, bins.len(), seed.wrapping_add(1)), k, lambda);
    Ok(Proposal { directions: bins.iter().map(|&b| bin_directions(b)).collect(), condition, random_condition })
}

/// The centre directions (wi, wo) of a bin.
pub fn bin_directions(bin: u32) -> (Vec3, Vec3) {
    let (th, td, pd) = Bin::from_index(bin as usize).centre();
    directions(th, td, pd)
}
