//! Ashikhmin-Shirley's Fresnel blend: a glossy coat over a diffuse base, energy-coupled
//! (`"fresnel-blend"`).
//!
//! Parameters:
//! - `diffuse` Rd (RGB): the base's albedo;
//! - `specular` Rs (RGB): the coat's normal-incidence reflectance (Schlick's R0);
//! - `distribution`: any microfacet distribution, normalised (see `microfacet`).
//!
//! Sampling: with probability 1/2 a cosine-weighted direction, else a half vector from the
//! distribution reflected about.

use super::{BxdfFlags, Model, Sampled, TransportMode, TwoLobes, diffuse_or_glossy, two_lobe_density};
use crate::catalog::{Description, ModelInfo, Param, Seeds, nonneg_color, reflectance01};
use crate::fresnel::fr_schlick;
use crate::lanes::{C3, Real, Scalar, V3};
use crate::material::{Color, DescError, join};
use crate::math::PI;
use crate::microfacet::{DISTRIBUTION, DistributionDesc, MicrofacetDistribution};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Ashikhmin & Shirley 2000, "An anisotropic Phong BRDF model": diffuse
/// 28/(23 pi) Rd (1 - Rs) (1 - (1 - cos_i/2)^5) (1 - (1 - cos_o/2)^5) plus specular
/// D(wh) F_schlick(wi.wh) / (4 |wi.wh| max(cos_i, cos_o)), with D any normalised distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct FresnelBlend<P = f64> {
    pub diffuse: Rgb<P>,
    pub specular: Rgb<P>,
    pub distribution: MicrofacetDistribution<P>,
}

/// (1 - cos/2)^5.
#[inline(always)]
fn p5<T: Real>(c: T) -> T {
    (T::one() - T::c(0.5) * c).powi(5)
}

impl<P: Scalar> TwoLobes for FresnelBlend<P> {
    type P = P;
    fn diffuse_probability(&self) -> P {
        P::c(0.5)
    }
    #[inline(always)]
    fn sample_glossy<T: Real>(&self, wo: V3<T>, u: [T; 2]) -> (V3<T>, T::Mask) {
        let wh = self.distribution.sample_wh(wo, u);
        (wo.reflect(wh), wo.dot(wh).gt(T::zero()))
    }
}

impl<P: Scalar> Model for FresnelBlend<P> {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION | BxdfFlags::GLOSSY
    }

    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        let k = (T::one() - p5(wi.z)) * (T::one() - p5(wo.z)) * T::c(28.0 / (23.0 * PI));
        let diffuse = C3::splat(k).tint(self.diffuse.zip_p(self.specular, |d, s| d * (P::one() - s)));
        let h = wo + wi;
        let len2 = h.length_squared();
        let wh = h * len2.sqrt().recip();
        let ih = wi.dot(wh).abs();
        let s = self.distribution.d(wh) / (T::c(4.0) * ih * wi.z.max(wo.z));
        let specular = (fr_schlick(ih, self.specular) * s).finite_or_zero().keep(len2.gt(T::zero()));
        (diffuse + specular).keep(wo.z.gt(T::zero()) & wi.z.gt(T::zero())).finite_or_zero()
    }

    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T> {
        diffuse_or_glossy(self, wo, uc, u, mode)
    }

    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        let glossy = self.distribution.pdf_reflected(wo, wi);
        two_lobe_density(P::c(0.5), wi.z, glossy).keep(wo.z.gt(T::zero()) & wi.z.gt(T::zero())).finite_or_zero()
    }
}

const DIFFUSE: Param = nonneg_color("diffuse", "Rd, the base's albedo");
const SPECULAR: Param = reflectance01("specular", "Rs, the coat's Schlick R0");

/// `{"type":"fresnel-blend","diffuse":..,"specular":..,"distribution":D}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FresnelBlendDesc {
    pub diffuse: Color,
    pub specular: Color,
    pub distribution: DistributionDesc,
}

impl Description for FresnelBlendDesc {
    type Model<P: Scalar> = FresnelBlend<P>;
    const INFO: ModelInfo = ModelInfo {
        name: "fresnel-blend",
        summary: "Ashikhmin-Shirley 2000 coupled diffuse and glossy coat",
        params: &[DIFFUSE, SPECULAR, DISTRIBUTION],
        example: r#"{"type":"fresnel-blend","diffuse":[0.6,0.1,0.1],"specular":0.05,"distribution":{"type":"ggx","alpha":0.15}}"#,
    };

    fn build<P: Scalar>(&self, path: &str, _base: Option<&Path>, seeds: &Seeds) -> Result<FresnelBlend<P>, DescError> {
        let (pd, ps) = (join(path, "diffuse"), join(path, "specular"));
        Ok(FresnelBlend {
            diffuse: seeds.color(&pd, DIFFUSE.check_color(&pd, &self.diffuse)?),
            specular: seeds.color(&ps, SPECULAR.check_color(&ps, &self.specular)?),
            distribution: self.distribution.build(&join(path, "distribution"), seeds)?,
        })
    }
}
