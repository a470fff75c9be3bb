//! Perfect specular transmission through a dielectric interface, Fresnel-modulated.
//!
//! Parameters:
//! - `transmittance` (RGB): a scale on the transmitted light;
//! - `eta` (> 0): index of refraction inside / outside (the side the normal points to is outside).

use super::{BsdfSample, BxDF, BxdfFlags, Reciprocity, TransportMode};
use crate::fresnel::fr_dielectric;
use crate::geometry::{Vec2, Vec3, refract};
use crate::spectrum::Rgb;

/// Snell's law: a delta lobe at the refracted direction, weighted by T (1 - F(cos theta_o));
/// in radiance mode divided by eta_rel^2, eta_rel = eta on wi's side / eta on wo's side.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecularTransmission {
    pub transmittance: Rgb,
    pub eta: f64,
}

/// Refract wo through the smooth interface z = 0 of relative index `eta` (inside / outside).
/// Returns wi and eta_rel = eta on wi's side / eta on wo's side, or `None` at total internal
/// reflection.
pub(crate) fn refract_local(wo: Vec3, eta: f64) -> Option<(Vec3, f64)> {
    let (n, etap) = if wo.z > 0.0 { (Vec3::Z, eta) } else { (-Vec3::Z, 1.0 / eta) };
    refract(wo, n, etap).map(|wi| (wi, etap))
}

impl BxDF for SpecularTransmission {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::SPECULAR_TRANSMISSION
    }

    fn f(&self, _wo: Vec3, _wi: Vec3, _mode: TransportMode) -> Rgb {
        Rgb::ZERO
    }

    fn sample_f(&self, wo: Vec3, _uc: f64, _u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let (wi, etap) = refract_local(wo, self.eta)?;
        if wi.z == 0.0 {
            return None;
        }
        let t = 1.0 - fr_dielectric(wo.z, self.eta);
        let mut f = self.transmittance * (t / wi.z.abs());
        if mode == TransportMode::Radiance {
            f /= etap * etap;
        }
        Some(BsdfSample {
            wi,
            f: super::finite_or_zero(f),
            pdf: 1.0,
            flags: BxdfFlags::SPECULAR_TRANSMISSION,
            eta: etap,
        })
    }

    fn pdf(&self, _wo: Vec3, _wi: Vec3) -> f64 {
        0.0
    }

    fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb {
        match self.sample_f(wo, 0.5, crate::geometry::Vec2::splat(0.5), mode) {
            Some(s) => s.weight(),
            None => Rgb::ZERO,
        }
    }

    fn reciprocity(&self) -> Reciprocity {
        Reciprocity::Interface { eta: self.eta }
    }
}
