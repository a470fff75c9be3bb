//! Lambertian reflection.
//!
//! Parameters:
//! - `reflectance` (RGB, 0..1): the albedo R.

use super::{BsdfSample, BxDF, BxdfFlags, TransportMode};
use crate::geometry::{Vec2, Vec3};
use crate::math::FRAC_1_PI;
use crate::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use crate::spectrum::Rgb;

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

impl BxDF for Lambertian {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION
    }

    fn f(&self, wo: Vec3, wi: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z > 0.0 && wi.z > 0.0 { self.reflectance * FRAC_1_PI } else { Rgb::ZERO }
    }

    fn sample_f(&self, wo: Vec3, _uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        super::reflection_sample(self, wo, sample_cosine_hemisphere(u), mode)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z > 0.0 && wi.z > 0.0 { cosine_hemisphere_pdf(wi.z) } else { 0.0 }
    }

    fn rho_hd(&self, wo: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z > 0.0 { self.reflectance } else { Rgb::ZERO }
    }

    fn rho_hh(&self, _mode: TransportMode) -> Rgb {
        self.reflectance
    }
}
