//! Lambertian reflection (`"lambertian"`).
//!
//! Parameters:
//! - `reflectance` (RGB, 0..1): the albedo R.
//!
//! Sampling: cosine-weighted.

use super::{BxdfFlags, Model, Sampled, TransportMode, reflection_sample};
use crate::catalog::{Description, ModelInfo, Param, Seeds, nonneg_color};
use crate::geometry::Vec3;
use crate::lanes::{C3, Mask, Real, Scalar, V3};
use crate::material::{Color, DescError, join};
use crate::math::FRAC_1_PI;
use crate::sampling::{cosine_hemisphere, cosine_hemisphere_density};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Lambert 1760, "Photometria": f = R / pi, the same in every direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Lambertian<P = f64> {
    pub reflectance: Rgb<P>,
}

impl<P: Scalar> Lambertian<P> {
    pub fn new(reflectance: Rgb<P>) -> Lambertian<P> {
        Lambertian { reflectance }
    }
}

impl<P: Scalar> Model for Lambertian<P> {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION
    }

    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        C3::c(self.reflectance.map_p(|r| r * P::c(FRAC_1_PI))).keep(wo.z.gt(T::zero()) & wi.z.gt(T::zero()))
    }

    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, _uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T> {
        reflection_sample(self, wo, cosine_hemisphere(u), T::Mask::splat(true), mode)
    }

    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        cosine_hemisphere_density(wi.z).keep(wo.z.gt(T::zero()))
    }

    fn rho_hd(&self, wo: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z > 0.0 { self.reflectance.value() } else { Rgb::ZERO }
    }

    fn rho_hh(&self, _mode: TransportMode) -> Rgb {
        self.reflectance.value()
    }
}

const REFLECTANCE: Param = nonneg_color("reflectance", "the albedo R (<= 1 to conserve energy)");

/// `{"type":"lambertian","reflectance":[..]}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LambertianDesc {
    pub reflectance: Color,
}

impl Description for LambertianDesc {
    type Model<P: Scalar> = Lambertian<P>;
    const INFO: ModelInfo = ModelInfo {
        name: "lambertian",
        summary: "Lambert: f = R/pi",
        params: &[REFLECTANCE],
        example: r#"{"type":"lambertian","reflectance":[0.8,0.6,0.4]}"#,
    };

    fn build<P: Scalar>(&self, path: &str, _base: Option<&Path>, seeds: &Seeds) -> Result<Lambertian<P>, DescError> {
        let p = join(path, "reflectance");
        Ok(Lambertian::new(seeds.color(&p, REFLECTANCE.check_color(&p, &self.reflectance)?)))
    }
}
