//! Oren-Nayar rough diffuse reflection (`"oren-nayar"`).
//!
//! Parameters:
//! - `reflectance` (RGB, 0..1): the albedo R of the facets;
//! - `sigma` (degrees, 0..90): standard deviation of the facet slope angle.
//!
//! Sampling: cosine-weighted.

use super::{BxdfFlags, Model, Sampled, TransportMode, reflection_sample};
use crate::catalog::{Description, ModelInfo, Param, Seeds, nonneg_color};
use crate::lanes::{C3, Mask, Real, Scalar, V3};
use crate::material::{Color, DescError, join};
use crate::math::FRAC_1_PI;
use crate::sampling::{cosine_hemisphere, cosine_hemisphere_density};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Oren & Nayar 1994, "Generalization of Lambert's reflectance model" (qualitative model):
/// f = R/pi (A + B max(0, cos(phi_i - phi_o)) sin(alpha) tan(beta)), alpha = max(theta_i, theta_o),
/// beta = min(theta_i, theta_o), A = 1 - sigma^2 / (2 (sigma^2 + 0.33)), B = 0.45 sigma^2 / (sigma^2 + 0.09).
#[derive(Clone, Debug, PartialEq)]
pub struct OrenNayar<P = f64> {
    pub reflectance: Rgb<P>,
    pub sigma_degrees: P,
    a: P,
    b: P,
}

impl<P: Scalar> OrenNayar<P> {
    pub fn new(reflectance: Rgb<P>, sigma_degrees: P) -> OrenNayar<P> {
        let s2 = (sigma_degrees * P::c(std::f64::consts::PI / 180.0)).sqr();
        let a = P::one() - s2 / (P::c(2.0) * (s2 + P::c(0.33)));
        let b = P::c(0.45) * s2 / (s2 + P::c(0.09));
        OrenNayar { reflectance, sigma_degrees, a, b }
    }
}

impl<P: Scalar> Model for OrenNayar<P> {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION
    }

    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        let sin_i = (wi.x * wi.x + wi.y * wi.y).sqrt();
        let sin_o = (wo.x * wo.x + wo.y * wo.y).sqrt();
        // cos(phi_i - phi_o) = (wi_xy . wo_xy) / (sin_i sin_o), 0 where an azimuth is undefined.
        let tiny = T::c(1e-12);
        let max_cos = ((wi.x * wo.x + wi.y * wo.y) / (sin_i * sin_o))
            .clamp(T::zero(), T::one())
            .keep(sin_i.gt(tiny) & sin_o.gt(tiny));
        // alpha is the larger angle (smaller cosine), beta the smaller.
        let i_higher = wi.z.gt(wo.z);
        let sin_alpha = T::select(i_higher, sin_o, sin_i);
        let tan_beta = T::select(i_higher, sin_i / wi.z, sin_o / wo.z);
        let s = T::lift(self.b) * max_cos * sin_alpha * tan_beta + T::lift(self.a);
        C3::c(self.reflectance.map_p(|r| r * P::c(FRAC_1_PI)))
            .scale(s)
            .keep(wo.z.gt(T::zero()) & wi.z.gt(T::zero()))
            .finite_or_zero()
    }

    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, _uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T> {
        reflection_sample(self, wo, cosine_hemisphere(u), T::Mask::splat(true), mode)
    }

    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        cosine_hemisphere_density(wi.z).keep(wo.z.gt(T::zero()))
    }
}

const REFLECTANCE: Param = nonneg_color("reflectance", "the facets' albedo R");
const SIGMA: Param =
    Param::number("sigma", "an angle in degrees", 0.0, 90.0, "facet slope standard deviation, degrees");

/// `{"type":"oren-nayar","reflectance":[..],"sigma":DEGREES}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrenNayarDesc {
    pub reflectance: Color,
    /// Facet slope standard deviation, in degrees.
    pub sigma: f64,
}

impl Description for OrenNayarDesc {
    type Model<P: Scalar> = OrenNayar<P>;
    const INFO: ModelInfo = ModelInfo {
        name: "oren-nayar",
        summary: "Oren-Nayar 1994 rough diffuse (A, B approximation)",
        params: &[REFLECTANCE, SIGMA],
        example: r#"{"type":"oren-nayar","reflectance":0.8,"sigma":20}"#,
    };

    fn build<P: Scalar>(&self, path: &str, _base: Option<&Path>, seeds: &Seeds) -> Result<OrenNayar<P>, DescError> {
        let (ps, pr) = (join(path, "sigma"), join(path, "reflectance"));
        let sigma = seeds.num(&ps, SIGMA.check(&ps, self.sigma)?);
        Ok(OrenNayar::new(seeds.color(&pr, REFLECTANCE.check_color(&pr, &self.reflectance)?), sigma))
    }
}
