//! MERL half-angle tables: the `.binary` files of the MERL BRDF database (Matusik, Pfister, Brand
//! and McMillan 2003, "A Data-Driven Reflectance Model", ACM TOG 22(3)).
//!
//! # Format
//! Three little-endian int32 dimensions (90, 90, 180), then three blocks (red, green, blue) of
//! 90 * 90 * 180 little-endian float64: phi_d varies fastest, then theta_d, then theta_h. A stored
//! value times the channel's scale (1/1500, 1.15/1500, 1.66/1500) is the BRDF in 1/sr; a negative
//! value marks a bin without data. brdfkit keeps the stored values in f32 (17.5 MB a table).
//!
//! # Lookup
//! The half vector h = normalize(wi + wo) and the difference vector d (wi rotated so that h is the
//! normal: by -phi_h about z, then by -theta_h about y, Rusinkiewicz 1998) give the bins
//! - theta_h: floor(90 sqrt(theta_h / (pi/2))), the square-root mapping that samples the
//!   specular peak finely;
//! - theta_d: floor(90 theta_d / (pi/2));
//! - phi_d: floor(180 phi_d / pi) after folding phi_d into [0, pi) (phi_d and phi_d + pi give the
//!   same value by reciprocity);
//!
//! each clamped to the table. [`reference_bin`] evaluates this mapping in the order of operations
//! of MERL's published reader (BRDFRead.cpp), which decides the bin where rounding puts a
//! direction on a bin boundary. [`bin_of`], used by the default lookup, gets the same bin for
//! every input without most of the trigonometry: theta_h through exact thresholds on h.z (the
//! reader's h.z is reproduced bit for bit), theta_d and phi_d from dot products, with a guard band
//! around each boundary, wide enough to cover the difference between the two evaluations, inside
//! which it falls back to the reference arithmetic.
//!
//! MERL's `in` direction is `wi` (towards the light) and `out` is `wo`.

use super::{MeasuredError, write_atomically};
use crate::bxdf::{BsdfSample, BxdfFlags, Model, Sampled, TransportMode, per_lane};
use crate::geometry::{Vec2, Vec3};
use crate::lanes::{C3, Real, V3};
use crate::math::{FRAC_PI_2, PI};
use crate::spectrum::Rgb;
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// Bins in theta_h.
pub const THETA_H_RES: usize = 90;
/// Bins in theta_d.
pub const THETA_D_RES: usize = 90;
/// Bins in phi_d (over [0, pi)).
pub const PHI_D_RES: usize = 180;
/// Bins of a table.
pub const BINS: usize = THETA_H_RES * THETA_D_RES * PHI_D_RES;
/// Stored value times this is the BRDF, per channel (MERL's RED/GREEN/BLUE_SCALE).
pub const SCALE: [f64; 3] = [1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0];
/// Size of a `.binary` file: the header and three blocks of f64.
pub const FILE_BYTES: u64 = 12 + 3 * 8 * BINS as u64;
/// The stored value of a bin without data.
pub const MISSING: f32 = -1.0;

const CHANNELS: [&str; 3] = ["red", "green", "blue"];

/// One bin of a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Bin {
    pub theta_h: usize,
    pub theta_d: usize,
    pub phi_d: usize,
}

impl Bin {
    /// Position in a channel block.
    #[inline]
    pub fn index(self) -> usize {
        (self.theta_h * THETA_D_RES + self.theta_d) * PHI_D_RES + self.phi_d
    }

    pub fn from_index(i: usize) -> Bin {
        Bin { theta_h: i / (THETA_D_RES * PHI_D_RES), theta_d: (i / PHI_D_RES) % THETA_D_RES, phi_d: i % PHI_D_RES }
    }

    /// (theta_h, theta_d, phi_d) of the bin's centre, in radians: the centre in the square-root
    /// coordinate for theta_h.
    pub fn centre(self) -> (f64, f64, f64) {
        let u = (self.theta_h as f64 + 0.5) / THETA_H_RES as f64;
        (
            u * u * FRAC_PI_2,
            (self.theta_d as f64 + 0.5) / THETA_D_RES as f64 * FRAC_PI_2,
            (self.phi_d as f64 + 0.5) / PHI_D_RES as f64 * PI,
        )
    }
}

/// The unit directions (wi, wo) with half-vector polar angle `theta_h` (azimuth 0) and difference
/// angles `theta_d`, `phi_d`: the inverse of the half/difference change of coordinates.
pub fn directions(theta_h: f64, theta_d: f64, phi_d: f64) -> (Vec3, Vec3) {
    let (sd, cd) = theta_d.sin_cos();
    let (sp, cp) = phi_d.sin_cos();
    let d = Vec3::new(sd * cp, sd * sp, cd);
    let (sh, ch) = theta_h.sin_cos();
    // Rotate d by +theta_h about y: the difference frame back to the local frame.
    let wi = Vec3::new(d.x * ch + d.z * sh, d.y, d.z * ch - d.x * sh);
    let h = Vec3::new(sh, 0.0, ch);
    let wo = 2.0 * wi.dot(h) * h - wi;
    (wi, wo)
}

// ---------------------------------------------------------------------------------------------
// The reference mapping

/// The reader's normalisation: divide each component by the length.
#[inline]
fn ref_normalize(v: Vec3) -> Vec3 {
    let len = (v.x * v.x + v.y * v.y + v.z * v.z).sqrt();
    Vec3::new(v.x / len, v.y / len, v.z / len)
}

/// Rodrigues' rotation of `v` by `angle` about the unit `axis`, term by term:
/// v cos + axis (axis . v)(1 - cos) + (axis x v) sin.
#[inline]
fn rodrigues(v: Vec3, axis: Vec3, angle: f64) -> Vec3 {
    let (c, s) = (angle.cos(), angle.sin());
    let k = (axis.x * v.x + axis.y * v.y + axis.z * v.z) * (1.0 - c);
    let cross = Vec3::new(axis.y * v.z - axis.z * v.y, axis.z * v.x - axis.x * v.z, axis.x * v.y - axis.y * v.x);
    Vec3::new(
        v.x * c + axis.x * k + cross.x * s,
        v.y * c + axis.y * k + cross.y * s,
        v.z * c + axis.z * k + cross.z * s,
    )
}

/// (theta_h, phi_h, theta_d, phi_d) as MERL's reader computes them from the direction vectors
/// `wi` and `wo` (not necessarily unit): the half vector from the raw sum, the difference vector
/// by two rotations of the normalised `wi`.
pub fn reference_half_diff(wi: Vec3, wo: Vec3) -> (f64, f64, f64, f64) {
    let i = ref_normalize(wi);
    let h = ref_normalize(Vec3::new((wi.x + wo.x) / 2.0, (wi.y + wo.y) / 2.0, (wi.z + wo.z) / 2.0));
    let theta_h = h.z.acos();
    let phi_h = h.y.atan2(h.x);
    let t = rodrigues(i, Vec3::Z, -phi_h);
    let d = rodrigues(t, Vec3::Y, -theta_h);
    (theta_h, phi_h, d.z.acos(), d.y.atan2(d.x))
}

/// C's conversion of a double to int for the values these mappings produce (NaN gives 0 after
/// the clamps, as the reader's does on x86-64).
#[inline]
fn trunc_index(v: f64, n: usize) -> usize {
    if v.is_nan() || v < 0.0 { 0 } else { (v as usize).min(n - 1) }
}

/// theta_h bin of MERL's reader: 0 for theta_h <= 0, else floor(sqrt(theta_h / (pi/2) * 90 * 90)).
#[inline]
pub fn reference_theta_h_index(theta_h: f64) -> usize {
    if theta_h <= 0.0 {
        return 0;
    }
    trunc_index(((theta_h / (PI / 2.0)) * THETA_H_RES as f64 * THETA_H_RES as f64).sqrt(), THETA_H_RES)
}

/// theta_d bin of MERL's reader: floor(theta_d / (pi/2) * 90).
#[inline]
pub fn reference_theta_d_index(theta_d: f64) -> usize {
    trunc_index(theta_d / (PI * 0.5) * THETA_D_RES as f64, THETA_D_RES)
}

/// phi_d bin of MERL's reader: phi_d + pi if negative, then floor(phi_d / pi * 180).
#[inline]
pub fn reference_phi_d_index(phi_d: f64) -> usize {
    let p = if phi_d < 0.0 { phi_d + PI } else { phi_d };
    trunc_index(p / PI * PHI_D_RES as f64, PHI_D_RES)
}

/// The bin MERL's reference reader looks up for the directions `wi` and `wo`.
pub fn reference_bin(wi: Vec3, wo: Vec3) -> Bin {
    let (th, _, td, pd) = reference_half_diff(wi, wo);
    Bin { theta_h: reference_theta_h_index(th), theta_d: reference_theta_d_index(td), phi_d: reference_phi_d_index(pd) }
}

/// The bin MERL's reader looks up for the angles (theta_in, phi_in, theta_out, phi_out), as
/// [`reference_bin_angles`], without calling libm: directions from polynomial sin and cos (within
/// a few ulps of the reader's) and the azimuth difference, guarded as [`bin_of`] is and on h.z
/// too.
#[inline]
pub fn bin_of_angles(theta_in: f64, phi_in: f64, theta_out: f64, phi_out: f64) -> Bin {
    // The bins depend on the azimuths only through their difference: rotate phi_in to 0 (the
    // vectors then differ from the reader's by a rotation plus ~1e-15, inside the guards).
    let (Some((sti, cti)), Some((sto, cto)), Some((sd, cd))) =
        (sin_cos_approx(theta_in), sin_cos_approx(theta_out), sin_cos_approx(phi_out - phi_in))
    else {
        return reference_bin_angles_cold(theta_in, phi_in, theta_out, phi_out);
    };
    let wi = Vec3::new(sti, 0.0, cti);
    let wo = Vec3::new(sto * cd, sto * sd, cto);
    match fast_bin(wi, wo, 1e-13) {
        Some(b) => b,
        None => reference_bin_angles_cold(theta_in, phi_in, theta_out, phi_out),
    }
}

#[cold]
#[inline(never)]
fn reference_bin_angles_cold(theta_in: f64, phi_in: f64, theta_out: f64, phi_out: f64) -> Bin {
    reference_bin_angles(theta_in, phi_in, theta_out, phi_out)
}

#[cold]
#[inline(never)]
fn reference_bin_cold(wi: Vec3, wo: Vec3) -> Bin {
    reference_bin(wi, wo)
}

/// The reader's own conversion of spherical angles to a direction vector.
pub fn reference_direction(theta: f64, phi: f64) -> Vec3 {
    let s = theta.sin();
    Vec3::new(s * phi.cos(), s * phi.sin(), theta.cos())
}

/// The bin MERL's reader looks up for the angles (theta_in, phi_in, theta_out, phi_out).
pub fn reference_bin_angles(theta_in: f64, phi_in: f64, theta_out: f64, phi_out: f64) -> Bin {
    reference_bin(reference_direction(theta_in, phi_in), reference_direction(theta_out, phi_out))
}

// ---------------------------------------------------------------------------------------------
// The fast mapping

/// Exact thresholds of the reader's theta_h and theta_d bins in terms of cos: bin >= k exactly
/// when the cosine is <= `t[k]` (t[0] = +inf, t[90] = -inf).
struct Thresholds {
    theta_h: [f64; 91],
    theta_d: [f64; 91],
}

/// f64 to an integer with the same order (-0 and +0 both map to 0).
#[inline]
fn ordered(x: f64) -> i64 {
    let b = x.to_bits();
    if b >> 63 == 0 { b as i64 } else { -((b & !(1u64 << 63)) as i64) }
}

#[inline]
fn from_ordered(k: i64) -> f64 {
    if k >= 0 { f64::from_bits(k as u64) } else { -f64::from_bits((-k) as u64) }
}

/// The largest x in [-1, 1] with index(x) >= k, for an index non-increasing in x.
fn threshold(index: &dyn Fn(f64) -> usize, k: usize) -> f64 {
    let (mut lo, mut hi) = (ordered(-1.0), ordered(1.0));
    if index(1.0) >= k {
        return 1.0;
    }
    if index(-1.0) < k {
        return f64::NEG_INFINITY;
    }
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if index(from_ordered(mid)) >= k {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    from_ordered(lo)
}

fn thresholds() -> &'static Thresholds {
    static T: OnceLock<Thresholds> = OnceLock::new();
    T.get_or_init(|| {
        let mut t = Thresholds { theta_h: [0.0; 91], theta_d: [0.0; 91] };
        let ih = |z: f64| reference_theta_h_index(z.acos());
        let id = |z: f64| reference_theta_d_index(z.acos());
        t.theta_h[0] = f64::INFINITY;
        t.theta_d[0] = f64::INFINITY;
        t.theta_h[90] = f64::NEG_INFINITY;
        t.theta_d[90] = f64::NEG_INFINITY;
        for k in 1..90 {
            t.theta_h[k] = threshold(&ih, k);
            t.theta_d[k] = threshold(&id, k);
        }
        t
    })
}

/// The largest k with z <= t[k] (t non-increasing, t[0] = +inf), without branches.
#[inline]
fn search(t: &[f64; 91], z: f64) -> usize {
    let mut k = 0usize;
    for step in [64usize, 32, 16, 8, 4, 2, 1] {
        let j = (k + step).min(90);
        k = if z <= t[j] { j } else { k };
    }
    k.min(89)
}

/// atan(x) for |x| <= 1 with absolute error below 1e-5 (Abramowitz and Stegun 4.4.47).
#[inline]
fn atan_unit(x: f64) -> f64 {
    let x2 = x * x;
    x * (0.999_866_0 + x2 * (-0.330_299_5 + x2 * (0.180_141_0 + x2 * (-0.085_133_0 + x2 * 0.020_835_1))))
}

/// Angle of (x, y) for y > 0, in (0, pi), with absolute error below 1e-5 (written with selects
/// rather than branches: the quadrant is unpredictable).
#[inline]
fn angle_upper(x: f64, y: f64) -> f64 {
    let swap = x.abs() < y;
    let q = if swap { x / y } else { y / x };
    let a = atan_unit(q);
    let base = if swap {
        FRAC_PI_2
    } else if x > 0.0 {
        0.0
    } else {
        PI
    };
    if swap { base - a } else { base + a }
}

/// Error bound of `angle_upper`, with margin.
const ANGLE_APPROX_ERROR: f64 = 2e-5;

/// The bin of MERL's reference lookup for `wi` and `wo` (see the module documentation); equal to
/// [`reference_bin`] for every input.
#[inline]
pub fn bin_of(wi: Vec3, wo: Vec3) -> Bin {
    match fast_bin(wi, wo, 0.0) {
        Some(b) => b,
        None => reference_bin_cold(wi, wo),
    }
}

/// sin and cos of `x` for |x| < 2^20, within a few ulps of the correctly rounded values: Cody and
/// Waite's reduction by pi/2 with fdlibm's split of pi/2, then Taylor polynomials on
/// [-pi/4, pi/4] (truncation error below 1e-19).
#[inline]
fn sin_cos_approx(x: f64) -> Option<(f64, f64)> {
    if !(x.abs() < 1_048_576.0) {
        return None;
    }
    const PIO2_1: f64 = 1.570_796_326_734_125_6; // 0x1.921fb544p+0: the first 33 bits of pi/2
    const PIO2_1T: f64 = 6.077_100_506_506_192e-11; // pi/2 - PIO2_1
    // Round to nearest by truncation (a conversion instruction rather than a libm call).
    let k = ((x * std::f64::consts::FRAC_2_PI) + 0.5f64.copysign(x)) as i64 as f64;
    let r = (x - k * PIO2_1) - k * PIO2_1T;
    let r2 = r * r;
    // 1/(2n+1)! and 1/(2n)!, alternating in sign.
    const S: [f64; 9] = [
        1.0,
        -0.16666666666666666,
        0.008333333333333333,
        -0.0001984126984126984,
        2.7557319223985893e-06,
        -2.505210838544172e-08,
        1.6059043836821613e-10,
        -7.647163731819816e-13,
        2.8114572543455206e-15,
    ];
    const C: [f64; 10] = [
        1.0,
        -0.5,
        0.041666666666666664,
        -0.001388888888888889,
        2.48015873015873e-05,
        -2.755731922398589e-07,
        2.08767569878681e-09,
        -1.1470745597729725e-11,
        4.779477332387385e-14,
        -1.5619206968586225e-16,
    ];
    // Estrin's scheme: shorter dependency chains than Horner's.
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let sp =
        (S[0] + S[1] * r2) + r4 * (S[2] + S[3] * r2) + r8 * ((S[4] + S[5] * r2) + r4 * (S[6] + S[7] * r2) + r8 * S[8]);
    let cp = (C[0] + C[1] * r2)
        + r4 * (C[2] + C[3] * r2)
        + r8 * ((C[4] + C[5] * r2) + r4 * (C[6] + C[7] * r2) + r8 * (C[8] + C[9] * r2));
    let (s, c) = (r * sp, cp);
    // The quadrant, with selects rather than branches (it is unpredictable).
    let q = (k as i64) & 3;
    let (a, b) = if q & 1 == 1 { (c, s) } else { (s, c) };
    let sin_sign = if q & 2 == 2 { -1.0 } else { 1.0 };
    let cos_sign = if (q + 1) & 2 == 2 { -1.0 } else { 1.0 };
    Some((a * sin_sign, b * cos_sign))
}

/// The bin without the reference arithmetic, or `None` where the input is within the guard band
/// of a boundary (or degenerate). With `hz_guard` = 0 the inputs must be the reader's own
/// vectors (h.z is then exact); otherwise they may differ from them by ~1e-15 and h.z is guarded
/// too.
#[inline]
fn fast_bin(wi: Vec3, wo: Vec3, hz_guard: f64) -> Option<Bin> {
    // h.z exactly as the reader computes it; everything else only to within the guard band.
    let hr = Vec3::new((wi.x + wo.x) / 2.0, (wi.y + wo.y) / 2.0, (wi.z + wo.z) / 2.0);
    let rr2 = hr.x * hr.x + hr.y * hr.y;
    let len_h = (rr2 + hr.z * hr.z).sqrt();
    let hz = hr.z / len_h;
    let inv_i = 1.0 / (wi.x * wi.x + wi.y * wi.y + wi.z * wi.z).sqrt();
    let i = wi * inv_i;
    if !(hz.abs() <= 1.0 && i.is_finite()) {
        return None;
    }
    let t = thresholds();
    let theta_h = search(&t.theta_h, hz);
    if hz_guard > 0.0 && ((hz - t.theta_h[theta_h]).abs() < hz_guard || (hz - t.theta_h[theta_h + 1]).abs() < hz_guard)
    {
        return None;
    }
    let rr = rr2.sqrt();
    let r = rr / len_h;
    if !(r > 1e-6) {
        return None;
    }
    // The reader rotates by acos(h.z), whose sine differs from r by up to ~2e-16 / r; its
    // difference vector differs from the one below by less than ~5e-15 + 3e-16 / r.
    let inv_rr = 1.0 / rr;
    let guard = 1e-13 + 1e-14 * len_h * inv_rr;
    let (c, s) = (hr.x * inv_rr, hr.y * inv_rr);
    let tx = i.x * c + i.y * s;
    let dy = i.y * c - i.x * s;
    let dx = tx * hz - i.z * r;
    let dz = tx * r + i.z * hz;
    let theta_d = search(&t.theta_d, dz);
    let near_d = (dz - t.theta_d[theta_d]).abs() < guard || (dz - t.theta_d[theta_d + 1]).abs() < guard;
    let rho2 = dx * dx + dy * dy;
    if near_d || !(rho2 > 1e-12) || dy.abs() < guard {
        return None;
    }
    let rho = rho2.sqrt();
    let sign = 1f64.copysign(dy);
    let v = angle_upper(dx * sign, dy * sign) * (PHI_D_RES as f64 / PI);
    // Within (approximation error + 2 guard / rho) of a boundary, in bins, times rho.
    let margin_rho = (ANGLE_APPROX_ERROR * rho + 2.0 * guard) * (PHI_D_RES as f64 / PI);
    let k = v as u32 as f64; // v > 0: truncation is floor
    if (v - k) * rho < margin_rho || (k + 1.0 - v) * rho < margin_rho {
        return None;
    }
    Some(Bin { theta_h, theta_d, phi_d: (k as usize).min(PHI_D_RES - 1) })
}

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

// ---------------------------------------------------------------------------------------------
// The table

/// A MERL table (Matusik et al. 2003): stored values per bin, red, green, blue, in f32; negative
/// marks a bin without data.
#[derive(Clone, PartialEq)]
pub struct MerlTable {
    values: Vec<[f32; 3]>,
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

    /// Parse a `.binary` file's bytes; `name` names it in errors.
    pub fn from_bytes(bytes: &[u8], name: &str) -> Result<MerlTable, MeasuredError> {
        let n = check_header(bytes.get(..12.min(bytes.len())).unwrap_or(&[]), bytes.len() as u64, name)?;
        let body = &bytes[12..];
        let mut values = vec![[0f32; 3]; n];
        for (c, block) in body.chunks_exact(8 * n).enumerate().take(3) {
            for (k, (slot, raw)) in values.iter_mut().zip(block.chunks_exact(8)).enumerate() {
                slot[c] = convert(raw, c, k, name)?;
            }
        }
        Ok(MerlTable { values })
    }

    /// Read a `.binary` file.
    pub fn read(path: &Path) -> Result<MerlTable, MeasuredError> {
        use std::io::Read;
        let name = path.display().to_string();
        let mut f = std::fs::File::open(path).map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
        let meta = f.metadata().map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
        if meta.is_dir() {
            return Err(MeasuredError::new(name, "is a folder, not a MERL table"));
        }
        let mut header = [0u8; 12];
        let mut got = 0;
        while got < 12 {
            match f.read(&mut header[got..]) {
                Ok(0) => break,
                Ok(k) => got += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(MeasuredError::io(path, "cannot read", &e)),
            }
        }
        let n = check_header(&header[..got], meta.len(), &name)?;
        // The file's size is now known to be exactly the table's.
        let mut body = Vec::with_capacity(24 * n);
        (&mut f)
            .take(24 * n as u64 + 1)
            .read_to_end(&mut body)
            .map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
        if body.len() != 24 * n {
            return Err(MeasuredError::new(
                name,
                format!("the file changed while being read ({} bytes of table data, {} expected)", body.len(), 24 * n),
            ));
        }
        let mut values = vec![[0f32; 3]; n];
        for (c, block) in body.chunks_exact(8 * n).enumerate() {
            for (k, (slot, raw)) in values.iter_mut().zip(block.chunks_exact(8)).enumerate() {
                slot[c] = convert(raw, c, k, &name)?;
            }
        }
        Ok(MerlTable { values })
    }

    /// The `.binary` encoding of the table.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(FILE_BYTES as usize);
        self.encode(&mut out).expect("writing to memory cannot fail");
        out
    }

    fn encode(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        for d in [THETA_H_RES, THETA_D_RES, PHI_D_RES] {
            w.write_all(&(d as i32).to_le_bytes())?;
        }
        let mut buf = Vec::with_capacity(8 * 4096);
        for c in 0..3 {
            for chunk in self.values.chunks(4096) {
                buf.clear();
                for v in chunk {
                    let x = if v[c] < 0.0 { -1.0 } else { v[c] as f64 };
                    buf.extend_from_slice(&x.to_le_bytes());
                }
                w.write_all(&buf)?;
            }
        }
        Ok(())
    }

    /// Write a `.binary` file (through a temporary file renamed into place).
    pub fn write(&self, path: &Path) -> Result<(), MeasuredError> {
        write_atomically(path, |w| self.encode(w))
    }
}

#[inline]
fn to_stored(v: Rgb) -> [f32; 3] {
    let mut s = [0f32; 3];
    for c in 0..3 {
        let x = v[c] / SCALE[c];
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

/// Validate the header (`header` holds up to its first 12 bytes) against the file's size;
/// returns the number of bins.
fn check_header(header: &[u8], file_len: u64, name: &str) -> Result<usize, MeasuredError> {
    let bad = |p: String| MeasuredError::new(name, p);
    if header.len() < 12 {
        return Err(bad(format!(
            "truncated: {file_len} bytes, shorter than the 12-byte header of three int32 dimensions"
        )));
    }
    let d: Vec<i32> = header.chunks_exact(4).map(|b| i32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    if let Some(k) = d.iter().position(|&x| x <= 0) {
        return Err(bad(format!(
            "dimension {} is {} (dimensions {} x {} x {}; a MERL table has 90 x 90 x 180)",
            k + 1,
            d[k],
            d[0],
            d[1],
            d[2]
        )));
    }
    let n = (d[0] as u64).checked_mul(d[1] as u64).and_then(|x| x.checked_mul(d[2] as u64));
    let bytes = n.and_then(|n| n.checked_mul(24)).and_then(|b| b.checked_add(12));
    let Some(bytes) = bytes else {
        return Err(bad(format!(
            "dimensions {} x {} x {} overflow: their product times 24 bytes does not fit in 64 bits",
            d[0], d[1], d[2]
        )));
    };
    if (d[0] as usize, d[1] as usize, d[2] as usize) != (THETA_H_RES, THETA_D_RES, PHI_D_RES) {
        return Err(bad(format!(
            "dimensions {} x {} x {} ({bytes} bytes of data); a MERL table has 90 x 90 x 180",
            d[0], d[1], d[2]
        )));
    }
    if file_len < FILE_BYTES {
        return Err(bad(format!("truncated: {file_len} bytes, a 90 x 90 x 180 table needs {FILE_BYTES}")));
    }
    if file_len > FILE_BYTES {
        return Err(bad(format!(
            "oversized: {file_len} bytes, a 90 x 90 x 180 table has {FILE_BYTES} ({} trailing bytes)",
            file_len - FILE_BYTES
        )));
    }
    Ok(BINS)
}

#[inline]
fn convert(raw: &[u8], channel: usize, k: usize, name: &str) -> Result<f32, MeasuredError> {
    let v = f64::from_le_bytes([raw[0], raw[1], raw[2], raw[3], raw[4], raw[5], raw[6], raw[7]]);
    if v.is_finite() && v.abs() <= f32::MAX as f64 {
        return Ok(if v < 0.0 { MISSING } else { v as f32 });
    }
    let b = Bin::from_index(k);
    let what = if v.is_nan() {
        "NaN".to_string()
    } else if v.is_infinite() {
        format!("{v}")
    } else {
        format!("{v:e}, beyond the range of f32")
    };
    Err(MeasuredError::new(
        name,
        format!(
            "{} value #{k} (theta_h bin {}, theta_d bin {}, phi_d bin {}) is {what}",
            CHANNELS[channel], b.theta_h, b.theta_d, b.phi_d
        ),
    ))
}

// ---------------------------------------------------------------------------------------------
// The BxDF

/// A measured isotropic BRDF over a MERL table (pbrt-v2's `RegularHalfangleBRDF`), importance
/// sampled through a tabulated half-vector distribution (see [`super::sampling`]).
#[derive(Clone)]
pub struct TableBxdf {
    table: Arc<MerlTable>,
    interpolate: bool,
    sampler: Arc<OnceLock<super::sampling::HalfVectorSampler>>,
}

impl std::fmt::Debug for TableBxdf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "TableBxdf {{ {:?}, interpolate: {} }}", self.table, self.interpolate)
    }
}

impl PartialEq for TableBxdf {
    fn eq(&self, o: &TableBxdf) -> bool {
        self.interpolate == o.interpolate && (Arc::ptr_eq(&self.table, &o.table) || self.table == o.table)
    }
}

impl TableBxdf {
    pub fn new(table: Arc<MerlTable>, interpolate: bool) -> TableBxdf {
        TableBxdf { table, interpolate, sampler: Arc::new(OnceLock::new()) }
    }

    pub fn table(&self) -> &Arc<MerlTable> {
        &self.table
    }

    pub fn interpolates(&self) -> bool {
        self.interpolate
    }

    /// The sampling distribution, built on first use.
    pub fn sampler(&self) -> &super::sampling::HalfVectorSampler {
        self.sampler.get_or_init(|| super::sampling::HalfVectorSampler::build(&|wo, wi| self.eval(wo, wi)))
    }

    /// f for unit directions in the upper hemisphere; missing bins give 0.
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return Rgb::ZERO;
        }
        let v = if self.interpolate { self.table.lookup_interpolated(wi, wo) } else { self.table.lookup(wi, wo) };
        v.unwrap_or(Rgb::ZERO)
    }
}

impl TableBxdf {
    fn sample_scalar(&self, wo: Vec3, uc: f64, u: Vec2) -> Option<BsdfSample> {
        if !(wo.z > 0.0) {
            return None;
        }
        let (wi, pdf) = self.sampler().sample(wo, uc, u)?;
        Some(BsdfSample { wi, f: self.eval(wo, wi), pdf, flags: BxdfFlags::GLOSSY_REFLECTION, eta: 1.0 })
    }
    fn pdf_scalar(&self, wo: Vec3, wi: Vec3) -> f64 {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return 0.0;
        }
        self.sampler().pdf(wo, wi)
    }
}

impl Model for TableBxdf {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::GLOSSY_REFLECTION | BxdfFlags::DIFFUSE
    }
    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        per_lane::eval(wo, wi, |o, i| TableBxdf::eval(self, o, i))
    }
    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        per_lane::density(wo, wi, |o, i| self.pdf_scalar(o, i))
    }
    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], _mode: TransportMode) -> Sampled<T> {
        per_lane::sample(wo, uc, u, |o, c, u| self.sample_scalar(o, c, u))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Sampler, sample_uniform_hemisphere};

    #[test]
    fn thresholds_reproduce_the_reference_indices() {
        let t = thresholds();
        for k in 1..90 {
            let x = t.theta_h[k];
            assert!(reference_theta_h_index(x.acos()) >= k);
            let next = from_ordered(ordered(x) + 1);
            assert!(reference_theta_h_index(next.acos()) < k, "k {k}");
            let x = t.theta_d[k];
            assert!(reference_theta_d_index(x.acos()) >= k);
            assert!(reference_theta_d_index(from_ordered(ordered(x) + 1).acos()) < k);
        }
    }

    #[test]
    fn fast_bins_equal_reference_bins() {
        let mut s = Sampler::new(5, 1);
        let mut fallbacks = 0;
        for _ in 0..200_000 {
            let wi = sample_uniform_hemisphere(s.next_2d());
            let wo = sample_uniform_hemisphere(s.next_2d());
            if fast_bin(wi, wo, 0.0).is_none() {
                fallbacks += 1;
            }
            assert_eq!(bin_of(wi, wo), reference_bin(wi, wo), "wi {wi} wo {wo}");
        }
        assert!(fallbacks < 2000, "{fallbacks} fallbacks");
    }

    #[test]
    fn polynomial_sin_cos_is_within_a_few_ulps() {
        let mut s = Sampler::new(2, 2);
        for _ in 0..200_000 {
            let x = (s.next_1d() - 0.5) * 40.0;
            let (a, b) = sin_cos_approx(x).unwrap();
            assert!((a - x.sin()).abs() <= 4e-16 && (b - x.cos()).abs() <= 4e-16, "{x}");
        }
        assert!(sin_cos_approx(f64::NAN).is_none() && sin_cos_approx(1e7).is_none());
    }

    #[test]
    fn centres_map_back_to_their_bins() {
        for i in (0..BINS).step_by(97) {
            let b = Bin::from_index(i);
            let (th, td, pd) = b.centre();
            let (wi, wo) = directions(th, td, pd);
            assert_eq!(bin_of(wi, wo), b);
            let (a, c, d) = half_diff(wi, wo);
            assert!((a - th).abs() < 1e-9 && (c - td).abs() < 1e-9 && (d - pd).abs() < 1e-9, "{b:?}");
        }
    }

    #[test]
    fn headers_are_checked() {
        let mut bytes = Vec::new();
        for d in [90i32, 90, 180] {
            bytes.extend_from_slice(&d.to_le_bytes());
        }
        let e = MerlTable::from_bytes(&bytes, "x.binary").unwrap_err();
        assert!(e.problem.contains("truncated"), "{e}");
        let e = MerlTable::from_bytes(&bytes[..7], "x.binary").unwrap_err();
        assert!(e.problem.contains("header"), "{e}");
        let mut big = Vec::new();
        for d in [i32::MAX, i32::MAX, i32::MAX] {
            big.extend_from_slice(&d.to_le_bytes());
        }
        let e = MerlTable::from_bytes(&big, "x.binary").unwrap_err();
        assert!(e.problem.contains("overflow"), "{e}");
    }
}
