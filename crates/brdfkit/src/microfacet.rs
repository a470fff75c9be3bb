//! Microfacet normal distributions: D(wh), Smith masking, and importance sampling of wh.
//!
//! Every distribution is normalised so that the projected microfacet area covers the
//! macrosurface, ∫ D(wh) cos(theta_h) dwh = 1 (exactly for Blinn, Beckmann and GGX;
//! Ashikhmin-Shirley's anisotropic normalisation is their paper's approximation).
//!
//! Blinn and Ashikhmin-Shirley sample wh from their own cos^e lobes; Beckmann and GGX sample the
//! distribution of normals visible from wo (Heitz & d'Eon 2014; Heitz 2018), so the sampled
//! density is D_wo(wh) = G1(wo) max(0, wo.wh) D(wh) / cos(theta_o).

use crate::geometry::{Vec2, Vec3};
use crate::math::{INV_2PI, PI, erfc, erfinv, safe_sqrt, sqr};

/// A microfacet normal distribution in the local frame (z = normal, x = tangent).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MicrofacetDistribution {
    /// Blinn 1977: D = (e + 2)/(2 pi) cos^e(theta_h).
    Blinn { exponent: f64 },
    /// Ashikhmin & Shirley 2000: D = sqrt((ex + 2)(ey + 2))/(2 pi) cos(theta_h)^(ex cos^2 phi_h + ey sin^2 phi_h).
    AshikhminShirley { exponent_x: f64, exponent_y: f64 },
    /// Beckmann 1963: D = exp(-tan^2 theta_h (cos^2 phi/ax^2 + sin^2 phi/ay^2)) / (pi ax ay cos^4 theta_h).
    Beckmann { alpha_x: f64, alpha_y: f64 },
    /// Trowbridge-Reitz 1975 / GGX (Walter et al. 2007): D = 1 / (pi ax ay (x^2/ax^2 + y^2/ay^2 + z^2)^2).
    Ggx { alpha_x: f64, alpha_y: f64 },
}

use MicrofacetDistribution::*;

impl MicrofacetDistribution {
    /// Whether the distribution has an exact Smith masking function (Beckmann and GGX).
    pub fn has_smith(&self) -> bool {
        matches!(self, Beckmann { .. } | Ggx { .. })
    }

    /// The microfacet normal density D(wh) per unit solid angle; 0 below the horizon.
    #[inline]
    pub fn d(&self, wh: Vec3) -> f64 {
        let z = wh.z;
        if z <= 0.0 {
            return 0.0;
        }
        let v = match *self {
            Blinn { exponent } => (exponent + 2.0) * INV_2PI * z.powf(exponent),
            AshikhminShirley { exponent_x, exponent_y } => {
                let e = anisotropic_exponent(wh, exponent_x, exponent_y);
                ((exponent_x + 2.0) * (exponent_y + 2.0)).sqrt() * INV_2PI * z.powf(e)
            }
            Beckmann { alpha_x, alpha_y } => {
                let z2 = z * z;
                let e = (sqr(wh.x / alpha_x) + sqr(wh.y / alpha_y)) / z2;
                (-e).exp() / (PI * alpha_x * alpha_y * z2 * z2)
            }
            Ggx { alpha_x, alpha_y } => {
                let t = sqr(wh.x / alpha_x) + sqr(wh.y / alpha_y) + z * z;
                1.0 / (PI * alpha_x * alpha_y * t * t)
            }
        };
        if v.is_finite() { v } else { 0.0 }
    }

    /// Smith's Lambda(w) (Smith 1967; Heitz 2014, "Understanding the masking-shadowing
    /// function"): the ratio of hidden to visible projected area. Symmetric in w.z.
    /// Zero for Blinn and Ashikhmin-Shirley, which have no Smith form (they use the V-groove term).
    #[inline]
    pub fn lambda(&self, w: Vec3) -> f64 {
        match *self {
            Blinn { .. } | AshikhminShirley { .. } => 0.0,
            Beckmann { alpha_x, alpha_y } => {
                let s = (sqr(alpha_x * w.x) + sqr(alpha_y * w.y)).sqrt();
                if s == 0.0 {
                    return 0.0;
                }
                let a = w.z.abs() / s; // 1 / (alpha tan(theta))
                if a == 0.0 {
                    return f64::INFINITY;
                }
                // (erf(a) - 1)/2 + exp(-a^2)/(2 a sqrt(pi)), written with erfc for large a.
                let l = 0.5 * ((-a * a).exp() / (a * PI.sqrt()) - erfc(a));
                l.max(0.0)
            }
            Ggx { alpha_x, alpha_y } => {
                let z2 = w.z * w.z;
                let t = sqr(alpha_x * w.x) + sqr(alpha_y * w.y);
                if t == 0.0 {
                    return 0.0;
                }
                if z2 == 0.0 {
                    return f64::INFINITY;
                }
                0.5 * ((1.0 + t / z2).sqrt() - 1.0)
            }
        }
    }

    /// Smith's monostatic masking G1(w) = 1 / (1 + Lambda(w)), without the facet-side test.
    #[inline]
    pub fn g1(&self, w: Vec3) -> f64 {
        1.0 / (1.0 + self.lambda(w))
    }

    /// Sample a microfacet normal for outgoing direction `wo` (either hemisphere; the result is in
    /// the upper hemisphere).
    pub fn sample_wh(&self, wo: Vec3, u: Vec2) -> Vec3 {
        match *self {
            Blinn { exponent } => crate::sampling::sample_cosine_power(u, exponent),
            AshikhminShirley { exponent_x, exponent_y } => sample_ashikhmin_shirley(u, exponent_x, exponent_y),
            Beckmann { alpha_x, alpha_y } => {
                let w = if wo.z < 0.0 { -wo } else { wo };
                sample_beckmann_visible(w, alpha_x, alpha_y, u)
            }
            Ggx { alpha_x, alpha_y } => {
                let w = if wo.z < 0.0 { -wo } else { wo };
                sample_ggx_visible(w, alpha_x, alpha_y, u)
            }
        }
    }

    /// Density of `sample_wh(wo, .)` at `wh`, per unit solid angle of wh.
    pub fn pdf_wh(&self, wo: Vec3, wh: Vec3) -> f64 {
        if wh.z <= 0.0 {
            return 0.0;
        }
        match *self {
            Blinn { exponent } => (exponent + 1.0) * INV_2PI * wh.z.powf(exponent),
            AshikhminShirley { exponent_x, exponent_y } => {
                let e = anisotropic_exponent(wh, exponent_x, exponent_y);
                ((exponent_x + 1.0) * (exponent_y + 1.0)).sqrt() * INV_2PI * wh.z.powf(e)
            }
            Beckmann { .. } | Ggx { .. } => {
                let w = if wo.z < 0.0 { -wo } else { wo };
                if w.z == 0.0 {
                    return 0.0;
                }
                let v = self.g1(w) * w.dot(wh).max(0.0) * self.d(wh) / w.z;
                if v.is_finite() { v } else { 0.0 }
            }
        }
    }
}

/// The Ashikhmin-Shirley exponent ex cos^2 phi + ey sin^2 phi of a unit direction.
#[inline]
fn anisotropic_exponent(w: Vec3, ex: f64, ey: f64) -> f64 {
    let s2 = w.x * w.x + w.y * w.y;
    if s2 == 0.0 { ex } else { (ex * w.x * w.x + ey * w.y * w.y) / s2 }
}

/// Ashikhmin & Shirley 2000, eq. 9: phi = atan(sqrt((ex+1)/(ey+1)) tan(pi u1 / 2)) in the first
/// quadrant, mirrored into the other three; cos theta = u2^(1/(ex cos^2 phi + ey sin^2 phi + 1)).
fn sample_ashikhmin_shirley(u: Vec2, ex: f64, ey: f64) -> Vec3 {
    let q = (4.0 * u.x).floor().min(3.0);
    let uq = (4.0 * u.x - q).clamp(0.0, 1.0);
    let phi0 = if ex == ey { 0.5 * PI * uq } else { (((ex + 1.0) / (ey + 1.0)).sqrt() * (0.5 * PI * uq).tan()).atan() };
    let phi = match q as u32 {
        0 => phi0,
        1 => PI - phi0,
        2 => PI + phi0,
        _ => 2.0 * PI - phi0,
    };
    let (sp, cp) = phi.sin_cos();
    let e = ex * cp * cp + ey * sp * sp;
    let cos_t = u.y.powf(1.0 / (e + 1.0));
    let sin_t = safe_sqrt(1.0 - cos_t * cos_t);
    Vec3::new(sin_t * cp, sin_t * sp, cos_t)
}

/// Visible-normal sampling of GGX (Heitz 2018, "Sampling the GGX distribution of visible
/// normals"): stretch wo to the unit-roughness configuration, sample the projected hemisphere
/// seen from it, and unstretch the normal.
fn sample_ggx_visible(wo: Vec3, ax: f64, ay: f64, u: Vec2) -> Vec3 {
    let vh = Vec3::new(ax * wo.x, ay * wo.y, wo.z).normalize_or(Vec3::Z);
    let len2 = vh.x * vh.x + vh.y * vh.y;
    let t1 = if len2 > 0.0 { Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt() } else { Vec3::X };
    let t2 = vh.cross(t1);
    let r = u.x.sqrt();
    let phi = 2.0 * PI * u.y;
    let p1 = r * phi.cos();
    let mut p2 = r * phi.sin();
    let s = 0.5 * (1.0 + vh.z);
    p2 = (1.0 - s) * safe_sqrt(1.0 - p1 * p1) + s * p2;
    let nh = p1 * t1 + p2 * t2 + safe_sqrt(1.0 - p1 * p1 - p2 * p2) * vh;
    Vec3::new(ax * nh.x, ay * nh.y, nh.z.max(1e-9)).normalize()
}

/// Visible-normal sampling of Beckmann (Heitz & d'Eon 2014, "Importance sampling
/// microfacet-based BSDFs using the distribution of visible normals"). In the stretched,
/// unit-roughness configuration with wo at polar angle theta in the xz-plane, the visible slope
/// density is proportional to (cot theta - x) exp(-x^2 - y^2) for x < cot theta: y is Gaussian and
/// x is drawn by inverting its CDF
///   F(x) = cot(theta) sqrt(pi)/2 erfc(-x) + exp(-x^2)/2
/// with safeguarded Newton iterations. The slopes are then rotated to wo's azimuth and
/// unstretched.
fn sample_beckmann_visible(wo: Vec3, ax: f64, ay: f64, u: Vec2) -> Vec3 {
    let v = Vec3::new(ax * wo.x, ay * wo.y, wo.z).normalize_or(Vec3::Z);
    let sin_t = safe_sqrt(1.0 - v.z * v.z);
    let (mut sx, mut sy);
    if sin_t < 1e-7 {
        // Normal incidence: the visible slopes are the slopes, a 2D Gaussian.
        let r = safe_sqrt(-(1.0 - u.x).ln());
        let phi = 2.0 * PI * u.y;
        sx = r * phi.cos();
        sy = r * phi.sin();
    } else {
        let cot = v.z / sin_t;
        let x = sample_beckmann_slope_x(cot, u.x);
        let y = erfinv((2.0 * u.y - 1.0).clamp(-1.0 + 1e-16, 1.0 - 1e-16));
        let (cp, sp) = (v.x / sin_t, v.y / sin_t);
        sx = cp * x - sp * y;
        sy = sp * x + cp * y;
    }
    sx *= ax;
    sy *= ay;
    let m = Vec3::new(-sx, -sy, 1.0);
    let m = m.normalize_or(Vec3::Z);
    if m.is_finite() { m } else { Vec3::Z }
}

/// Inverse of the slope CDF described at `sample_beckmann_visible`.
fn sample_beckmann_slope_x(cot: f64, u: f64) -> f64 {
    let sqrt_pi_2 = 0.5 * PI.sqrt();
    let cdf = |x: f64| cot * sqrt_pi_2 * erfc(-x) + 0.5 * (-x * x).exp();
    let hi0 = cot.min(7.0);
    let target = u * cdf(cot);
    let (mut lo, mut hi) = (-7.0f64, hi0);
    if target <= cdf(lo) {
        return lo;
    }
    let mut x = erfinv((2.0 * u - 1.0).clamp(-0.999_999, 0.999_999)).clamp(lo, hi);
    for _ in 0..64 {
        let g = cdf(x) - target;
        if g > 0.0 {
            hi = x
        } else {
            lo = x
        }
        let dg = (cot - x) * (-x * x).exp();
        let mut next = if dg > 0.0 { x - g / dg } else { f64::NAN };
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - x).abs() < 1e-13 * (1.0 + x.abs()) || hi - lo < 1e-14 {
            return next;
        }
        x = next;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::spherical_direction;
    use crate::math::erf;
    use crate::sampling::Sampler;

    fn all() -> Vec<MicrofacetDistribution> {
        vec![
            Blinn { exponent: 0.0 },
            Blinn { exponent: 20.0 },
            Blinn { exponent: 1000.0 },
            AshikhminShirley { exponent_x: 10.0, exponent_y: 100.0 },
            Beckmann { alpha_x: 0.3, alpha_y: 0.3 },
            Beckmann { alpha_x: 0.1, alpha_y: 0.5 },
            Ggx { alpha_x: 0.2, alpha_y: 0.2 },
            Ggx { alpha_x: 0.05, alpha_y: 0.6 },
            Ggx { alpha_x: 1.0, alpha_y: 1.0 },
        ]
    }

    /// ∫ f(theta, phi) over the hemisphere with the midpoint rule in (cos theta, phi), refined
    /// near the pole so that sharp lobes are resolved.
    fn integrate_hemisphere(f: impl Fn(Vec3) -> f64) -> f64 {
        let (nt, np) = (3000, 720);
        let mut sum = 0.0;
        for i in 0..nt {
            // t in (0,1) mapped so that cos theta = 1 - t^3 concentrates samples at the pole.
            let t0 = i as f64 / nt as f64;
            let t1 = (i + 1) as f64 / nt as f64;
            let tm = 0.5 * (t0 + t1);
            let cos_t = 1.0 - tm * tm * tm;
            let dcos = (t1 * t1 * t1) - (t0 * t0 * t0);
            let sin_t = safe_sqrt(1.0 - cos_t * cos_t);
            for j in 0..np {
                let phi = (j as f64 + 0.5) / np as f64 * 2.0 * PI;
                let w = Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t);
                sum += f(w) * dcos * (2.0 * PI / np as f64);
            }
        }
        sum
    }

    #[test]
    fn projected_area_is_normalised() {
        for d in all() {
            let v = integrate_hemisphere(|w| d.d(w) * w.z);
            let tol = if matches!(d, AshikhminShirley { .. }) { 0.05 } else { 2e-3 };
            assert!((v - 1.0).abs() < tol, "{d:?}: {v}");
        }
    }

    #[test]
    fn wh_pdfs_integrate_to_one() {
        for d in all() {
            for theta in [0.0, 0.7, 1.4] {
                let wo = spherical_direction(theta, 0.3);
                let v = integrate_hemisphere(|w| d.pdf_wh(wo, w));
                assert!((v - 1.0).abs() < 2e-3, "{d:?} theta {theta}: {v}");
            }
        }
    }

    #[test]
    fn smith_g1_is_normalisation_of_visible_normals() {
        // ∫ G1(wo) max(0, wo.wh) D(wh) dwh = cos(theta_o): the visible projected area (Heitz 2014).
        for d in all().into_iter().filter(|d| d.has_smith()) {
            for theta in [0.2, 1.0, 1.5] {
                let wo = spherical_direction(theta, 1.1);
                let v = integrate_hemisphere(|w| d.g1(wo) * wo.dot(w).max(0.0) * d.d(w));
                assert!((v - wo.z).abs() < 3e-3 * wo.z.max(0.1), "{d:?} theta {theta}: {v} vs {}", wo.z);
            }
        }
    }

    #[test]
    fn beckmann_lambda_closed_form() {
        // Lambda at a = 1: (erf(1) - 1)/2 + exp(-1)/(2 sqrt(pi)).
        let d = Beckmann { alpha_x: 0.5, alpha_y: 0.5 };
        let tan_t: f64 = 2.0; // a = 1/(0.5*2) = 1
        let w = Vec3::new(tan_t, 0.0, 1.0).normalize();
        let expect = 0.5 * (erf(1.0) - 1.0) + (-1.0f64).exp() / (2.0 * PI.sqrt());
        assert!((d.lambda(w) - expect).abs() < 1e-14);
        assert_eq!(d.lambda(Vec3::Z), 0.0);
        assert!(d.g1(Vec3::X) == 0.0);
    }

    #[test]
    fn samples_are_unit_and_upper() {
        let mut s = Sampler::new(11, 0);
        for d in all() {
            for theta in [0.0, 0.5, 1.2, crate::math::FRAC_PI_2, 2.5] {
                let wo = spherical_direction(theta, 0.4);
                for _ in 0..2000 {
                    let wh = d.sample_wh(wo, s.next_2d());
                    assert!(wh.is_finite() && (wh.length() - 1.0).abs() < 1e-9 && wh.z > 0.0, "{d:?} {wh}");
                }
            }
        }
    }

    #[test]
    fn beckmann_slope_inversion_hits_target() {
        let sqrt_pi_2 = 0.5 * PI.sqrt();
        for cot in [0.0, 0.01, 0.5, 2.0, 30.0] {
            let cdf = |x: f64| cot * sqrt_pi_2 * erfc(-x) + 0.5 * (-x * x).exp();
            for i in 1..100 {
                let u = i as f64 / 100.0;
                let x = sample_beckmann_slope_x(cot, u);
                assert!((cdf(x) / cdf(cot) - u).abs() < 1e-9, "cot {cot} u {u} x {x}");
            }
        }
    }
}
