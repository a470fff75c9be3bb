//! Perfect specular reflection (a mirror), Fresnel-modulated.
//!
//! Parameters:
//! - `reflectance` (RGB): a scale on the reflected light;
//! - `fresnel`: the Fresnel term (conductor, dielectric, Schlick or none).

use super::{BsdfSample, BxDF, BxdfFlags, TransportMode};
use crate::fresnel::Fresnel;
use crate::geometry::{Vec2, Vec3, reflect_z};
use crate::spectrum::Rgb;

/// The law of reflection: a delta lobe at the mirror direction of wo,
/// f = R F(cos theta_o) delta(wi - mirror(wo)) / |cos theta_i|.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecularReflection {
    pub reflectance: Rgb,
    pub fresnel: Fresnel,
}

impl BxDF for SpecularReflection {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::SPECULAR_REFLECTION
    }

    fn f(&self, _wo: Vec3, _wi: Vec3, _mode: TransportMode) -> Rgb {
        Rgb::ZERO
    }

    fn sample_f(&self, wo: Vec3, _uc: f64, _u: Vec2, _mode: TransportMode) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = reflect_z(wo);
        let f = self.reflectance * self.fresnel.eval(wo.z) / wi.z;
        Some(BsdfSample { wi, f: super::finite_or_zero(f), pdf: 1.0, flags: BxdfFlags::SPECULAR_REFLECTION, eta: 1.0 })
    }

    fn pdf(&self, _wo: Vec3, _wi: Vec3) -> f64 {
        0.0
    }

    fn rho_hd(&self, wo: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z > 0.0 { self.reflectance * self.fresnel.eval(wo.z) } else { Rgb::ZERO }
    }
}
