//! Torrance-Sparrow microfacet reflection over any microfacet distribution (`"microfacet"`).
//!
//! Parameters:
//! - `reflectance` (RGB, default 1): a scale on the reflected light;
//! - `distribution`: Blinn, Ashikhmin-Shirley, Beckmann or GGX (see `microfacet`);
//! - `fresnel`: conductor, dielectric, Schlick or none, evaluated at wo.wh;
//! - `masking`: `v-groove` (Torrance & Sparrow's shadowing of V-shaped grooves, the default for
//!   Blinn and Ashikhmin-Shirley), `smith` (separable G1(wo) G1(wi), Walter et al. 2007, the
//!   default for Beckmann and GGX) or `smith-correlated` (height-correlated, Heitz 2014).
//!
//! Sampling: wh from the distribution (visible normals for Beckmann and GGX), wi = reflect(wo, wh),
//! with pdf(wi) = pdf(wh) / (4 wo.wh).

use super::{BxdfFlags, Model, Sampled, TransportMode};
use crate::catalog::{Description, Kind, ModelInfo, Param};
use crate::fresnel::{FRESNEL, Fresnel, FresnelDesc};
use crate::lanes::{C3, Mask, Real, V3};
use crate::material::{Color, DescError, err, join};
use crate::microfacet::{DISTRIBUTION, DistributionDesc, MicrofacetDistribution};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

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
    /// G(wo, wi) for the unit half vector wh of a reflection; both directions above the surface
    /// and on the front of the facet.
    #[inline(always)]
    pub fn g<T: Real>(self, d: &MicrofacetDistribution, wo: V3<T>, wi: V3<T>, wh: V3<T>) -> T {
        match self {
            Masking::VGroove => {
                let two_nh_oh = T::c(2.0) * wh.z / wo.dot(wh).abs();
                (two_nh_oh * wo.z.abs()).min(two_nh_oh * wi.z.abs()).min(T::one()).finite_or_zero()
            }
            Masking::Smith => d.g1(wo) * d.g1(wi),
            Masking::SmithCorrelated => (T::one() + d.lambda(wo) + d.lambda(wi)).recip(),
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
    /// Cosine-free value at a known unit half vector, for pairs above the surface.
    #[inline(always)]
    fn eval_wh<T: Real>(&self, wo: V3<T>, wi: V3<T>, wh: V3<T>) -> C3<T> {
        let d = self.distribution.d(wh);
        let g = self.masking.g(&self.distribution, wo, wi, wh);
        let fr = self.fresnel.eval(wo.dot(wh));
        let s = d * g / (T::c(4.0) * wo.z * wi.z);
        (fr * s).tint(self.reflectance).finite_or_zero()
    }
}

impl Model for TorranceSparrow {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::GLOSSY_REFLECTION
    }

    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        let h = wo + wi;
        let len2 = h.length_squared();
        let valid = wo.z.gt(T::zero()) & wi.z.gt(T::zero()) & len2.gt(T::zero());
        self.eval_wh(wo, wi, h * len2.sqrt().recip()).keep(valid)
    }

    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, _uc: T, u: [T; 2], _mode: TransportMode) -> Sampled<T> {
        let wh = self.distribution.sample_wh(wo, u);
        let oh = wo.dot(wh);
        let wi = wo.reflect(wh);
        let pdf = self.distribution.pdf_wh(wo, wh) / (T::c(4.0) * oh);
        let no = T::Mask::splat(false);
        Sampled {
            wi,
            f: self.eval_wh(wo, wi, wh),
            pdf,
            eta: T::one(),
            valid: wo.z.gt(T::zero()) & oh.gt(T::zero()) & wi.z.gt(T::zero()),
            specular: no,
            transmission: no,
        }
        .checked()
    }

    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        let wh = (wo + wi).normalize_or(V3::c(0.0, 0.0, 0.0));
        let oh = wo.dot(wh);
        let valid = wo.z.gt(T::zero()) & wi.z.gt(T::zero()) & oh.gt(T::zero());
        (self.distribution.pdf_wh(wo, wh) / (T::c(4.0) * oh)).keep(valid).finite_or_zero()
    }
}

// ---------------------------------------------------------------------------------------------
// Description

/// The masking-shadowing term of a microfacet model, as the description names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MaskingDesc {
    VGroove,
    Smith,
    SmithCorrelated,
}

/// The masking a description asks for (or the distribution's default), checked against it.
pub(crate) fn masking_of(path: &str, m: Option<MaskingDesc>, d: &MicrofacetDistribution) -> Result<Masking, DescError> {
    let m = m.unwrap_or(if d.has_smith() { MaskingDesc::Smith } else { MaskingDesc::VGroove });
    match m {
        MaskingDesc::VGroove => Ok(Masking::VGroove),
        MaskingDesc::Smith | MaskingDesc::SmithCorrelated if !d.has_smith() => Err(err(
            &join(path, "masking"),
            "smith masking needs a beckmann or ggx distribution (blinn and ashikhmin-shirley use v-groove)",
        )),
        MaskingDesc::Smith => Ok(Masking::Smith),
        MaskingDesc::SmithCorrelated => Ok(Masking::SmithCorrelated),
    }
}

/// The `masking` field.
pub(crate) const MASKING: Param = Param {
    name: "masking",
    kind: Kind::Choice { options: &["v-groove", "smith", "smith-correlated"], default: None },
    doc: "default v-groove for blinn and ashikhmin-shirley, smith for beckmann and ggx",
};

const REFLECTANCE: Param = crate::catalog::nonneg_color("reflectance", "RGB scale").default(1.0);

pub(crate) fn one() -> Color {
    Color::grey(1.0)
}
pub(crate) fn is_one(c: &Color) -> bool {
    c.0 == Rgb::ONE
}

/// `{"type":"microfacet","reflectance":..,"distribution":D,"fresnel":F,"masking":..}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MicrofacetDesc {
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub reflectance: Color,
    pub distribution: DistributionDesc,
    pub fresnel: FresnelDesc,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub masking: Option<MaskingDesc>,
}

impl Description for MicrofacetDesc {
    type Model = TorranceSparrow;
    const INFO: ModelInfo = ModelInfo {
        name: "microfacet",
        summary: "Torrance-Sparrow: R D G F / (4 cos_o cos_i) over any distribution",
        params: &[REFLECTANCE, DISTRIBUTION, FRESNEL, MASKING],
        example: r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#,
    };

    fn build(&self, path: &str, base: Option<&Path>) -> Result<TorranceSparrow, DescError> {
        let d = self.distribution.build(&join(path, "distribution"))?;
        Ok(TorranceSparrow {
            reflectance: REFLECTANCE.check_color(&join(path, "reflectance"), &self.reflectance)?,
            masking: masking_of(path, self.masking, &d)?,
            distribution: d,
            fresnel: self.fresnel.build(&join(path, "fresnel"), base)?,
        })
    }
}
