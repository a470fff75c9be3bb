//! Blinn-Phong reflection as a BRDF, with the classic local-shading ambient term.
//!
//! Parameters:
//! - `diffuse` kd (RGB), `specular` ks (RGB);
//! - `exponent` n (>= 0);
//! - `normalized` (bool): scale the specular lobe by (n + 8) / (8 pi), the usual approximate
//!   normalisation (Akenine-Möller, Haines & Hoffman, "Real-Time Rendering", 3rd ed., 7.6);
//! - `ambient` ka (RGB): used only by local shading, never by `f`.
//!
//! Sampling: a cosine-weighted diffuse lobe, and half vectors with density (n+1)/(2 pi) cos^n
//! theta_h mapped to wi by reflection about them.

use super::{BsdfSample, BxDF, BxdfFlags, TransportMode};
use crate::geometry::{Vec2, Vec3, reflect};
use crate::math::{FRAC_1_PI, PI};
use crate::sampling::{cosine_hemisphere_pdf, cosine_power_pdf, sample_cosine_hemisphere, sample_cosine_power};
use crate::spectrum::Rgb;

/// Blinn 1977, "Models of light reflection for computer synthesized pictures", read as a BRDF:
/// f = kd/pi + ks (n.h)^n, with h the half vector of wo and wi.
#[derive(Clone, Debug, PartialEq)]
pub struct BlinnPhong {
    pub diffuse: Rgb,
    pub specular: Rgb,
    pub exponent: f64,
    pub normalized: bool,
    pub ambient: Rgb,
}

impl BlinnPhong {
    /// Scale of the specular lobe: (n + 8)/(8 pi) when normalized, else 1.
    pub fn specular_scale(&self) -> f64 {
        if self.normalized { (self.exponent + 8.0) / (8.0 * PI) } else { 1.0 }
    }

    fn diffuse_probability(&self) -> f64 {
        let d = self.diffuse.luminance().max(0.0);
        let s = self.specular.luminance().max(0.0) * self.specular_scale() * 8.0 * PI / (self.exponent + 8.0);
        if d + s > 0.0 { d / (d + s) } else { 1.0 }
    }
}

impl BxDF for BlinnPhong {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION | BxdfFlags::GLOSSY
    }

    fn f(&self, wo: Vec3, wi: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Rgb::ZERO;
        }
        let h = (wo + wi).normalize_or_zero();
        let spec = if h.z > 0.0 { h.z.min(1.0).powf(self.exponent) * self.specular_scale() } else { 0.0 };
        self.diffuse * FRAC_1_PI + self.specular * spec
    }

    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = if uc < self.diffuse_probability() {
            sample_cosine_hemisphere(u)
        } else {
            let wh = sample_cosine_power(u, self.exponent);
            if wo.dot(wh) <= 0.0 {
                return None;
            }
            reflect(wo, wh)
        };
        super::reflection_sample(self, wo, wi, mode)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let pd = self.diffuse_probability();
        let wh = (wo + wi).normalize_or_zero();
        let d = wo.dot(wh);
        let spec = if d > 0.0 { cosine_power_pdf(wh.z.min(1.0), self.exponent) / (4.0 * d) } else { 0.0 };
        let p = pd * cosine_hemisphere_pdf(wi.z) + (1.0 - pd) * spec;
        if p.is_finite() { p } else { 0.0 }
    }
}
