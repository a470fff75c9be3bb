//! A smooth dielectric interface (glass, water): specular reflection and transmission.
//!
//! Parameters:
//! - `eta` (> 0): index of refraction inside / outside.
//!
//! Sampling picks reflection with probability F and transmission with probability 1 - F, so the
//! sample weight is 1 for reflection and, in radiance mode, 1 / eta_rel^2 for transmission.

use super::specular_transmission::refract_local;
use super::{BsdfSample, BxDF, BxdfFlags, Reciprocity, TransportMode};
use crate::fresnel::fr_dielectric;
use crate::geometry::{Vec2, Vec3, reflect_z};
use crate::spectrum::Rgb;

/// Fresnel's equations for a smooth interface: a reflection delta of weight F(cos theta_o) and a
/// refraction delta of weight 1 - F, divided by eta_rel^2 in radiance mode.
#[derive(Clone, Debug, PartialEq)]
pub struct Dielectric {
    pub eta: f64,
}

impl BxDF for Dielectric {
    fn flags(&self) -> BxdfFlags {
        if self.eta == 1.0 {
            BxdfFlags::SPECULAR_TRANSMISSION
        } else {
            BxdfFlags::SPECULAR_REFLECTION | BxdfFlags::SPECULAR_TRANSMISSION
        }
    }

    fn f(&self, _wo: Vec3, _wi: Vec3, _mode: TransportMode) -> Rgb {
        Rgb::ZERO
    }

    fn sample_f(&self, wo: Vec3, uc: f64, _u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let r = fr_dielectric(wo.z, self.eta);
        let t = 1.0 - r;
        if uc < r {
            let wi = reflect_z(wo);
            let f = Rgb::splat(r / wi.z.abs());
            Some(BsdfSample {
                wi,
                f: super::finite_or_zero(f),
                pdf: r,
                flags: BxdfFlags::SPECULAR_REFLECTION,
                eta: 1.0,
            })
        } else {
            let (wi, etap) = refract_local(wo, self.eta)?;
            if wi.z == 0.0 || t <= 0.0 {
                return None;
            }
            let mut f = t / wi.z.abs();
            if mode == TransportMode::Radiance {
                f /= etap * etap;
            }
            Some(BsdfSample {
                wi,
                f: super::finite_or_zero(Rgb::splat(f)),
                pdf: t,
                flags: BxdfFlags::SPECULAR_TRANSMISSION,
                eta: etap,
            })
        }
    }

    fn pdf(&self, _wo: Vec3, _wi: Vec3) -> f64 {
        0.0
    }

    fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb {
        if wo.z == 0.0 {
            return Rgb::ZERO;
        }
        let r = fr_dielectric(wo.z, self.eta);
        let t = match (refract_local(wo, self.eta), mode) {
            (None, _) => 0.0,
            (Some((_, etap)), TransportMode::Radiance) => (1.0 - r) / (etap * etap),
            (Some(_), TransportMode::Importance) => 1.0 - r,
        };
        Rgb::splat(r + t)
    }

    fn reciprocity(&self) -> Reciprocity {
        Reciprocity::Interface { eta: self.eta }
    }
}
