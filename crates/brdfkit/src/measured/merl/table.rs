//! The table: stored values per bin and their lookups, MERL's nearest bin and trilinear
//! interpolation between bin centres.

use super::{BINS, Bin, MISSING, PHI_D_RES, SCALE, THETA_D_RES, THETA_H_RES, bin_of, bin_of_angles};
use crate::geometry::Vec3;
use crate::lanes::{C3, Real, V3};
use crate::math::{FRAC_PI_2, PI};
use crate::spectrum::Rgb;

/// (theta_h, theta_d, phi_d) of a pair of unit directions, accurately (atan2 throughout), with
/// phi_d folded into [0, pi).
pub fn half_diff(wi: Vec3, wo: Vec3) -> (f64, f64, f64) {
    let h = (wi + wo).normalize_or_zero();
    let r = (h.x * h.x + h.y * h.y).sqrt();
    let theta_h = r.atan2(h.z);
    let (c, s) = if r > 0.0 { (h.x / r, h.y / r) } else { (1.0, 0.0) };
    let tx = wi.x * c + wi.y * s;
    let dy = wi.y * c - wi.x * s;
    let dx = tx * h.z - wi.z * r;
    let dz = tx * r + wi.z * h.z;
    let theta_d = (dx * dx + dy * dy).sqrt().atan2(dz);
    let mut phi_d = dy.atan2(dx);
    if phi_d < 0.0 {
        phi_d += PI;
    }
    if phi_d >= PI {
        phi_d -= PI;
    }
    (theta_h, theta_d, phi_d)
}

/// [`half_diff`] over lanes: the same formulas with the lane type's atan2 (f32 lanes: within a
/// few ulps, so that a direction within rounding of a bin boundary may fall in the neighbouring
/// bin).
#[inline(always)]
pub fn half_diff_lanes<T: Real>(wi: V3<T>, wo: V3<T>) -> (T, T, T) {
    let h = (wi + wo).normalize_or(V3::c(0.0, 0.0, 1.0));
    let r = (h.x * h.x + h.y * h.y).sqrt();
    let theta_h = r.atan2(h.z);
    let off_axis = r.gt(T::zero());
    let c = T::select(off_axis, h.x / r, T::one());
    let s = T::select(off_axis, h.y / r, T::zero());
    let tx = wi.x.mul_add(c, wi.y * s);
    let dy = wi.y.mul_add(c, -(wi.x * s));
    let dx = tx.mul_add(h.z, -(wi.z * r));
    let dz = tx.mul_add(r, wi.z * h.z);
    let theta_d = (dx * dx + dy * dy).sqrt().atan2(dz);
    let mut phi_d = dy.atan2(dx);
    phi_d += T::c(PI).keep(phi_d.lt(T::zero()));
    phi_d -= T::c(PI).keep(phi_d.ge(T::c(PI)));
    (theta_h, theta_d, phi_d)
}

// ---------------------------------------------------------------------------------------------
// The table

/// A MERL table (Matusik et al. 2003): stored values per bin, red, green, blue, in f32; negative
/// marks a bin without data.
#[derive(Clone, PartialEq)]
pub struct MerlTable {
    pub(super) values: Vec<[f32; 3]>,
}

impl std::fmt::Debug for MerlTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MerlTable {{ {} bins, {} missing }}", self.values.len(), self.missing_bins())
    }
}

impl MerlTable {
    /// A table with every bin missing.
    pub fn empty() -> MerlTable {
        MerlTable { values: vec![[MISSING; 3]; BINS] }
    }

    /// A table from the BRDF value of each bin (None: missing), in bin-index order.
    pub fn from_fn(f: impl Fn(Bin) -> Option<Rgb> + Sync) -> MerlTable {
        use rayon::prelude::*;
        let values = (0..BINS)
            .into_par_iter()
            .map(|i| match f(Bin::from_index(i)) {
                Some(v) => to_stored(v),
                None => [MISSING; 3],
            })
            .collect();
        MerlTable { values }
    }

    /// The stored (unscaled) values of a bin.
    #[inline]
    pub fn stored(&self, bin: Bin) -> [f32; 3] {
        self.values[bin.index()]
    }

    /// Set a bin's BRDF value, or mark it missing.
    pub fn set(&mut self, bin: Bin, value: Option<Rgb>) {
        self.values[bin.index()] = match value {
            Some(v) => to_stored(v),
            None => [MISSING; 3],
        };
    }

    /// Set a bin's stored (unscaled) values by bin index.
    #[inline]
    pub(crate) fn set_stored(&mut self, index: usize, v: [f32; 3]) {
        self.values[index] = v;
    }

    /// The stored values in bin-index order.
    pub fn stored_values(&self) -> &[[f32; 3]] {
        &self.values
    }

    /// The BRDF value of a bin, None where any channel is missing.
    #[inline]
    pub fn value(&self, bin: Bin) -> Option<Rgb> {
        value_of(self.values[bin.index()])
    }

    /// Bins with a missing channel.
    pub fn missing_bins(&self) -> usize {
        self.values.iter().filter(|v| v.iter().any(|&c| c < 0.0)).count()
    }

    /// MERL's reference lookup: the raw BRDF value of the bin of (wi, wo), stored value times
    /// scale, negative where the bin is missing (as the reference reader returns it).
    #[inline]
    pub fn lookup_raw(&self, wi: Vec3, wo: Vec3) -> Rgb {
        let s = self.values[bin_of(wi, wo).index()];
        Rgb::new(s[0] as f64 * SCALE[0], s[1] as f64 * SCALE[1], s[2] as f64 * SCALE[2])
    }

    /// MERL's `lookup_brdf_val` interface: the raw value for incident angles (theta_in, phi_in)
    /// and outgoing angles (theta_out, phi_out), converted to vectors as the reader does.
    pub fn lookup_angles(&self, theta_in: f64, phi_in: f64, theta_out: f64, phi_out: f64) -> Rgb {
        let s = self.values[bin_of_angles(theta_in, phi_in, theta_out, phi_out).index()];
        Rgb::new(s[0] as f64 * SCALE[0], s[1] as f64 * SCALE[1], s[2] as f64 * SCALE[2])
    }

    /// [`Self::lookup_raw`] for many pairs: bins are found a block at a time and then gathered,
    /// so that the table reads of a block overlap. The slices must have the same length.
    pub fn lookup_raw_batch(&self, wi: &[Vec3], wo: &[Vec3], out: &mut [Rgb]) {
        assert!(wi.len() == wo.len() && wo.len() == out.len(), "lookup_raw_batch: slices of different lengths");
        self.gather(out, |k| bin_of(wi[k], wo[k]));
    }

    /// [`Self::lookup_angles`] for many (theta_in, phi_in, theta_out, phi_out), as
    /// [`Self::lookup_raw_batch`].
    pub fn lookup_angles_batch(&self, angles: &[[f64; 4]], out: &mut [Rgb]) {
        assert!(angles.len() == out.len(), "lookup_angles_batch: slices of different lengths");
        self.gather(out, |k| {
            let a = angles[k];
            bin_of_angles(a[0], a[1], a[2], a[3])
        });
    }

    #[inline]
    fn gather(&self, out: &mut [Rgb], bin: impl Fn(usize) -> Bin) {
        const BLOCK: usize = 64;
        let mut idx = [0usize; BLOCK];
        for (b, chunk) in out.chunks_mut(BLOCK).enumerate() {
            for (j, slot) in idx.iter_mut().enumerate().take(chunk.len()) {
                *slot = bin(b * BLOCK + j).index();
            }
            for (o, &i) in chunk.iter_mut().zip(&idx) {
                let s = self.values[i];
                *o = Rgb::new(s[0] as f64 * SCALE[0], s[1] as f64 * SCALE[1], s[2] as f64 * SCALE[2]);
            }
        }
    }

    /// The BRDF value of the bins at flat bin indices `idx` (integer-valued lanes), and the
    /// lanes where no channel is missing.
    #[inline(always)]
    fn gather_bins<T: Real>(&self, idx: T) -> (C3<T>, T::Mask) {
        let flat = self.values.as_flattened();
        let i = idx * T::c(3.0);
        let r = T::gather(flat, i);
        let g = T::gather(flat, i + T::one());
        let b = T::gather(flat, i + T::c(2.0));
        let ok = r.ge(T::zero()) & g.ge(T::zero()) & b.ge(T::zero());
        (C3([r * T::c(SCALE[0]), g * T::c(SCALE[1]), b * T::c(SCALE[2])]), ok)
    }

    /// [`Self::lookup`] over lanes, 0 where the bin is missing: the bins of [`half_diff_lanes`]
    /// (MERL's mapping: square root in theta_h, linear in theta_d and phi_d, clamped), the three
    /// channels read with `Real::gather`. Over f32 lanes a pair within rounding of a bin boundary
    /// may read the neighbouring bin; [`Self::lookup`] is the exact reference.
    #[inline(always)]
    pub fn lookup_lanes<T: Real>(&self, wi: V3<T>, wo: V3<T>) -> C3<T> {
        let (th, td, pd) = half_diff_lanes(wi, wo);
        let ih = ((th * T::c(1.0 / FRAC_PI_2)).safe_sqrt() * T::c(THETA_H_RES as f64))
            .floor()
            .clamp(T::zero(), T::c((THETA_H_RES - 1) as f64));
        let id = (td * T::c(THETA_D_RES as f64 / FRAC_PI_2)).floor().clamp(T::zero(), T::c((THETA_D_RES - 1) as f64));
        let ip = (pd * T::c(PHI_D_RES as f64 / PI)).floor().clamp(T::zero(), T::c((PHI_D_RES - 1) as f64));
        let idx = (ih * T::c(THETA_D_RES as f64) + id).mul_add(T::c(PHI_D_RES as f64), ip);
        let (v, ok) = self.gather_bins(idx);
        v.keep(ok & th.is_finite() & td.is_finite() & pd.is_finite())
    }

    /// [`Self::lookup_interpolated`] over lanes, 0 where every neighbour is missing.
    #[inline(always)]
    pub fn lookup_interpolated_lanes<T: Real>(&self, wi: V3<T>, wo: V3<T>) -> C3<T> {
        let (th, td, pd) = half_diff_lanes(wi, wo);
        let finite = th.is_finite() & td.is_finite() & pd.is_finite();
        let uh = (th.max(T::zero()) * T::c(1.0 / FRAC_PI_2)).safe_sqrt() * T::c(THETA_H_RES as f64) - T::c(0.5);
        let ud = td * T::c(THETA_D_RES as f64 / FRAC_PI_2) - T::c(0.5);
        let up = pd * T::c(PHI_D_RES as f64 / PI) - T::c(0.5);
        let (h, d, p) =
            (lerp_axis(uh, THETA_H_RES, false), lerp_axis(ud, THETA_D_RES, false), lerp_axis(up, PHI_D_RES, true));
        let mut sum = C3::zero();
        let mut wsum = T::zero();
        for (bh, wh) in h {
            for (bd, wd) in d {
                let row = (bh * T::c(THETA_D_RES as f64) + bd) * T::c(PHI_D_RES as f64);
                for (bp, wp) in p {
                    let w = wh * wd * wp;
                    let (v, ok) = self.gather_bins(row + bp);
                    let w = w.keep(ok & w.gt(T::zero()));
                    sum = sum + v.scale(w);
                    wsum += w;
                }
            }
        }
        let any = wsum.gt(T::zero()) & finite;
        sum.scale(T::select(any, wsum, T::one()).recip()).keep(any)
    }

    /// The value of the nearest bin (MERL's lookup), None where it is missing.
    #[inline]
    pub fn lookup(&self, wi: Vec3, wo: Vec3) -> Option<Rgb> {
        self.value(bin_of(wi, wo))
    }

    /// Trilinear interpolation between the centres of the bins around (wi, wo) in (sqrt theta_h,
    /// theta_d, phi_d) coordinates, clamped at the ends of theta_h and theta_d and periodic in
    /// phi_d (period pi); missing neighbours are left out and the weights renormalised.
    pub fn lookup_interpolated(&self, wi: Vec3, wo: Vec3) -> Option<Rgb> {
        let (th, td, pd) = half_diff(wi, wo);
        if !(th.is_finite() && td.is_finite() && pd.is_finite()) {
            return None;
        }
        let uh = (th.max(0.0) / FRAC_PI_2).sqrt() * THETA_H_RES as f64 - 0.5;
        let ud = td / FRAC_PI_2 * THETA_D_RES as f64 - 0.5;
        let up = pd / PI * PHI_D_RES as f64 - 0.5;
        let axis = |u: f64, n: usize, periodic: bool| -> [(usize, f64); 2] {
            let f = u.floor();
            let t = u - f;
            let (a, b) = (f as i64, f as i64 + 1);
            let fix = |k: i64| {
                if periodic { k.rem_euclid(n as i64) as usize } else { k.clamp(0, n as i64 - 1) as usize }
            };
            [(fix(a), 1.0 - t), (fix(b), t)]
        };
        let (ah, ad, ap) = (axis(uh, THETA_H_RES, false), axis(ud, THETA_D_RES, false), axis(up, PHI_D_RES, true));
        let mut sum = Rgb::ZERO;
        let mut wsum = 0.0;
        for &(h, wh) in &ah {
            for &(d, wd) in &ad {
                for &(p, wp) in &ap {
                    let w = wh * wd * wp;
                    if w <= 0.0 {
                        continue;
                    }
                    if let Some(v) = self.value(Bin { theta_h: h, theta_d: d, phi_d: p }) {
                        sum += v * w;
                        wsum += w;
                    }
                }
            }
        }
        if wsum > 0.0 { Some(sum / wsum) } else { None }
    }
}

/// The two bins around coordinate `u` (bin centres at integers) of an axis of `n` bins, clamped
/// at the ends or periodic, with their linear weights.
#[inline(always)]
fn lerp_axis<T: Real>(u: T, n: usize, periodic: bool) -> [(T, T); 2] {
    let f = u.floor();
    let t = u - f;
    [(fix_index(f, n, periodic), T::one() - t), (fix_index(f + T::one(), n, periodic), t)]
}

/// Bin `k` (integer-valued) of an axis of `n` bins: wrapped into [0, n) or clamped to it.
#[inline(always)]
fn fix_index<T: Real>(k: T, n: usize, periodic: bool) -> T {
    let nn = T::c(n as f64);
    if periodic { k - nn * (k / nn).floor() } else { k.clamp(T::zero(), T::c((n - 1) as f64)) }
}

#[inline]
pub(super) fn to_stored(v: Rgb) -> [f32; 3] {
    let mut s = [0f32; 3];
    for c in 0..3 {
        // At most MAX_VALUE, the largest value every channel can store in f32.
        let x = v[c].min(crate::measured::MAX_VALUE) / SCALE[c];
        s[c] = if x.is_finite() { (x.max(0.0) as f32).min(f32::MAX) } else { MISSING };
    }
    s
}

#[inline]
fn value_of(s: [f32; 3]) -> Option<Rgb> {
    if s[0] < 0.0 || s[1] < 0.0 || s[2] < 0.0 {
        None
    } else {
        Some(Rgb::new(s[0] as f64 * SCALE[0], s[1] as f64 * SCALE[1], s[2] as f64 * SCALE[2]))
    }
}
