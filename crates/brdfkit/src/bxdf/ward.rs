//! Ward's anisotropic Gaussian reflection.
//!
//! Parameters:
//! - `diffuse` rho_d (RGB), `specular` rho_s (RGB);
//! - `alpha_x`, `alpha_y` (> 0): standard deviations of the surface slope along the tangent and
//!   the bitangent (equal for the isotropic model).
//!
//! Sampling (Walter 2005, "Notes on the Ward BRDF"): diffuse cosine-weighted, or a half vector
//! with phi_h = atan(alpha_y/alpha_x tan(2 pi u2)) and
//! tan^2 theta_h = -log(u1) / (cos^2 phi_h / alpha_x^2 + sin^2 phi_h / alpha_y^2), whose density is
//! exp(-tan^2 theta_h (...)) / (pi alpha_x alpha_y cos^3 theta_h).

use super::{BsdfSample, BxDF, BxdfFlags, TransportMode};
use crate::geometry::{Vec2, Vec3, reflect};
use crate::math::{FRAC_1_PI, INV_4PI, PI, sqr};
use crate::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use crate::spectrum::Rgb;

/// Ward 1992, "Measuring and modeling anisotropic reflection": f = rho_d/pi + rho_s
/// exp(-tan^2 theta_h (cos^2 phi_h/ax^2 + sin^2 phi_h/ay^2)) / (4 pi ax ay sqrt(cos theta_i cos theta_o)).
#[derive(Clone, Debug, PartialEq)]
pub struct Ward {
    pub diffuse: Rgb,
    pub specular: Rgb,
    pub alpha_x: f64,
    pub alpha_y: f64,
}

impl Ward {
    /// tan^2 theta_h (cos^2 phi_h/ax^2 + sin^2 phi_h/ay^2) of a unit half vector.
    #[inline]
    fn exponent(&self, h: Vec3) -> f64 {
        (sqr(h.x / self.alpha_x) + sqr(h.y / self.alpha_y)) / (h.z * h.z)
    }

    fn diffuse_probability(&self) -> f64 {
        let d = self.diffuse.luminance().max(0.0);
        let s = self.specular.luminance().max(0.0);
        if d + s > 0.0 { d / (d + s) } else { 1.0 }
    }

    fn pdf_h(&self, h: Vec3) -> f64 {
        if h.z <= 0.0 {
            return 0.0;
        }
        let p = (-self.exponent(h)).exp() / (PI * self.alpha_x * self.alpha_y * h.z * h.z * h.z);
        if p.is_finite() { p } else { 0.0 }
    }
}

impl BxDF for Ward {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION | BxdfFlags::GLOSSY
    }

    fn f(&self, wo: Vec3, wi: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Rgb::ZERO;
        }
        let h = (wo + wi).normalize_or_zero();
        let spec = if h.z > 0.0 {
            (-self.exponent(h)).exp() * INV_4PI / (self.alpha_x * self.alpha_y * (wi.z * wo.z).sqrt())
        } else {
            0.0
        };
        super::finite_or_zero(self.diffuse * FRAC_1_PI + self.specular * spec)
    }

    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = if uc < self.diffuse_probability() {
            sample_cosine_hemisphere(u)
        } else {
            let x = 2.0 * PI * u.y;
            let phi = (self.alpha_y * x.sin()).atan2(self.alpha_x * x.cos());
            let (sp, cp) = phi.sin_cos();
            let g = sqr(cp / self.alpha_x) + sqr(sp / self.alpha_y);
            let tan2 = -(1.0 - u.x).ln() / g;
            let cos_t = 1.0 / (1.0 + tan2).sqrt();
            let sin_t = (tan2 / (1.0 + tan2)).sqrt();
            let h = Vec3::new(sin_t * cp, sin_t * sp, cos_t);
            if wo.dot(h) <= 0.0 {
                return None;
            }
            reflect(wo, h)
        };
        super::reflection_sample(self, wo, wi, mode)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let pd = self.diffuse_probability();
        let h = (wo + wi).normalize_or_zero();
        let oh = wo.dot(h);
        let spec = if oh > 0.0 { self.pdf_h(h) / (4.0 * oh) } else { 0.0 };
        let p = pd * cosine_hemisphere_pdf(wi.z) + (1.0 - pd) * spec;
        if p.is_finite() { p } else { 0.0 }
    }
}
