//! Lambertian reflection (`"lambertian"`).
//!
//! Parameters:
//! - `reflectance` (RGB, 0..1): the albedo R.
//!
//! Sampling: cosine-weighted.

use super::{BxdfFlags, Model, Sampled, TransportMode, reflection_sample};
use crate::catalog::{Description, ModelInfo, Param, nonneg_color};
use crate::geometry::Vec3;
use crate::lanes::{C3, Mask, Real, V3};
use crate::material::{Color, DescError, join};
use crate::math::FRAC_1_PI;
use crate::sampling::{cosine_hemisphere, cosine_hemisphere_density};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Lambert 1760, "Photometria": f = R / pi, the same in every direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Lambertian {
    pub reflectance: Rgb,
}

impl Lambertian {
    pub fn new(reflectance: Rgb) -> Lambertian {
        Lambertian { reflectance }
    }
}

impl Model for Lambertian {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION
    }

    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        C3::c(self.reflectance * FRAC_1_PI).keep(wo.z.gt(T::zero()) & wi.z.gt(T::zero()))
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
        if wo.z > 0.0 { self.reflectance } else { Rgb::ZERO }
    }

    fn rho_hh(&self, _mode: TransportMode) -> Rgb {
        self.reflectance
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
    type Model = Lambertian;
    const INFO: ModelInfo = ModelInfo {
        name: "lambertian",
        summary: "Lambert: f = R/pi",
        params: &[REFLECTANCE],
        example: r#"{"type":"lambertian","reflectance":[0.8,0.6,0.4]}"#,
    };

    fn build(&self, path: &str, _base: Option<&Path>) -> Result<Lambertian, DescError> {
        Ok(Lambertian::new(REFLECTANCE.check_color(&join(path, "reflectance"), &self.reflectance)?))
    }
}
