//! Phong reflection as a BRDF, with the classic local-shading ambient term.
//!
//! Parameters:
//! - `diffuse` kd (RGB), `specular` ks (RGB);
//! - `exponent` n (>= 0): the specular highlight's sharpness;
//! - `normalized` (bool): scale the specular lobe by (n + 2) / (2 pi) so that it conserves energy
//!   for kd + ks <= 1 (Lewis 1994, "Making shaders more physically plausible");
//! - `ambient` ka (RGB): used only by local shading (I = ka Ia + sum of lights), never by `f`.
//!
//! Sampling: a cosine-weighted diffuse lobe and a cos^n lobe about the mirror direction of wo,
//! picked in proportion to their estimated albedos.

use super::{BsdfSample, BxDF, BxdfFlags, TransportMode};
use crate::geometry::{Frame, Vec2, Vec3, reflect_z};
use crate::math::{FRAC_1_PI, INV_2PI, PI};
use crate::sampling::{cosine_hemisphere_pdf, cosine_power_pdf, sample_cosine_hemisphere, sample_cosine_power};
use crate::spectrum::Rgb;

/// Phong 1975, "Illumination for computer generated pictures", read as a BRDF:
/// f = kd/pi + ks max(0, r.wo)^n, with r the mirror of wi about the normal.
#[derive(Clone, Debug, PartialEq)]
pub struct Phong {
    pub diffuse: Rgb,
    pub specular: Rgb,
    pub exponent: f64,
    pub normalized: bool,
    pub ambient: Rgb,
}

impl Phong {
    /// Scale of the specular lobe: (n + 2)/(2 pi) when normalized, else 1.
    pub fn specular_scale(&self) -> f64 {
        if self.normalized { (self.exponent + 2.0) * INV_2PI } else { 1.0 }
    }

    /// Probability of sampling the diffuse lobe.
    fn diffuse_probability(&self) -> f64 {
        let d = self.diffuse.luminance().max(0.0);
        // The cos-weighted integral of the specular lobe at normal incidence is
        // 2 pi / (n + 2) times its scale.
        let s = self.specular.luminance().max(0.0) * self.specular_scale() * 2.0 * PI / (self.exponent + 2.0);
        if d + s > 0.0 { d / (d + s) } else { 1.0 }
    }
}

impl BxDF for Phong {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION | BxdfFlags::GLOSSY
    }

    fn f(&self, wo: Vec3, wi: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Rgb::ZERO;
        }
        let c = reflect_z(wi).dot(wo);
        let spec = if c > 0.0 { c.min(1.0).powf(self.exponent) * self.specular_scale() } else { 0.0 };
        self.diffuse * FRAC_1_PI + self.specular * spec
    }

    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = if uc < self.diffuse_probability() {
            sample_cosine_hemisphere(u)
        } else {
            Frame::from_normal(reflect_z(wo)).to_world(sample_cosine_power(u, self.exponent))
        };
        super::reflection_sample(self, wo, wi, mode)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let pd = self.diffuse_probability();
        pd * cosine_hemisphere_pdf(wi.z) + (1.0 - pd) * cosine_power_pdf(reflect_z(wo).dot(wi).min(1.0), self.exponent)
    }
}
