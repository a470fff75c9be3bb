//! MERL's reference mapping from directions to bins, in the order of operations of the published
//! reader (BRDFRead.cpp), which decides the bin where rounding puts a direction on a boundary.

use super::{Bin, PHI_D_RES, THETA_D_RES, THETA_H_RES};
use crate::geometry::Vec3;
use crate::math::PI;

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

/// The reader's own conversion of spherical angles to a direction vector.
pub fn reference_direction(theta: f64, phi: f64) -> Vec3 {
    let s = theta.sin();
    Vec3::new(s * phi.cos(), s * phi.sin(), theta.cos())
}

/// The bin MERL's reader looks up for the angles (theta_in, phi_in, theta_out, phi_out).
pub fn reference_bin_angles(theta_in: f64, phi_in: f64, theta_out: f64, phi_out: f64) -> Bin {
    reference_bin(reference_direction(theta_in, phi_in), reference_direction(theta_out, phi_out))
}
