//! Ward's anisotropic Gaussian reflection (`"ward"`).
//!
//! Parameters:
//! - `diffuse` rho_d (RGB), `specular` rho_s (RGB);
//! - `alpha_x`, `alpha_y` (> 0): standard deviations of the surface slope along the tangent and
//!   the bitangent (or `alpha` for the isotropic model).
//!
//! Sampling (Walter 2005, "Notes on the Ward BRDF"): diffuse cosine-weighted, or a half vector
//! with phi_h = atan(alpha_y/alpha_x tan(2 pi u2)) and
//! tan^2 theta_h = -log(u1) / (cos^2 phi_h / alpha_x^2 + sin^2 phi_h / alpha_y^2), whose density is
//! exp(-tan^2 theta_h (...)) / (pi alpha_x alpha_y cos^3 theta_h).

use super::phong::diffuse_share;
use super::{BxdfFlags, Model, Sampled, TransportMode, TwoLobes, diffuse_or_glossy, two_lobe_density};
use crate::catalog::{Description, ModelInfo, Param, Seeds, nonneg_color};
use crate::lanes::{C3, Real, Scalar, V3};
use crate::material::{Color, DescError, join};
use crate::math::{FRAC_1_PI, INV_4PI, PI};
use crate::microfacet::{ALPHA, ALPHA_X, ALPHA_Y, alpha_pair};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Ward 1992, "Measuring and modeling anisotropic reflection": f = rho_d/pi + rho_s
/// exp(-tan^2 theta_h (cos^2 phi_h/ax^2 + sin^2 phi_h/ay^2)) / (4 pi ax ay sqrt(cos theta_i cos theta_o)).
#[derive(Clone, Debug, PartialEq)]
pub struct Ward<P = f64> {
    pub diffuse: Rgb<P>,
    pub specular: Rgb<P>,
    pub alpha_x: P,
    pub alpha_y: P,
}

impl<P: Scalar> Ward<P> {
    /// tan^2 theta_h (cos^2 phi_h/ax^2 + sin^2 phi_h/ay^2) of a unit half vector.
    #[inline(always)]
    fn exponent<T: Real>(&self, h: V3<T>) -> T {
        ((h.x * T::lift(self.alpha_x.recip())).sqr() + (h.y * T::lift(self.alpha_y.recip())).sqr()) / (h.z * h.z)
    }

    /// Density of the sampled half vectors.
    #[inline(always)]
    fn pdf_h<T: Real>(&self, h: V3<T>) -> T {
        ((-self.exponent(h)).exp() / (h.z * h.z * h.z) * T::lift((P::c(PI) * self.alpha_x * self.alpha_y).recip()))
            .keep(h.z.gt(T::zero()))
            .finite_or_zero()
    }
}

impl<P: Scalar> TwoLobes for Ward<P> {
    type P = P;
    fn diffuse_probability(&self) -> P {
        diffuse_share(self.diffuse, self.specular.luminance_p().max(P::zero()))
    }
    #[inline(always)]
    fn sample_glossy<T: Real>(&self, wo: V3<T>, u: [T; 2]) -> (V3<T>, T::Mask) {
        let (sx, cx) = (u[1] * T::c(2.0 * PI)).sin_cos();
        let phi = (sx * T::lift(self.alpha_y)).atan2(cx * T::lift(self.alpha_x));
        let (sp, cp) = phi.sin_cos();
        let g = (cp * T::lift(self.alpha_x.recip())).sqr() + (sp * T::lift(self.alpha_y.recip())).sqr();
        let tan2 = -(T::one() - u[0]).ln() / g;
        let cos_t = (T::one() + tan2).sqrt().recip();
        let sin_t = (tan2 / (T::one() + tan2)).sqrt();
        let h = V3::new(sin_t * cp, sin_t * sp, cos_t);
        (wo.reflect(h), wo.dot(h).gt(T::zero()))
    }
}

impl<P: Scalar> Model for Ward<P> {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION | BxdfFlags::GLOSSY
    }

    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        let h = (wo + wi).normalize_or(V3::c(0.0, 0.0, 0.0));
        let spec = ((-self.exponent(h)).exp() / (wi.z * wo.z).sqrt()
            * T::lift(P::c(INV_4PI) / (self.alpha_x * self.alpha_y)))
        .keep(h.z.gt(T::zero()))
        .finite_or_zero();
        (C3::c(self.diffuse.map_p(|d| d * P::c(FRAC_1_PI))) + C3::splat(spec).tint(self.specular))
            .keep(wo.z.gt(T::zero()) & wi.z.gt(T::zero()))
            .finite_or_zero()
    }

    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T> {
        diffuse_or_glossy(self, wo, uc, u, mode)
    }

    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        let h = (wo + wi).normalize_or(V3::c(0.0, 0.0, 0.0));
        let oh = wo.dot(h);
        let glossy = (self.pdf_h(h) / (T::c(4.0) * oh)).keep(oh.gt(T::zero()));
        two_lobe_density(self.diffuse_probability(), wi.z, glossy)
            .keep(wo.z.gt(T::zero()) & wi.z.gt(T::zero()))
            .finite_or_zero()
    }
}

const DIFFUSE: Param = nonneg_color("diffuse", "rho_d").default(0.0);
const SPECULAR: Param = nonneg_color("specular", "rho_s");

/// `{"type":"ward","diffuse":..,"specular":..,"alpha_x":..,"alpha_y":..}` (or `alpha`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WardDesc {
    #[serde(default)]
    pub diffuse: Color,
    pub specular: Color,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_x: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_y: Option<f64>,
}

impl Description for WardDesc {
    type Model<P: Scalar> = Ward<P>;
    const INFO: ModelInfo = ModelInfo {
        name: "ward",
        summary: "Ward 1992 anisotropic Gaussian",
        params: &[DIFFUSE, SPECULAR, ALPHA, ALPHA_X, ALPHA_Y],
        example: r#"{"type":"ward","diffuse":0.1,"specular":0.2,"alpha_x":0.05,"alpha_y":0.3}"#,
    };

    fn build<P: Scalar>(&self, path: &str, _base: Option<&Path>, seeds: &Seeds) -> Result<Ward<P>, DescError> {
        let (alpha_x, alpha_y) = alpha_pair(path, self.alpha, self.alpha_x, self.alpha_y, seeds)?;
        let (pd, ps) = (join(path, "diffuse"), join(path, "specular"));
        Ok(Ward {
            diffuse: seeds.color(&pd, DIFFUSE.check_color(&pd, &self.diffuse)?),
            specular: seeds.color(&ps, SPECULAR.check_color(&ps, &self.specular)?),
            alpha_x,
            alpha_y,
        })
    }
}
