//! Measured reflectance: MERL half-angle tables, irregular isotropic samples, and the tools that
//! turn analytic models and raw measurements into tables.
//!
//! - [`merl`]: the `.binary` tables of the MERL database (Matusik et al. 2003), read, written
//!   and looked up exactly as MERL's reference reader does, or with interpolation.
//! - [`sampling`]: importance sampling of a table through a tabulated half-vector distribution.
//! - [`irregular`]: scattered isotropic samples (the Cornell `.brdf` text files, or CSV), looked up
//!   through a kd-tree with Gaussian weights (pbrt-v2's `IrregIsotropicBRDF`).
//! - [`tabulate`]: a table from any BSDF (value at each bin's centre) or from raw samples (binned,
//!   with a robust average per bin), streaming with bounded memory.
//! - [`synth`]: a synthetic database of tables from randomised analytic materials.
//!
//! Every reader reports a problem as one [`MeasuredError`] naming the file, never panics, and
//! allocates no more than the size of the file justifies. Every reader applies one validity rule
//! to the values it reads ([`check_value`]: finite, magnitude at most [`MAX_VALUE`]) and refuses
//! an input with no valid record.
//!
//! Sign policy: a negative value is accepted in raw measurements and irregular samples (noise,
//! out-of-gamut spectra converted to RGB), kept through averages, and the result of a lookup or of
//! a bin's average is clamped at 0; in a MERL table a negative stored value marks a missing bin. Every writer writes a temporary file
//! next to the destination and renames it, so that an interrupted run leaves no partial output.

pub mod irregular;
pub mod merl;
pub mod sampling;
pub mod synth;
pub mod tabulate;

use crate::bxdf::{BxdfFlags, Model, Sampled, TransportMode};
use crate::catalog::{Description, Kind, ModelInfo, Param, Seeds};
use crate::lanes::Scalar;
use crate::lanes::{C3, Real, V3};
use crate::material::{DescError, err, join, resolve_path};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;
use std::sync::Arc;

pub use irregular::{IrregularBxdf, IrregularSamples};
pub use merl::{MerlTable, TableBxdf};

/// A problem with a measured-data file: which file, and what is wrong with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeasuredError {
    pub file: String,
    pub problem: String,
}

impl MeasuredError {
    pub fn new(file: impl Into<String>, problem: impl Into<String>) -> MeasuredError {
        MeasuredError { file: file.into(), problem: problem.into() }
    }

    /// An I/O failure on `file` while doing `what` (e.g. "cannot read").
    pub fn io(file: &Path, what: &str, e: &std::io::Error) -> MeasuredError {
        MeasuredError::new(file.display().to_string(), format!("{what}: {}", crate::material::io_reason(e)))
    }
}

impl fmt::Display for MeasuredError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "'{}': {}", self.file, self.problem)
    }
}

impl std::error::Error for MeasuredError {}

/// The largest magnitude of a measured BRDF value (1/sr) any reader accepts: f32::MAX / 1500,
/// about 2.3e35, the largest value a MERL table can store in f32 in every channel (stored values
/// are the BRDF divided by the channel's scale, at least 1/1500).
pub const MAX_VALUE: f64 = f32::MAX as f64 / 1500.0;

/// The validity rule of every measured reader: `x` (a BRDF value in 1/sr, or a spectral value)
/// is finite and its magnitude at most [`MAX_VALUE`]; the error says what `x` is. Negative values
/// pass (see the sign policy in the module documentation).
pub fn check_value(x: f64) -> Result<f64, String> {
    if is_valid_value(x) {
        Ok(x)
    } else if x.is_nan() {
        Err("NaN is not a value".into())
    } else if x.is_infinite() {
        Err(format!("{x} is not finite"))
    } else {
        Err(format!(
            "{} is beyond the range of measured values (magnitude at most {MAX_VALUE:.3e}, what a MERL table stores in f32)",
            crate::text::number(x)
        ))
    }
}

/// [`check_value`]'s rule as a test, for readers that need no message (NaN fails it).
#[inline]
pub fn is_valid_value(x: f64) -> bool {
    x.abs() <= MAX_VALUE * (1.0 + 1e-12)
}

/// The formats of measured data brdfkit reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeasuredFormat {
    /// MERL `.binary` half-angle table.
    Merl,
    /// Cornell / pbrt-v2 text: wavelengths, then (theta_i, phi_i, theta_o, phi_o, spectrum) records.
    Cornell,
    /// CSV rows of theta_i, phi_i, theta_o, phi_o, r, g, b (radians, linear RGB, 1/sr).
    AngleCsv,
}

impl MeasuredFormat {
    /// The names accepted by the material description's `format` field.
    pub const NAMES: &'static [&'static str] = &["merl", "cornell", "csv"];

    pub fn from_name(name: &str) -> Option<MeasuredFormat> {
        match name {
            "merl" => Some(MeasuredFormat::Merl),
            "cornell" => Some(MeasuredFormat::Cornell),
            "csv" => Some(MeasuredFormat::AngleCsv),
            _ => None,
        }
    }

    /// The format implied by a file name: `.binary` (MERL), `.brdf` (Cornell), `.csv`.
    pub fn from_path(path: &Path) -> Option<MeasuredFormat> {
        match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
            Some("binary") => Some(MeasuredFormat::Merl),
            Some("brdf") => Some(MeasuredFormat::Cornell),
            Some("csv") => Some(MeasuredFormat::AngleCsv),
            _ => None,
        }
    }
}

/// Options of a measured BxDF.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MeasuredOptions {
    /// MERL tables: interpolate between bin centres instead of MERL's nearest-bin lookup.
    pub interpolate: bool,
}

/// A measured reflection model: a MERL table or irregular samples. The data is shared (`Arc`)
/// between clones.
#[derive(Clone, Debug, PartialEq)]
pub enum Measured {
    Table(TableBxdf),
    Irregular(IrregularBxdf),
}

impl Measured {
    /// Load measured data from a file, in `format` or the format its extension names.
    pub fn load(path: &Path, format: Option<MeasuredFormat>, opts: MeasuredOptions) -> Result<Measured, MeasuredError> {
        let format = match format.or_else(|| MeasuredFormat::from_path(path)) {
            Some(f) => f,
            None => {
                return Err(MeasuredError::new(
                    path.display().to_string(),
                    "unknown measured-data format: name it with `format` (merl, cornell or csv) or use the \
                     extension .binary, .brdf or .csv",
                ));
            }
        };
        Ok(match format {
            MeasuredFormat::Merl => Measured::Table(TableBxdf::new(Arc::new(MerlTable::read(path)?), opts.interpolate)),
            MeasuredFormat::Cornell => {
                Measured::Irregular(IrregularBxdf::new(Arc::new(IrregularSamples::read_cornell(path)?)))
            }
            MeasuredFormat::AngleCsv => {
                Measured::Irregular(IrregularBxdf::new(Arc::new(IrregularSamples::read_angle_csv(path)?)))
            }
        })
    }
}

impl Model for Measured {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::GLOSSY_REFLECTION | BxdfFlags::DIFFUSE
    }
    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, mode: TransportMode) -> C3<T> {
        match self {
            Measured::Table(t) => t.eval(wo, wi, mode),
            Measured::Irregular(t) => t.eval(wo, wi, mode),
        }
    }
    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        match self {
            Measured::Table(t) => t.density(wo, wi),
            Measured::Irregular(t) => t.density(wo, wi),
        }
    }
    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T> {
        match self {
            Measured::Table(t) => t.sample(wo, uc, u, mode),
            Measured::Irregular(t) => t.sample(wo, uc, u, mode),
        }
    }
}

/// `{"type":"measured","file":"gold.binary","interpolate":false,"format":"merl"}`: measured data,
/// a MERL table (`.binary`), Cornell samples (`.brdf`) or angle CSV (`.csv`); `format` overrides
/// the extension, `interpolate` applies to MERL tables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuredDesc {
    pub file: String,
    #[serde(default, skip_serializing_if = "is_false")]
    pub interpolate: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<String>,
}

fn is_false(b: &bool) -> bool {
    !*b
}

impl Description for MeasuredDesc {
    type Model<P: Scalar> = Measured;
    const INFO: ModelInfo = ModelInfo {
        name: "measured",
        summary: "measured data: a MERL .binary table (Matusik et al. 2003) or irregular samples (.brdf, .csv)",
        params: &[
            Param {
                name: "file",
                kind: Kind::File,
                doc: "data file, relative to the description's folder: .binary, .brdf or .csv",
            },
            Param {
                name: "format",
                kind: Kind::Choice { options: MeasuredFormat::NAMES, default: None },
                doc: "default from the extension",
            },
            Param {
                name: "interpolate",
                kind: Kind::Bool { default: false },
                doc: "interpolate between MERL bins instead of the nearest-bin lookup",
            },
        ],
        example: r#"{"type":"measured","file":"../shared/data/brdfs/cornell/acryl_blue.brdf"}"#,
    };

    fn build<P: Scalar>(&self, path: &str, base: Option<&Path>, _seeds: &Seeds) -> Result<Measured, DescError> {
        let format = match &self.format {
            None => None,
            Some(f) => Some(MeasuredFormat::from_name(f).ok_or_else(|| {
                err(
                    &join(path, "format"),
                    format!("unknown format `{f}` (known: {})", MeasuredFormat::NAMES.join(", ")),
                )
            })?),
        };
        let m =
            Measured::load(&resolve_path(&self.file, base), format, MeasuredOptions { interpolate: self.interpolate })
                .map_err(|e| err(&join(path, "file"), e.to_string()))?;
        if self.interpolate && !matches!(m, Measured::Table(_)) {
            return Err(err(&join(path, "interpolate"), "interpolation applies to MERL tables only"));
        }
        Ok(m)
    }
}

/// Write `path` through a temporary file renamed into place ([`crate::fileio::write_atomically`]):
/// a reader sees the old file or the whole new one, and a failure or a signal leaves nothing
/// behind.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> Result<(), MeasuredError> {
    crate::fileio::write_atomically(path, write).map_err(|e| MeasuredError::io(path, "cannot write", &e))
}

/// Read a whole file, refusing one larger than `limit` bytes (before allocating for it).
pub(crate) fn read_limited(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>, MeasuredError> {
    use std::io::Read;
    let f = std::fs::File::open(path).map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
    let meta = f.metadata().map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
    if meta.is_dir() {
        return Err(MeasuredError::new(path.display().to_string(), "is a folder, not a file"));
    }
    if meta.len() > limit {
        return Err(MeasuredError::new(
            path.display().to_string(),
            format!("{} bytes is more than a {what} can hold ({limit} bytes at most)", meta.len()),
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    f.take(limit + 1).read_to_end(&mut bytes).map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
    if bytes.len() as u64 > limit {
        return Err(MeasuredError::new(
            path.display().to_string(),
            format!("more than the {limit} bytes a {what} can hold"),
        ));
    }
    Ok(bytes)
}
