//! Torrance-Sparrow microfacet reflection over any microfacet distribution.
//!
//! Parameters:
//! - `reflectance` (RGB, default 1): a scale on the reflected light;
//! - `distribution`: Blinn, Ashikhmin-Shirley, Beckmann or GGX (see `microfacet`);
//! - `fresnel`: conductor, dielectric, Schlick or none, evaluated at wo.wh;
//! - `masking`: `VGroove` (Torrance & Sparrow's shadowing of V-shaped grooves, the default for
//!   Blinn and Ashikhmin-Shirley), `Smith` (separable G1(wo) G1(wi), Walter et al. 2007, the
//!   default for Beckmann and GGX) or `SmithCorrelated` (height-correlated, Heitz 2014).
//!
//! Sampling: wh from the distribution (visible normals for Beckmann and GGX), wi = reflect(wo, wh),
//! with pdf(wi) = pdf(wh) / (4 wo.wh).

use super::{BsdfSample, BxDF, BxdfFlags, TransportMode};
use crate::fresnel::Fresnel;
use crate::geometry::{Vec2, Vec3, reflect};
use crate::microfacet::MicrofacetDistribution;
use crate::spectrum::Rgb;

/// The masking-shadowing term G(wo, wi) of a microfacet model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Masking {
    /// G = min(1, 2 (n.h)(n.wo)/(wo.h), 2 (n.h)(n.wi)/(wo.h)) (Torrance & Sparrow 1967; Blinn 1977).
    VGroove,
    /// G = G1(wo) G1(wi) with Smith's G1 = 1 / (1 + Lambda) (Walter et al. 2007).
    Smith,
    /// G = 1 / (1 + Lambda(wo) + Lambda(wi)) (Heitz 2014, height-correlated).
    SmithCorrelated,
}

impl Masking {
    /// G(wo, wi) for the half vector wh of a reflection; both directions above the surface and
    /// on the front of the facet.
    #[inline]
    pub fn g(self, d: &MicrofacetDistribution, wo: Vec3, wi: Vec3, wh: Vec3) -> f64 {
        match self {
            Masking::VGroove => {
                let nh = wh.z;
                let oh = wo.dot(wh).abs();
                if oh == 0.0 {
                    return 0.0;
                }
                (2.0 * nh * wo.z.abs() / oh).min(2.0 * nh * wi.z.abs() / oh).min(1.0)
            }
            Masking::Smith => d.g1(wo) * d.g1(wi),
            Masking::SmithCorrelated => 1.0 / (1.0 + d.lambda(wo) + d.lambda(wi)),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Masking::VGroove => "v-groove",
            Masking::Smith => "smith",
            Masking::SmithCorrelated => "smith-correlated",
        }
    }
}

/// Torrance & Sparrow 1967, "Theory for off-specular reflection from roughened surfaces", in
/// Cook & Torrance's form: f = R D(wh) G(wo, wi) F(wo.wh) / (4 cos theta_o cos theta_i).
#[derive(Clone, Debug, PartialEq)]
pub struct TorranceSparrow {
    pub reflectance: Rgb,
    pub distribution: MicrofacetDistribution,
    pub fresnel: Fresnel,
    pub masking: Masking,
}

impl TorranceSparrow {
    /// Cosine-free value at a known half vector.
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3, wh: Vec3) -> Rgb {
        let d = self.distribution.d(wh);
        if d == 0.0 {
            return Rgb::ZERO;
        }
        let g = self.masking.g(&self.distribution, wo, wi, wh);
        let fr = self.fresnel.eval(wo.dot(wh));
        super::finite_or_zero(self.reflectance * fr * (d * g / (4.0 * wo.z * wi.z)))
    }
}

impl BxDF for TorranceSparrow {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::GLOSSY_REFLECTION
    }

    fn f(&self, wo: Vec3, wi: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Rgb::ZERO;
        }
        let wh = wo + wi;
        let len2 = wh.length_squared();
        if len2 == 0.0 {
            return Rgb::ZERO;
        }
        self.eval(wo, wi, wh / len2.sqrt())
    }

    fn sample_f(&self, wo: Vec3, _uc: f64, u: Vec2, _mode: TransportMode) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wh = self.distribution.sample_wh(wo, u);
        let oh = wo.dot(wh);
        if oh <= 0.0 {
            return None;
        }
        let wi = reflect(wo, wh);
        if wi.z <= 0.0 {
            return None;
        }
        let pdf = self.distribution.pdf_wh(wo, wh) / (4.0 * oh);
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(BsdfSample { wi, f: self.eval(wo, wi, wh), pdf, flags: BxdfFlags::GLOSSY_REFLECTION, eta: 1.0 })
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let wh = (wo + wi).normalize_or_zero();
        let oh = wo.dot(wh);
        if oh <= 0.0 {
            return 0.0;
        }
        let p = self.distribution.pdf_wh(wo, wh) / (4.0 * oh);
        if p.is_finite() { p } else { 0.0 }
    }
}
