//! A rough dielectric interface: microfacet reflection and refraction (`"rough-dielectric"`).
//!
//! Parameters:
//! - `eta` (> 0): index of refraction inside / outside;
//! - `distribution`: Beckmann or GGX (a Smith masking function is required);
//! - `masking`: `smith` (default) or `smith-correlated`.
//!
//! Sampling: a visible normal wm for wo, then reflection with probability F(wo.wm) and refraction
//! otherwise (Walter et al. 2007; Heitz & d'Eon 2014).

use super::specular_transmission::ETA;
use super::torrance_sparrow::{MASKING, masking_of};
use super::{BxdfFlags, Dielectric, Masking, MaskingDesc, Model, Reciprocity, Sampled, TransportMode};
use crate::catalog::{Description, ModelInfo, Param, Seeds};
use crate::fresnel::fresnel_dielectric;
use crate::lanes::{C3, Mask, Real, Scalar, V3};
use crate::material::{DescError, Eta, err, join};
use crate::microfacet::{DISTRIBUTION, DistributionDesc, MicrofacetDistribution};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Walter, Marschner, Li & Torrance 2007, "Microfacet models for refraction through rough
/// surfaces": reflection F D G / (4 |cos_o cos_i|); transmission
/// (1 - F) D G |wi.wm| |wo.wm| / (|cos_i cos_o| (wi.wm + wo.wm / eta_rel)^2), divided by eta_rel^2
/// in radiance mode, with wm the generalised half vector wo + eta_rel wi.
#[derive(Clone, Debug, PartialEq)]
pub struct RoughDielectric<P = f64> {
    pub eta: P,
    pub distribution: MicrofacetDistribution<P>,
    pub masking: Masking,
}

/// The generalised half vector of a pair: wm (upper hemisphere), 1 / eta_rel (1 for reflection),
/// inv_len2 = 1 / |h|^2 and cos_a = a.wm for h = a + eta b in the pair's canonical order (below;
/// eta is 1 for reflection), the reflection lanes, and the lanes that some facet produces.
///
/// Reciprocity by construction: the pair is put in canonical order, a the direction of larger z
/// (for refraction, the outside one) and b the other, and h = a + eta b is formed once, so f(wo, wi)
/// and f(wi, wo) compute the same h, D, G and Fresnel term from the same numbers and differ only by
/// the eta_rel^2 factor of radiance. In f32 the two orders then agree to the rounding of that
/// factor, not to the rounding of two different sums (up to 1e-3 relative where F is steep: near
/// the critical angle of internal reflection, and at the edge of refraction).
struct Half<T: Real> {
    wm: V3<T>,
    inv_etap: T,
    a: V3<T>,
    b: V3<T>,
    /// 1 / |h|^2.
    inv_len2: T,
    cos_a: T,
    reflect: T::Mask,
    valid: T::Mask,
}

impl<P: Scalar> RoughDielectric<P> {
    /// G(wo, wi) / (4 |cos_o cos_i|): the masking of both directions (either side), over the
    /// cosines the model divides by.
    #[inline(always)]
    fn g_over_4cos<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        self.masking.g_over_4cos(&self.distribution, wo, wi, V3::c(0.0, 0.0, 1.0))
    }

    #[inline(always)]
    fn half_vector<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> Half<T> {
        let (co, ci) = (wo.z, wi.z);
        let reflect = (co * ci).gt(T::zero());
        let outside = co.gt(T::zero());
        let inv_etap = T::select(reflect, T::one(), T::select(outside, T::lift(self.eta.recip()), T::lift(self.eta)));
        // Canonical order: a the direction of larger z (outside for refraction), b the other; for
        // refraction h = a + eta b is wo + eta_rel wi scaled by 1 or eta.
        let first = co.ge(ci);
        let (a, b) = (V3::select(first, wo, wi), V3::select(first, wi, wo));
        let h = b * T::select(reflect, T::one(), T::lift(self.eta)) + a;
        let len2 = h.length_squared();
        let inv_len = len2.sqrt().recip();
        // wm in the upper hemisphere: h scaled by +-1/|h| (one select where flipping wm took
        // three).
        let wm = h * T::select(h.z.lt(T::zero()), -inv_len, inv_len);
        // Facets seen from their back side contribute nothing.
        let front = (wm.dot(wi) * ci).ge(T::zero()) & (wm.dot(wo) * co).ge(T::zero());
        let valid = !co.eq(T::zero()) & !ci.eq(T::zero()) & len2.gt(T::zero()) & len2.is_finite() & front;
        Half { wm, inv_etap, a, b, inv_len2: inv_len * inv_len, cos_a: a.dot(wm), reflect, valid }
    }

    fn smooth(&self) -> Dielectric {
        Dielectric { eta: self.eta.value() }
    }
}

/// The densities of the reflected and of the refracted direction (Walter et al. 2007, eqs. 14
/// and 17, times the probability of each branch): pdf_wm / (4 |wo.wm|) r and
/// pdf_wm |wi.wm| / (wo.wm / eta_rel + wi.wm)^2 t, from 1 / eta_rel.
#[inline(always)]
fn split_densities<T: Real>(pdf_wm: T, om: T, im: T, inv_etap: T, r: T, t: T) -> (T, T) {
    let pr = pdf_wm / (T::c(4.0) * om.abs()) * r;
    let pt = pdf_wm * im.abs() / om.mul_add(inv_etap, im).sqr() * t;
    (pr, pt)
}

impl<P: Scalar> Model for RoughDielectric<P> {
    fn flags(&self) -> BxdfFlags {
        if self.eta.value() == 1.0 {
            BxdfFlags::SPECULAR_TRANSMISSION
        } else {
            BxdfFlags::GLOSSY_REFLECTION | BxdfFlags::GLOSSY_TRANSMISSION
        }
    }

    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, mode: TransportMode) -> C3<T> {
        if self.eta.value() == 1.0 {
            return C3::zero();
        }
        let Half { wm, a, b, inv_len2, cos_a, reflect, valid, .. } = self.half_vector(wo, wi);
        let d = self.distribution.d(wm);
        let (om, im) = (wo.dot(wm), wi.dot(wm));
        // G in canonical order too: the height-correlated sum is not associative in floating point.
        let g4 = self.g_over_4cos(a, b);
        let outside = wo.z.gt(T::zero());
        let (fr, ft) = fresnel_dielectric(cos_a, self.eta);
        let dg4 = d * g4;
        let fr_value = dg4 * fr;
        // (1 - F) D G |wi.wm wo.wm| / (|cos_i cos_o| (wi.wm + wo.wm / eta_rel)^2), where
        // (wi.wm + wo.wm / eta_rel)^2 = len2 / eta^2 with wo outside and len2 with wo inside, and
        // radiance carries 1 / eta_rel^2: the two orders differ by eta^2 alone. `scale4` is 4
        // times that factor (4 from G / (4 |cos_i cos_o|)).
        let (one, eta2) = (T::c(4.0), T::lift(P::c(4.0) * self.eta * self.eta));
        let scale4 = match mode {
            TransportMode::Radiance => T::select(outside, one, eta2),
            TransportMode::Importance => T::select(outside, eta2, one),
        };
        let ft = dg4 * ft * ((im * om).abs() * inv_len2 * scale4);
        C3::splat(T::select(reflect, fr_value, ft).keep(valid).finite_or_zero())
    }

    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T> {
        if self.eta.value() == 1.0 {
            return self.smooth().sample(wo, uc, u, mode);
        }
        let wm = self.distribution.sample_wh(wo, u);
        let om = wo.dot(wm);
        let (r, t) = fresnel_dielectric(om, self.eta);
        let pdf_wm = self.distribution.pdf_wh(wo, wm);
        let reflect = uc.lt(r);
        // Reflection about wm.
        let wr = wo.reflect(wm);
        // Refraction: the facet normal on wo's side, eta_rel = eta on wi's side / on wo's side.
        let front = om.gt(T::zero());
        let n = V3::select(front, wm, -wm);
        let etap = T::select(front, T::lift(self.eta), T::lift(self.eta.recip()));
        let inv_etap = T::select(front, T::lift(self.eta.recip()), T::lift(self.eta));
        let (wt, ok) = wo.refract(n, etap);
        let it = wt.dot(wm);
        let (pr, pt) = split_densities(pdf_wm, om, it, inv_etap, r, t);
        let wi = V3::select(reflect, wr, wt);
        let valid = !wo.z.eq(T::zero())
            & !om.eq(T::zero())
            & T::Mask::select_mask(reflect, (wr.z * wo.z).gt(T::zero()), ok & (wt.z * wo.z).lt(T::zero()));
        Sampled {
            wi,
            f: self.eval(wo, wi, mode),
            pdf: T::select(reflect, pr, pt),
            eta: T::select(reflect, T::one(), etap),
            valid,
            specular: T::Mask::splat(false),
            transmission: !reflect,
        }
        .checked()
    }

    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        if self.eta.value() == 1.0 {
            return T::zero();
        }
        let Half { wm, inv_etap, reflect, valid, .. } = self.half_vector(wo, wi);
        let (om, im) = (wo.dot(wm), wi.dot(wm));
        let (r, t) = fresnel_dielectric(om, self.eta);
        let pdf_wm = self.distribution.pdf_wh(wo, wm);
        let (pr, pt) = split_densities(pdf_wm, om, im, inv_etap, r, t);
        T::select(reflect, pr, pt).keep(valid).finite_or_zero()
    }

    fn reciprocity(&self) -> Reciprocity {
        Reciprocity::Interface { eta: self.eta.value() }
    }
}

/// `{"type":"rough-dielectric","eta":1.5,"distribution":D,"masking":..}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughDielectricDesc {
    pub eta: Eta,
    pub distribution: DistributionDesc,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub masking: Option<MaskingDesc>,
}

impl Description for RoughDielectricDesc {
    type Model<P: Scalar> = RoughDielectric<P>;
    const INFO: ModelInfo = ModelInfo {
        name: "rough-dielectric",
        summary: "Walter et al. 2007 microfacet reflection and refraction",
        params: &[
            ETA,
            Param { doc: "beckmann or ggx", ..DISTRIBUTION },
            Param { doc: "smith (default) | smith-correlated", ..MASKING },
        ],
        example: r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.2}}"#,
    };

    fn build<P: Scalar>(
        &self,
        path: &str,
        _base: Option<&Path>,
        seeds: &Seeds,
    ) -> Result<RoughDielectric<P>, DescError> {
        let dpath = join(path, "distribution");
        let d = self.distribution.build(&dpath, seeds)?;
        if !d.has_smith() {
            return Err(err(&join(&dpath, "type"), "rough-dielectric needs a beckmann or ggx distribution"));
        }
        let m = masking_of(path, self.masking, &d)?;
        if m == Masking::VGroove {
            return Err(err(&join(path, "masking"), "rough-dielectric needs smith or smith-correlated masking"));
        }
        let pe = join(path, "eta");
        Ok(RoughDielectric { eta: seeds.num(&pe, self.eta.resolve(&pe)?), distribution: d, masking: m })
    }
}
