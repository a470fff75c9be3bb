//! The material description: one serde schema (JSON or TOML) for every model, used by the
//! library, the command line, the tests and the explorer.
//!
//! Colours are linear-RGB triples; a single number stands for a grey triple. Unknown fields,
//! wrong types and out-of-range values are rejected with a message naming the field (as a path
//! such as `components[1].bsdf.distribution.alpha`) and the allowed range.

pub mod checked;
pub(crate) mod tagged;
mod values;

pub(crate) use tagged::tagged_enum_deserialize;
pub use values::{Color, Eta, SpectralColor, resolve_path};

use crate::bsdf::{Bsdf, Component};
use crate::bxdf::Bxdf;
use crate::catalog::{Description, Kind, ModelInfo, Param, Seeds};
use crate::lanes::Scalar;
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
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

/// The error `message` at the field `path`.
pub fn err(path: &str, message: impl Into<String>) -> DescError {
    DescError { path: path.to_string(), message: message.into() }
}

/// The path of `field` under `path`.
pub fn join(path: &str, field: &str) -> String {
    if path.is_empty() { field.to_string() } else { format!("{path}.{field}") }
}

// ---------------------------------------------------------------------------------------------
// The schema

macro_rules! material_desc {
    ($($variant:ident($model:ty, $desc:ty) = $name:literal),* $(,)?) => {
        /// A material: one reflection model with its parameters, or a mix of materials.
        #[derive(Clone, Debug, PartialEq, Serialize)]
        #[serde(tag = "type")]
        pub enum MaterialDesc {
            $(#[serde(rename = $name)] $variant($desc),)*
            #[serde(rename = "mix")]
            Mix(MixDesc),
        }

        tagged_enum_deserialize!(MaterialDesc, "a material", {
            $($name => $variant($desc),)*
            "mix" => Mix(MixDesc),
        });

        impl MaterialDesc {
            /// The model name as spelled in the `type` field.
            pub fn type_name(&self) -> &'static str {
                match self {
                    $(MaterialDesc::$variant(_) => $name,)*
                    MaterialDesc::Mix(_) => "mix",
                }
            }

            /// Build the single BxDF of a non-mix description, the fields `seeds` names as
            /// variables of `P` (`Seeds::NONE` and `f64` for an ordinary model).
            pub fn build_bxdf<P: Scalar>(&self, path: &str, base: Option<&Path>, seeds: &Seeds) -> Result<Bxdf<P>, DescError> {
                match self {
                    $(MaterialDesc::$variant(d) => Ok(Bxdf::$variant(Description::build::<P>(d, path, base, seeds)?)),)*
                    MaterialDesc::Mix(_) => Err(err(path, "a mix has several BxDFs; build it with `build`")),
                }
            }
        }
    };
}
crate::bxdf::for_each_model!(material_desc);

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

/// The largest TOML description: 1 MiB. The TOML parser takes up to 100 bytes of memory a byte
/// of text (1.6 GB for 16 MiB of `[1,1,...]`); the largest description of the schema is a few
/// hundred kilobytes.
pub const TOML_BYTES: u64 = 1 << 20;

/// The most BxDFs a material may have, over all its (nested) mixes.
pub const MAX_COMPONENTS: usize = 64;

pub(crate) const MIX_WEIGHT: Param = crate::catalog::nonneg_color("weight", "the component's weight");

/// The catalogue entry of a mix.
pub const MIX_INFO: ModelInfo = ModelInfo {
    name: "mix",
    summary: "weighted sum of materials, sampled in proportion to the weights",
    params: &[Param {
        name: "components",
        kind: Kind::List,
        doc: "non-empty list of {weight: number or RGB >= 0, bsdf: material}",
    }],
    example: r#"{"type":"mix","components":[{"weight":0.7,"bsdf":{"type":"lambertian","reflectance":[0.1,0.3,0.6]}},{"weight":0.3,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"dielectric","eta":1.5}}}]}"#,
};

impl MaterialDesc {
    /// Parse a JSON description.
    /// Parse a JSON description: a leading byte-order mark is skipped, a duplicate key is an
    /// error, and the text may hold at most [`checked::MAX_VALUES`] values.
    pub fn from_json_str(text: &str) -> Result<MaterialDesc, DescError> {
        let v =
            checked::json_value(crate::fileio::skip_bom(text)).map_err(|e| err("", format!("invalid JSON: {e}")))?;
        MaterialDesc::from_value(v)
    }

    /// Parse a TOML description (same schema as JSON: top-level keys, sub-tables for nested
    /// objects, `[[components]]` arrays for mixes).
    pub fn from_toml_str(text: &str) -> Result<MaterialDesc, DescError> {
        let text = crate::fileio::skip_bom(text);
        if text.len() as u64 > TOML_BYTES {
            return Err(err(
                "",
                format!(
                    "a TOML description is at most {} (its parser needs up to 100 times that in memory; JSON may hold {})",
                    crate::fileio::size(TOML_BYTES),
                    crate::fileio::size(crate::fileio::DESCRIPTION_BYTES)
                ),
            ));
        }
        let v: toml::Value = toml::from_str(text).map_err(|e| err("", toml_error(text, &e)))?;
        if !checked::toml_within_limits(&v) {
            return Err(err("", format!("more than {} values: no description holds that many", checked::MAX_VALUES)));
        }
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

    fn collect(&self, path: &str, base: Option<&Path>, weight: Rgb, out: &mut Vec<Component>) -> Result<(), DescError> {
        match self {
            MaterialDesc::Mix(MixDesc { components }) => {
                let cpath = join(path, "components");
                if components.is_empty() {
                    return Err(err(&cpath, "a mix needs at least one component"));
                }

                for (i, c) in components.iter().enumerate() {
                    let p = format!("{cpath}[{i}]");
                    let w = MIX_WEIGHT.check_color(&join(&p, "weight"), &c.weight)?;
                    c.bsdf.collect(&join(&p, "bsdf"), base, weight * w, out)?;
                }
                Ok(())
            }
            _ => {
                if out.len() == MAX_COMPONENTS {
                    return Err(err(
                        path,
                        format!("a material has at most {MAX_COMPONENTS} BxDFs in all its mixes, this is one more"),
                    ));
                }
                let bxdf = self.build_bxdf(path, base, &Seeds::NONE)?;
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

/// A TOML error as one line: where, what, and a short excerpt of the line (the parser's own
/// message quotes the whole line, which may be megabytes of input or hold control characters).
fn toml_error(text: &str, e: &toml::de::Error) -> String {
    let what = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    match e.span() {
        Some(span) if span.start <= text.len() => {
            let start = (0..=span.start).rev().find(|&i| text.is_char_boundary(i)).unwrap_or(0);
            let before = &text[..start];
            let line = before.matches('\n').count() + 1;
            let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
            let column = text[line_start..start].chars().count() + 1;
            let near: String = text[start..].chars().take_while(|&c| c != '\n').collect();
            format!("invalid TOML at line {line}, column {column}: {what} (near `{}`)", crate::text::excerpt(&near))
        }
        _ => format!("invalid TOML: {what}"),
    }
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

/// Load a material from a command-line argument: inline JSON (starting with `{`), the name of a
/// built-in material (`catalog::GALLERY`: `ggx-gold`, `glass`, ...), or the path of a `.json` or
/// `.toml` file (a file of a built-in name in the working folder takes precedence).
pub fn load_material(arg: &str) -> Result<LoadedMaterial, DescError> {
    let t = arg.trim_start();
    if t.starts_with('{') {
        let desc = MaterialDesc::from_json_str(t)
            .map_err(|e| DescError { path: e.path, message: format!("{} (in inline JSON)", e.message) })?;
        return Ok(LoadedMaterial { desc, base: None, source: "inline JSON".into() });
    }
    if let Some(json) = crate::catalog::gallery_material(arg) {
        if !Path::new(arg).exists() {
            let desc = MaterialDesc::from_json_str(json)?;
            return Ok(LoadedMaterial { desc, base: None, source: format!("built-in material '{arg}'") });
        }
    }
    let path = Path::new(arg);
    if path.extension().is_none() && !path.exists() {
        return Err(err(
            "",
            format!("unknown material '{arg}': not a built-in name (brdfkit list --materials) nor a file"),
        ));
    }
    let text = crate::fileio::read_text_capped(path, crate::fileio::DESCRIPTION_BYTES)
        .map_err(|e| err("", e.describe("material file", path)))?;
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    let desc = match ext.as_deref() {
        Some("toml") => MaterialDesc::from_toml_str(&text),
        Some("json") => MaterialDesc::from_json_str(&text),
        _ => {
            return Err(err(
                "",
                format!(
                    "material file '{}' must end in .json or .toml (or pass inline JSON starting with '{{', or a built-in name: brdfkit list --materials)",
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
    crate::fileio::reason(e)
}
