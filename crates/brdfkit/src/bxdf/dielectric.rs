//! A smooth dielectric interface (glass, water): specular reflection and transmission
//! (`"dielectric"`).
//!
//! Parameters:
//! - `eta` (> 0): index of refraction inside / outside.
//!
//! Sampling picks reflection with probability F and transmission with probability 1 - F, so the
//! sample weight is 1 for reflection and, in radiance mode, 1 / eta_rel^2 for transmission.

use super::specular_transmission::{ETA, radiance_scale, refract_local};
use super::{BxdfFlags, Model, Reciprocity, Sampled, TransportMode};
use crate::catalog::{Description, ModelInfo, Seeds};
use crate::fresnel::fr_dielectric;
use crate::geometry::Vec3;
use crate::lanes::Scalar;
use crate::lanes::{C3, Mask, Real, V3};
use crate::material::{DescError, Eta, join};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Fresnel's equations for a smooth interface: a reflection delta of weight F(cos theta_o) and a
/// refraction delta of weight 1 - F, divided by eta_rel^2 in radiance mode.
#[derive(Clone, Debug, PartialEq)]
pub struct Dielectric {
    pub eta: f64,
}

impl Model for Dielectric {
    fn flags(&self) -> BxdfFlags {
        if self.eta == 1.0 {
            BxdfFlags::SPECULAR_TRANSMISSION
        } else {
            BxdfFlags::SPECULAR_REFLECTION | BxdfFlags::SPECULAR_TRANSMISSION
        }
    }

    #[inline(always)]
    fn eval<T: Real>(&self, _wo: V3<T>, _wi: V3<T>, _mode: TransportMode) -> C3<T> {
        C3::zero()
    }

    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, _u: [T; 2], mode: TransportMode) -> Sampled<T> {
        let r = fr_dielectric(wo.z, self.eta);
        let t = T::one() - r;
        let reflect = uc.lt(r);
        let (wt, etap, ok) = refract_local(wo, self.eta);
        let wr = V3::new(-wo.x, -wo.y, wo.z);
        let wi = V3::select(reflect, wr, wt);
        let f = T::select(reflect, r, t * radiance_scale(etap, mode)) / wi.z.abs();
        let yes = T::Mask::splat(true);
        Sampled {
            wi,
            f: C3::splat(f.finite_or_zero()),
            pdf: T::select(reflect, r, t),
            eta: T::select(reflect, T::one(), etap),
            valid: !wo.z.eq(T::zero()) & (reflect | (ok & t.gt(T::zero()))),
            specular: yes,
            transmission: !reflect,
        }
        .checked()
    }

    #[inline(always)]
    fn density<T: Real>(&self, _wo: V3<T>, _wi: V3<T>) -> T {
        T::zero()
    }

    fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb {
        if wo.z == 0.0 {
            return Rgb::ZERO;
        }
        let r = fr_dielectric(wo.z, self.eta);
        let (_, etap, ok) = refract_local::<f64>(wo.into(), self.eta);
        let t = if ok { (1.0 - r) * radiance_scale(etap, mode) } else { 0.0 };
        Rgb::splat(r + t)
    }

    fn reciprocity(&self) -> Reciprocity {
        Reciprocity::Interface { eta: self.eta }
    }
}

/// `{"type":"dielectric","eta":1.5}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DielectricDesc {
    pub eta: Eta,
}

impl Description for DielectricDesc {
    type Model<P: Scalar> = Dielectric;
    const INFO: ModelInfo = ModelInfo {
        name: "dielectric",
        summary: "smooth dielectric: specular reflection F and refraction 1 - F",
        params: &[ETA],
        example: r#"{"type":"dielectric","eta":1.5}"#,
    };

    fn build<P: Scalar>(&self, path: &str, _base: Option<&Path>, _seeds: &Seeds) -> Result<Dielectric, DescError> {
        Ok(Dielectric { eta: self.eta.resolve(&join(path, "eta"))? })
    }
}
