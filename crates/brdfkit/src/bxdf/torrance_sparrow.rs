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
use crate::catalog::{Description, Kind, ModelInfo, Param, Seeds};
use crate::fresnel::{FRESNEL, Fresnel, FresnelDesc};
use crate::lanes::{C3, Mask, Real, Scalar, V3};
use crate::material::{Color, DescError, err, join};
use crate::microfacet::{
    DISTRIBUTION, DistributionDesc, MicrofacetDistribution, visible_pdf_reflected, visible_pdf_wh,
};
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
    /// G(wo, wi) / (4 |cos theta_o cos theta_i|) for the half vector `h` (not necessarily
    /// normalised) of a reflection, both directions on the front of the facet: the factor of
    /// D F in the Torrance-Sparrow model. The Smith forms follow from A(w) = |cos| (1 + Lambda(w))
    /// (`MicrofacetDistribution::cos_one_plus_lambda`): separable, 1 / (4 A(wo) A(wi));
    /// height-correlated, 1 / (4 (A(wo) |cos_i| + A(wi) |cos_o| - |cos_o cos_i|)).
    #[inline(always)]
    pub fn g_over_4cos<P: Scalar, T: Real>(self, d: &MicrofacetDistribution<P>, wo: V3<T>, wi: V3<T>, h: V3<T>) -> T {
        let (co, ci) = (wo.z.abs(), wi.z.abs());
        let v = match self {
            Masking::VGroove => {
                // 2 (n.h)(n.w)/(wo.h), with n.h / wo.h free of h's length.
                let k = T::c(2.0) * h.z / wo.dot(h).abs();
                (k * co).min(k * ci).min(T::one()) / (T::c(4.0) * co * ci)
            }
            Masking::Smith | Masking::SmithCorrelated => {
                return self.smith_over_4cos(d.twice_cos_one_plus_lambda(wo), d.twice_cos_one_plus_lambda(wi), co, ci);
            }
        };
        v.finite_or_zero()
    }

    /// The Smith forms of `g_over_4cos` (`self` is `Smith` or `SmithCorrelated`) from 2 A(wo),
    /// 2 A(wi) (`twice_cos_one_plus_lambda`) and |cos theta_o|, |cos theta_i|, for a caller that
    /// has 2 A(wo) already (the density uses it too). Every product is exactly twice or four times
    /// the one written with A, so the numbers are those of the formulas above.
    #[inline(always)]
    pub fn smith_over_4cos<T: Real>(self, a2o: T, a2i: T, co: T, ci: T) -> T {
        let v = match self {
            Masking::SmithCorrelated => (T::c(2.0) * (a2o.mul_add(ci, a2i * co) - T::c(2.0) * co * ci)).recip(),
            Masking::Smith | Masking::VGroove => (a2o * a2i).recip(),
        };
        v.finite_or_zero()
    }

    /// G(wo, wi) itself.
    #[inline(always)]
    pub fn g<P: Scalar, T: Real>(self, d: &MicrofacetDistribution<P>, wo: V3<T>, wi: V3<T>, h: V3<T>) -> T {
        (self.g_over_4cos(d, wo, wi, h) * T::c(4.0) * wo.z.abs() * wi.z.abs()).finite_or_zero()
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
pub struct TorranceSparrow<P = f64> {
    pub reflectance: Rgb<P>,
    pub distribution: MicrofacetDistribution<P>,
    pub fresnel: Fresnel<P>,
    pub masking: Masking,
}

impl<P: Scalar> TorranceSparrow<P> {
    /// D(h), G(wo, wi) / (4 cos theta_o cos theta_i) and 2 A(wo) (`twice_cos_one_plus_lambda`,
    /// which the visible-normal densities use too) for the half vector `h` (not necessarily
    /// normalised) of a pair above the surface.
    #[inline(always)]
    fn terms<T: Real>(&self, wo: V3<T>, wi: V3<T>, h: V3<T>) -> (T, T, T) {
        let d = &self.distribution;
        let a2o = d.twice_cos_one_plus_lambda(wo);
        let g = match self.masking {
            Masking::VGroove => self.masking.g_over_4cos(d, wo, wi, h),
            m => m.smith_over_4cos(a2o, d.twice_cos_one_plus_lambda(wi), wo.z.abs(), wi.z.abs()),
        };
        (d.d(h), g, a2o)
    }

    /// f and, if `with_density`, the density (else 0), sharing D(wo + wi) and A(wo) for Beckmann
    /// and GGX: the numbers of `eval` and `density` apart.
    #[inline(always)]
    fn eval_density_with<T: Real>(&self, wo: V3<T>, wi: V3<T>, with_density: bool) -> (C3<T>, T) {
        let h = wo + wi;
        let len2 = h.length_squared();
        let valid = wo.z.gt(T::zero()) & wi.z.gt(T::zero()) & len2.gt(T::zero());
        // For unit wo and wi, wo.h = 1 + wo.wi = |h|^2 / 2: cos^2(wo, h) = |h|^2 / 4.
        let cos2 = (len2 * T::c(0.25)).min(T::one());
        let (d, g, a2o) = self.terms(wo, wi, h);
        let f = self.value(d * g, cos2).keep(valid);
        let pdf = match (with_density, self.distribution.has_smith()) {
            (false, _) => T::zero(),
            (true, true) => visible_pdf_reflected(wo, h, d, a2o).keep(wi.z.gt(T::zero())),
            (true, false) => self.density(wo, wi),
        };
        (f, pdf)
    }

    /// R F(cos) D G / (4 cos theta_o cos theta_i) from `dg` = D G / (4 cos theta_o cos theta_i)
    /// and the squared cosine of wo with the half vector.
    #[inline(always)]
    fn value<T: Real>(&self, dg: T, cos2: T) -> C3<T> {
        (self.fresnel.eval_cos2(cos2) * dg).tint(self.reflectance).finite_or_zero()
    }
}

impl<P: Scalar> Model for TorranceSparrow<P> {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::GLOSSY_REFLECTION
    }

    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        self.eval_density_with(wo, wi, false).0
    }

    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, _uc: T, u: [T; 2], _mode: TransportMode) -> Sampled<T> {
        let wh = self.distribution.sample_wh(wo, u);
        let oh = wo.dot(wh);
        let wi = wo.reflect(wh);
        let (d, g, a2o) = self.terms(wo, wi, wh);
        // The visible-normal density from the same D and A(wo) as f.
        let pdf_wh = if self.distribution.has_smith() {
            visible_pdf_wh(wo, wh, d, a2o)
        } else {
            self.distribution.pdf_wh(wo, wh)
        };
        let no = T::Mask::splat(false);
        Sampled {
            wi,
            f: self.value(d * g, (oh * oh).min(T::one())),
            pdf: pdf_wh / (T::c(4.0) * oh),
            eta: T::one(),
            valid: wo.z.gt(T::zero()) & oh.gt(T::zero()) & wi.z.gt(T::zero()),
            specular: no,
            transmission: no,
        }
        .checked()
    }

    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        self.distribution.pdf_reflected(wo, wi).keep(wi.z.gt(T::zero()))
    }

    #[inline(always)]
    fn eval_density<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> (C3<T>, T) {
        self.eval_density_with(wo, wi, true)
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
pub(crate) fn masking_of<P: Scalar>(
    path: &str,
    m: Option<MaskingDesc>,
    d: &MicrofacetDistribution<P>,
) -> Result<Masking, DescError> {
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
    type Model<P: Scalar> = TorranceSparrow<P>;
    const INFO: ModelInfo = ModelInfo {
        name: "microfacet",
        summary: "Torrance-Sparrow: R D G F / (4 cos_o cos_i) over any distribution",
        params: &[REFLECTANCE, DISTRIBUTION, FRESNEL, MASKING],
        example: r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#,
    };

    fn build<P: Scalar>(
        &self,
        path: &str,
        base: Option<&Path>,
        seeds: &Seeds,
    ) -> Result<TorranceSparrow<P>, DescError> {
        let d = self.distribution.build(&join(path, "distribution"), seeds)?;
        let pr = join(path, "reflectance");
        Ok(TorranceSparrow {
            reflectance: seeds.color(&pr, REFLECTANCE.check_color(&pr, &self.reflectance)?),
            masking: masking_of(path, self.masking, &d)?,
            distribution: d,
            fresnel: self.fresnel.build(&join(path, "fresnel"), base, seeds)?,
        })
    }
}
