//! Sampled spectra (piecewise-linear functions of wavelength) and their conversion to linear
//! sRGB.
//!
//! # Convention
//!
//! brdfkit converts a spectral quantity to RGB as if it were a **reflectance seen under CIE
//! illuminant D65**, the white point of sRGB:
//!
//! ```text
//!        ∫ s(λ) D65(λ) cmf(λ) dλ
//! XYZ = -------------------------        cmf = x̄, ȳ, z̄ (CIE 1931 2°)
//!          ∫ D65(λ) ȳ(λ) dλ
//! ```
//!
//! summed over 360-830 nm at 1 nm (the tables in [`cie_tables`]), with `s` interpolated linearly
//! between its samples and held constant beyond its first and last wavelengths. XYZ is then
//! mapped to linear sRGB (Rec. 709 primaries) by [`XYZ_TO_LINEAR_SRGB`].
//!
//! That matrix is not the rounded one printed in IEC 61966-2-1: it is derived here, at compile
//! time, from the ITU-R BT.709 primaries' chromaticities and from the white point integrated
//! from the same tables (the XYZ of the unit spectrum, [`D65_WHITE_XYZ`]). The two halves
//! therefore agree exactly, and a constant spectrum `c` maps to `(c, c, c)` up to rounding
//! (about 1e-15).
//!
//! Why weight by D65 at all: eta and k of a metal, or a measured BRDF value, are not light, so
//! their "colour" depends on the light they are seen under. Weighting by the illuminant that
//! defines sRGB's white makes the conversion white-balanced: a metal whose eta or k does not
//! depend on wavelength gets a grey triple, and a spectrally flat reflectance of 1 is RGB
//! white. Without the weighting (integrating against the colour-matching functions alone, an
//! equal-energy white) a constant eta would come out tinted.
//!
//! The conversion is linear in `s`, which is what lets [`SpectrumToRgb`] precompute one weight
//! per sample for a fixed list of wavelengths. Applied to eta and k it is the usual RGB
//! approximation of optical constants, not an exact reduction (Fresnel reflectance is not linear
//! in eta and k).
//!
//! Emission spectra use [`SampledSpectrum::to_xyz_emissive`] instead: `∫ s cmf dλ / ∫ D65 ȳ dλ`,
//! which maps the D65 spectrum itself to RGB (1, 1, 1).
//!
//! # `.spd` files
//!
//! Plain text, one `wavelength_nm value` pair per line, the two numbers separated by spaces,
//! tabs and/or commas. `#` starts a comment that runs to the end of the line; blank lines are
//! ignored; wavelengths must increase strictly. Errors name the file and the line.

#[path = "cie_tables.rs"]
pub mod cie_tables;

use std::path::Path;

use thiserror::Error;

use super::Rgb;
use cie_tables::{CIE_D65, CIE_LAMBDA_MIN, CIE_SAMPLES, CIE_X, CIE_Y, CIE_Z};

// ---------------------------------------------------------------------------------------------
// Colorimetric constants, all evaluated at compile time from the tables.
// ---------------------------------------------------------------------------------------------

/// Chromaticities (x, y) of the Rec. 709 / sRGB primaries red, green, blue
/// (ITU-R BT.709-6, item 1.4; the same in IEC 61966-2-1).
pub const SRGB_PRIMARIES_XY: [[f64; 2]; 3] = [[0.640, 0.330], [0.300, 0.600], [0.150, 0.060]];

/// `Σ D65(λ) ȳ(λ)` over the 1 nm tables (the 1 nm step cancels in every ratio).
const D65_Y_SUM: f64 = {
    let mut s = 0.0;
    let mut i = 0;
    while i < CIE_SAMPLES {
        s += CIE_D65[i] * CIE_Y[i];
        i += 1;
    }
    s
};

/// Per-sample XYZ weights of a reflectance: `D65_i * cmf_i / Σ D65 ȳ`.
const REFLECTANCE_XYZ_WEIGHTS: [[f64; 3]; CIE_SAMPLES] = {
    let mut w = [[0.0; 3]; CIE_SAMPLES];
    let mut i = 0;
    while i < CIE_SAMPLES {
        let d = CIE_D65[i] / D65_Y_SUM;
        w[i] = [d * CIE_X[i], d * CIE_Y[i], d * CIE_Z[i]];
        i += 1;
    }
    w
};

/// XYZ of the unit reflectance under D65, with the tables and normalisation used throughout:
/// the white point of the conversion (Y = 1; x, y ≈ 0.31273, 0.32902).
pub const D65_WHITE_XYZ: [f64; 3] = {
    let mut s = [0.0; 3];
    let mut i = 0;
    while i < CIE_SAMPLES {
        s[0] += REFLECTANCE_XYZ_WEIGHTS[i][0];
        s[1] += REFLECTANCE_XYZ_WEIGHTS[i][1];
        s[2] += REFLECTANCE_XYZ_WEIGHTS[i][2];
        i += 1;
    }
    s
};

const fn mat_inverse(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    // Adjugate over determinant; the matrices inverted here are far from singular.
    let c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
    let c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
    let c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    let det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    let inv_det = 1.0 / det;
    [
        [
            c00 * inv_det,
            (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * inv_det,
            (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * inv_det,
        ],
        [
            c01 * inv_det,
            (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * inv_det,
            (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * inv_det,
        ],
        [
            c02 * inv_det,
            (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * inv_det,
            (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * inv_det,
        ],
    ]
}

const fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// Linear sRGB to XYZ (rows X, Y, Z), derived from the primaries and the white point
/// (SMPTE RP 177-1993, "Derivation of Basic Television Color Equations"): the columns are the
/// primaries' XYZ `(x/y, 1, (1-x-y)/y)`, scaled so that RGB (1, 1, 1) is [`D65_WHITE_XYZ`].
pub const LINEAR_SRGB_TO_XYZ: [[f64; 3]; 3] = {
    let p = SRGB_PRIMARIES_XY;
    let mut cols = [[0.0; 3]; 3]; // cols[j] = XYZ of primary j with Y = 1
    let mut j = 0;
    while j < 3 {
        let (x, y) = (p[j][0], p[j][1]);
        cols[j] = [x / y, 1.0, (1.0 - x - y) / y];
        j += 1;
    }
    let pm = [
        [cols[0][0], cols[1][0], cols[2][0]],
        [cols[0][1], cols[1][1], cols[2][1]],
        [cols[0][2], cols[1][2], cols[2][2]],
    ];
    let s = mat_vec(&mat_inverse(pm), D65_WHITE_XYZ);
    [
        [pm[0][0] * s[0], pm[0][1] * s[1], pm[0][2] * s[2]],
        [pm[1][0] * s[0], pm[1][1] * s[1], pm[1][2] * s[2]],
        [pm[2][0] * s[0], pm[2][1] * s[1], pm[2][2] * s[2]],
    ]
};

/// XYZ to linear sRGB: the inverse of [`LINEAR_SRGB_TO_XYZ`].
pub const XYZ_TO_LINEAR_SRGB: [[f64; 3]; 3] = mat_inverse(LINEAR_SRGB_TO_XYZ);

/// XYZ (Y = 1 for the white) to linear sRGB.
#[inline]
pub fn xyz_to_linear_srgb(xyz: [f64; 3]) -> Rgb {
    Rgb(mat_vec(&XYZ_TO_LINEAR_SRGB, xyz))
}

/// Linear sRGB to XYZ: the inverse of [`xyz_to_linear_srgb`].
#[inline]
pub fn linear_srgb_to_xyz(rgb: Rgb) -> [f64; 3] {
    mat_vec(&LINEAR_SRGB_TO_XYZ, rgb.0)
}

/// Wavelength of the `i`-th table sample, nm.
#[inline]
fn table_lambda(i: usize) -> f64 {
    CIE_LAMBDA_MIN + i as f64
}

/// The largest `.spd` file read: 16 MiB (a spectrum at every picometre of the visible range is
/// under 10 MB).
pub const SPD_BYTES: u64 = 16 << 20;

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

/// Why a spectrum could not be built or read. Each message is a single line; messages about a
/// file start with `FILE:LINE:` (or `FILE:` where no line applies).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SpectrumError {
    #[error("spectrum has {wavelengths} wavelengths but {values} values")]
    LengthMismatch { wavelengths: usize, values: usize },
    #[error("spectrum has no samples")]
    Empty,
    #[error("spectrum {what} #{index} is not finite ({})", crate::text::number(*.value))]
    NonFinite { what: &'static str, index: usize, value: f64 },
    #[error(
        "spectrum wavelength #{index} ({} nm) is not greater than the one before it ({} nm)",
        crate::text::number(*.value),
        crate::text::number(*.previous)
    )]
    NotIncreasing { index: usize, value: f64, previous: f64 },
    #[error("{file}: {reason}")]
    Unreadable { file: String, reason: String },
    #[error("{file}: no data: the file holds only blank lines and comments")]
    EmptyFile { file: String },
    #[error("{file}:{line}: expected 2 columns (wavelength_nm value), found {found}")]
    ColumnCount { file: String, line: usize, found: usize },
    #[error("{file}:{line}: the {column} \"{}\" is not a number", crate::text::excerpt(.token))]
    NotANumber { file: String, line: usize, column: &'static str, token: String },
    #[error("{file}:{line}: the {column} \"{}\" is not finite", crate::text::excerpt(.token))]
    NotFiniteInFile { file: String, line: usize, column: &'static str, token: String },
    #[error(
        "{file}:{line}: wavelength {} nm is not greater than the previous one \
         ({} nm, line {previous_line}); wavelengths must increase strictly",
        crate::text::number(*.wavelength),
        crate::text::number(*.previous)
    )]
    NonIncreasingInFile { file: String, line: usize, wavelength: f64, previous: f64, previous_line: usize },
}

/// Checks the rules shared by [`SampledSpectrum::new`] and [`SpectrumToRgb::new`].
fn check_wavelengths(wavelengths: &[f64]) -> Result<(), SpectrumError> {
    if wavelengths.is_empty() {
        return Err(SpectrumError::Empty);
    }
    for (index, &value) in wavelengths.iter().enumerate() {
        if !value.is_finite() {
            return Err(SpectrumError::NonFinite { what: "wavelength", index, value });
        }
        if index > 0 {
            let previous = wavelengths[index - 1];
            if value <= previous {
                return Err(SpectrumError::NotIncreasing { index, value, previous });
            }
        }
    }
    Ok(())
}

/// At most this many characters of an offending token are quoted in an error message.
const MAX_TOKEN_CHARS: usize = 40;

fn quote_token(token: &str) -> String {
    if token.chars().count() <= MAX_TOKEN_CHARS {
        token.to_string()
    } else {
        let mut s: String = token.chars().take(MAX_TOKEN_CHARS).collect();
        s.push('…');
        s
    }
}

// ---------------------------------------------------------------------------------------------
// SampledSpectrum
// ---------------------------------------------------------------------------------------------

/// A spectrum given at strictly increasing wavelengths (nm), linear in between and constant
/// beyond the first and last samples.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledSpectrum {
    wavelengths: Vec<f64>,
    values: Vec<f64>,
}

impl SampledSpectrum {
    /// A spectrum from samples: the two vectors must have the same, non-zero length, the
    /// wavelengths must increase strictly, and every number must be finite.
    pub fn new(wavelengths: Vec<f64>, values: Vec<f64>) -> Result<Self, SpectrumError> {
        if wavelengths.len() != values.len() {
            return Err(SpectrumError::LengthMismatch { wavelengths: wavelengths.len(), values: values.len() });
        }
        check_wavelengths(&wavelengths)?;
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SpectrumError::NonFinite { what: "value", index, value });
        }
        Ok(Self { wavelengths, values })
    }

    /// The same value at every wavelength (one sample at 560 nm).
    pub fn constant(value: f64) -> Result<Self, SpectrumError> {
        Self::new(vec![560.0], vec![value])
    }

    /// The CIE D65 relative spectral power distribution of [`cie_tables`] (100 at 560 nm),
    /// 360-830 nm at 1 nm.
    pub fn cie_d65() -> Self {
        Self { wavelengths: (0..CIE_SAMPLES).map(table_lambda).collect(), values: CIE_D65.to_vec() }
    }

    /// Sample wavelengths, nm, strictly increasing.
    pub fn wavelengths(&self) -> &[f64] {
        &self.wavelengths
    }

    /// Sample values, one per wavelength.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Number of samples (at least 1).
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Always false: a spectrum has at least one sample.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The wavelengths and values.
    pub fn into_parts(self) -> (Vec<f64>, Vec<f64>) {
        (self.wavelengths, self.values)
    }

    /// The value at `lambda_nm`: linear interpolation between neighbouring samples, the first
    /// (last) value below (above) the sampled range. NaN for a NaN wavelength.
    pub fn eval(&self, lambda_nm: f64) -> f64 {
        let w = &self.wavelengths;
        let v = &self.values;
        let n = w.len();
        if lambda_nm.is_nan() {
            return f64::NAN;
        }
        if lambda_nm <= w[0] {
            return v[0];
        }
        if lambda_nm >= w[n - 1] {
            return v[n - 1];
        }
        // w[0] < lambda < w[n-1], so 1 <= i <= n-1 and w[i-1] <= lambda < w[i].
        let i = w.partition_point(|&x| x <= lambda_nm);
        let (w0, w1) = (w[i - 1], w[i]);
        let t = (lambda_nm - w0) / (w1 - w0);
        (1.0 - t) * v[i - 1] + t * v[i]
    }

    /// XYZ of the spectrum taken as a reflectance under D65 (Y = 1 for the unit spectrum).
    pub fn to_xyz(&self) -> [f64; 3] {
        let mut xyz = [0.0; 3];
        for (i, w) in REFLECTANCE_XYZ_WEIGHTS.iter().enumerate() {
            let s = self.eval(table_lambda(i));
            xyz[0] += s * w[0];
            xyz[1] += s * w[1];
            xyz[2] += s * w[2];
        }
        xyz
    }

    /// Linear sRGB of the spectrum taken as a reflectance under D65: a constant `c` gives
    /// `(c, c, c)`.
    pub fn to_rgb(&self) -> Rgb {
        xyz_to_linear_srgb(self.to_xyz())
    }

    /// XYZ of the spectrum taken as emitted light, `∫ s cmf dλ / ∫ D65 ȳ dλ`: the D65 table
    /// itself gives [`D65_WHITE_XYZ`].
    pub fn to_xyz_emissive(&self) -> [f64; 3] {
        let mut xyz = [0.0; 3];
        for i in 0..CIE_SAMPLES {
            let s = self.eval(table_lambda(i)) / D65_Y_SUM;
            xyz[0] += s * CIE_X[i];
            xyz[1] += s * CIE_Y[i];
            xyz[2] += s * CIE_Z[i];
        }
        xyz
    }

    /// Linear sRGB of the spectrum taken as emitted light: D65 gives (1, 1, 1).
    pub fn to_rgb_emissive(&self) -> Rgb {
        xyz_to_linear_srgb(self.to_xyz_emissive())
    }

    /// Parses `.spd` text (see the module documentation). `source` names the text in error
    /// messages, usually the file's path.
    pub fn from_spd_str(text: &str, source: &str) -> Result<Self, SpectrumError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut wavelengths = Vec::new();
        let mut values = Vec::new();
        let mut previous_line = 0;
        for (index, raw) in text.lines().enumerate() {
            let line = index + 1;
            let data = raw.split('#').next().unwrap_or("");
            let mut tokens = data.split(|c: char| c.is_whitespace() || c == ',').filter(|t| !t.is_empty());
            let (Some(wl_token), value_token, rest) = (tokens.next(), tokens.next(), tokens.count()) else {
                continue; // blank or comment-only line
            };
            let Some(value_token) = value_token.filter(|_| rest == 0) else {
                let found = 1 + usize::from(value_token.is_some()) + rest;
                return Err(SpectrumError::ColumnCount { file: source.to_string(), line, found });
            };
            let parse = |token: &str, column: &'static str| -> Result<f64, SpectrumError> {
                let x: f64 = token.parse().map_err(|_| SpectrumError::NotANumber {
                    file: source.to_string(),
                    line,
                    column,
                    token: quote_token(token),
                })?;
                if !x.is_finite() {
                    return Err(SpectrumError::NotFiniteInFile {
                        file: source.to_string(),
                        line,
                        column,
                        token: quote_token(token),
                    });
                }
                Ok(x)
            };
            let wavelength = parse(wl_token, "wavelength")?;
            let value = parse(value_token, "value")?;
            if let Some(&previous) = wavelengths.last()
                && wavelength <= previous
            {
                return Err(SpectrumError::NonIncreasingInFile {
                    file: source.to_string(),
                    line,
                    wavelength,
                    previous,
                    previous_line,
                });
            }
            wavelengths.push(wavelength);
            values.push(value);
            previous_line = line;
        }
        if wavelengths.is_empty() {
            return Err(SpectrumError::EmptyFile { file: source.to_string() });
        }
        Ok(Self { wavelengths, values })
    }

    /// Reads a `.spd` file (at most [`SPD_BYTES`]). Bytes that are not UTF-8 are tolerated in comments; in the data they
    /// make the line's number unreadable, which is reported with the line.
    pub fn from_spd_file(path: impl AsRef<Path>) -> Result<Self, SpectrumError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        // Bounded as every reader of brdfkit: a spectrum file is a few kilobytes.
        let bytes = crate::fileio::read_capped(path, SPD_BYTES)
            .map_err(|e| SpectrumError::Unreadable { file: file.clone(), reason: e.problem("spectrum file") })?;
        let text = String::from_utf8_lossy(&bytes);
        Self::from_spd_str(&text, &file)
    }
}

// ---------------------------------------------------------------------------------------------
// SpectrumToRgb
// ---------------------------------------------------------------------------------------------

/// The reflectance-under-D65 conversion of [`SampledSpectrum::to_rgb`], precomputed for one list
/// of wavelengths: each sample gets an XYZ and an RGB weight, and converting a spectrum given at
/// those wavelengths is a dot product. Piecewise-linear interpolation and the constant
/// extension beyond the ends are built into the weights, so the result equals
/// `SampledSpectrum::new(wavelengths, values)?.to_rgb()` up to rounding.
#[derive(Clone, Debug, PartialEq)]
pub struct SpectrumToRgb {
    wavelengths: Vec<f64>,
    xyz_weights: Vec<[f64; 3]>,
    rgb_weights: Vec<[f64; 3]>,
}

impl SpectrumToRgb {
    /// Weights for spectra sampled at `wavelengths` (non-empty, finite, strictly increasing).
    pub fn new(wavelengths: &[f64]) -> Result<Self, SpectrumError> {
        check_wavelengths(wavelengths)?;
        let n = wavelengths.len();
        let mut xyz_weights = vec![[0.0; 3]; n];
        let add = |acc: &mut [f64; 3], f: f64, w: &[f64; 3]| {
            acc[0] += f * w[0];
            acc[1] += f * w[1];
            acc[2] += f * w[2];
        };
        // The table wavelengths increase, so one forward pass over the segments suffices.
        let mut j = 0; // wavelengths[j] <= lambda < wavelengths[j + 1] once inside the range
        for (i, w) in REFLECTANCE_XYZ_WEIGHTS.iter().enumerate() {
            let lambda = table_lambda(i);
            if lambda <= wavelengths[0] {
                add(&mut xyz_weights[0], 1.0, w);
            } else if lambda >= wavelengths[n - 1] {
                add(&mut xyz_weights[n - 1], 1.0, w);
            } else {
                while wavelengths[j + 1] <= lambda {
                    j += 1;
                }
                let t = (lambda - wavelengths[j]) / (wavelengths[j + 1] - wavelengths[j]);
                add(&mut xyz_weights[j], 1.0 - t, w);
                add(&mut xyz_weights[j + 1], t, w);
            }
        }
        let rgb_weights = xyz_weights.iter().map(|&w| mat_vec(&XYZ_TO_LINEAR_SRGB, w)).collect();
        Ok(Self { wavelengths: wavelengths.to_vec(), xyz_weights, rgb_weights })
    }

    /// The wavelengths the weights are for.
    pub fn wavelengths(&self) -> &[f64] {
        &self.wavelengths
    }

    /// XYZ weight of each sample: `XYZ = Σ values[j] * xyz_weights[j]`.
    pub fn xyz_weights(&self) -> &[[f64; 3]] {
        &self.xyz_weights
    }

    /// Linear-sRGB weight of each sample: `RGB = Σ values[j] * rgb_weights[j]`.
    pub fn rgb_weights(&self) -> &[[f64; 3]] {
        &self.rgb_weights
    }

    fn dot(weights: &[[f64; 3]], values: &[f64]) -> Result<[f64; 3], SpectrumError> {
        if values.len() != weights.len() {
            return Err(SpectrumError::LengthMismatch { wavelengths: weights.len(), values: values.len() });
        }
        let mut acc = [0.0; 3];
        for (w, &v) in weights.iter().zip(values) {
            acc[0] += v * w[0];
            acc[1] += v * w[1];
            acc[2] += v * w[2];
        }
        Ok(acc)
    }

    /// XYZ of the spectrum with these samples (one value per wavelength).
    pub fn to_xyz(&self, values: &[f64]) -> Result<[f64; 3], SpectrumError> {
        Self::dot(&self.xyz_weights, values)
    }

    /// Linear sRGB of the spectrum with these samples (one value per wavelength).
    pub fn to_rgb(&self, values: &[f64]) -> Result<Rgb, SpectrumError> {
        Self::dot(&self.rgb_weights, values).map(Rgb)
    }
}

// ---------------------------------------------------------------------------------------------
// Metals
// ---------------------------------------------------------------------------------------------

/// RGB optical constants (eta, k) of a conductor from its `.eta.spd` and `.k.spd` files, each
/// converted with [`SampledSpectrum::to_rgb`]. This is the derivation behind
/// `fresnel::metals_rgb` (see the `derive_metals` example).
pub fn metal_rgb_from_files(eta_path: impl AsRef<Path>, k_path: impl AsRef<Path>) -> Result<(Rgb, Rgb), SpectrumError> {
    let eta = SampledSpectrum::from_spd_file(eta_path)?;
    let k = SampledSpectrum::from_spd_file(k_path)?;
    Ok((eta.to_rgb(), k.to_rgb()))
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // matrix and channel indices read best as indices
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    fn assert_rgb_close(got: Rgb, want: [f64; 3], tol: f64, what: &str) {
        for c in 0..3 {
            assert!(close(got[c], want[c], tol), "{what}: got {got:?}, want {want:?} (tol {tol})");
        }
    }

    /// 1 nm samples of `f` over the table range.
    fn tabulate(f: impl Fn(f64) -> f64) -> SampledSpectrum {
        let w: Vec<f64> = (0..CIE_SAMPLES).map(table_lambda).collect();
        let v = w.iter().map(|&l| f(l)).collect();
        SampledSpectrum::new(w, v).unwrap()
    }

    /// Deterministic pseudo-random numbers in [0, 1) (64-bit LCG, Knuth's MMIX constants).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn white_point_and_matrices() {
        let [x, y, z] = D65_WHITE_XYZ;
        assert!(close(y, 1.0, 1e-14), "Y of the white is {y}");
        let (cx, cy) = (x / (x + y + z), y / (x + y + z));
        // CIE 015 gives D65 x, y = 0.31272, 0.32903 for the 1931 observer.
        assert!(close(cx, 0.31272, 2e-5) && close(cy, 0.32903, 2e-5), "white xy {cx} {cy}");
        // Mutual inverses.
        for i in 0..3 {
            for j in 0..3 {
                let p: f64 = (0..3).map(|k| XYZ_TO_LINEAR_SRGB[i][k] * LINEAR_SRGB_TO_XYZ[k][j]).sum();
                assert!(close(p, if i == j { 1.0 } else { 0.0 }, 1e-14), "M M^-1 [{i}][{j}] = {p}");
            }
        }
        // Close to the rounded matrix of IEC 61966-2-1 (white xy 0.3127, 0.3290).
        let iec = [[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]];
        for i in 0..3 {
            for j in 0..3 {
                assert!(close(XYZ_TO_LINEAR_SRGB[i][j], iec[i][j], 1e-3), "[{i}][{j}] {}", XYZ_TO_LINEAR_SRGB[i][j]);
            }
        }
        // Y row is the Rec. 709 luminance weights 0.2126, 0.7152, 0.0722 (to their 4 decimals).
        let yr = LINEAR_SRGB_TO_XYZ[1];
        assert!(close(yr[0], 0.2126, 1e-4) && close(yr[1], 0.7152, 1e-4) && close(yr[2], 0.0722, 1e-4), "{yr:?}");
        assert_rgb_close(xyz_to_linear_srgb(D65_WHITE_XYZ), [1.0; 3], 1e-14, "white");
    }

    #[test]
    fn xyz_rgb_round_trip() {
        let mut r = Lcg(7);
        for _ in 0..100 {
            let rgb = Rgb::new(r.next() * 2.0 - 0.5, r.next(), r.next() * 3.0);
            let back = xyz_to_linear_srgb(linear_srgb_to_xyz(rgb));
            assert_rgb_close(back, rgb.0, 1e-14, "round trip");
        }
    }

    #[test]
    fn constant_spectrum_is_grey() {
        for c in [0.0f64, 1.0, 0.5, 2.5, -0.3, 0.177, 3.638, 1000.0] {
            let tol = 1e-9 * c.abs().max(1.0);
            let one = SampledSpectrum::constant(c).unwrap();
            assert_rgb_close(one.to_rgb(), [c; 3], tol, "single sample");
            let two = SampledSpectrum::new(vec![420.0, 690.0], vec![c, c]).unwrap();
            assert_rgb_close(two.to_rgb(), [c; 3], tol, "two samples");
            let full = tabulate(|_| c);
            assert_rgb_close(full.to_rgb(), [c; 3], tol, "tabulated");
            let xyz = full.to_xyz();
            for k in 0..3 {
                assert!(close(xyz[k], c * D65_WHITE_XYZ[k], tol));
            }
            let conv = SpectrumToRgb::new(&[300.0, 555.5, 901.0]).unwrap();
            assert_rgb_close(conv.to_rgb(&[c, c, c]).unwrap(), [c; 3], tol, "SpectrumToRgb");
        }
        // Measured (rounding noise is ~1e-16).
        let g = SampledSpectrum::constant(1.0).unwrap().to_rgb();
        assert!((g - Rgb::ONE).0.iter().all(|d| d.abs() < 1e-14), "{g:?}");
    }

    #[test]
    fn d65_emission_is_white() {
        let d65 = SampledSpectrum::cie_d65();
        assert_eq!(d65.len(), CIE_SAMPLES);
        assert_eq!(d65.eval(560.0), 100.0);
        assert_rgb_close(d65.to_rgb_emissive(), [1.0; 3], 1e-12, "D65 as light");
        let xyz = d65.to_xyz_emissive();
        for k in 0..3 {
            assert!(close(xyz[k], D65_WHITE_XYZ[k], 1e-12));
        }
        // Illuminant E (x = y = 1/3) is warmer than D65: R > G > B in D65-white sRGB.
        let e = SampledSpectrum::constant(100.0).unwrap().to_rgb_emissive();
        assert!(e.r() > e.g() && e.g() > e.b(), "illuminant E in D65-white sRGB: {e:?}");
        // Taken as a reflectance, D65 (scaled to 1 at 560 nm) is weighted by D65 a second time
        // and is not grey: the reflectance convention maps the flat spectrum, not D65, to white.
        let refl = SampledSpectrum::new(d65.wavelengths().to_vec(), d65.values().iter().map(|v| v / 100.0).collect())
            .unwrap()
            .to_rgb();
        assert!(refl.max_component() - refl.min_component() > 1e-3, "{refl:?}");
    }

    #[test]
    fn dominant_channels() {
        // Rising with wavelength: reddish. Falling: bluish.
        let rising = SampledSpectrum::new(vec![400.0, 700.0], vec![0.1, 0.9]).unwrap().to_rgb();
        assert!(rising.r() > rising.g() && rising.g() > rising.b(), "rising {rising:?}");
        let falling = SampledSpectrum::new(vec![400.0, 700.0], vec![0.9, 0.1]).unwrap().to_rgb();
        assert!(falling.b() > falling.g() && falling.g() > falling.r(), "falling {falling:?}");
        // Narrow bands.
        let band = |centre: f64| tabulate(|l| (-((l - centre) / 10.0).powi(2)).exp()).to_rgb();
        let b = band(450.0);
        assert!(b.b() > 0.0 && b.b() > b.g() && b.b() > b.r(), "450 nm {b:?}");
        let g = band(535.0);
        assert!(g.g() > 0.0 && g.g() > g.r() && g.g() > g.b(), "535 nm {g:?}");
        let r = band(620.0);
        assert!(r.r() > 0.0 && r.r() > r.g() && r.r() > r.b(), "620 nm {r:?}");
        // A band outside the visible range is black.
        let ir = SampledSpectrum::new(vec![850.0, 900.0, 950.0], vec![0.0, 1.0, 0.0]).unwrap().to_rgb();
        assert_eq!(ir, Rgb::ZERO);
    }

    #[test]
    fn eval_is_piecewise_linear_and_constant_outside() {
        let s = SampledSpectrum::new(vec![400.0, 500.0, 700.0], vec![1.0, 3.0, -1.0]).unwrap();
        assert_eq!(s.eval(400.0), 1.0);
        assert_eq!(s.eval(500.0), 3.0);
        assert_eq!(s.eval(700.0), -1.0);
        assert!(close(s.eval(450.0), 2.0, 1e-15));
        assert!(close(s.eval(650.0), 0.0, 1e-15));
        assert_eq!(s.eval(100.0), 1.0);
        assert_eq!(s.eval(f64::NEG_INFINITY), 1.0);
        assert_eq!(s.eval(1e6), -1.0);
        assert_eq!(s.eval(f64::INFINITY), -1.0);
        assert!(s.eval(f64::NAN).is_nan());
        let one = SampledSpectrum::constant(0.25).unwrap();
        assert_eq!(one.eval(-5.0), 0.25);
        assert_eq!(one.eval(5000.0), 0.25);
        assert_eq!(one.wavelengths(), &[560.0]);
        assert_eq!(one.values(), &[0.25]);
    }

    #[test]
    fn new_rejects_bad_samples() {
        use SpectrumError::*;
        let e = SampledSpectrum::new(vec![1.0, 2.0], vec![1.0]).unwrap_err();
        assert_eq!(e, LengthMismatch { wavelengths: 2, values: 1 });
        assert_eq!(SampledSpectrum::new(vec![], vec![]).unwrap_err(), Empty);
        assert!(matches!(
            SampledSpectrum::new(vec![400.0, f64::NAN], vec![1.0, 1.0]),
            Err(NonFinite { what: "wavelength", index: 1, .. })
        ));
        assert!(matches!(
            SampledSpectrum::new(vec![400.0, 500.0], vec![1.0, f64::INFINITY]),
            Err(NonFinite { what: "value", index: 1, .. })
        ));
        assert!(matches!(
            SampledSpectrum::new(vec![400.0, 500.0, 500.0], vec![1.0; 3]),
            Err(NotIncreasing { index: 2, .. })
        ));
        assert!(matches!(SampledSpectrum::new(vec![500.0, 400.0], vec![1.0; 2]), Err(NotIncreasing { index: 1, .. })));
        assert!(SpectrumToRgb::new(&[]).is_err());
        assert!(SpectrumToRgb::new(&[500.0, 400.0]).is_err());
        let conv = SpectrumToRgb::new(&[400.0, 500.0]).unwrap();
        assert_eq!(conv.to_rgb(&[1.0]).unwrap_err(), LengthMismatch { wavelengths: 2, values: 1 });
        for e in [Empty, LengthMismatch { wavelengths: 2, values: 1 }] {
            assert!(!e.to_string().contains('\n'));
        }
    }

    #[test]
    fn spd_parsing_accepts_the_documented_syntax() {
        let text = "\u{feff}# header comment\n\
                    \n\
                    400 0.5\n\
                    410\t0.6   # trailing comment\n\
                    420,0.7\r\n\
                    \t 430 , 8e-1 \r\n\
                    #440 9\n\
                    450.5 +1.0\n\
                    \n";
        let s = SampledSpectrum::from_spd_str(text, "ok.spd").unwrap();
        assert_eq!(s.wavelengths(), &[400.0, 410.0, 420.0, 430.0, 450.5]);
        assert_eq!(s.values(), &[0.5, 0.6, 0.7, 0.8, 1.0]);
        // Negative values are data, not errors.
        let s = SampledSpectrum::from_spd_str("500 -0.25", "neg.spd").unwrap();
        assert_eq!(s.values(), &[-0.25]);
    }

    /// Each malformed input gives an error whose one-line message names the file and the line.
    #[test]
    fn spd_errors_name_file_and_line() {
        let cases: &[(&str, &str, &str)] = &[
            ("400 1\n410 x1\n", "bad.spd:2:", "not a number"),
            ("400 1\n\n# c\nfoo 1\n", "bad.spd:4:", "wavelength \"foo\" is not a number"),
            ("400 1\n410\n", "bad.spd:2:", "found 1"),
            ("400 1 2\n", "bad.spd:1:", "found 3"),
            ("400,,\n", "bad.spd:1:", "found 1"),
            ("400 1\n410 2\n405 3\n", "bad.spd:3:", "line 2"),
            ("400 1\n400 2\n", "bad.spd:2:", "not greater"),
            ("400 1\n410 NaN\n", "bad.spd:2:", "not finite"),
            ("400 1\ninf 1\n", "bad.spd:2:", "not finite"),
            ("400 1\n410 -infinity\n", "bad.spd:2:", "not finite"),
            ("400 1e400\n", "bad.spd:1:", "not finite"),
            ("", "bad.spd:", "no data"),
            ("# only\n\n   \n#\n", "bad.spd:", "no data"),
            ("400 1\n410 0x10\n", "bad.spd:2:", "not a number"),
        ];
        for (text, prefix, what) in cases {
            let e = SampledSpectrum::from_spd_str(text, "bad.spd").unwrap_err();
            let msg = e.to_string();
            assert!(msg.starts_with(prefix), "{text:?}: {msg}");
            assert!(msg.contains(what), "{text:?}: {msg}");
            assert!(!msg.contains('\n'), "{text:?}: {msg}");
        }
        // Long tokens are shortened in the message.
        let long = format!("400 {}\n", "z".repeat(10_000));
        let msg = SampledSpectrum::from_spd_str(&long, "long.spd").unwrap_err().to_string();
        assert!(msg.starts_with("long.spd:1:") && msg.len() < 200, "{msg}");
    }

    #[test]
    fn spd_file_errors() {
        let dir = std::env::temp_dir().join(format!("brdfkit-sampled-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // Missing file and a directory.
        let missing = dir.join("missing.spd");
        let msg = SampledSpectrum::from_spd_file(&missing).unwrap_err().to_string();
        assert!(msg.starts_with(&format!("{}:", missing.display())) && msg.contains("cannot read"), "{msg}");
        let msg = SampledSpectrum::from_spd_file(&dir).unwrap_err().to_string();
        assert!(msg.starts_with(&format!("{}:", dir.display())), "{msg}");
        // A file with non-UTF-8 bytes in a comment reads; in the data it is a line error.
        let latin1 = dir.join("latin1.spd");
        std::fs::write(&latin1, b"# \xc5ngstr\xf6m\n400 1\n410 2\n").unwrap();
        assert_eq!(SampledSpectrum::from_spd_file(&latin1).unwrap().values(), &[1.0, 2.0]);
        std::fs::write(&latin1, b"400 1\n410 2\xff\n").unwrap();
        let msg = SampledSpectrum::from_spd_file(&latin1).unwrap_err().to_string();
        assert!(msg.starts_with(&format!("{}:2:", latin1.display())), "{msg}");
        // A bad line in a file names the path and the line.
        let bad = dir.join("bad.k.spd");
        std::fs::write(&bad, "# k\n400 1\n410\n").unwrap();
        let msg = SampledSpectrum::from_spd_file(&bad).unwrap_err().to_string();
        assert_eq!(msg, format!("{}:3: expected 2 columns (wavelength_nm value), found 1", bad.display()));
        // metal_rgb_from_files reports whichever file is wrong.
        let good = dir.join("good.eta.spd");
        std::fs::write(&good, "400 0.5\n700 0.5\n").unwrap();
        let msg = metal_rgb_from_files(&good, &bad).unwrap_err().to_string();
        assert!(msg.starts_with(&format!("{}:3:", bad.display())), "{msg}");
        let (eta, k) = metal_rgb_from_files(&good, &good).unwrap();
        assert_rgb_close(eta, [0.5; 3], 1e-12, "eta");
        assert_rgb_close(k, [0.5; 3], 1e-12, "k");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn spectrum_to_rgb_agrees_with_to_rgb() {
        let mut r = Lcg(12345);
        let mut lists: Vec<Vec<f64>> = vec![
            (0..31).map(|i| 400.0 + 10.0 * i as f64).collect(), // a measured-BRDF layout
            vec![560.0],
            vec![505.0, 507.5, 510.0],             // entirely inside the range
            vec![100.0, 2000.0],                   // straddling it
            vec![900.0, 950.0],                    // entirely above it
            vec![200.0, 300.0, 359.5],             // entirely below it
            (0..=470).map(table_lambda).collect(), // exactly the table
        ];
        // Irregular, like the metals' files (roughly uniform in energy, 300-890 nm).
        for _ in 0..5 {
            let mut w = Vec::new();
            let mut l = 290.0 + 20.0 * r.next();
            while l < 900.0 {
                w.push(l);
                l += 0.3 + 25.0 * r.next();
            }
            lists.push(w);
        }
        for w in &lists {
            let conv = SpectrumToRgb::new(w).unwrap();
            assert_eq!(conv.wavelengths(), &w[..]);
            for _ in 0..5 {
                let v: Vec<f64> = w.iter().map(|_| 5.0 * r.next() - 1.0).collect();
                let direct = SampledSpectrum::new(w.clone(), v.clone()).unwrap();
                let want = direct.to_rgb();
                let got = conv.to_rgb(&v).unwrap();
                assert_rgb_close(got, want.0, 1e-12, &format!("{} wavelengths", w.len()));
                let (gx, wx) = (conv.to_xyz(&v).unwrap(), direct.to_xyz());
                assert!((0..3).all(|k| close(gx[k], wx[k], 1e-12)), "{gx:?} {wx:?}");
            }
        }
    }

    /// Linear sRGB (and XYZ) of three test spectra computed by colour-science 0.4.7 with
    /// `tools/spectrum_reference.py` (`sd_to_XYZ(..., illuminant=SDS_ILLUMINANTS["D65"],
    /// method="Integration") / 100`, then `XYZ_to_RGB(XYZ, "sRGB")`).
    ///
    /// Reached: XYZ within 3e-8 and RGB within 1.3e-4 (tested at 1e-7 and 2e-4). The RGB
    /// difference is colour's sRGB matrix, the IEC 61966-2-1 one rounded to 4 decimals (it maps
    /// its own D65 white to (1.0000057, 1.0000753, 0.9998329)), where brdfkit derives its matrix
    /// unrounded from the primaries and its integrated white: brdfkit's XYZ through the rounded
    /// matrix reproduces colour's RGB to 1e-7. The XYZ difference is colour's D65 stopping at
    /// 780 nm (held constant beyond) where brdfkit's runs to 830 nm.
    #[test]
    fn colour_science_reference() {
        const NODES: [(f64, f64); 6] =
            [(380.0, 0.9), (450.0, 0.1), (520.0, 0.6), (600.0, 0.05), (700.0, 0.7), (780.0, 0.3)];
        let gauss = tabulate(|l| 0.2 + 0.6 * (-((l - 600.0) / 40.0).powi(2)).exp());
        let wave = tabulate(|l| 0.5 + 0.4 * (l / 23.0).sin());
        let nodes =
            SampledSpectrum::new(NODES.iter().map(|p| p.0).collect(), NODES.iter().map(|p| p.1).collect()).unwrap();
        let reference: [(&str, &SampledSpectrum, [f64; 3], [f64; 3]); 3] = [
            (
                "gauss",
                &gauss,
                [0.485659358783, 0.427573049628, 0.218662013130],
                [0.807537546436, 0.340560647312, 0.170952072038],
            ),
            (
                "wave",
                &wave,
                [0.573572912273, 0.426903757209, 0.751788741605],
                [0.827642057367, 0.276250505847, 0.739500344620],
            ),
            (
                "nodes",
                &nodes,
                [0.220785928063, 0.336973354372, 0.279728565308],
                [0.058010775477, 0.429783867892, 0.239228305431],
            ),
        ];
        // IEC 61966-2-1's rounded XYZ-to-sRGB matrix, the one colour-science uses.
        let iec = [[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]];
        for (name, s, xyz, rgb) in reference {
            let got = s.to_xyz();
            for k in 0..3 {
                assert!(close(got[k], xyz[k], 1e-7), "{name} XYZ {got:?} vs colour {xyz:?}");
            }
            assert_rgb_close(s.to_rgb(), rgb, 2e-4, name);
            assert_rgb_close(Rgb(mat_vec(&iec, got)), rgb, 1e-7, &format!("{name} through the IEC matrix"));
        }
    }

    proptest! {
        #[test]
        fn spd_reader_never_panics(text in "[0-9a-fA-FxXinNIyt .,eE+\\-#\t\r\n\u{feff}]{0,200}") {
            if let Err(e) = SampledSpectrum::from_spd_str(&text, "p.spd") {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("p.spd:"));
                prop_assert!(!msg.contains('\n'));
            }
        }

        #[test]
        fn spd_reader_never_panics_on_any_text(text in any::<String>()) {
            let _ = SampledSpectrum::from_spd_str(&text, "p.spd");
        }
    }
}
