//! The material description: one serde schema (JSON or TOML) for every model, used by the
//! library, the command line, the tests and the explorer.
//!
//! Colours are linear-RGB triples; a single number stands for a grey triple. Unknown fields,
//! wrong types and out-of-range values are rejected with a message naming the field (as a path
//! such as `components[1].bsdf.distribution.alpha`) and the allowed range.

use crate::bsdf::{Bsdf, Component};
use crate::bxdf::*;
use crate::fresnel::{self, Fresnel};
use crate::microfacet::MicrofacetDistribution;
use crate::spectrum::Rgb;
use crate::spectrum::sampled::SampledSpectrum;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;
use std::path::{Path, PathBuf};

/// A description error: the path of the offending field and what is wrong with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DescError {
    pub path: String,
    pub message: String,
}

impl fmt::Display for DescError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() || self.path == "." {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

impl std::error::Error for DescError {}

fn err(path: &str, message: impl Into<String>) -> DescError {
    DescError { path: path.to_string(), message: message.into() }
}

fn join(path: &str, field: &str) -> String {
    if path.is_empty() { field.to_string() } else { format!("{path}.{field}") }
}

// ---------------------------------------------------------------------------------------------
// Value types

/// A colour: `[r, g, b]` or one number for a grey triple.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Color(pub Rgb);

impl Color {
    pub const fn grey(v: f64) -> Color {
        Color(Rgb([v; 3]))
    }
}

impl Default for Color {
    fn default() -> Color {
        Color::grey(0.0)
    }
}

impl Serialize for Color {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let c = self.0.0;
        if c[0] == c[1] && c[1] == c[2] { s.serialize_f64(c[0]) } else { c.serialize(s) }
    }
}

struct ColorVisitor;

impl<'de> Visitor<'de> for ColorVisitor {
    type Value = Color;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number or an [r, g, b] triple of numbers")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Color, E> {
        Ok(Color::grey(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Color, E> {
        Ok(Color::grey(v as f64))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Color, E> {
        Ok(Color::grey(v as f64))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Color, A::Error> {
        let mut c = [0.0; 3];
        for (i, slot) in c.iter_mut().enumerate() {
            *slot = seq
                .next_element::<f64>()?
                .ok_or_else(|| de::Error::invalid_length(i, &"an [r, g, b] triple of three numbers"))?;
        }
        if seq.next_element::<de::IgnoredAny>()?.is_some() {
            return Err(de::Error::invalid_length(4, &"an [r, g, b] triple of three numbers"));
        }
        Ok(Color(Rgb(c)))
    }
}

impl<'de> Deserialize<'de> for Color {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Color, D::Error> {
        d.deserialize_any(ColorVisitor)
    }
}

/// An index of refraction: a number, or the name of a preset (`water`, `glass`, `diamond`, ...).
#[derive(Clone, Debug, PartialEq)]
pub enum Eta {
    Value(f64),
    Named(String),
}

impl Eta {
    fn resolve(&self, path: &str) -> Result<f64, DescError> {
        let v = match self {
            Eta::Value(v) => *v,
            Eta::Named(n) => fresnel::ior_preset(n).ok_or_else(|| {
                let names: Vec<&str> = fresnel::IOR_PRESETS.iter().map(|p| p.name).collect();
                err(path, format!("unknown index-of-refraction preset `{n}` (known: {})", names.join(", ")))
            })?,
        };
        check_range(path, v, 1e-3, 100.0, "an index of refraction in [0.001, 100]")?;
        Ok(v)
    }
}

impl Serialize for Eta {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Eta::Value(v) => s.serialize_f64(*v),
            Eta::Named(n) => s.serialize_str(n),
        }
    }
}

impl<'de> Deserialize<'de> for Eta {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Eta, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Eta;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an index of refraction (a number) or a preset name such as \"glass\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Eta, E> {
                Ok(Eta::Value(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Eta, E> {
                Ok(Eta::Value(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Eta, E> {
                Ok(Eta::Value(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Eta, E> {
                Ok(Eta::Named(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

/// A per-channel optical constant: a number, an `[r, g, b]` triple, or the path of a spectral
/// `.spd` file (`wavelength_nm value` lines), converted to RGB when the material is built.
#[derive(Clone, Debug, PartialEq)]
pub enum SpectralColor {
    Rgb(Color),
    File(String),
}

impl SpectralColor {
    fn resolve(&self, path: &str, base: Option<&Path>) -> Result<Rgb, DescError> {
        match self {
            SpectralColor::Rgb(c) => Ok(c.0),
            SpectralColor::File(f) => {
                let p = resolve_path(f, base);
                SampledSpectrum::from_spd_file(&p).map(|s| s.to_rgb()).map_err(|e| err(path, e.to_string()))
            }
        }
    }
}

impl Serialize for SpectralColor {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            SpectralColor::Rgb(c) => c.serialize(s),
            SpectralColor::File(f) => s.serialize_str(f),
        }
    }
}

impl<'de> Deserialize<'de> for SpectralColor {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<SpectralColor, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = SpectralColor;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number, an [r, g, b] triple, or the path of a .spd spectrum file")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<SpectralColor, E> {
                Ok(SpectralColor::Rgb(Color::grey(v)))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<SpectralColor, E> {
                Ok(SpectralColor::Rgb(Color::grey(v as f64)))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<SpectralColor, E> {
                Ok(SpectralColor::Rgb(Color::grey(v as f64)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<SpectralColor, E> {
                Ok(SpectralColor::File(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<SpectralColor, A::Error> {
                ColorVisitor.visit_seq(seq).map(SpectralColor::Rgb)
            }
        }
        d.deserialize_any(V)
    }
}

fn resolve_path(file: &str, base: Option<&Path>) -> PathBuf {
    let p = Path::new(file);
    match base {
        Some(b) if p.is_relative() => b.join(p),
        _ => p.to_path_buf(),
    }
}

// ---------------------------------------------------------------------------------------------
// Tagged objects
//
// Every description object names its kind in a `type` field. The objects are read with a
// hand-written visitor rather than serde's internally tagged enums, which buffer their content
// and so lose the position of an error: this way an error names the full path of the field.

/// Checks the value of `type` against the known names, so that an unknown one is reported at
/// the `type` field itself.
struct TagSeed {
    variants: &'static [&'static str],
}

impl<'de> de::DeserializeSeed<'de> for TagSeed {
    type Value = String;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<String, D::Error> {
        let t = String::deserialize(d)?;
        if self.variants.contains(&t.as_str()) { Ok(t) } else { Err(de::Error::unknown_variant(&t, self.variants)) }
    }
}

/// The entries of a tagged object after its `type`: any entries that came before `type`
/// (buffered), then the rest of the live map.
struct TaggedRest<M> {
    before: std::vec::IntoIter<(String, serde_json::Value)>,
    pending: Option<(String, serde_json::Value)>,
    map: M,
}

impl<'de, M: MapAccess<'de>> MapAccess<'de> for TaggedRest<M> {
    type Error = M::Error;
    fn next_key_seed<K: de::DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, M::Error> {
        if let Some((k, v)) = self.before.next() {
            let key = seed.deserialize(de::value::StringDeserializer::<M::Error>::new(k.clone()))?;
            self.pending = Some((k, v));
            return Ok(Some(key));
        }
        self.map.next_key_seed(seed)
    }
    fn next_value_seed<V: de::DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, M::Error> {
        if let Some((k, v)) = self.pending.take() {
            return seed.deserialize(v).map_err(|e| de::Error::custom(format!("{k}: {e}")));
        }
        self.map.next_value_seed(seed)
    }
}

/// Read a tagged object: `dispatch` deserialises the variant named by `type` from the rest.
macro_rules! tagged_enum_deserialize {
    ($ty:ident, $what:literal, { $($tag:literal => $variant:ident($inner:ty)),* $(,)? }) => {
        impl<'de> Deserialize<'de> for $ty {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<$ty, D::Error> {
                const VARIANTS: &[&str] = &[$($tag),*];
                struct V;
                impl<'de> Visitor<'de> for V {
                    type Value = $ty;
                    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                        f.write_str(concat!($what, " object with a `type` field"))
                    }
                    fn visit_map<M: MapAccess<'de>>(self, mut map: M) -> Result<$ty, M::Error> {
                        let mut before = Vec::new();
                        loop {
                            match map.next_key::<String>()? {
                                Some(k) if k == "type" => {
                                    let t = map.next_value_seed(TagSeed { variants: VARIANTS })?;
                                    let rest = de::value::MapAccessDeserializer::new(TaggedRest {
                                        before: before.into_iter(),
                                        pending: None,
                                        map,
                                    });
                                    return match t.as_str() {
                                        $($tag => <$inner>::deserialize(rest).map($ty::$variant),)*
                                        _ => Err(de::Error::unknown_variant(&t, VARIANTS)),
                                    };
                                }
                                Some(k) => {
                                    let v: serde_json::Value = map.next_value()?;
                                    before.push((k, v));
                                }
                                None => return Err(de::Error::missing_field("type")),
                            }
                        }
                    }
                }
                d.deserialize_map(V)
            }
        }
    };
}

// ---------------------------------------------------------------------------------------------
// The schema

/// A microfacet distribution.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum DistributionDesc {
    Blinn(BlinnDesc),
    AshikhminShirley(AshikhminShirleyDesc),
    Beckmann(AlphaDesc),
    Ggx(AlphaDesc),
}

tagged_enum_deserialize!(DistributionDesc, "a distribution", {
    "blinn" => Blinn(BlinnDesc),
    "ashikhmin-shirley" => AshikhminShirley(AshikhminShirleyDesc),
    "beckmann" => Beckmann(AlphaDesc),
    "ggx" => Ggx(AlphaDesc),
});

/// `{"type":"blinn","exponent":e}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlinnDesc {
    pub exponent: f64,
}

/// `{"type":"ashikhmin-shirley","exponent_x":ex,"exponent_y":ey}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AshikhminShirleyDesc {
    pub exponent_x: f64,
    pub exponent_y: f64,
}

/// Roughness: `alpha` (isotropic) or `alpha_x` and `alpha_y`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlphaDesc {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_x: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_y: Option<f64>,
}

impl AlphaDesc {
    pub fn isotropic(a: f64) -> AlphaDesc {
        AlphaDesc { alpha: Some(a), ..Default::default() }
    }
    pub fn anisotropic(ax: f64, ay: f64) -> AlphaDesc {
        AlphaDesc { alpha: None, alpha_x: Some(ax), alpha_y: Some(ay) }
    }
}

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

/// The masking-shadowing term of a microfacet model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MaskingDesc {
    VGroove,
    Smith,
    SmithCorrelated,
}

fn one() -> Color {
    Color::grey(1.0)
}
fn fresnel_none() -> FresnelDesc {
    FresnelDesc::None(NoFresnelDesc {})
}
fn is_false(b: &bool) -> bool {
    !*b
}
fn is_black(c: &Color) -> bool {
    c.0.is_black()
}
fn is_one(c: &Color) -> bool {
    c.0 == Rgb::ONE
}

/// A material: one reflection model with its parameters, or a mix of materials.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum MaterialDesc {
    Lambertian(LambertianDesc),
    OrenNayar(OrenNayarDesc),
    Phong(PhongDesc),
    BlinnPhong(PhongDesc),
    Microfacet(MicrofacetDesc),
    SpecularReflection(SpecularReflectionDesc),
    SpecularTransmission(SpecularTransmissionDesc),
    Dielectric(DielectricDesc),
    RoughDielectric(RoughDielectricDesc),
    FresnelBlend(FresnelBlendDesc),
    Lafortune(LafortuneDesc),
    Ward(WardDesc),
    Measured(MeasuredDesc),
    Mix(MixDesc),
}

tagged_enum_deserialize!(MaterialDesc, "a material", {
    "lambertian" => Lambertian(LambertianDesc),
    "oren-nayar" => OrenNayar(OrenNayarDesc),
    "phong" => Phong(PhongDesc),
    "blinn-phong" => BlinnPhong(PhongDesc),
    "microfacet" => Microfacet(MicrofacetDesc),
    "specular-reflection" => SpecularReflection(SpecularReflectionDesc),
    "specular-transmission" => SpecularTransmission(SpecularTransmissionDesc),
    "dielectric" => Dielectric(DielectricDesc),
    "rough-dielectric" => RoughDielectric(RoughDielectricDesc),
    "fresnel-blend" => FresnelBlend(FresnelBlendDesc),
    "lafortune" => Lafortune(LafortuneDesc),
    "ward" => Ward(WardDesc),
    "measured" => Measured(MeasuredDesc),
    "mix" => Mix(MixDesc),
});

/// `{"type":"lambertian","reflectance":[..]}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LambertianDesc {
    pub reflectance: Color,
}

/// `{"type":"oren-nayar","reflectance":[..],"sigma":DEGREES}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrenNayarDesc {
    pub reflectance: Color,
    /// Facet slope standard deviation, in degrees.
    pub sigma: f64,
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

/// `{"type":"microfacet","reflectance":..,"distribution":D,"fresnel":F,"masking":..}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MicrofacetDesc {
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub reflectance: Color,
    pub distribution: DistributionDesc,
    pub fresnel: FresnelDesc,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub masking: Option<MaskingDesc>,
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

/// `{"type":"specular-transmission","transmittance":..,"eta":1.5}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecularTransmissionDesc {
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub transmittance: Color,
    pub eta: Eta,
}

/// `{"type":"dielectric","eta":1.5}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DielectricDesc {
    pub eta: Eta,
}

/// `{"type":"rough-dielectric","eta":1.5,"distribution":D,"masking":..}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughDielectricDesc {
    pub eta: Eta,
    pub distribution: DistributionDesc,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub masking: Option<MaskingDesc>,
}

/// `{"type":"fresnel-blend","diffuse":..,"specular":..,"distribution":D}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FresnelBlendDesc {
    pub diffuse: Color,
    pub specular: Color,
    pub distribution: DistributionDesc,
}

/// `{"type":"lafortune","diffuse":..,"lobes":[{"cx":..,"cy":..,"cz":..,"exponent":..}, ...]}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LafortuneDesc {
    #[serde(default)]
    pub diffuse: Color,
    pub lobes: Vec<LobeDesc>,
}

/// One lobe of a Lafortune model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LobeDesc {
    pub cx: Color,
    pub cy: Color,
    pub cz: Color,
    pub exponent: Color,
}

/// `{"type":"ward","diffuse":..,"specular":..,"alpha_x":..,"alpha_y":..}` (or `alpha`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WardDesc {
    #[serde(default)]
    pub diffuse: Color,
    pub specular: Color,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_x: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_y: Option<f64>,
}

/// `{"type":"measured","file":"gold.binary","interpolate":false,"format":"merl"}`: measured data
/// (see `crate::measured`), a MERL table (`.binary`), Cornell samples (`.brdf`) or angle CSV
/// (`.csv`); `format` overrides the extension, `interpolate` applies to MERL tables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuredDesc {
    pub file: String,
    #[serde(default, skip_serializing_if = "is_false")]
    pub interpolate: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<String>,
}

/// `{"type":"mix","components":[{"weight":w,"bsdf":{...}}, ...]}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MixDesc {
    pub components: Vec<MixComponentDesc>,
}

/// One weighted component of a mix.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MixComponentDesc {
    pub weight: Color,
    pub bsdf: MaterialDesc,
}

// ---------------------------------------------------------------------------------------------
// Ranges

/// Largest exponent accepted for Phong-like lobes.
pub const MAX_EXPONENT: f64 = 1e6;
/// Smallest and largest microfacet / Ward roughness alpha.
pub const MIN_ALPHA: f64 = 1e-4;
pub const MAX_ALPHA: f64 = 10.0;

fn check_range(path: &str, v: f64, lo: f64, hi: f64, what: &str) -> Result<(), DescError> {
    if !v.is_finite() || v < lo || v > hi {
        return Err(err(path, format!("must be {what}, got {v}")));
    }
    Ok(())
}

fn check_color(path: &str, c: &Color, lo: f64, hi: f64, what: &str) -> Result<Rgb, DescError> {
    for (i, v) in c.0.0.iter().enumerate() {
        if !v.is_finite() || *v < lo || *v > hi {
            let channel = ["r", "g", "b"][i];
            return Err(err(path, format!("must be {what}, got {v} in channel {channel}")));
        }
    }
    Ok(c.0)
}

fn nonneg_color(path: &str, c: &Color) -> Result<Rgb, DescError> {
    check_color(path, c, 0.0, 1e6, "a non-negative colour (each channel in [0, 1e6])")
}

fn exponent(path: &str, v: f64) -> Result<f64, DescError> {
    check_range(path, v, 0.0, MAX_EXPONENT, "an exponent in [0, 1e6]")?;
    Ok(v)
}

fn alpha(path: &str, v: f64) -> Result<f64, DescError> {
    check_range(path, v, MIN_ALPHA, MAX_ALPHA, "a roughness alpha in [0.0001, 10]")?;
    Ok(v)
}

/// Resolve `alpha` or (`alpha_x`, `alpha_y`) into an anisotropic pair.
fn alpha_pair(path: &str, a: Option<f64>, ax: Option<f64>, ay: Option<f64>) -> Result<(f64, f64), DescError> {
    match (a, ax, ay) {
        (Some(a), None, None) => {
            let a = alpha(&join(path, "alpha"), a)?;
            Ok((a, a))
        }
        (None, Some(x), Some(y)) => Ok((alpha(&join(path, "alpha_x"), x)?, alpha(&join(path, "alpha_y"), y)?)),
        (Some(_), _, _) => Err(err(path, "give either `alpha` or both `alpha_x` and `alpha_y`, not both forms")),
        (None, Some(_), None) => {
            Err(err(path, "missing field `alpha_y` (anisotropic roughness needs both `alpha_x` and `alpha_y`)"))
        }
        (None, None, Some(_)) => {
            Err(err(path, "missing field `alpha_x` (anisotropic roughness needs both `alpha_x` and `alpha_y`)"))
        }
        (None, None, None) => Err(err(path, "missing field `alpha` (or `alpha_x` and `alpha_y`)")),
    }
}

impl DistributionDesc {
    pub fn build(&self, path: &str) -> Result<MicrofacetDistribution, DescError> {
        Ok(match *self {
            DistributionDesc::Blinn(BlinnDesc { exponent: e }) => {
                MicrofacetDistribution::Blinn { exponent: exponent(&join(path, "exponent"), e)? }
            }
            DistributionDesc::AshikhminShirley(AshikhminShirleyDesc { exponent_x, exponent_y }) => {
                MicrofacetDistribution::AshikhminShirley {
                    exponent_x: exponent(&join(path, "exponent_x"), exponent_x)?,
                    exponent_y: exponent(&join(path, "exponent_y"), exponent_y)?,
                }
            }
            DistributionDesc::Beckmann(AlphaDesc { alpha, alpha_x, alpha_y }) => {
                let (ax, ay) = alpha_pair(path, alpha, alpha_x, alpha_y)?;
                MicrofacetDistribution::Beckmann { alpha_x: ax, alpha_y: ay }
            }
            DistributionDesc::Ggx(AlphaDesc { alpha, alpha_x, alpha_y }) => {
                let (ax, ay) = alpha_pair(path, alpha, alpha_x, alpha_y)?;
                MicrofacetDistribution::Ggx { alpha_x: ax, alpha_y: ay }
            }
        })
    }
}

impl FresnelDesc {
    pub fn build(&self, path: &str, base: Option<&Path>) -> Result<Fresnel, DescError> {
        Ok(match self {
            FresnelDesc::None(_) => Fresnel::None,
            FresnelDesc::Dielectric(DielectricFresnelDesc { eta }) => {
                Fresnel::Dielectric { eta: eta.resolve(&join(path, "eta"))? }
            }
            FresnelDesc::Schlick(SchlickDesc { r0 }) => {
                Fresnel::Schlick { r0: check_color(&join(path, "r0"), r0, 0.0, 1.0, "a reflectance in [0, 1]")? }
            }
            FresnelDesc::Conductor(ConductorDesc { eta, k, material, reflectance }) => {
                let (eta, k) = match (eta, k, material, reflectance) {
                    (Some(e), Some(k), None, None) => {
                        (e.resolve(&join(path, "eta"), base)?, k.resolve(&join(path, "k"), base)?)
                    }
                    (None, None, Some(m), None) => fresnel::conductor_preset(m).ok_or_else(|| {
                        err(
                            &join(path, "material"),
                            format!("unknown conductor `{m}` (run `brdfkit list` for the presets)"),
                        )
                    })?,
                    (None, None, None, Some(r)) => {
                        let r = check_color(&join(path, "reflectance"), r, 0.0, 0.999, "a reflectance in [0, 0.999]")?;
                        (Rgb::ONE, fresnel::approx_k(r))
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
                let eta = check_color(
                    &join(path, "eta"),
                    &Color(eta),
                    1e-3,
                    100.0,
                    "an index of refraction in [0.001, 100]",
                )?;
                let k = check_color(&join(path, "k"), &Color(k), 0.0, 100.0, "an extinction coefficient in [0, 100]")?;
                Fresnel::Conductor { eta, k }
            }
        })
    }
}

fn masking_of(path: &str, m: Option<MaskingDesc>, d: &MicrofacetDistribution) -> Result<Masking, DescError> {
    let m = m.unwrap_or(if d.has_smith() { MaskingDesc::Smith } else { MaskingDesc::VGroove });
    match m {
        MaskingDesc::VGroove => Ok(Masking::VGroove),
        MaskingDesc::Smith | MaskingDesc::SmithCorrelated if !d.has_smith() => Err(err(
            &join(path, "masking"),
            "smith masking needs a beckmann or ggx distribution (blinn and ashikhmin-shirley use v-groove)",
        )),
        MaskingDesc::Smith => Ok(Masking::Smith),
        MaskingDesc::SmithCorrelated => Ok(Masking::SmithCorrelated),
    }
}

impl MaterialDesc {
    /// The model name as spelled in the `type` field.
    pub fn type_name(&self) -> &'static str {
        match self {
            MaterialDesc::Lambertian(_) => "lambertian",
            MaterialDesc::OrenNayar(_) => "oren-nayar",
            MaterialDesc::Phong(_) => "phong",
            MaterialDesc::BlinnPhong(_) => "blinn-phong",
            MaterialDesc::Microfacet(_) => "microfacet",
            MaterialDesc::SpecularReflection(_) => "specular-reflection",
            MaterialDesc::SpecularTransmission(_) => "specular-transmission",
            MaterialDesc::Dielectric(_) => "dielectric",
            MaterialDesc::RoughDielectric(_) => "rough-dielectric",
            MaterialDesc::FresnelBlend(_) => "fresnel-blend",
            MaterialDesc::Lafortune(_) => "lafortune",
            MaterialDesc::Ward(_) => "ward",
            MaterialDesc::Measured(_) => "measured",
            MaterialDesc::Mix(_) => "mix",
        }
    }

    /// Parse a JSON description.
    pub fn from_json_str(text: &str) -> Result<MaterialDesc, DescError> {
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| err("", format!("invalid JSON: {e}")))?;
        MaterialDesc::from_value(v)
    }

    /// Parse a TOML description (same schema as JSON: top-level keys, sub-tables for nested
    /// objects, `[[components]]` arrays for mixes).
    pub fn from_toml_str(text: &str) -> Result<MaterialDesc, DescError> {
        let v: toml::Value = toml::from_str(text).map_err(|e| err("", one_line(&e.to_string())))?;
        check_toml_finite(&v, "")?;
        let json = serde_json::to_value(&v).map_err(|e| err("", e.to_string()))?;
        MaterialDesc::from_value(json)
    }

    /// Deserialise from a JSON value tree.
    pub fn from_value(mut v: serde_json::Value) -> Result<MaterialDesc, DescError> {
        type_first(&mut v);
        serde_path_to_error::deserialize(v).map_err(|e| {
            let path = e.path().to_string();
            err(if path == "." { "" } else { &path }, e.into_inner().to_string())
        })
    }

    /// The description as a JSON value tree.
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }

    /// Serialise to compact JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Build the BSDF, validating every parameter. Relative file paths (spectra, measured data)
    /// are resolved against `base`, normally the folder of the description file.
    pub fn build_with_base(&self, base: Option<&Path>) -> Result<Bsdf, DescError> {
        let mut components = Vec::new();
        self.collect("", base, Rgb::ONE, &mut components)?;
        Ok(Bsdf::new(components))
    }

    /// Build the BSDF with paths relative to the current directory.
    pub fn build(&self) -> Result<Bsdf, DescError> {
        self.build_with_base(None)
    }

    /// Build the single BxDF of a non-mix description.
    pub fn build_bxdf(&self, path: &str, base: Option<&Path>) -> Result<Bxdf, DescError> {
        Ok(match self {
            MaterialDesc::Lambertian(LambertianDesc { reflectance }) => {
                Bxdf::Lambertian(Lambertian::new(nonneg_color(&join(path, "reflectance"), reflectance)?))
            }
            MaterialDesc::OrenNayar(OrenNayarDesc { reflectance, sigma }) => {
                check_range(&join(path, "sigma"), *sigma, 0.0, 90.0, "an angle in degrees in [0, 90]")?;
                Bxdf::OrenNayar(OrenNayar::new(nonneg_color(&join(path, "reflectance"), reflectance)?, *sigma))
            }
            MaterialDesc::Phong(PhongDesc { diffuse, specular, exponent: e, normalized, ambient }) => {
                Bxdf::Phong(Phong {
                    diffuse: nonneg_color(&join(path, "diffuse"), diffuse)?,
                    specular: nonneg_color(&join(path, "specular"), specular)?,
                    exponent: exponent(&join(path, "exponent"), *e)?,
                    normalized: *normalized,
                    ambient: nonneg_color(&join(path, "ambient"), ambient)?,
                })
            }
            MaterialDesc::BlinnPhong(PhongDesc { diffuse, specular, exponent: e, normalized, ambient }) => {
                Bxdf::BlinnPhong(BlinnPhong {
                    diffuse: nonneg_color(&join(path, "diffuse"), diffuse)?,
                    specular: nonneg_color(&join(path, "specular"), specular)?,
                    exponent: exponent(&join(path, "exponent"), *e)?,
                    normalized: *normalized,
                    ambient: nonneg_color(&join(path, "ambient"), ambient)?,
                })
            }
            MaterialDesc::Microfacet(MicrofacetDesc { reflectance, distribution, fresnel, masking }) => {
                let d = distribution.build(&join(path, "distribution"))?;
                Bxdf::TorranceSparrow(TorranceSparrow {
                    reflectance: nonneg_color(&join(path, "reflectance"), reflectance)?,
                    masking: masking_of(path, *masking, &d)?,
                    distribution: d,
                    fresnel: fresnel.build(&join(path, "fresnel"), base)?,
                })
            }
            MaterialDesc::SpecularReflection(SpecularReflectionDesc { reflectance, fresnel }) => {
                Bxdf::SpecularReflection(SpecularReflection {
                    reflectance: nonneg_color(&join(path, "reflectance"), reflectance)?,
                    fresnel: fresnel.build(&join(path, "fresnel"), base)?,
                })
            }
            MaterialDesc::SpecularTransmission(SpecularTransmissionDesc { transmittance, eta }) => {
                Bxdf::SpecularTransmission(SpecularTransmission {
                    transmittance: nonneg_color(&join(path, "transmittance"), transmittance)?,
                    eta: eta.resolve(&join(path, "eta"))?,
                })
            }
            MaterialDesc::Dielectric(DielectricDesc { eta }) => {
                Bxdf::Dielectric(Dielectric { eta: eta.resolve(&join(path, "eta"))? })
            }
            MaterialDesc::RoughDielectric(RoughDielectricDesc { eta, distribution, masking }) => {
                let dpath = join(path, "distribution");
                let d = distribution.build(&dpath)?;
                if !d.has_smith() {
                    return Err(err(&join(&dpath, "type"), "rough-dielectric needs a beckmann or ggx distribution"));
                }
                let m = masking_of(path, *masking, &d)?;
                if m == Masking::VGroove {
                    return Err(err(
                        &join(path, "masking"),
                        "rough-dielectric needs smith or smith-correlated masking",
                    ));
                }
                Bxdf::RoughDielectric(RoughDielectric {
                    eta: eta.resolve(&join(path, "eta"))?,
                    distribution: d,
                    masking: m,
                })
            }
            MaterialDesc::FresnelBlend(FresnelBlendDesc { diffuse, specular, distribution }) => {
                Bxdf::FresnelBlend(FresnelBlend {
                    diffuse: nonneg_color(&join(path, "diffuse"), diffuse)?,
                    specular: check_color(&join(path, "specular"), specular, 0.0, 1.0, "a reflectance in [0, 1]")?,
                    distribution: distribution.build(&join(path, "distribution"))?,
                })
            }
            MaterialDesc::Lafortune(LafortuneDesc { diffuse, lobes }) => {
                let mut out = Vec::with_capacity(lobes.len());
                for (i, l) in lobes.iter().enumerate() {
                    let lp = format!("{}[{i}]", join(path, "lobes"));
                    let coef = |name: &str, c: &Color| {
                        check_color(&join(&lp, name), c, -1e3, 1e3, "a coefficient in [-1000, 1000]")
                    };
                    out.push(LafortuneLobe {
                        cx: coef("cx", &l.cx)?,
                        cy: coef("cy", &l.cy)?,
                        cz: coef("cz", &l.cz)?,
                        exponent: check_color(
                            &join(&lp, "exponent"),
                            &l.exponent,
                            0.0,
                            MAX_EXPONENT,
                            "an exponent in [0, 1e6]",
                        )?,
                    });
                }
                Bxdf::Lafortune(Lafortune { diffuse: nonneg_color(&join(path, "diffuse"), diffuse)?, lobes: out })
            }
            MaterialDesc::Ward(WardDesc { diffuse, specular, alpha, alpha_x, alpha_y }) => {
                let (ax, ay) = alpha_pair(path, *alpha, *alpha_x, *alpha_y)?;
                Bxdf::Ward(Ward {
                    diffuse: nonneg_color(&join(path, "diffuse"), diffuse)?,
                    specular: nonneg_color(&join(path, "specular"), specular)?,
                    alpha_x: ax,
                    alpha_y: ay,
                })
            }
            MaterialDesc::Measured(MeasuredDesc { file, interpolate, format }) => {
                use crate::measured::{Measured, MeasuredFormat, MeasuredOptions};
                let format = match format {
                    None => None,
                    Some(f) => Some(MeasuredFormat::from_name(f).ok_or_else(|| {
                        err(
                            &join(path, "format"),
                            format!("unknown format `{f}` (known: {})", MeasuredFormat::NAMES.join(", ")),
                        )
                    })?),
                };
                let m =
                    Measured::load(&resolve_path(file, base), format, MeasuredOptions { interpolate: *interpolate })
                        .map_err(|e| err(&join(path, "file"), e.to_string()))?;
                if *interpolate && !matches!(m, Measured::Table(_)) {
                    return Err(err(&join(path, "interpolate"), "interpolation applies to MERL tables only"));
                }
                Bxdf::Measured(m)
            }
            MaterialDesc::Mix(_) => return Err(err(path, "a mix has several BxDFs; build it with `build`")),
        })
    }

    fn collect(&self, path: &str, base: Option<&Path>, weight: Rgb, out: &mut Vec<Component>) -> Result<(), DescError> {
        match self {
            MaterialDesc::Mix(MixDesc { components }) => {
                let cpath = join(path, "components");
                if components.is_empty() {
                    return Err(err(&cpath, "a mix needs at least one component"));
                }
                for (i, c) in components.iter().enumerate() {
                    let p = format!("{cpath}[{i}]");
                    let w = nonneg_color(&join(&p, "weight"), &c.weight)?;
                    c.bsdf.collect(&join(&p, "bsdf"), base, weight * w, out)?;
                }
                Ok(())
            }
            _ => {
                let bxdf = self.build_bxdf(path, base)?;
                out.push(Component { weight, bxdf });
                Ok(())
            }
        }
    }
}

/// Move every object's `type` key to the front, so that the tagged-object reader never has to
/// buffer entries (and error paths stay exact).
fn type_first(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            if let Some(t) = m.shift_remove("type") {
                let rest = std::mem::take(m);
                m.insert("type".to_string(), t);
                m.extend(rest);
            }
            m.values_mut().for_each(type_first);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(type_first),
        _ => {}
    }
}

/// TOML can spell nan and inf, which JSON cannot carry: reject them here, by path.
fn check_toml_finite(v: &toml::Value, path: &str) -> Result<(), DescError> {
    match v {
        toml::Value::Float(f) if !f.is_finite() => Err(err(path, format!("must be a finite number, got {f}"))),
        toml::Value::Table(t) => t.iter().try_for_each(|(k, v)| check_toml_finite(v, &join(path, k))),
        toml::Value::Array(a) => {
            a.iter().enumerate().try_for_each(|(i, v)| check_toml_finite(v, &format!("{path}[{i}]")))
        }
        _ => Ok(()),
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Where a material came from, for error messages and relative paths.
#[derive(Clone, Debug)]
pub struct LoadedMaterial {
    pub desc: MaterialDesc,
    /// Folder against which relative paths are resolved.
    pub base: Option<PathBuf>,
    /// The file, or "inline JSON".
    pub source: String,
}

impl LoadedMaterial {
    pub fn build(&self) -> Result<Bsdf, DescError> {
        self.desc
            .build_with_base(self.base.as_deref())
            .map_err(|e| DescError { path: e.path, message: format!("{} (in {})", e.message, self.source) })
    }
}

/// Load a material from a command-line argument: inline JSON (starting with `{`), or the path
/// of a `.json` or `.toml` file.
pub fn load_material(arg: &str) -> Result<LoadedMaterial, DescError> {
    let t = arg.trim_start();
    if t.starts_with('{') {
        let desc = MaterialDesc::from_json_str(t)
            .map_err(|e| DescError { path: e.path, message: format!("{} (in inline JSON)", e.message) })?;
        return Ok(LoadedMaterial { desc, base: None, source: "inline JSON".into() });
    }
    let path = Path::new(arg);
    let text = std::fs::read_to_string(path)
        .map_err(|e| err("", format!("cannot read material file '{}': {}", path.display(), io_reason(&e))))?;
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    let desc = match ext.as_deref() {
        Some("toml") => MaterialDesc::from_toml_str(&text),
        Some("json") => MaterialDesc::from_json_str(&text),
        _ => {
            return Err(err(
                "",
                format!(
                    "material file '{}' must end in .json or .toml (or pass inline JSON starting with '{{')",
                    path.display()
                ),
            ));
        }
    }
    .map_err(|e| DescError { path: e.path, message: format!("{} (in {})", e.message, path.display()) })?;
    Ok(LoadedMaterial {
        desc,
        base: path.parent().map(|p| if p.as_os_str().is_empty() { PathBuf::from(".") } else { p.to_path_buf() }),
        source: path.display().to_string(),
    })
}

/// The reason of an I/O error without Rust's "(os error N)" suffix.
pub fn io_reason(e: &std::io::Error) -> String {
    let s = e.to_string();
    match s.find(" (os error") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}
