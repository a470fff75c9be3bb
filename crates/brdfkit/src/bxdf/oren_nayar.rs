//! Oren-Nayar rough diffuse reflection.
//!
//! Parameters:
//! - `reflectance` (RGB, 0..1): the albedo R of the facets.
//! - `sigma` (degrees, 0..90): standard deviation of the facet slope angle.

use super::{BsdfSample, BxDF, BxdfFlags, TransportMode};
use crate::geometry::{Vec2, Vec3};
use crate::math::FRAC_1_PI;
use crate::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use crate::spectrum::Rgb;

/// Oren & Nayar 1994, "Generalization of Lambert's reflectance model" (qualitative model):
/// f = R/pi (A + B max(0, cos(phi_i - phi_o)) sin(alpha) tan(beta)), alpha = max(theta_i, theta_o),
/// beta = min(theta_i, theta_o), A = 1 - sigma^2 / (2 (sigma^2 + 0.33)), B = 0.45 sigma^2 / (sigma^2 + 0.09).
#[derive(Clone, Debug, PartialEq)]
pub struct OrenNayar {
    pub reflectance: Rgb,
    pub sigma_degrees: f64,
    a: f64,
    b: f64,
}

impl OrenNayar {
    pub fn new(reflectance: Rgb, sigma_degrees: f64) -> OrenNayar {
        let s2 = sigma_degrees.to_radians().powi(2);
        let a = 1.0 - s2 / (2.0 * (s2 + 0.33));
        let b = 0.45 * s2 / (s2 + 0.09);
        OrenNayar { reflectance, sigma_degrees, a, b }
    }
}

impl BxDF for OrenNayar {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION
    }

    fn f(&self, wo: Vec3, wi: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Rgb::ZERO;
        }
        let sin_i = (wi.x * wi.x + wi.y * wi.y).sqrt();
        let sin_o = (wo.x * wo.x + wo.y * wo.y).sqrt();
        // cos(phi_i - phi_o) = (wi_xy . wo_xy) / (sin_i sin_o).
        let max_cos = if sin_i > 1e-12 && sin_o > 1e-12 {
            ((wi.x * wo.x + wi.y * wo.y) / (sin_i * sin_o)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        // alpha is the larger angle (smaller cosine), beta the smaller.
        let (sin_alpha, tan_beta) = if wi.z > wo.z { (sin_o, sin_i / wi.z) } else { (sin_i, sin_o / wo.z) };
        self.reflectance * (FRAC_1_PI * (self.a + self.b * max_cos * sin_alpha * tan_beta))
    }

    fn sample_f(&self, wo: Vec3, _uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        super::reflection_sample(self, wo, sample_cosine_hemisphere(u), mode)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z > 0.0 && wi.z > 0.0 { cosine_hemisphere_pdf(wi.z) } else { 0.0 }
    }
}
