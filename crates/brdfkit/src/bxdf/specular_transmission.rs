//! Perfect specular transmission through a dielectric interface, Fresnel-modulated
//! (`"specular-transmission"`).
//!
//! Parameters:
//! - `transmittance` (RGB): a scale on the transmitted light;
//! - `eta` (> 0): index of refraction inside / outside (the side the normal points to is outside).

use super::torrance_sparrow::{is_one, one};
use super::{BxdfFlags, Model, Reciprocity, Sampled, TransportMode};
use crate::catalog::{Description, ModelInfo, Param, Seeds, eta, nonneg_color};
use crate::fresnel::fr_dielectric;
use crate::geometry::Vec3;
use crate::lanes::Scalar;
use crate::lanes::{C3, Mask, Real, V3};
use crate::material::{Color, DescError, Eta, join};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Snell's law: a delta lobe at the refracted direction, weighted by T (1 - F(cos theta_o));
/// in radiance mode divided by eta_rel^2, eta_rel = eta on wi's side / eta on wo's side.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecularTransmission {
    pub transmittance: Rgb,
    pub eta: f64,
}

/// Refract wo through the smooth interface z = 0 of relative index `eta` (inside / outside):
/// wi, eta_rel = eta on wi's side / eta on wo's side, and the lanes without total internal
/// reflection.
#[inline(always)]
pub(crate) fn refract_local<T: Real>(wo: V3<T>, eta: f64) -> (V3<T>, T, T::Mask) {
    let outside = wo.z.gt(T::zero());
    let n = V3::new(T::zero(), T::zero(), T::select(outside, T::one(), -T::one()));
    let etap = T::select(outside, T::c(eta), T::c(1.0 / eta));
    let (wi, ok) = wo.refract(n, etap);
    (wi, etap, ok & !wo.z.eq(T::zero()) & !wi.z.eq(T::zero()))
}

/// The 1/eta_rel^2 factor of transmitted radiance (1 for importance).
#[inline(always)]
pub(crate) fn radiance_scale<T: Real>(etap: T, mode: TransportMode) -> T {
    match mode {
        TransportMode::Radiance => (etap * etap).recip(),
        TransportMode::Importance => T::one(),
    }
}

impl Model for SpecularTransmission {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::SPECULAR_TRANSMISSION
    }

    #[inline(always)]
    fn eval<T: Real>(&self, _wo: V3<T>, _wi: V3<T>, _mode: TransportMode) -> C3<T> {
        C3::zero()
    }

    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, _uc: T, _u: [T; 2], mode: TransportMode) -> Sampled<T> {
        let (wi, etap, ok) = refract_local(wo, self.eta);
        let t = T::one() - fr_dielectric(wo.z, self.eta);
        let f = C3::splat(t / wi.z.abs() * radiance_scale(etap, mode)).tint(self.transmittance).finite_or_zero();
        let yes = T::Mask::splat(true);
        Sampled { wi, f, pdf: T::one(), eta: etap, valid: ok, specular: yes, transmission: yes }.checked()
    }

    #[inline(always)]
    fn density<T: Real>(&self, _wo: V3<T>, _wi: V3<T>) -> T {
        T::zero()
    }

    fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb {
        self.sample::<f64>(wo.into(), 0.5, [0.5, 0.5], mode).weight().into()
    }

    fn reciprocity(&self) -> Reciprocity {
        Reciprocity::Interface { eta: self.eta }
    }
}

const TRANSMITTANCE: Param = nonneg_color("transmittance", "RGB scale").default(1.0);
pub(crate) const ETA: Param = eta("eta", "inside/outside index");

/// `{"type":"specular-transmission","transmittance":..,"eta":1.5}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecularTransmissionDesc {
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub transmittance: Color,
    pub eta: Eta,
}

impl Description for SpecularTransmissionDesc {
    type Model<P: Scalar> = SpecularTransmission;
    const INFO: ModelInfo = ModelInfo {
        name: "specular-transmission",
        summary: "perfect refraction by Snell's law, weighted by T (1 - F) (delta lobe)",
        params: &[TRANSMITTANCE, ETA],
        example: r#"{"type":"specular-transmission","eta":"glass"}"#,
    };

    fn build<P: Scalar>(
        &self,
        path: &str,
        _base: Option<&Path>,
        _seeds: &Seeds,
    ) -> Result<SpecularTransmission, DescError> {
        Ok(SpecularTransmission {
            transmittance: TRANSMITTANCE.check_color(&join(path, "transmittance"), &self.transmittance)?,
            eta: self.eta.resolve(&join(path, "eta"))?,
        })
    }
}
