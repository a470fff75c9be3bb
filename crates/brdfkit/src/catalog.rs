//! The catalogue of models: each model's parameters with their kinds and ranges (declared in the
//! model's own file and used both to validate descriptions and to print them), one example per
//! model (used by the README and checked by the tests), and the built-in gallery that
//! `brdfkit check` runs on by default and that every command accepts by name.

use crate::lanes::Scalar;
use crate::material::{Color, DescError, err};
use crate::spectrum::Rgb;
use std::path::Path;

/// A model as the material description names it.
#[derive(Debug)]
pub struct ModelInfo {
    pub name: &'static str,
    pub summary: &'static str,
    pub params: &'static [Param],
    pub example: &'static str,
}

/// One field of a model's description.
#[derive(Clone, Copy, Debug)]
pub struct Param {
    pub name: &'static str,
    pub kind: Kind,
    /// What the field means.
    pub doc: &'static str,
}

/// The kind of a field, with its range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// A number in [min, max]; `what` names it in messages ("a roughness alpha").
    Number { what: &'static str, min: f64, max: f64, default: Option<f64> },
    /// An RGB triple (or one number for grey), each channel in [min, max].
    Color { what: &'static str, min: f64, max: f64, default: Option<f64> },
    /// true or false.
    Bool { default: bool },
    /// An index of refraction: a number in [0.001, 100] or a preset name.
    Eta,
    /// One of a fixed set of names.
    Choice { options: &'static [&'static str], default: Option<&'static str> },
    /// A sub-object chosen by its `type`, one of `types`.
    Object { types: &'static [&'static str] },
    /// A list of sub-objects.
    List,
    /// A file path, relative to the description's folder.
    File,
}

impl Param {
    /// A number field in [min, max].
    pub const fn number(name: &'static str, what: &'static str, min: f64, max: f64, doc: &'static str) -> Param {
        Param { name, kind: Kind::Number { what, min, max, default: None }, doc }
    }
    /// A colour field with each channel in [min, max].
    pub const fn color(name: &'static str, what: &'static str, min: f64, max: f64, doc: &'static str) -> Param {
        Param { name, kind: Kind::Color { what, min, max, default: None }, doc }
    }
    /// The same field with a default.
    pub const fn default(self, v: f64) -> Param {
        let kind = match self.kind {
            Kind::Number { what, min, max, .. } => Kind::Number { what, min, max, default: Some(v) },
            Kind::Color { what, min, max, .. } => Kind::Color { what, min, max, default: Some(v) },
            k => k,
        };
        Param { kind, ..self }
    }
    /// A numeric field's range and whether it is a colour (each channel in the range):
    /// `Some((min, max, rgb))` for numbers, colours and indices of refraction.
    pub fn range(&self) -> Option<(f64, f64, bool)> {
        match self.kind {
            Kind::Number { min, max, .. } => Some((min, max, false)),
            Kind::Color { min, max, .. } => Some((min, max, true)),
            Kind::Eta => Some((MIN_ETA, MAX_ETA, false)),
            _ => None,
        }
    }
    /// The same field under another name (`alpha_x` from `alpha`).
    pub const fn named(self, name: &'static str) -> Param {
        Param { name, ..self }
    }

    /// The value `v` of this number field at `path`, or the error naming its range.
    pub fn check(&self, path: &str, v: f64) -> Result<f64, DescError> {
        let Kind::Number { what, min, max, .. } = self.kind else {
            return Err(err(path, format!("field `{}` is not a number field", self.name)));
        };
        if !v.is_finite() || v < min || v > max {
            return Err(err(
                path,
                format!("must be {what} in [{}, {}], got {}", fmt_bound(min), fmt_bound(max), crate::text::number(v)),
            ));
        }
        Ok(v)
    }

    /// The colour `c` of this colour field at `path`, or the error naming its range.
    pub fn check_color(&self, path: &str, c: &Color) -> Result<Rgb, DescError> {
        let Kind::Color { what, min, max, .. } = self.kind else {
            return Err(err(path, format!("field `{}` is not a colour field", self.name)));
        };
        check_channels(path, c.0, what, min, max)
    }

    /// The field's range and meaning, as `brdfkit list` prints it.
    pub fn describe(&self) -> String {
        let range = match self.kind {
            Kind::Number { min, max, default, .. } => {
                let d = default.map(|d| format!(", default {}", fmt_bound(d))).unwrap_or_default();
                format!("number in [{}, {}]{d}", fmt_bound(min), fmt_bound(max))
            }
            Kind::Color { min, max, default, .. } => {
                let d = default.map(|d| format!(", default {}", fmt_bound(d))).unwrap_or_default();
                format!("RGB triple or number, each channel in [{}, {}]{d}", fmt_bound(min), fmt_bound(max))
            }
            Kind::Bool { default } => format!("bool, default {default}"),
            Kind::Eta => "index of refraction in [0.001, 100] or a preset name".to_string(),
            Kind::Choice { options, default } => {
                let d = default.map(|d| format!(", default {d}")).unwrap_or_default();
                format!("{}{d}", options.join(" | "))
            }
            Kind::Object { types } => format!("object with `type` {}", types.join(" | ")),
            Kind::List => "list".to_string(),
            Kind::File => "file path".to_string(),
        };
        if self.doc.is_empty() { range } else { format!("{range}: {}", self.doc) }
    }
}

/// Check every channel of `c` against [min, max].
pub(crate) fn check_channels(path: &str, c: Rgb, what: &str, min: f64, max: f64) -> Result<Rgb, DescError> {
    for (i, v) in c.0.iter().enumerate() {
        if !v.is_finite() || *v < min || *v > max {
            let channel = ["r", "g", "b"][i];
            return Err(err(
                path,
                format!(
                    "must be {what} (each channel in [{}, {}]), got {} in channel {channel}",
                    fmt_bound(min),
                    fmt_bound(max),
                    crate::text::number(*v)
                ),
            ));
        }
    }
    Ok(c)
}

/// A range bound as messages and `brdfkit list` print it: 1e6 rather than 1000000.
fn fmt_bound(v: f64) -> String {
    if v.abs() >= 1e5 && v.is_finite() {
        let e = v.abs().log10().round() as i32;
        if (10f64.powi(e) - v.abs()).abs() < 1e-9 * v.abs() {
            return format!("{}1e{e}", if v < 0.0 { "-" } else { "" });
        }
    }
    crate::text::number(v)
}

/// A model's description type: its catalogue entry and how it builds the model, validating
/// every field.
pub trait Description {
    /// The model, of parameters `P` (models without parameters to differentiate ignore it).
    type Model<P: Scalar>;
    const INFO: ModelInfo;
    /// The model, or the error of the first invalid field (named by its path under `path`).
    /// Relative file paths are resolved against `base`. The fields that `seeds` names become
    /// independent variables of `P` (dual numbers; `f64` ignores them).
    fn build<P: Scalar>(&self, path: &str, base: Option<&Path>, seeds: &Seeds) -> Result<Self::Model<P>, DescError>;
}

/// The fields of a description that are independent variables of a derivative: each named by
/// its path (as messages spell it, `components[1].bsdf.distribution.alpha`) and, for a colour,
/// its channel, with the dual-number slot it takes. A field named without a channel seeds all
/// three channels of a colour alike (a grey colour). The fitter's Jacobian comes from building
/// a description with its fitted fields seeded and evaluating it over [`crate::lanes::Dual`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Seeds {
    slots: Vec<(String, Option<usize>, usize)>,
}

impl Seeds {
    /// No field seeded: every parameter a constant.
    pub const NONE: Seeds = Seeds { slots: Vec::new() };

    /// Seed `path` (channel `channel` of a colour, or the whole field) in `slot`.
    pub fn seed(&mut self, path: impl Into<String>, channel: Option<usize>, slot: usize) {
        self.slots.push((path.into(), channel, slot));
    }

    fn slot(&self, path: &str, channel: Option<usize>) -> Option<usize> {
        self.slots.iter().find(|(p, c, _)| p == path && (*c == channel || c.is_none())).map(|s| s.2)
    }

    /// The number field at `path`, of value `v`.
    pub fn num<P: Scalar>(&self, path: &str, v: f64) -> P {
        if self.slots.is_empty() { P::c(v) } else { P::seeded(v, self.slot(path, None)) }
    }

    /// The colour field at `path`, of value `c`.
    pub fn color<P: Scalar>(&self, path: &str, c: Rgb) -> Rgb<P> {
        if self.slots.is_empty() {
            return Rgb(c.0.map(P::c));
        }
        Rgb([0, 1, 2].map(|i| P::seeded(c[i], self.slot(path, Some(i)))))
    }
}

// ---------------------------------------------------------------------------------------------
// Fields several models share

/// A reflectance-like colour: non-negative (<= 1 to conserve energy).
pub const fn nonneg_color(name: &'static str, doc: &'static str) -> Param {
    Param::color(name, "a non-negative colour", 0.0, 1e6, doc)
}

/// A reflectance in [0, 1] per channel.
pub const fn reflectance01(name: &'static str, doc: &'static str) -> Param {
    Param::color(name, "a reflectance", 0.0, 1.0, doc)
}

/// Largest exponent accepted for Phong-like lobes.
pub const MAX_EXPONENT: f64 = 1e6;
/// Smallest and largest microfacet and Ward roughness alpha.
pub const MIN_ALPHA: f64 = 1e-4;
pub const MAX_ALPHA: f64 = 10.0;

/// An exponent of a cos^n lobe.
pub const fn exponent(name: &'static str, doc: &'static str) -> Param {
    Param::number(name, "an exponent", 0.0, MAX_EXPONENT, doc)
}

/// A roughness alpha.
pub const fn alpha(name: &'static str, doc: &'static str) -> Param {
    Param::number(name, "a roughness alpha", MIN_ALPHA, MAX_ALPHA, doc)
}

/// Smallest and largest index of refraction (a preset name resolves to a number in this range).
pub const MIN_ETA: f64 = 1e-3;
pub const MAX_ETA: f64 = 100.0;

/// An index of refraction field.
pub const fn eta(name: &'static str, doc: &'static str) -> Param {
    Param { name, kind: Kind::Eta, doc }
}

// ---------------------------------------------------------------------------------------------
// The catalogue

/// Where a field sits in a description: at a model's top level, or in one of the sub-objects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place<'a> {
    /// A model object, by its `type` (`lambertian`, `microfacet`, `mix`, ...).
    Model(&'a str),
    /// A `distribution` object, by its `type` (`ggx`, `beckmann`, `blinn`, ...).
    Distribution(&'a str),
    /// A `fresnel` object, by its `type` (`conductor`, `dielectric`, `schlick`).
    Fresnel(&'a str),
    /// One entry of a Lafortune material's `lobes`.
    LafortuneLobe,
    /// One `{"weight": .., "bsdf": ..}` entry of a mix's `components`.
    MixComponent,
}

/// The field `name` at `place` as the catalogue declares it: the `Param` that validates it (so
/// its kind and range are the ones descriptions are checked against), or None if there is no
/// such field.
pub fn field(place: Place, name: &str) -> Option<Param> {
    let fields: &[Param] = match place {
        Place::Model(t) => MODELS.iter().find(|m| m.name == t)?.params,
        Place::Distribution(t) => crate::microfacet::DISTRIBUTION_FIELDS.iter().find(|(n, _)| *n == t)?.1,
        Place::Fresnel(t) => crate::fresnel::FRESNEL_FIELDS.iter().find(|(n, _)| *n == t)?.1,
        Place::LafortuneLobe => crate::bxdf::LAFORTUNE_LOBE_FIELDS,
        Place::MixComponent => &[crate::material::MIX_WEIGHT],
    };
    fields.iter().find(|p| p.name == name).copied()
}

macro_rules! model_infos {
    ($($variant:ident($model:ty, $desc:ty) = $name:literal),* $(,)?) => {
        /// Every model of the material description, in the order of `brdfkit list`.
        pub const MODELS: &[&ModelInfo] = &[$(&<$desc as Description>::INFO,)* &crate::material::MIX_INFO];
    };
}
crate::bxdf::for_each_model!(model_infos);

/// The model named `name` in a description's `type` field.
pub fn model(name: &str) -> Option<&'static ModelInfo> {
    MODELS.iter().copied().find(|m| m.name == name)
}

/// The built-in gallery: every model, with the variants that exercise each distribution and
/// masking term. (name, JSON)
pub const GALLERY: &[(&str, &str)] = &[
    ("lambertian", r#"{"type":"lambertian","reflectance":[0.8,0.6,0.4]}"#),
    ("oren-nayar", r#"{"type":"oren-nayar","reflectance":0.8,"sigma":20}"#),
    ("phong", r#"{"type":"phong","diffuse":[0.5,0.2,0.1],"specular":0.3,"exponent":40,"normalized":true}"#),
    ("phong-classic", r#"{"type":"phong","diffuse":0.5,"specular":0.1,"exponent":20,"ambient":0.1}"#),
    ("blinn-phong", r#"{"type":"blinn-phong","diffuse":[0.1,0.2,0.5],"specular":0.3,"exponent":60,"normalized":true}"#),
    ("mirror-silver", r#"{"type":"specular-reflection","fresnel":{"type":"conductor","material":"Ag"}}"#),
    ("specular-transmission", r#"{"type":"specular-transmission","eta":"glass"}"#),
    ("glass", r#"{"type":"dielectric","eta":1.5}"#),
    (
        "blinn-copper",
        r#"{"type":"microfacet","distribution":{"type":"blinn","exponent":100},"fresnel":{"type":"conductor","material":"Cu"}}"#,
    ),
    (
        "ashikhmin-shirley-aluminium",
        r#"{"type":"microfacet","distribution":{"type":"ashikhmin-shirley","exponent_x":20,"exponent_y":400},"fresnel":{"type":"conductor","material":"Al"}}"#,
    ),
    (
        "beckmann-gold",
        r#"{"type":"microfacet","distribution":{"type":"beckmann","alpha":0.3},"fresnel":{"type":"conductor","material":"Au"}}"#,
    ),
    (
        "ggx-gold",
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#,
    ),
    (
        "ggx-aniso-silver",
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha_x":0.1,"alpha_y":0.4},"fresnel":{"type":"conductor","material":"Ag"},"masking":"smith-correlated"}"#,
    ),
    (
        "ggx-steel-vgroove",
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","material":"steel"},"masking":"v-groove"}"#,
    ),
    ("rough-glass", r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.2}}"#),
    ("rough-water", r#"{"type":"rough-dielectric","eta":"water","distribution":{"type":"beckmann","alpha":0.3}}"#),
    (
        "fresnel-blend",
        r#"{"type":"fresnel-blend","diffuse":[0.6,0.1,0.1],"specular":0.05,"distribution":{"type":"ggx","alpha":0.15}}"#,
    ),
    (
        "lafortune",
        r#"{"type":"lafortune","diffuse":0.2,"lobes":[{"cx":-1.0,"cy":-1.0,"cz":0.95,"exponent":20},{"cx":0.6,"cy":0.6,"cz":0.6,"exponent":5}]}"#,
    ),
    ("ward", r#"{"type":"ward","diffuse":[0.3,0.3,0.35],"specular":0.1,"alpha":0.15}"#),
    ("ward-aniso", r#"{"type":"ward","diffuse":0.1,"specular":0.2,"alpha_x":0.05,"alpha_y":0.3}"#),
    (
        "plastic-mix",
        r#"{"type":"mix","components":[{"weight":0.7,"bsdf":{"type":"lambertian","reflectance":[0.1,0.3,0.6]}},{"weight":0.3,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"dielectric","eta":1.5}}}]}"#,
    ),
    (
        "varnish-mix",
        r#"{"type":"mix","components":[{"weight":0.9,"bsdf":{"type":"lambertian","reflectance":0.5}},{"weight":0.1,"bsdf":{"type":"specular-reflection","fresnel":{"type":"schlick","r0":0.04}}}]}"#,
    ),
];

/// The gallery material named `name`, as JSON.
pub fn gallery_material(name: &str) -> Option<&'static str> {
    GALLERY.iter().find(|(n, _)| *n == name).map(|(_, j)| *j)
}
