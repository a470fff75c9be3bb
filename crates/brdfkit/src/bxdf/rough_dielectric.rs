//! A rough dielectric interface: microfacet reflection and refraction.
//!
//! Parameters:
//! - `eta` (> 0): index of refraction inside / outside;
//! - `distribution`: Beckmann or GGX (a Smith masking function is required);
//! - `masking`: `Smith` (default) or `SmithCorrelated`.
//!
//! Sampling: a visible normal wm for wo, then reflection with probability F(wo.wm) and refraction
//! otherwise (Walter et al. 2007; Heitz & d'Eon 2014).

use super::{BsdfSample, BxDF, BxdfFlags, Dielectric, Masking, Reciprocity, TransportMode};
use crate::fresnel::fr_dielectric;
use crate::geometry::{Vec2, Vec3, reflect, refract};
use crate::microfacet::MicrofacetDistribution;
use crate::spectrum::Rgb;

/// Walter, Marschner, Li & Torrance 2007, "Microfacet models for refraction through rough
/// surfaces": reflection F D G / (4 |cos_o cos_i|); transmission
/// (1 - F) D G |wi.wm| |wo.wm| / (|cos_i cos_o| (wi.wm + wo.wm / eta_rel)^2), divided by eta_rel^2
/// in radiance mode, with wm the generalised half vector wo + eta_rel wi.
#[derive(Clone, Debug, PartialEq)]
pub struct RoughDielectric {
    pub eta: f64,
    pub distribution: MicrofacetDistribution,
    pub masking: Masking,
}

impl RoughDielectric {
    fn g(&self, wo: Vec3, wi: Vec3) -> f64 {
        match self.masking {
            Masking::SmithCorrelated => 1.0 / (1.0 + self.distribution.lambda(wo) + self.distribution.lambda(wi)),
            _ => self.distribution.g1(wo) * self.distribution.g1(wi),
        }
    }

    /// The half vector of a pair, in the upper hemisphere, with eta_rel (1 for reflection);
    /// `None` for configurations that no facet produces.
    fn half_vector(&self, wo: Vec3, wi: Vec3) -> Option<(Vec3, f64, bool)> {
        let (co, ci) = (wo.z, wi.z);
        if co == 0.0 || ci == 0.0 {
            return None;
        }
        let reflect = co * ci > 0.0;
        let etap = if reflect {
            1.0
        } else if co > 0.0 {
            self.eta
        } else {
            1.0 / self.eta
        };
        let wm = wi * etap + wo;
        let len2 = wm.length_squared();
        if !(len2 > 0.0) || !len2.is_finite() {
            return None;
        }
        let mut wm = wm / len2.sqrt();
        if wm.z < 0.0 {
            wm = -wm;
        }
        // Facets seen from their back side contribute nothing.
        if wm.dot(wi) * ci < 0.0 || wm.dot(wo) * co < 0.0 {
            return None;
        }
        Some((wm, etap, reflect))
    }

    fn smooth(&self) -> Dielectric {
        Dielectric { eta: self.eta }
    }
}

impl BxDF for RoughDielectric {
    fn flags(&self) -> BxdfFlags {
        if self.eta == 1.0 {
            BxdfFlags::SPECULAR_TRANSMISSION
        } else {
            BxdfFlags::GLOSSY_REFLECTION | BxdfFlags::GLOSSY_TRANSMISSION
        }
    }

    fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb {
        if self.eta == 1.0 {
            return Rgb::ZERO;
        }
        let Some((wm, etap, is_reflection)) = self.half_vector(wo, wi) else {
            return Rgb::ZERO;
        };
        let d = self.distribution.d(wm);
        if d == 0.0 {
            return Rgb::ZERO;
        }
        let fr = fr_dielectric(wo.dot(wm), self.eta);
        let g = self.g(wo, wi);
        let v = if is_reflection {
            d * g * fr / (4.0 * (wo.z * wi.z).abs())
        } else {
            let denom = (wi.dot(wm) + wo.dot(wm) / etap).powi(2) * wi.z * wo.z;
            let mut ft = d * (1.0 - fr) * g * (wi.dot(wm) * wo.dot(wm) / denom).abs();
            if mode == TransportMode::Radiance {
                ft /= etap * etap;
            }
            ft
        };
        if v.is_finite() { Rgb::splat(v) } else { Rgb::ZERO }
    }

    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if self.eta == 1.0 {
            return self.smooth().sample_f(wo, uc, u, mode);
        }
        if wo.z == 0.0 {
            return None;
        }
        let wm = self.distribution.sample_wh(wo, u);
        let om = wo.dot(wm);
        if om == 0.0 {
            return None;
        }
        let r = fr_dielectric(om, self.eta);
        let t = 1.0 - r;
        let pdf_wm = self.distribution.pdf_wh(wo, wm);
        let (wi, pdf, flags, eta) = if uc < r {
            let wi = reflect(wo, wm);
            if wi.z * wo.z <= 0.0 {
                return None;
            }
            (wi, pdf_wm / (4.0 * om.abs()) * r, BxdfFlags::GLOSSY_REFLECTION, 1.0)
        } else {
            // The facet normal on wo's side, and eta_rel = eta on wi's side / eta on wo's side.
            let (n, etap) = if om > 0.0 { (wm, self.eta) } else { (-wm, 1.0 / self.eta) };
            let wi = refract(wo, n, etap)?;
            if wi.z * wo.z >= 0.0 {
                return None;
            }
            let denom = (wi.dot(wm) + om / etap).powi(2);
            let dwm_dwi = wi.dot(wm).abs() / denom;
            (wi, pdf_wm * dwm_dwi * t, BxdfFlags::GLOSSY_TRANSMISSION, etap)
        };
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        let f = self.f(wo, wi, mode);
        Some(BsdfSample { wi, f, pdf, flags, eta })
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if self.eta == 1.0 {
            return 0.0;
        }
        let Some((wm, etap, is_reflection)) = self.half_vector(wo, wi) else {
            return 0.0;
        };
        let r = fr_dielectric(wo.dot(wm), self.eta);
        let t = 1.0 - r;
        let pdf_wm = self.distribution.pdf_wh(wo, wm);
        let p = if is_reflection {
            pdf_wm / (4.0 * wo.dot(wm).abs()) * r
        } else {
            let denom = (wi.dot(wm) + wo.dot(wm) / etap).powi(2);
            pdf_wm * wi.dot(wm).abs() / denom * t
        };
        if p.is_finite() { p } else { 0.0 }
    }

    fn reciprocity(&self) -> Reciprocity {
        Reciprocity::Interface { eta: self.eta }
    }
}
