//! Phong reflection as a BRDF, with the classic local-shading ambient term (`"phong"`).
//!
//! Parameters:
//! - `diffuse` kd (RGB), `specular` ks (RGB);
//! - `exponent` n (>= 0): the specular highlight's sharpness;
//! - `normalized` (bool): scale the specular lobe by (n + 2) / (2 pi) so that it conserves energy
//!   for kd + ks <= 1 (Lewis 1994, "Making shaders more physically plausible");
//! - `ambient` ka (RGB): used only by local shading (I = ka Ia + sum of lights), never by `f`.
//!
//! Sampling: a cosine-weighted diffuse lobe and a cos^n lobe about the mirror direction of wo,
//! picked in proportion to their estimated albedos.

use super::{BxdfFlags, Model, Sampled, TransportMode, TwoLobes, diffuse_or_glossy, two_lobe_density};
use crate::catalog::{Description, Kind, ModelInfo, Param, Seeds, exponent, nonneg_color};
use crate::lanes::{C3, Mask, Real, Scalar, V3};
use crate::material::{Color, DescError, join};
use crate::math::{FRAC_1_PI, INV_2PI, PI};
use crate::sampling::{cosine_power, cosine_power_density};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Phong 1975, "Illumination for computer generated pictures", read as a BRDF:
/// f = kd/pi + ks max(0, r.wo)^n, with r the mirror of wi about the normal.
#[derive(Clone, Debug, PartialEq)]
pub struct Phong<P = f64> {
    pub diffuse: Rgb<P>,
    pub specular: Rgb<P>,
    pub exponent: P,
    pub normalized: bool,
    pub ambient: Rgb,
}

impl<P: Scalar> Phong<P> {
    /// Scale of the specular lobe: (n + 2)/(2 pi) when normalized, else 1.
    pub fn specular_scale(&self) -> P {
        if self.normalized { (self.exponent + P::c(2.0)) * P::c(INV_2PI) } else { P::one() }
    }
}

impl<P: Scalar> TwoLobes for Phong<P> {
    type P = P;
    fn diffuse_probability(&self) -> P {
        // The cos-weighted integral of the specular lobe at normal incidence is 2 pi / (n + 2)
        // times its scale.
        let lum = self.specular.luminance_p().max(P::zero());
        let s = lum * self.specular_scale() * P::c(2.0) * P::c(PI) / (self.exponent + P::c(2.0));
        diffuse_share(self.diffuse, s)
    }
    #[inline(always)]
    fn sample_glossy<T: Real>(&self, wo: V3<T>, u: [T; 2]) -> (V3<T>, T::Mask) {
        (mirror_z(wo).from_basis(cosine_power(u, self.exponent)), T::Mask::splat(true))
    }
}

/// The probability of picking a diffuse lobe of albedo `diffuse` against a glossy lobe of
/// estimated albedo `glossy` (their luminances; 1 when both vanish).
pub(crate) fn diffuse_share<P: Scalar>(diffuse: Rgb<P>, glossy: P) -> P {
    let d = diffuse.luminance_p().max(P::zero());
    if (d + glossy).value() > 0.0 { d / (d + glossy) } else { P::one() }
}

/// The mirror of `w` about the normal.
#[inline(always)]
fn mirror_z<T: Real>(w: V3<T>) -> V3<T> {
    V3::new(-w.x, -w.y, w.z)
}

impl<P: Scalar> Model for Phong<P> {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION | BxdfFlags::GLOSSY
    }

    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        let c = mirror_z(wi).dot(wo);
        let spec = c.min(T::one()).max(T::zero()).powf(T::lift(self.exponent)).keep(c.gt(T::zero()))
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
        let glossy = cosine_power_density(mirror_z(wo).dot(wi).min(T::one()), self.exponent);
        two_lobe_density(self.diffuse_probability(), wi.z, glossy)
            .keep(wo.z.gt(T::zero()) & wi.z.gt(T::zero()))
            .finite_or_zero()
    }
}

// ---------------------------------------------------------------------------------------------
// Description (shared with Blinn-Phong)

pub(crate) const DIFFUSE: Param = nonneg_color("diffuse", "kd").default(0.0);
pub(crate) const SPECULAR: Param = nonneg_color("specular", "ks");
pub(crate) const EXPONENT: Param = exponent("exponent", "n, the highlight's sharpness");
pub(crate) const AMBIENT: Param = nonneg_color("ambient", "ka, used only by local shading").default(0.0);

fn is_false(b: &bool) -> bool {
    !*b
}
fn is_black(c: &Color) -> bool {
    c.0.is_black()
}

/// Phong and Blinn-Phong: `diffuse`, `specular`, `exponent`, `normalized`, `ambient`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhongDesc {
    #[serde(default)]
    pub diffuse: Color,
    pub specular: Color,
    pub exponent: f64,
    #[serde(default, skip_serializing_if = "is_false")]
    pub normalized: bool,
    #[serde(default, skip_serializing_if = "is_black")]
    pub ambient: Color,
}

/// The validated fields of a Phong-like description: (kd, ks, n, normalized, ka).
pub(crate) type PhongFields<P> = (Rgb<P>, Rgb<P>, P, bool, Rgb);

pub(crate) fn phong_fields<P: Scalar>(d: &PhongDesc, path: &str, seeds: &Seeds) -> Result<PhongFields<P>, DescError> {
    let (pd, ps, pe) = (join(path, "diffuse"), join(path, "specular"), join(path, "exponent"));
    Ok((
        seeds.color(&pd, DIFFUSE.check_color(&pd, &d.diffuse)?),
        seeds.color(&ps, SPECULAR.check_color(&ps, &d.specular)?),
        seeds.num(&pe, EXPONENT.check(&pe, d.exponent)?),
        d.normalized,
        AMBIENT.check_color(&join(path, "ambient"), &d.ambient)?,
    ))
}

impl Description for PhongDesc {
    type Model<P: Scalar> = Phong<P>;
    const INFO: ModelInfo = ModelInfo {
        name: "phong",
        summary: "Phong 1975 as a BRDF: kd/pi + ks (r.v)^n, r the mirror of wi",
        params: &[
            DIFFUSE,
            SPECULAR,
            EXPONENT,
            Param { name: "normalized", kind: Kind::Bool { default: false }, doc: "scale the lobe by (n+2)/(2 pi)" },
            AMBIENT,
        ],
        example: r#"{"type":"phong","diffuse":[0.5,0.2,0.1],"specular":0.3,"exponent":40,"normalized":true}"#,
    };

    fn build<P: Scalar>(&self, path: &str, _base: Option<&Path>, seeds: &Seeds) -> Result<Phong<P>, DescError> {
        let (diffuse, specular, exponent, normalized, ambient) = phong_fields(self, path, seeds)?;
        Ok(Phong { diffuse, specular, exponent, normalized, ambient })
    }
}
