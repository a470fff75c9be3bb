//! Importance sampling of tabulated BRDFs through the half vector.
//!
//! For each of `THETA_O_BINS` outgoing polar angles, a piecewise-constant density over the half
//! vector h is tabulated on a grid of (square-root theta_h, relative azimuth) cells, with weights
//! proportional to the ideal density f(wo, wi) cos(theta_i) dwi / dh = 4 (wo . h) f cos(theta_i)
//! integrated over the cell (the reflected-direction change of variables of Torrance-Sparrow
//! sampling, as in pbrt's microfacet sampling). Within a cell h is uniform in solid angle, and
//! wi is h's reflection of wo, so pdf(wi) = p(h) / (4 wo . h). A fraction `COSINE_FRACTION` of the
//! samples is cosine-distributed, a one-sample mixture (Veach's balance heuristic) that keeps the
//! density positive wherever the table has value.
//!
//! The same distribution serves MERL tables and irregular (Cornell) samples, whose proxy is
//! tabulated from the kd-tree lookup (see `irregular`). [`HalfVectorSampler::sample`] and
//! [`HalfVectorSampler::pdf`] are the f64 reference; [`HalfVectorSampler::sample_lanes`] and
//! [`HalfVectorSampler::pdf_lanes`] are the same mapping over f32 lanes, with the tables read
//! through `Real::gather` and the CDFs inverted by a branch-free binary search.

use crate::geometry::{Vec2, Vec3};
use crate::lanes::{Real, V3};
use crate::math::{FRAC_1_PI, FRAC_PI_2, PI};
use crate::sampling::sample_cosine_hemisphere;
use crate::spectrum::Rgb;
use rayon::prelude::*;

/// Outgoing polar-angle bins with their own distribution.
pub const THETA_O_BINS: usize = 32;
/// Half-vector polar bins, in the square-root coordinate of MERL tables.
pub const THETA_H_BINS: usize = 90;
/// Half-vector azimuth bins, relative to wo's azimuth, over [0, 2 pi).
pub const PHI_BINS: usize = 32;
/// Probability of drawing a cosine-distributed direction instead of a tabulated one.
pub const COSINE_FRACTION: f64 = 0.1;

/// One outgoing angle's distribution over the half-vector cells.
#[derive(Clone, Debug)]
struct CellDistribution {
    /// Marginal over theta_h bins (CDF with THETA_H_BINS + 1 entries).
    marginal: Vec<f64>,
    /// Conditional CDF over azimuth per theta_h bin ((PHI_BINS + 1) entries each).
    conditional: Vec<f64>,
    /// Density in half-vector solid angle of each cell.
    density: Vec<f64>,
}

/// A half-vector sampling distribution for an isotropic BRDF: `THETA_O_BINS` tabulated densities
/// over h, mixed with cosine sampling (Matusik et al. 2003 importance-sample MERL data over the
/// half-angle parametrisation; this is a piecewise-constant variant of that idea).
#[derive(Clone, Debug)]
pub struct HalfVectorSampler {
    tables: Vec<Option<CellDistribution>>,
    /// cos(theta_h) at the theta_h bin boundaries, decreasing.
    cos_bounds: [f64; THETA_H_BINS + 1],
    /// f32 copies of the tables for the lane path.
    lanes: LaneTables,
}

/// The distribution's tables in f32, flat, for [`Real::gather`]: per outgoing bin k, whether it
/// has a distribution, its marginal CDF, its conditional CDFs and its cell densities.
#[derive(Clone, Debug)]
struct LaneTables {
    /// 1 where outgoing bin k has a distribution, else 0 (`THETA_O_BINS`).
    present: Vec<f32>,
    /// `THETA_O_BINS * (THETA_H_BINS + 1)`.
    marginal: Vec<f32>,
    /// `THETA_O_BINS * THETA_H_BINS * (PHI_BINS + 1)`.
    conditional: Vec<f32>,
    /// `THETA_O_BINS * THETA_H_BINS * PHI_BINS`.
    density: Vec<f32>,
    /// `cos_bounds` (`THETA_H_BINS + 1`).
    cos_bounds: Vec<f32>,
}

impl LaneTables {
    fn new(tables: &[Option<CellDistribution>], cos_bounds: &[f64]) -> LaneTables {
        let mut t = LaneTables {
            present: Vec::with_capacity(THETA_O_BINS),
            marginal: Vec::with_capacity(THETA_O_BINS * (THETA_H_BINS + 1)),
            conditional: Vec::with_capacity(THETA_O_BINS * THETA_H_BINS * (PHI_BINS + 1)),
            density: Vec::with_capacity(THETA_O_BINS * THETA_H_BINS * PHI_BINS),
            cos_bounds: cos_bounds.iter().map(|&c| c as f32).collect(),
        };
        for d in tables {
            match d {
                Some(d) => {
                    t.present.push(1.0);
                    t.marginal.extend(d.marginal.iter().map(|&x| x as f32));
                    t.conditional.extend(d.conditional.iter().map(|&x| x as f32));
                    t.density.extend(d.density.iter().map(|&x| x as f32));
                }
                None => {
                    t.present.push(0.0);
                    t.marginal.extend((0..=THETA_H_BINS).map(|j| j as f32 / THETA_H_BINS as f32));
                    t.conditional
                        .extend((0..THETA_H_BINS).flat_map(|_| (0..=PHI_BINS).map(|j| j as f32 / PHI_BINS as f32)));
                    t.density.extend(std::iter::repeat_n(0.0, THETA_H_BINS * PHI_BINS));
                }
            }
        }
        t
    }
}

/// The bin of a CDF of `n` bins stored at `base` of `c` (n + 1 entries, c[0] = 0, c[n] = 1) that
/// holds u in [0, 1): the largest k <= n - 1 with c[k] <= u (the first k with c[k + 1] > u, as
/// [`sample_cdf`]), by binary search; and u rescaled within the bin.
#[inline(always)]
fn sample_cdf_lanes<T: Real>(c: &[f32], base: T, n: usize, u: T) -> (T, T) {
    let mut k = T::zero();
    let last = T::c((n - 1) as f64);
    let mut step = (n - 1).next_power_of_two();
    while step > 0 {
        let cand = k + T::c(step as f64);
        let ok = cand.le(last) & T::gather(c, base + cand).le(u);
        k = T::select(ok, cand, k);
        step >>= 1;
    }
    let lo = T::gather(c, base + k);
    let hi = T::gather(c, base + k + T::one());
    let t = ((u - lo) / (hi - lo)).clamp(T::zero(), T::c(1.0 - T::EPSILON));
    (k, T::select(hi.gt(lo), t, T::c(0.5)))
}

const DPHI: f64 = 2.0 * PI / PHI_BINS as f64;

fn cdf(weights: &[f64]) -> Option<Vec<f64>> {
    let total: f64 = weights.iter().sum();
    if !(total > 0.0 && total.is_finite()) {
        return None;
    }
    let mut c = Vec::with_capacity(weights.len() + 1);
    let mut acc = 0.0;
    c.push(0.0);
    for w in weights {
        acc += w / total;
        c.push(acc);
    }
    *c.last_mut().unwrap() = 1.0;
    Some(c)
}

/// Pick a bin of a CDF with u in [0, 1); returns the bin and u rescaled within it.
#[inline]
fn sample_cdf(c: &[f64], u: f64) -> (usize, f64) {
    let n = c.len() - 1;
    // The first k with c[k + 1] > u.
    let k = c[1..].partition_point(|&x| x <= u).min(n - 1);
    let (lo, hi) = (c[k], c[k + 1]);
    let t = if hi > lo { ((u - lo) / (hi - lo)).clamp(0.0, crate::math::ONE_MINUS_EPSILON) } else { 0.5 };
    (k, t)
}

impl HalfVectorSampler {
    /// Tabulate the distribution of a BRDF given by `f(wo, wi)` (unit directions).
    pub fn build(f: &(dyn Fn(Vec3, Vec3) -> Rgb + Sync)) -> HalfVectorSampler {
        let mut cos_bounds = [0.0; THETA_H_BINS + 1];
        for (a, c) in cos_bounds.iter_mut().enumerate() {
            let u = a as f64 / THETA_H_BINS as f64;
            *c = (u * u * FRAC_PI_2).cos();
        }
        cos_bounds[THETA_H_BINS] = 0.0;
        let tables: Vec<Option<CellDistribution>> = (0..THETA_O_BINS)
            .into_par_iter()
            .map(|k| {
                let theta_o = (k as f64 + 0.5) / THETA_O_BINS as f64 * FRAC_PI_2;
                let wo = Vec3::new(theta_o.sin(), 0.0, theta_o.cos());
                let mut weights = vec![0.0; THETA_H_BINS * PHI_BINS];
                for a in 0..THETA_H_BINS {
                    let (c0, c1) = (cos_bounds[a], cos_bounds[a + 1]);
                    let solid_angle = (c0 - c1) * DPHI;
                    for b in 0..PHI_BINS {
                        let mut sum = 0.0;
                        for (su, sp) in [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)] {
                            let ch = c0 + su * (c1 - c0);
                            let sh = (1.0 - ch * ch).max(0.0).sqrt();
                            let phi = (b as f64 + sp) * DPHI;
                            let h = Vec3::new(sh * phi.cos(), sh * phi.sin(), ch);
                            let woh = wo.dot(h);
                            if woh <= 0.0 {
                                continue;
                            }
                            let wi = 2.0 * woh * h - wo;
                            if wi.z <= 0.0 {
                                continue;
                            }
                            let v = f(wo, wi).average();
                            if v.is_finite() && v > 0.0 {
                                sum += 4.0 * woh * v * wi.z;
                            }
                        }
                        weights[a * PHI_BINS + b] = 0.25 * sum * solid_angle;
                    }
                }
                let rows: Vec<f64> = weights.chunks(PHI_BINS).map(|r| r.iter().sum()).collect();
                let marginal = cdf(&rows)?;
                let total: f64 = rows.iter().sum();
                let mut conditional = Vec::with_capacity(THETA_H_BINS * (PHI_BINS + 1));
                let mut density = vec![0.0; THETA_H_BINS * PHI_BINS];
                for a in 0..THETA_H_BINS {
                    let row = &weights[a * PHI_BINS..(a + 1) * PHI_BINS];
                    match cdf(row) {
                        Some(c) => conditional.extend(c),
                        None => conditional.extend((0..=PHI_BINS).map(|j| j as f64 / PHI_BINS as f64)),
                    }
                    let solid_angle = (cos_bounds[a] - cos_bounds[a + 1]) * DPHI;
                    for b in 0..PHI_BINS {
                        density[a * PHI_BINS + b] = row[b] / total / solid_angle;
                    }
                }
                Some(CellDistribution { marginal, conditional, density })
            })
            .collect();
        let lanes = LaneTables::new(&tables, &cos_bounds);
        HalfVectorSampler { tables, cos_bounds, lanes }
    }

    /// The outgoing bin of wo (unit, wo.z > 0) in lanes, as `table_of`.
    #[inline(always)]
    fn table_index_lanes<T: Real>(wo: V3<T>) -> T {
        let theta_o = wo.z.acos();
        (theta_o * T::c(THETA_O_BINS as f64 / FRAC_PI_2)).floor().clamp(T::zero(), T::c((THETA_O_BINS - 1) as f64))
    }

    /// Azimuth of wo in lanes, 0 along the normal.
    #[inline(always)]
    fn phi_o_lanes<T: Real>(wo: V3<T>) -> T {
        let axis = wo.x.eq(T::zero()) & wo.y.eq(T::zero());
        T::select(axis, T::zero(), wo.y.atan2(wo.x))
    }

    /// [`Self::pdf`] over lanes, for unit directions; lanes with wo.z or wi.z not above the
    /// surface give what `pdf` gives for them (callers mask them).
    #[inline(always)]
    pub fn pdf_lanes<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        let l = &self.lanes;
        let cosine = wi.z.max(T::zero()) * T::c(FRAC_1_PI);
        let k = Self::table_index_lanes(wo);
        let present = T::gather(&l.present, k).gt(T::c(0.5));
        let h = (wo + wi).normalize_or(V3::c(0.0, 0.0, 0.0));
        let woh = wo.dot(h);
        let cell_ok = h.z.gt(T::zero()) & woh.gt(T::zero());
        // theta_h bin: floor(90 sqrt(theta_h / (pi/2))), the bin whose cos bounds hold h.z.
        let theta_h = h.z.acos();
        let a = ((theta_h * T::c(1.0 / FRAC_PI_2)).safe_sqrt() * T::c(THETA_H_BINS as f64))
            .floor()
            .clamp(T::zero(), T::c((THETA_H_BINS - 1) as f64));
        let axis = h.x.eq(T::zero()) & h.y.eq(T::zero());
        let mut phi = T::select(axis, T::zero(), h.y.atan2(h.x)) - Self::phi_o_lanes(wo);
        phi -= T::c(2.0 * PI) * (phi * T::c(0.5 / PI)).floor();
        let b = (phi * T::c(1.0 / DPHI)).floor().clamp(T::zero(), T::c((PHI_BINS - 1) as f64));
        let cell = (k * T::c(THETA_H_BINS as f64) + a) * T::c(PHI_BINS as f64) + b;
        let ph = T::gather(&l.density, cell);
        let mixed = T::c(COSINE_FRACTION).mul_add(cosine, T::c(1.0 - COSINE_FRACTION) * ph / (T::c(4.0) * woh));
        let with_table = T::select(cell_ok, mixed, T::c(COSINE_FRACTION) * cosine);
        T::select(present, with_table, cosine)
    }

    /// [`Self::sample`] over lanes: wi, its density, and the lanes with a sample. wo is unit;
    /// lanes with wo.z <= 0 are to be masked by the caller.
    #[inline(always)]
    pub fn sample_lanes<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2]) -> (V3<T>, T, T::Mask) {
        let l = &self.lanes;
        let k = Self::table_index_lanes(wo);
        let present = T::gather(&l.present, k).gt(T::c(0.5));
        let cosine = uc.lt(T::c(COSINE_FRACTION)) | !present;
        let (a, ua) = sample_cdf_lanes(&l.marginal, k * T::c((THETA_H_BINS + 1) as f64), THETA_H_BINS, u[0]);
        let row = (k * T::c(THETA_H_BINS as f64) + a) * T::c((PHI_BINS + 1) as f64);
        let (b, ub) = sample_cdf_lanes(&l.conditional, row, PHI_BINS, u[1]);
        let c0 = T::gather(&l.cos_bounds, a);
        let c1 = T::gather(&l.cos_bounds, a + T::one());
        let ch = ua.mul_add(c1 - c0, c0);
        let sh = (T::one() - ch * ch).safe_sqrt();
        let phi = (b + ub).mul_add(T::c(DPHI), Self::phi_o_lanes(wo));
        let (sp, cp) = phi.sin_cos();
        let h = V3::new(sh * cp, sh * sp, ch);
        let woh = wo.dot(h);
        let reflected = (h.scale(T::c(2.0) * woh) - wo).normalize_or(V3::c(0.0, 0.0, 0.0));
        let tabulated_ok = woh.gt(T::zero());
        let wi = V3::select(cosine, crate::sampling::cosine_hemisphere(u), reflected);
        let ok = (cosine | tabulated_ok) & wi.z.gt(T::zero());
        let pdf = self.pdf_lanes(wo, wi);
        (wi, pdf, ok & pdf.gt(T::zero()) & pdf.is_finite())
    }

    #[inline]
    fn table_of(&self, wo: Vec3) -> Option<&CellDistribution> {
        let theta_o = crate::math::safe_acos(wo.z);
        let k = ((theta_o / FRAC_PI_2 * THETA_O_BINS as f64) as usize).min(THETA_O_BINS - 1);
        self.tables[k].as_ref()
    }

    /// Azimuth of wo (0 along the normal).
    #[inline]
    fn phi_o(wo: Vec3) -> f64 {
        if wo.x == 0.0 && wo.y == 0.0 { 0.0 } else { wo.y.atan2(wo.x) }
    }

    /// Sample wi for a unit wo with wo.z > 0; returns wi and its density.
    pub fn sample(&self, wo: Vec3, uc: f64, u: Vec2) -> Option<(Vec3, f64)> {
        let table = self.table_of(wo);
        let wi = if uc < COSINE_FRACTION || table.is_none() {
            sample_cosine_hemisphere(u)
        } else {
            let t = table?;
            let (a, ua) = sample_cdf(&t.marginal, u.x);
            let (b, ub) = sample_cdf(&t.conditional[a * (PHI_BINS + 1)..(a + 1) * (PHI_BINS + 1)], u.y);
            let (c0, c1) = (self.cos_bounds[a], self.cos_bounds[a + 1]);
            let ch = c0 + ua * (c1 - c0);
            let sh = (1.0 - ch * ch).max(0.0).sqrt();
            let phi = (b as f64 + ub) * DPHI + Self::phi_o(wo);
            let h = Vec3::new(sh * phi.cos(), sh * phi.sin(), ch);
            let woh = wo.dot(h);
            if woh <= 0.0 {
                return None;
            }
            crate::geometry::try_normalize(2.0 * woh * h - wo)?
        };
        if !(wi.z > 0.0) {
            return None;
        }
        let pdf = self.pdf(wo, wi);
        if pdf > 0.0 && pdf.is_finite() { Some((wi, pdf)) } else { None }
    }

    /// Density of `sample` (solid angle of wi) for unit directions in the upper hemisphere.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        let cosine = wi.z.max(0.0) * FRAC_1_PI;
        let Some(t) = self.table_of(wo) else { return cosine };
        let h = (wo + wi).normalize_or_zero();
        let woh = wo.dot(h);
        if !(h.z > 0.0 && woh > 0.0) {
            return COSINE_FRACTION * cosine;
        }
        // theta_h bin: the last boundary with cos >= h.z.
        let a = self.cos_bounds[1..].partition_point(|&c| c >= h.z).min(THETA_H_BINS - 1);
        let mut phi = if h.x == 0.0 && h.y == 0.0 { 0.0 } else { h.y.atan2(h.x) } - Self::phi_o(wo);
        phi = phi.rem_euclid(2.0 * PI);
        let b = ((phi / DPHI) as usize).min(PHI_BINS - 1);
        let ph = t.density[a * PHI_BINS + b];
        COSINE_FRACTION * cosine + (1.0 - COSINE_FRACTION) * ph / (4.0 * woh)
    }
}
