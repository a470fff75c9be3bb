//! Directions and the local shading frame.
//!
//! Conventions used throughout brdfkit: in the local frame z is the shading normal and x the
//! tangent (the direction of `alpha_x` / `exponent_x` for anisotropic models). `wo` points towards
//! the viewer, `wi` towards the light; both point away from the surface.

use crate::math::PI;
pub use glam::{DVec2 as Vec2, DVec3 as Vec3};

#[inline]
pub fn cos_theta(w: Vec3) -> f64 {
    w.z
}
#[inline]
pub fn cos2_theta(w: Vec3) -> f64 {
    w.z * w.z
}
#[inline]
pub fn abs_cos_theta(w: Vec3) -> f64 {
    w.z.abs()
}
#[inline]
pub fn sin2_theta(w: Vec3) -> f64 {
    (1.0 - cos2_theta(w)).max(0.0)
}
#[inline]
pub fn sin_theta(w: Vec3) -> f64 {
    sin2_theta(w).sqrt()
}
#[inline]
pub fn tan_theta(w: Vec3) -> f64 {
    sin_theta(w) / cos_theta(w)
}
#[inline]
pub fn tan2_theta(w: Vec3) -> f64 {
    sin2_theta(w) / cos2_theta(w)
}

/// cos(phi) of a direction; 1 for directions along the normal.
#[inline]
pub fn cos_phi(w: Vec3) -> f64 {
    let s = sin_theta(w);
    if s == 0.0 { 1.0 } else { (w.x / s).clamp(-1.0, 1.0) }
}

/// sin(phi) of a direction; 0 for directions along the normal.
#[inline]
pub fn sin_phi(w: Vec3) -> f64 {
    let s = sin_theta(w);
    if s == 0.0 { 0.0 } else { (w.y / s).clamp(-1.0, 1.0) }
}

/// Azimuth of a direction in [0, 2 pi).
#[inline]
pub fn phi(w: Vec3) -> f64 {
    let p = w.y.atan2(w.x);
    if p < 0.0 { p + 2.0 * PI } else { p }
}

/// Polar angle of a unit direction, in [0, pi].
#[inline]
pub fn theta(w: Vec3) -> f64 {
    crate::math::safe_acos(w.z)
}

/// The unit direction with the given polar angle and azimuth.
#[inline]
pub fn spherical_direction(theta: f64, phi: f64) -> Vec3 {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    Vec3::new(st * cp, st * sp, ct)
}

/// The unit direction from sin/cos of theta and the azimuth.
#[inline]
pub fn spherical_direction_sc(sin_theta: f64, cos_theta: f64, phi: f64) -> Vec3 {
    let (sp, cp) = phi.sin_cos();
    Vec3::new(sin_theta.clamp(-1.0, 1.0) * cp, sin_theta.clamp(-1.0, 1.0) * sp, cos_theta.clamp(-1.0, 1.0))
}

#[inline]
pub fn same_hemisphere(a: Vec3, b: Vec3) -> bool {
    a.z * b.z > 0.0
}

/// Mirror of `w` about the normal `n`: the reflected direction, pointing away from the surface.
#[inline]
pub fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    crate::lanes::V3::from(w).reflect(n.into()).into()
}

/// Mirror of `w` about the local normal z.
#[inline]
pub fn reflect_z(w: Vec3) -> Vec3 {
    Vec3::new(-w.x, -w.y, w.z)
}

/// Refraction of `wi` (pointing away from the surface) through an interface with normal `n` on
/// `wi`'s side and relative index `eta` = eta_transmitted / eta_incident. Returns the refracted
/// direction (pointing away on the other side) or `None` at total internal reflection.
#[inline]
pub fn refract(wi: Vec3, n: Vec3, eta: f64) -> Option<Vec3> {
    let (t, ok) = crate::lanes::V3::from(wi).refract(n.into(), eta);
    ok.then(|| t.into())
}

/// `v` flipped, if needed, to lie in the same hemisphere as `reference`.
#[inline]
pub fn face_forward(v: Vec3, reference: Vec3) -> Vec3 {
    if v.dot(reference) < 0.0 { -v } else { v }
}

/// Normalise a direction; `None` for zero-length or non-finite input.
#[inline]
pub fn try_normalize(v: Vec3) -> Option<Vec3> {
    let len2 = v.length_squared();
    if len2 > 0.0 && len2.is_finite() {
        Some(v / len2.sqrt())
    } else if v.is_finite() && v != Vec3::ZERO {
        // Very large or very small components: rescale before normalising.
        let m = v.abs().max_element();
        let s = v / m;
        Some(s / s.length())
    } else {
        None
    }
}

/// An orthonormal shading frame: `s` (tangent, local x), `t` (bitangent, local y), `n` (local z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub s: Vec3,
    pub t: Vec3,
    pub n: Vec3,
}

impl Frame {
    /// The identity frame: local and world coincide.
    pub const IDENTITY: Frame = Frame { s: Vec3::X, t: Vec3::Y, n: Vec3::Z };

    /// A frame around a normal, with a tangent chosen continuously (Duff et al. 2017,
    /// "Building an orthonormal basis, revisited").
    pub fn from_normal(n: Vec3) -> Frame {
        let n = try_normalize(n).unwrap_or(Vec3::Z);
        let (s, t) = crate::lanes::V3::from(n).basis();
        Frame { s: s.into(), t: t.into(), n }
    }

    /// A frame from a normal and a tangent: the tangent is made orthogonal to the normal
    /// (Gram-Schmidt). A tangent parallel to the normal falls back to `from_normal`.
    pub fn from_normal_tangent(n: Vec3, tangent: Vec3) -> Frame {
        let n = try_normalize(n).unwrap_or(Vec3::Z);
        match try_normalize(tangent - n * n.dot(tangent)) {
            Some(s) if (tangent - n * n.dot(tangent)).length_squared() > 1e-20 => Frame { s, t: n.cross(s), n },
            _ => Frame::from_normal(n),
        }
    }

    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.s), v.dot(self.t), v.dot(self.n))
    }

    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.s * v.x + self.t * v.y + self.n * v.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal_and_round_trips() {
        for n in [Vec3::Z, -Vec3::Z, Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.0, -1.0, 1e-12), Vec3::new(-1.0, 0.0, -1e-9)]
        {
            let f = Frame::from_normal(n);
            assert!((f.s.length() - 1.0).abs() < 1e-12);
            assert!((f.t.length() - 1.0).abs() < 1e-12);
            assert!(f.s.dot(f.t).abs() < 1e-12 && f.s.dot(f.n).abs() < 1e-12);
            assert!((f.s.cross(f.t) - f.n).length() < 1e-12, "right-handed");
            let v = Vec3::new(0.3, -0.4, 0.5);
            assert!((f.to_world(f.to_local(v)) - v).length() < 1e-12);
        }
    }

    #[test]
    fn tangent_frame_keeps_tangent_direction() {
        let f = Frame::from_normal_tangent(Vec3::Z, Vec3::new(1.0, 1.0, 0.5));
        assert!((f.s - Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-12);
        assert!((f.n - Vec3::Z).length() < 1e-12);
        // Degenerate tangent (parallel to the normal) still gives a valid frame.
        let g = Frame::from_normal_tangent(Vec3::Z, Vec3::Z);
        assert!(g.s.dot(g.n).abs() < 1e-12);
    }

    #[test]
    fn refraction_obeys_snell() {
        let wi = spherical_direction(0.6, 1.0);
        let wt = refract(wi, Vec3::Z, 1.5).unwrap();
        assert!(wt.z < 0.0);
        assert!((sin_theta(wi) - 1.5 * sin_theta(wt)).abs() < 1e-12);
        assert!((wt.length() - 1.0).abs() < 1e-12);
        // Azimuth flips by pi.
        assert!((cos_phi(wt) + cos_phi(wi)).abs() < 1e-12);
        // Total internal reflection from the dense side.
        let inside = Vec3::new(0.9, 0.0, -(1.0f64 - 0.81).sqrt());
        assert!(refract(inside, -Vec3::Z, 1.0 / 1.5).is_none());
    }

    #[test]
    fn normalisation_of_odd_lengths() {
        assert!(try_normalize(Vec3::ZERO).is_none());
        assert!(try_normalize(Vec3::new(f64::NAN, 0.0, 1.0)).is_none());
        let big = try_normalize(Vec3::new(1e300, 1e300, 0.0)).unwrap();
        assert!((big.length() - 1.0).abs() < 1e-12);
        let small = try_normalize(Vec3::new(1e-320, 0.0, 1e-320)).unwrap();
        assert!((small.length() - 1.0).abs() < 1e-12);
    }
}
