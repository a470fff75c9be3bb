//! Ashikhmin-Shirley's Fresnel blend: a glossy coat over a diffuse base, energy-coupled.
//!
//! Parameters:
//! - `diffuse` Rd (RGB): the base's albedo;
//! - `specular` Rs (RGB): the coat's normal-incidence reflectance (Schlick's R0);
//! - `distribution`: any microfacet distribution, normalised (see `microfacet`).
//!
//! Sampling: with probability 1/2 a cosine-weighted direction, else a half vector from the
//! distribution reflected about.

use super::{BsdfSample, BxDF, BxdfFlags, TransportMode};
use crate::fresnel::fr_schlick;
use crate::geometry::{Vec2, Vec3, reflect};
use crate::math::PI;
use crate::microfacet::MicrofacetDistribution;
use crate::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use crate::spectrum::Rgb;

/// Ashikhmin & Shirley 2000, "An anisotropic Phong BRDF model": diffuse
/// 28/(23 pi) Rd (1 - Rs) (1 - (1 - cos_i/2)^5) (1 - (1 - cos_o/2)^5) plus specular
/// D(wh) F_schlick(wi.wh) / (4 |wi.wh| max(cos_i, cos_o)), with D any normalised distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct FresnelBlend {
    pub diffuse: Rgb,
    pub specular: Rgb,
    pub distribution: MicrofacetDistribution,
}

impl BxDF for FresnelBlend {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION | BxdfFlags::GLOSSY
    }

    fn f(&self, wo: Vec3, wi: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Rgb::ZERO;
        }
        let p5 = |c: f64| (1.0 - 0.5 * c).powi(5);
        let diffuse =
            self.diffuse * (Rgb::ONE - self.specular) * (28.0 / (23.0 * PI) * (1.0 - p5(wi.z)) * (1.0 - p5(wo.z)));
        let wh = (wo + wi).normalize_or_zero();
        if wh == Vec3::ZERO {
            return diffuse;
        }
        let ih = wi.dot(wh).abs();
        let specular = fr_schlick(ih, self.specular) * (self.distribution.d(wh) / (4.0 * ih * wi.z.max(wo.z)));
        super::finite_or_zero(diffuse + specular)
    }

    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = if uc < 0.5 {
            sample_cosine_hemisphere(u)
        } else {
            let wh = self.distribution.sample_wh(wo, u);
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
        let wh = (wo + wi).normalize_or_zero();
        let oh = wo.dot(wh);
        let spec = if oh > 0.0 { self.distribution.pdf_wh(wo, wh) / (4.0 * oh) } else { 0.0 };
        let p = 0.5 * (cosine_hemisphere_pdf(wi.z) + spec);
        if p.is_finite() { p } else { 0.0 }
    }
}
