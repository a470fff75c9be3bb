//! The description of a Fresnel term: `{"type":"conductor","material":"Au"}`,
//! `{"type":"dielectric","eta":1.5}`, `{"type":"schlick","r0":0.04}`, `{"type":"none"}`.

use super::{Fresnel, approx_k, conductor_preset};
use crate::catalog::{Kind, Param, Seeds};
use crate::lanes::Scalar;
use crate::material::{Color, DescError, Eta, SpectralColor, err, join, tagged_enum_deserialize};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `fresnel` field of the models that reflect off an interface.
pub const FRESNEL: Param = Param {
    name: "fresnel",
    kind: Kind::Object { types: &["conductor", "dielectric", "schlick", "none"] },
    doc: "conductor {eta, k | material | reflectance} | dielectric {eta} | schlick {r0} | none",
};
const R0: Param = crate::catalog::reflectance01("r0", "normal-incidence reflectance");
const DIELECTRIC_ETA: Param = crate::catalog::eta("eta", "inside / outside index");
const REFLECTANCE: Param = Param::color("reflectance", "a reflectance", 0.0, 0.999, "normal-incidence reflectance");
const ETA: Param = Param::color("eta", "an index of refraction", 1e-3, 100.0, "real part of the index");
const K: Param = Param::color("k", "an extinction coefficient", 0.0, 100.0, "imaginary part of the index");

/// The numeric fields of each Fresnel type (`catalog::field`).
pub const FRESNEL_FIELDS: &[(&str, &[Param])] =
    &[("conductor", &[ETA, K, REFLECTANCE]), ("dielectric", &[DIELECTRIC_ETA]), ("schlick", &[R0]), ("none", &[])];

/// A Fresnel term.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum FresnelDesc {
    Conductor(ConductorDesc),
    Dielectric(DielectricFresnelDesc),
    Schlick(SchlickDesc),
    None(NoFresnelDesc),
}

tagged_enum_deserialize!(FresnelDesc, "a Fresnel term", {
    "conductor" => Conductor(ConductorDesc),
    "dielectric" => Dielectric(DielectricFresnelDesc),
    "schlick" => Schlick(SchlickDesc),
    "none" => None(NoFresnelDesc),
});

/// A conductor: `eta` and `k`, or a `material` preset, or a normal-incidence `reflectance`
/// (then eta = 1 and k = 2 sqrt(R / (1 - R)), which reproduces R at normal incidence).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConductorDesc {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eta: Option<SpectralColor>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<SpectralColor>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reflectance: Option<Color>,
}

/// `{"type":"dielectric","eta":1.5}`, eta = inside / outside.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DielectricFresnelDesc {
    pub eta: Eta,
}

/// `{"type":"schlick","r0":[..]}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SchlickDesc {
    pub r0: Color,
}

/// `{"type":"none"}`: F = 1.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoFresnelDesc {}

impl FresnelDesc {
    /// The Fresnel term, the fields `seeds` names as variables of `P`.
    pub fn build<P: Scalar>(&self, path: &str, base: Option<&Path>, seeds: &Seeds) -> Result<Fresnel<P>, DescError> {
        Ok(match self {
            FresnelDesc::None(_) => Fresnel::None,
            FresnelDesc::Dielectric(DielectricFresnelDesc { eta }) => {
                let p = join(path, "eta");
                Fresnel::Dielectric { eta: seeds.num(&p, eta.resolve(&p)?) }
            }
            FresnelDesc::Schlick(SchlickDesc { r0 }) => {
                let p = join(path, "r0");
                Fresnel::Schlick { r0: seeds.color(&p, R0.check_color(&p, r0)?) }
            }
            FresnelDesc::Conductor(ConductorDesc { eta, k, material, reflectance }) => {
                let (eta, k) = match (eta, k, material, reflectance) {
                    (Some(e), Some(k), None, None) => {
                        (e.resolve(&join(path, "eta"), base)?, k.resolve(&join(path, "k"), base)?)
                    }
                    (None, None, Some(m), None) => conductor_preset(m).ok_or_else(|| {
                        err(
                            &join(path, "material"),
                            format!("unknown conductor `{m}` (run `brdfkit list` for the presets)"),
                        )
                    })?,
                    (None, None, None, Some(r)) => {
                        let r = REFLECTANCE.check_color(&join(path, "reflectance"), r)?;
                        (Rgb::ONE, approx_k(r))
                    }
                    (Some(_), None, None, None) => {
                        return Err(err(path, "missing field `k` (a conductor needs both `eta` and `k`)"));
                    }
                    (None, Some(_), None, None) => {
                        return Err(err(path, "missing field `eta` (a conductor needs both `eta` and `k`)"));
                    }
                    (None, None, None, None) => {
                        return Err(err(path, "a conductor needs `eta` and `k`, or `material`, or `reflectance`"));
                    }
                    _ => return Err(err(path, "give one of: `eta` and `k`; `material`; `reflectance`")),
                };
                let (pe, pk) = (join(path, "eta"), join(path, "k"));
                let eta = seeds.color(&pe, ETA.check_color(&pe, &Color(eta))?);
                let k = seeds.color(&pk, K.check_color(&pk, &Color(k))?);
                Fresnel::Conductor { eta, k }
            }
        })
    }
}
