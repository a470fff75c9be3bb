//! The value types of descriptions: colours, indices of refraction, spectral constants.

use super::{DescError, err};
use crate::catalog::Param;
use crate::fresnel;
use crate::spectrum::Rgb;
use crate::spectrum::sampled::SampledSpectrum;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;
use std::path::{Path, PathBuf};

/// The range of every index of refraction.
const ETA_RANGE: Param =
    Param::number("eta", "an index of refraction", crate::catalog::MIN_ETA, crate::catalog::MAX_ETA, "");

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

pub(crate) struct ColorVisitor;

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
        let wrong = |n: usize| de::Error::custom(format!("an [r, g, b] triple has three numbers, got {n}"));
        let mut c = [0.0; 3];
        for (i, slot) in c.iter_mut().enumerate() {
            *slot = seq.next_element::<f64>()?.ok_or_else(|| wrong(i))?;
        }
        // Say how many there were, not only that there was a fourth.
        let mut n = 3;
        while seq.next_element::<de::IgnoredAny>()?.is_some() {
            n += 1;
        }
        if n != 3 {
            return Err(wrong(n));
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
    /// The index: the number, or the preset's value, in [0.001, 100].
    pub fn resolve(&self, path: &str) -> Result<f64, DescError> {
        let v = match self {
            Eta::Value(v) => *v,
            Eta::Named(n) => fresnel::ior_preset(n).ok_or_else(|| {
                let names: Vec<&str> = fresnel::IOR_PRESETS.iter().map(|p| p.name).collect();
                err(path, format!("unknown index-of-refraction preset `{n}` (known: {})", names.join(", ")))
            })?,
        };
        ETA_RANGE.check(path, v)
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
    /// The RGB value: the triple, or the spectrum file (relative to `base`) converted to RGB.
    pub fn resolve(&self, path: &str, base: Option<&Path>) -> Result<Rgb, DescError> {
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

/// `file` relative to `base` (unless absolute).
pub fn resolve_path(file: &str, base: Option<&Path>) -> PathBuf {
    let p = Path::new(file);
    match base {
        Some(b) if p.is_relative() => b.join(p),
        _ => p.to_path_buf(),
    }
}
