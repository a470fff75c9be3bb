//! The fast exact mapping: the bin of MERL's reference lookup for every input, without most of
//! its trigonometry (see the module documentation of `merl`).

use super::reference::{reference_bin, reference_bin_angles, reference_theta_d_index, reference_theta_h_index};
use super::{Bin, PHI_D_RES};
use crate::geometry::Vec3;
use crate::math::{FRAC_PI_2, PI};
use std::sync::OnceLock;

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
}
