//! Blinn-Phong reflection as a BRDF, with the classic local-shading ambient term
//! (`"blinn-phong"`).
//!
//! Parameters:
//! - `diffuse` kd (RGB), `specular` ks (RGB);
//! - `exponent` n (>= 0);
//! - `normalized` (bool): scale the specular lobe by (n + 8) / (8 pi), the usual approximate
//!   normalisation (Akenine-Möller, Haines & Hoffman, "Real-Time Rendering", 3rd ed., 7.6);
//! - `ambient` ka (RGB): used only by local shading, never by `f`.
//!
//! Sampling: a cosine-weighted diffuse lobe, and half vectors with density (n+1)/(2 pi) cos^n
//! theta_h mapped to wi by reflection about them.

use super::phong::{AMBIENT, DIFFUSE, EXPONENT, PhongDesc, SPECULAR, diffuse_share, phong_fields};
use super::{BxdfFlags, Model, Sampled, TransportMode, TwoLobes, diffuse_or_glossy, two_lobe_density};
use crate::catalog::{Description, Kind, ModelInfo, Param, Seeds};
use crate::lanes::{C3, Real, Scalar, V3};
use crate::material::DescError;
use crate::math::{FRAC_1_PI, PI};
use crate::sampling::{cosine_power, cosine_power_density};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Blinn 1977, "Models of light reflection for computer synthesized pictures", read as a BRDF:
/// f = kd/pi + ks (n.h)^n, with h the half vector of wo and wi.
#[derive(Clone, Debug, PartialEq)]
pub struct BlinnPhong<P = f64> {
    pub diffuse: Rgb<P>,
    pub specular: Rgb<P>,
    pub exponent: P,
    pub normalized: bool,
    pub ambient: Rgb,
}

impl<P: Scalar> BlinnPhong<P> {
    /// Scale of the specular lobe: (n + 8)/(8 pi) when normalized, else 1.
    pub fn specular_scale(&self) -> P {
        if self.normalized { (self.exponent + P::c(8.0)) / P::c(8.0 * PI) } else { P::one() }
    }
}

impl<P: Scalar> TwoLobes for BlinnPhong<P> {
    type P = P;
    fn diffuse_probability(&self) -> P {
        let lum = self.specular.luminance_p().max(P::zero());
        let s = lum * self.specular_scale() * P::c(8.0) * P::c(PI) / (self.exponent + P::c(8.0));
        diffuse_share(self.diffuse, s)
    }
    #[inline(always)]
    fn sample_glossy<T: Real>(&self, wo: V3<T>, u: [T; 2]) -> (V3<T>, T::Mask) {
        let wh = cosine_power(u, self.exponent);
        (wo.reflect(wh), wo.dot(wh).gt(T::zero()))
    }
}

impl<P: Scalar> Model for BlinnPhong<P> {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION | BxdfFlags::GLOSSY
    }

    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        let h = (wo + wi).normalize_or(V3::c(0.0, 0.0, 0.0));
        let spec = h.z.min(T::one()).max(T::zero()).powf(T::lift(self.exponent)).keep(h.z.gt(T::zero()))
            * T::lift(self.specular_scale());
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
        let wh = (wo + wi).normalize_or(V3::c(0.0, 0.0, 0.0));
        let d = wo.dot(wh);
        let glossy = (cosine_power_density(wh.z.min(T::one()), self.exponent) / (T::c(4.0) * d)).keep(d.gt(T::zero()));
        two_lobe_density(self.diffuse_probability(), wi.z, glossy)
            .keep(wo.z.gt(T::zero()) & wi.z.gt(T::zero()))
            .finite_or_zero()
    }
}

/// `{"type":"blinn-phong", ...}`: the fields of Phong's description.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct BlinnPhongDesc(pub PhongDesc);

impl Description for BlinnPhongDesc {
    type Model<P: Scalar> = BlinnPhong<P>;
    const INFO: ModelInfo = ModelInfo {
        name: "blinn-phong",
        summary: "Blinn 1977 as a BRDF: kd/pi + ks (n.h)^n",
        params: &[
            DIFFUSE,
            SPECULAR,
            EXPONENT,
            Param { name: "normalized", kind: Kind::Bool { default: false }, doc: "scale the lobe by (n+8)/(8 pi)" },
            AMBIENT,
        ],
        example: r#"{"type":"blinn-phong","diffuse":[0.1,0.2,0.5],"specular":0.3,"exponent":60,"normalized":true}"#,
    };

    fn build<P: Scalar>(&self, path: &str, _base: Option<&Path>, seeds: &Seeds) -> Result<BlinnPhong<P>, DescError> {
        let (diffuse, specular, exponent, normalized, ambient) = phong_fields(&self.0, path, seeds)?;
        Ok(BlinnPhong { diffuse, specular, exponent, normalized, ambient })
    }
}
