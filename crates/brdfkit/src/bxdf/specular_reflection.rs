//! Perfect specular reflection (a mirror), Fresnel-modulated (`"specular-reflection"`).
//!
//! Parameters:
//! - `reflectance` (RGB): a scale on the reflected light;
//! - `fresnel`: the Fresnel term (conductor, dielectric, Schlick or none; default none).

use super::torrance_sparrow::{is_one, one};
use super::{BxdfFlags, Model, Sampled, TransportMode};
use crate::catalog::{Description, ModelInfo, Param, Seeds, nonneg_color};
use crate::fresnel::{FRESNEL, Fresnel, FresnelDesc, NoFresnelDesc};
use crate::geometry::Vec3;
use crate::lanes::Scalar;
use crate::lanes::{C3, Mask, Real, V3};
use crate::material::{Color, DescError, join};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The law of reflection: a delta lobe at the mirror direction of wo,
/// f = R F(cos theta_o) delta(wi - mirror(wo)) / |cos theta_i|.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecularReflection {
    pub reflectance: Rgb,
    pub fresnel: Fresnel,
}

impl Model for SpecularReflection {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::SPECULAR_REFLECTION
    }

    #[inline(always)]
    fn eval<T: Real>(&self, _wo: V3<T>, _wi: V3<T>, _mode: TransportMode) -> C3<T> {
        C3::zero()
    }

    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, _uc: T, _u: [T; 2], _mode: TransportMode) -> Sampled<T> {
        let wi = V3::new(-wo.x, -wo.y, wo.z);
        let f = (self.fresnel.eval(wo.z) * wi.z.recip()).tint(self.reflectance).finite_or_zero();
        let yes = T::Mask::splat(true);
        Sampled { wi, f, pdf: T::one(), eta: T::one(), valid: wo.z.gt(T::zero()), specular: yes, transmission: !yes }
            .checked()
    }

    #[inline(always)]
    fn density<T: Real>(&self, _wo: V3<T>, _wi: V3<T>) -> T {
        T::zero()
    }

    fn rho_hd(&self, wo: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z > 0.0 { self.reflectance * self.fresnel.eval_f64(wo.z) } else { Rgb::ZERO }
    }
}

const REFLECTANCE: Param = nonneg_color("reflectance", "RGB scale").default(1.0);

fn fresnel_none() -> FresnelDesc {
    FresnelDesc::None(NoFresnelDesc {})
}

/// `{"type":"specular-reflection","reflectance":..,"fresnel":F}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecularReflectionDesc {
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub reflectance: Color,
    #[serde(default = "fresnel_none")]
    pub fresnel: FresnelDesc,
}

impl Description for SpecularReflectionDesc {
    type Model<P: Scalar> = SpecularReflection;
    const INFO: ModelInfo = ModelInfo {
        name: "specular-reflection",
        summary: "perfect mirror, Fresnel-modulated (delta lobe)",
        params: &[REFLECTANCE, Param { doc: "as for microfacet; default none", ..FRESNEL }],
        example: r#"{"type":"specular-reflection","fresnel":{"type":"conductor","material":"Ag"}}"#,
    };

    fn build<P: Scalar>(
        &self,
        path: &str,
        base: Option<&Path>,
        _seeds: &Seeds,
    ) -> Result<SpecularReflection, DescError> {
        Ok(SpecularReflection {
            reflectance: REFLECTANCE.check_color(&join(path, "reflectance"), &self.reflectance)?,
            fresnel: self.fresnel.build::<f64>(&join(path, "fresnel"), base, &Seeds::NONE)?,
        })
    }
}
