//! Irregularly sampled isotropic BRDFs: scattered measurements looked up through a kd-tree with
//! Gaussian weights, as pbrt-v2's `IrregIsotropicBRDF` (Pharr and Humphreys, "Physically Based
//! Rendering", 2nd ed., section 8.6.1).
//!
//! A pair of directions maps to the point (sin theta_i sin theta_o, delta phi / pi,
//! cos theta_i cos theta_o), with delta phi the azimuth difference folded into [0, pi]: the same
//! point for (wo, wi) and (wi, wo), and for any rotation about the normal. A lookup gathers the
//! samples within squared distance r2 of the query, starting at r2 = 0.001 and doubling until more
//! than two are found or r2 exceeds 1.5, and averages their RGB values with weights
//! exp(-100 d^2). Negative channels (out-of-gamut spectra) are kept through the average; only
//! the result is clamped at zero. Where no sample is found, the nearest sample's value is used.
//!
//! Importance sampling: a proxy distribution is tabulated from the lookup on first use, the
//! half-vector distribution MERL tables use ([`super::sampling::HalfVectorSampler`]: for 32
//! outgoing polar angles, a piecewise-constant density over 90 x 32 half-vector cells with
//! weights f cos(theta_i) / (dh / dwi), mixed with 10% cosine sampling); `pdf` is that
//! distribution's density, so sample and pdf agree exactly. pbrt-v2 samples these materials with
//! the cosine distribution only, which makes glossy measurements sparkle in renders.
//!
//! Batches: the kd-tree query runs lane by lane (over f32 lanes each lane's f32 directions are
//! looked up in f64); the sampling distribution's density and inversion are lane kernels.

use super::MeasuredError;
use super::sampling::HalfVectorSampler;
use crate::bxdf::{BsdfSample, BxdfFlags, Model, Sampled, TransportMode};
use crate::geometry::{Vec2, Vec3};
use crate::lanes::{C3, MAX_LANES, Mask, Real, V3};
use crate::math::PI;
use crate::spectrum::Rgb;
use crate::spectrum::sampled::SpectrumToRgb;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// Starting squared search radius.
pub const START_RADIUS2: f64 = 0.001;
/// The search stops growing past this squared radius.
pub const MAX_RADIUS2: f64 = 1.5;
/// Gaussian falloff: weight exp(-FALLOFF d^2).
pub const FALLOFF: f64 = 100.0;
/// Largest text file accepted (bytes).
pub const MAX_TEXT_BYTES: u64 = 1 << 30;

/// The remapped coordinates of a direction pair.
#[inline]
pub fn remap(wo: Vec3, wi: Vec3) -> [f64; 3] {
    let (ci, co) = (wi.z.clamp(-1.0, 1.0), wo.z.clamp(-1.0, 1.0));
    let (si, so) = ((1.0 - ci * ci).max(0.0).sqrt(), (1.0 - co * co).max(0.0).sqrt());
    let phi = |w: Vec3| if w.x == 0.0 && w.y == 0.0 { 0.0 } else { w.y.atan2(w.x) };
    let mut dphi = (phi(wi) - phi(wo)).abs();
    if dphi > PI {
        dphi = 2.0 * PI - dphi;
    }
    [si * so, dphi / PI, ci * co]
}

/// Scattered isotropic BRDF samples (pbrt-v2's `IrregIsotropicBRDF` data): remapped points, their
/// RGB values (1/sr, possibly negative), and a kd-tree over the points.
pub struct IrregularSamples {
    points: Vec<[f64; 3]>,
    values: Vec<Rgb>,
    tree: ImmutableKdTree<f64, 3>,
}

impl std::fmt::Debug for IrregularSamples {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "IrregularSamples {{ {} samples }}", self.points.len())
    }
}

impl PartialEq for IrregularSamples {
    fn eq(&self, o: &IrregularSamples) -> bool {
        self.points == o.points && self.values == o.values
    }
}

/// One measured sample: directions and RGB value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub wo: Vec3,
    pub wi: Vec3,
    pub value: Rgb,
}

impl IrregularSamples {
    /// Build the lookup structure over samples; `name` names the source in errors.
    pub fn new(samples: &[Sample], name: &str) -> Result<IrregularSamples, MeasuredError> {
        if samples.is_empty() {
            return Err(MeasuredError::new(name, "no samples"));
        }
        if samples.len() > u32::MAX as usize {
            return Err(MeasuredError::new(name, "more than 2^32 samples"));
        }
        let points: Vec<[f64; 3]> = samples.iter().map(|s| remap(s.wo, s.wi)).collect();
        let values = samples.iter().map(|s| s.value).collect();
        let tree = ImmutableKdTree::new_from_slice(&points)
            .map_err(|e| MeasuredError::new(name, format!("cannot build the kd-tree: {e:?}")))?;
        Ok(IrregularSamples { points, values, tree })
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The remapped points and values, in input order.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }
    pub fn values(&self) -> &[Rgb] {
        &self.values
    }

    /// The interpolated value at a direction pair (see the module documentation), clamped at 0.
    pub fn lookup(&self, wo: Vec3, wi: Vec3) -> Rgb {
        self.lookup_point(remap(wo, wi))
    }

    /// The interpolated value at a remapped point, clamped at 0.
    pub fn lookup_point(&self, q: [f64; 3]) -> Rgb {
        if !q.iter().all(|x| x.is_finite()) {
            return Rgb::ZERO;
        }
        let mut r2 = START_RADIUS2;
        loop {
            let found = self.tree.query(&q).within::<SquaredEuclidean<f64>>(r2).unsorted().execute();
            if found.len() > 2 || r2 > MAX_RADIUS2 {
                if !found.is_empty() {
                    let mut sum = Rgb::ZERO;
                    let mut wsum = 0.0;
                    for r in &found {
                        let w = (-FALLOFF * r.distance).exp();
                        sum += self.values[r.item as usize] * w;
                        wsum += w;
                    }
                    if wsum > 0.0 {
                        return (sum / wsum).map(|v| v.max(0.0));
                    }
                }
                break;
            }
            r2 *= 2.0;
        }
        let nearest = self.tree.query(&q).nearest_one::<SquaredEuclidean<f64>>().execute();
        self.values[nearest.item as usize].map(|v| v.max(0.0))
    }

    /// Parse the Cornell / pbrt-v2 text format: `#` comments; the number of wavelengths W, W
    /// wavelengths in nm, then records of theta_i, phi_i, theta_o, phi_o (radians) and W spectral
    /// values (1/sr), converted to linear sRGB with [`SpectrumToRgb`].
    pub fn parse_cornell(text: &str, name: &str) -> Result<IrregularSamples, MeasuredError> {
        let bad = |p: String| MeasuredError::new(name, p);
        let mut nums = numbers(text);
        let mut next = |what: &str| -> Result<Option<(f64, usize)>, MeasuredError> {
            match nums.next() {
                None => Ok(None),
                Some(Ok(x)) => Ok(Some(x)),
                Some(Err((tok, line))) => Err(bad(format!("line {line}: '{tok}' is not a number (reading {what})"))),
            }
        };
        let (w, line) = next("the number of wavelengths")?
            .ok_or_else(|| bad("no data: the file holds only blank lines and comments".into()))?;
        if !((1.0..=10_000.0).contains(&w) && w.fract() == 0.0) {
            return Err(bad(format!(
                "line {line}: the number of wavelengths must be a whole number in [1, 10000], got {w}"
            )));
        }
        let w = w as usize;
        let mut wavelengths = Vec::with_capacity(w);
        for k in 0..w {
            let (x, line) =
                next("the wavelengths")?.ok_or_else(|| bad(format!("ends after {k} of the {w} wavelengths")))?;
            if !x.is_finite() {
                return Err(bad(format!("line {line}: wavelength {} is {x}", k + 1)));
            }
            wavelengths.push(x);
        }
        let conv = SpectrumToRgb::new(&wavelengths).map_err(|e| bad(format!("wavelengths: {e}")))?;
        let per = 4 + w;
        let mut samples = Vec::new();
        let mut rec = Vec::with_capacity(per);
        let mut count = 0usize;
        while let Some((x, line)) = next("a record")? {
            count += 1;
            if rec.len() < 4 {
                if !x.is_finite() {
                    return Err(bad(format!("line {line}: angle {x} is not finite")));
                }
            } else {
                super::check_value(x).map_err(|p| bad(format!("line {line}: spectral value: {p}")))?;
            }
            rec.push(x);
            if rec.len() == per {
                let (ti, pi, to, po) = (rec[0], rec[1], rec[2], rec[3]);
                check_angles(ti, to).map_err(|p| bad(format!("line {line}: {p}")))?;
                let value = conv.to_rgb(&rec[4..]).map_err(|e| bad(format!("line {line}: {e}")))?;
                check_rgb(value).map_err(|p| bad(format!("line {line}: the record's RGB value: {p}")))?;
                samples.push(Sample {
                    wi: crate::geometry::spherical_direction(ti, pi),
                    wo: crate::geometry::spherical_direction(to, po),
                    value,
                });
                rec.clear();
            }
        }
        if !rec.is_empty() {
            return Err(bad(format!(
                "{count} numbers after the wavelengths do not divide into records of 4 angles + {w} values ({} left over)",
                rec.len()
            )));
        }
        if samples.is_empty() {
            return Err(bad("no records after the wavelengths".into()));
        }
        IrregularSamples::new(&samples, name)
    }

    /// Read a Cornell `.brdf` file.
    pub fn read_cornell(path: &Path) -> Result<IrregularSamples, MeasuredError> {
        let bytes = super::read_limited(path, MAX_TEXT_BYTES, "measured-data text file")?;
        let text = std::str::from_utf8(&bytes)
            .map_err(|e| MeasuredError::new(path.display().to_string(), format!("not UTF-8 text: {e}")))?;
        IrregularSamples::parse_cornell(text, &path.display().to_string())
    }

    /// Parse CSV rows `theta_i, phi_i, theta_o, phi_o, r, g, b` (radians, linear RGB in 1/sr);
    /// `#` comments, blank lines and a header line are allowed.
    pub fn parse_angle_csv(text: &str, name: &str) -> Result<IrregularSamples, MeasuredError> {
        let bad = |p: String| MeasuredError::new(name, p);
        let mut samples = Vec::new();
        let mut first = true;
        for (i, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(|f| f.trim()).collect();
            let parsed: Result<Vec<f64>, &str> = fields.iter().map(|f| f.parse::<f64>().map_err(|_| *f)).collect();
            let v = match parsed {
                Ok(v) => v,
                // A first line of names is a header.
                Err(_) if first && fields.iter().all(|f| f.parse::<f64>().is_err()) => {
                    first = false;
                    continue;
                }
                Err(tok) => return Err(bad(format!("line {}: '{tok}' is not a number", i + 1))),
            };
            first = false;
            if v.len() != 7 {
                return Err(bad(format!(
                    "line {}: {} fields; each row has 7: theta_i, phi_i, theta_o, phi_o, r, g, b",
                    i + 1,
                    v.len()
                )));
            }
            if let Some(x) = v[..4].iter().find(|x| !x.is_finite()) {
                return Err(bad(format!("line {}: angle {x} is not finite", i + 1)));
            }
            check_rgb(Rgb::new(v[4], v[5], v[6])).map_err(|p| bad(format!("line {}: {p}", i + 1)))?;
            check_angles(v[0], v[2]).map_err(|p| bad(format!("line {}: {p}", i + 1)))?;
            samples.push(Sample {
                wi: crate::geometry::spherical_direction(v[0], v[1]),
                wo: crate::geometry::spherical_direction(v[2], v[3]),
                value: Rgb::new(v[4], v[5], v[6]),
            });
        }
        if samples.is_empty() {
            return Err(bad("no data rows".into()));
        }
        IrregularSamples::new(&samples, name)
    }

    /// Read a CSV file of angle samples.
    pub fn read_angle_csv(path: &Path) -> Result<IrregularSamples, MeasuredError> {
        let bytes = super::read_limited(path, MAX_TEXT_BYTES, "measured-data text file")?;
        let text = std::str::from_utf8(&bytes)
            .map_err(|e| MeasuredError::new(path.display().to_string(), format!("not UTF-8 text: {e}")))?;
        IrregularSamples::parse_angle_csv(text, &path.display().to_string())
    }
}

/// The validity rule ([`super::check_value`]) on each channel.
fn check_rgb(v: Rgb) -> Result<(), String> {
    for (c, name) in super::merl::CHANNELS.iter().enumerate() {
        super::check_value(v[c]).map_err(|p| format!("{name}: {p}"))?;
    }
    Ok(())
}

fn check_angles(theta_i: f64, theta_o: f64) -> Result<(), String> {
    for (what, t) in [("theta_i", theta_i), ("theta_o", theta_o)] {
        if !(0.0..=PI / 2.0 + 1e-6).contains(&t) {
            return Err(format!("{what} = {t} rad is outside [0, pi/2] (reflection data)"));
        }
    }
    Ok(())
}

/// The numbers of a text with `#` comments, with their line numbers; a token that is not a
/// number is returned as an error with its line.
fn numbers(text: &str) -> impl Iterator<Item = Result<(f64, usize), (String, usize)>> + '_ {
    text.lines().enumerate().flat_map(|(i, line)| {
        let content = line.split('#').next().unwrap_or("");
        content.split(|c: char| c.is_whitespace() || c == ',').filter(|t| !t.is_empty()).map(move |t| {
            match t.parse::<f64>() {
                Ok(x) => Ok((x, i + 1)),
                Err(_) => Err((t.chars().take(40).collect(), i + 1)),
            }
        })
    })
}

/// A measured isotropic BRDF from scattered samples (pbrt-v2's `IrregIsotropicBRDF`),
/// importance sampled through a half-vector distribution tabulated from the data (see the
/// module documentation).
#[derive(Clone)]
pub struct IrregularBxdf {
    data: Arc<IrregularSamples>,
    sampler: Arc<OnceLock<HalfVectorSampler>>,
}

impl std::fmt::Debug for IrregularBxdf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "IrregularBxdf {{ {:?} }}", self.data)
    }
}

impl PartialEq for IrregularBxdf {
    fn eq(&self, o: &IrregularBxdf) -> bool {
        Arc::ptr_eq(&self.data, &o.data) || self.data == o.data
    }
}

impl IrregularBxdf {
    pub fn new(data: Arc<IrregularSamples>) -> IrregularBxdf {
        IrregularBxdf { data, sampler: Arc::new(OnceLock::new()) }
    }
    pub fn data(&self) -> &Arc<IrregularSamples> {
        &self.data
    }

    /// The sampling distribution (the proxy), tabulated on first use.
    pub fn sampler(&self) -> &HalfVectorSampler {
        self.sampler.get_or_init(|| HalfVectorSampler::build(&|wo, wi| self.f_scalar(wo, wi)))
    }

    fn f_scalar(&self, wo: Vec3, wi: Vec3) -> Rgb {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return Rgb::ZERO;
        }
        self.data.lookup(wo, wi)
    }
    fn pdf_scalar(&self, wo: Vec3, wi: Vec3) -> f64 {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return 0.0;
        }
        self.sampler().pdf(wo, wi)
    }
    fn sample_scalar(&self, wo: Vec3, uc: f64, u: Vec2) -> Option<BsdfSample> {
        if !(wo.z > 0.0) {
            return None;
        }
        let (wi, pdf) = self.sampler().sample(wo, uc, u)?;
        Some(BsdfSample { wi, f: self.f_scalar(wo, wi), pdf, flags: BxdfFlags::GLOSSY_REFLECTION, eta: 1.0 })
    }

    /// f over f32 lanes: the kd-tree lookup lane by lane, in f64 on each lane's directions.
    #[inline(always)]
    fn eval_lanes<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> C3<T> {
        let mut v = [[0f32; MAX_LANES]; 3];
        for i in 0..T::LANES {
            let f = self.f_scalar(wo.lane(i), wi.lane(i));
            for (c, slot) in v.iter_mut().enumerate() {
                slot[i] = f[c] as f32;
            }
        }
        C3([T::load(&v[0][..T::LANES]), T::load(&v[1][..T::LANES]), T::load(&v[2][..T::LANES])])
    }
}

/// Over f64 (one lane) the model is the f64 reference; over f32 lanes the density and sampling
/// are lane kernels and the lookup runs lane by lane.
impl Model for IrregularBxdf {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::GLOSSY_REFLECTION | BxdfFlags::DIFFUSE
    }
    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        if T::LANES == 1 {
            let v = self.f_scalar(wo.lane(0), wi.lane(0));
            return C3([T::c(v[0]), T::c(v[1]), T::c(v[2])]);
        }
        self.eval_lanes(wo, wi)
    }
    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        if T::LANES == 1 {
            return T::c(self.pdf_scalar(wo.lane(0), wi.lane(0)));
        }
        let above = wo.z.gt(T::zero()) & wi.z.gt(T::zero());
        self.sampler().pdf_lanes(wo, wi).keep(above)
    }
    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], _mode: TransportMode) -> Sampled<T> {
        if T::LANES == 1 {
            return super::merl::scalar_sampled(self.sample_scalar(
                wo.lane(0),
                uc.lane(0),
                Vec2::new(u[0].lane(0), u[1].lane(0)),
            ));
        }
        let (wi, pdf, ok) = self.sampler().sample_lanes(wo, uc, u);
        let ok = ok & wo.z.gt(T::zero());
        let no = T::Mask::splat(false);
        let f = self.eval_lanes(wo, wi).keep(ok);
        Sampled { wi, f, pdf, eta: T::one(), valid: ok, specular: no, transmission: no }.checked()
    }
}
