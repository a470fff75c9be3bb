//! The validation suite behind `brdfkit check` and the tests: reciprocity, energy conservation,
//! a chi-square test of sampling against the pdf, consistency of `sample_f` with `f` and `pdf`,
//! and finiteness for any input.

pub mod integrate;
mod lanes;
pub use lanes::AtLevel;

use crate::bsdf::Bsdf;
use crate::bxdf::{BsdfSample, BxdfFlags, Reciprocity, TransportMode};
use crate::geometry::{Vec2, Vec3, spherical_direction};
use crate::math::PI;
use crate::sampling::{Sampler, sample_uniform_sphere};
use crate::spectrum::Rgb;
use rayon::prelude::*;
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Settings of the suite.
#[derive(Clone, Debug)]
pub struct CheckOptions {
    /// Samples per chi-square test.
    pub chi2_samples: usize,
    /// Polar resolution of the chi-square grid over a hemisphere (doubled over the sphere).
    pub chi2_theta_res: usize,
    /// Azimuthal resolution of the chi-square grid.
    pub chi2_phi_res: usize,
    /// Polar angles (degrees) of the outgoing directions tested by chi-square.
    pub chi2_theta_o: Vec<f64>,
    /// Samples per outgoing direction for the energy test.
    pub energy_samples: usize,
    /// Polar angles (degrees) for the energy test.
    pub energy_theta_o: Vec<f64>,
    /// Random pairs for the reciprocity and consistency tests.
    pub pairs: usize,
    /// Family-wise significance level of the chi-square tests.
    pub significance: f64,
    /// Number of chi-square tests the significance is shared by (Sidak correction); 0 means the
    /// number run by this call.
    pub sidak_tests: usize,
    pub seed: u64,
}

impl Default for CheckOptions {
    fn default() -> CheckOptions {
        CheckOptions {
            chi2_samples: 1_000_000,
            chi2_theta_res: 16,
            chi2_phi_res: 32,
            chi2_theta_o: vec![10.0, 50.0, 80.0],
            energy_samples: 100_000,
            energy_theta_o: vec![0.0, 20.0, 40.0, 60.0, 75.0, 85.0, 89.0],
            pairs: 2000,
            significance: 0.01,
            sidak_tests: 0,
            seed: 1,
        }
    }
}

impl CheckOptions {
    /// A lighter setting for quick interactive checks.
    pub fn quick() -> CheckOptions {
        CheckOptions { chi2_samples: 200_000, energy_samples: 20_000, pairs: 500, ..Default::default() }
    }

    /// Number of chi-square tests `check_bsdf` runs on a BSDF (0 if it has only delta lobes).
    pub fn chi2_tests_for(&self, bsdf: &dyn Scatter) -> usize {
        if !bsdf.flags().has_non_specular() {
            return 0;
        }
        self.chi2_theta_o.len() * if has_transmission(bsdf) { 2 } else { 1 }
    }
}

/// What the suite needs of a scattering model: implemented by `Bsdf`, and by anything else
/// (measured data, test doubles) that should be validated the same way.
pub trait Scatter: Sync {
    fn flags(&self) -> BxdfFlags;
    fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb;
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64;
    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample>;
    fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb;
    fn reciprocity(&self) -> Reciprocity;
    /// The relative error the exact identities (reciprocity, the adjoint, sample_f against f and
    /// pdf) may show: rounding of the number type the model is evaluated in.
    fn tolerance(&self) -> f64 {
        1e-6
    }
    /// The density the chi-square test integrates into expected frequencies (by adaptive
    /// quadrature to 1e-7). A model evaluated in f32 gives its f64 density here: the quadrature
    /// cannot converge on f32 rounding noise, and the consistency check ties the model's own pdf
    /// to the density of each sample it draws.
    fn quadrature_pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        self.pdf(wo, wi)
    }
    /// The absolute error of each component of a direction the model computes and returns (a
    /// sampled wi): a few f32 ulps of 1 at a SIMD level, 0 in f64. Where a lobe is sharp and the
    /// half vector of a grazing pair is short, pdf(wo, wi) changes by more than `tolerance` within
    /// that error, and the consistency check accepts any value within it.
    fn direction_error(&self) -> f64 {
        0.0
    }
}

impl Scatter for Bsdf {
    fn flags(&self) -> BxdfFlags {
        Bsdf::flags(self)
    }
    fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb {
        Bsdf::f(self, wo, wi, mode)
    }
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        Bsdf::pdf(self, wo, wi)
    }
    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        Bsdf::sample_f(self, wo, uc, u, mode)
    }
    fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb {
        Bsdf::rho_hd(self, wo, mode)
    }
    fn reciprocity(&self) -> Reciprocity {
        Bsdf::reciprocity(self)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Pass,
    Fail,
    /// Does not apply to this material (with the reason in the detail).
    NotApplicable,
}

impl Status {
    pub fn label(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "FAIL",
            Status::NotApplicable => "n/a",
        }
    }
}

/// The result of one check.
#[derive(Clone, Debug)]
pub struct CheckResult {
    pub name: &'static str,
    pub status: Status,
    pub detail: String,
}

/// Every check's result for one material.
#[derive(Clone, Debug)]
pub struct Report {
    pub results: Vec<CheckResult>,
}

impl Report {
    pub fn passed(&self) -> bool {
        self.results.iter().all(|r| r.status != Status::Fail)
    }
    pub fn get(&self, name: &str) -> Option<&CheckResult> {
        self.results.iter().find(|r| r.name == name)
    }
}

fn has_transmission(bsdf: &dyn Scatter) -> bool {
    bsdf.flags().contains(BxdfFlags::TRANSMISSION)
}

/// Run every check on a BSDF.
pub fn check_bsdf(bsdf: &dyn Scatter, opts: &CheckOptions) -> Report {
    let n_tests = if opts.sidak_tests > 0 { opts.sidak_tests } else { opts.chi2_tests_for(bsdf).max(1) };
    let alpha = sidak(opts.significance, n_tests);
    let results = vec![
        check_finite(bsdf, opts),
        check_reciprocity(bsdf, opts),
        check_adjoint(bsdf, opts),
        check_energy(bsdf, opts),
        check_sampling_consistency(bsdf, opts),
        check_chi2(bsdf, opts, alpha),
    ];
    Report { results }
}

/// Per-test significance that keeps the family-wise level at `alpha` over `n` tests.
pub fn sidak(alpha: f64, n: usize) -> f64 {
    1.0 - (1.0 - alpha).powf(1.0 / n.max(1) as f64)
}

// ---------------------------------------------------------------------------------------------
// Finite values for any input

/// Directions that stress the models: exactly normal, grazing, below the horizon, zero length,
/// not normalised, huge and tiny, NaN and infinite.
pub fn edge_directions(seed: u64) -> Vec<Vec3> {
    let mut v = vec![
        Vec3::Z,
        -Vec3::Z,
        Vec3::X,
        -Vec3::X,
        Vec3::Y,
        Vec3::new(1.0, 0.0, 1e-300),
        Vec3::new(1.0, 0.0, -1e-300),
        Vec3::new(1.0, 0.0, 1e-17),
        Vec3::new(0.0, 1.0, 1e-9),
        Vec3::new(1e-300, 0.0, 1.0),
        Vec3::new(1e-170, 1e-170, 1e-170),
        Vec3::new(3.0, -4.0, 12.0),
        Vec3::new(1e300, 1e300, 1e300),
        Vec3::new(-1e300, 0.0, 1e-300),
        Vec3::new(f64::MIN_POSITIVE, 0.0, f64::MIN_POSITIVE),
        Vec3::new(4.9e-324, 0.0, 4.9e-324),
        Vec3::ZERO,
        Vec3::new(f64::NAN, 0.0, 1.0),
        Vec3::new(0.0, f64::INFINITY, 1.0),
        Vec3::new(0.0, 0.0, f64::NEG_INFINITY),
        spherical_direction(89.999f64.to_radians(), 0.3),
        spherical_direction(90.001f64.to_radians(), 2.0),
    ];
    let mut s = Sampler::new(seed, 77);
    for _ in 0..24 {
        let d = sample_uniform_sphere(s.next_2d());
        let scale = 10f64.powf(6.0 * s.next_1d() - 3.0);
        v.push(d * scale);
    }
    v
}

fn rgb_ok(c: Rgb) -> bool {
    c.is_finite() && c.0.iter().all(|&x| x >= 0.0)
}

/// f, pdf, sample_f and rho are finite and non-negative for every combination of edge
/// directions and edge samples.
pub fn check_finite(bsdf: &dyn Scatter, opts: &CheckOptions) -> CheckResult {
    let dirs = edge_directions(opts.seed);
    let us = [0.0, 0.5, 1.0 - f64::EPSILON / 2.0, 1.0, -0.0, 0.25, 0.999_999_9, f64::NAN];
    let mut bad: Vec<String> = Vec::new();
    let mut evaluated = 0usize;
    for mode in [TransportMode::Radiance, TransportMode::Importance] {
        for &wo in &dirs {
            for &wi in &dirs {
                evaluated += 1;
                let f = bsdf.f(wo, wi, mode);
                let p = bsdf.pdf(wo, wi);
                if !(rgb_ok(f) && p.is_finite() && p >= 0.0) {
                    bad.push(format!("f/pdf({wo}, {wi}) = {f}, {p}"));
                }
            }
            for &uc in &us {
                for &u0 in &us {
                    for &u1 in &us[..4] {
                        evaluated += 1;
                        if let Some(s) = bsdf.sample_f(wo, uc, Vec2::new(u0, u1), mode) {
                            let unit = (s.wi.length() - 1.0).abs() < 1e-2 * bsdf.tolerance();
                            if !(rgb_ok(s.f) && s.pdf.is_finite() && s.pdf > 0.0 && unit) {
                                bad.push(format!(
                                    "sample_f({wo}, {uc}, ({u0}, {u1})) = wi {}, f {}, pdf {}",
                                    s.wi, s.f, s.pdf
                                ));
                            }
                        }
                    }
                }
            }
            evaluated += 1;
            let r = bsdf.rho_hd(wo, mode);
            if !rgb_ok(r) {
                bad.push(format!("rho({wo}) = {r}"));
            }
        }
    }
    if bad.is_empty() {
        CheckResult {
            name: "finite",
            status: Status::Pass,
            detail: format!("{evaluated} edge-case evaluations finite and >= 0"),
        }
    } else {
        CheckResult {
            name: "finite",
            status: Status::Fail,
            detail: format!("{} of {evaluated} evaluations not finite or negative, e.g. {}", bad.len(), bad[0]),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Reciprocity

fn random_pairs(n: usize, seed: u64, sphere: bool) -> Vec<(Vec3, Vec3)> {
    let mut s = Sampler::new(seed, 3);
    (0..n)
        .map(|_| {
            let mut a = sample_uniform_sphere(s.next_2d());
            let mut b = sample_uniform_sphere(s.next_2d());
            if !sphere {
                a.z = a.z.abs();
                b.z = b.z.abs();
            }
            (a, b)
        })
        .collect()
}

/// Relative difference of two colours, against the larger.
fn rel_diff(a: Rgb, b: Rgb) -> f64 {
    let mut worst: f64 = 0.0;
    for c in 0..3 {
        let m = a[c].abs().max(b[c].abs());
        if m > 0.0 {
            worst = worst.max((a[c] - b[c]).abs() / m);
        }
    }
    worst
}

/// Mirror directions onto each other's glossy peak, where a model's value is largest.
fn pairs_for(bsdf: &dyn Scatter, opts: &CheckOptions, salt: u64) -> Vec<(Vec3, Vec3)> {
    let sphere = has_transmission(bsdf);
    let mut pairs = random_pairs(opts.pairs, opts.seed ^ salt, sphere);
    // Add sampled pairs, which concentrate where f is large.
    let mut s = Sampler::new(opts.seed ^ salt, 9);
    for (wo, _) in random_pairs(opts.pairs / 2, opts.seed ^ salt ^ 0xabc, sphere) {
        if let Some(smp) = bsdf.sample_f(wo, s.next_1d(), s.next_2d(), TransportMode::Radiance)
            && !smp.is_specular()
        {
            pairs.push((wo, smp.wi));
        }
    }
    pairs
}

/// f(wo, wi) = f(wi, wo), or for transmission the radiance form
/// f(wo, wi) / f(wi, wo) = (eta_o / eta_i)^2.
pub fn check_reciprocity(bsdf: &dyn Scatter, opts: &CheckOptions) -> CheckResult {
    let recip = bsdf.reciprocity();
    if let Reciprocity::NotReciprocal(why) = recip {
        return CheckResult {
            name: "reciprocity",
            status: Status::NotApplicable,
            detail: format!("not reciprocal: {why}"),
        };
    }
    if !bsdf.flags().has_non_specular() {
        return CheckResult {
            name: "reciprocity",
            status: Status::NotApplicable,
            detail: "delta lobes only (f is zero everywhere); checked through the adjoint test".into(),
        };
    }
    let eta = match recip {
        Reciprocity::Interface { eta } => eta,
        _ => 1.0,
    };
    let mut worst = 0.0f64;
    let mut worst_pair = None;
    let mut nonzero = 0usize;
    for (wo, wi) in pairs_for(bsdf, opts, 0x11) {
        let a = bsdf.f(wo, wi, TransportMode::Radiance);
        let b = bsdf.f(wi, wo, TransportMode::Radiance);
        let side = |w: Vec3| if w.z >= 0.0 { 1.0 } else { eta };
        let expect = b * (side(wo) / side(wi)).powi(2);
        if !a.is_black() || !b.is_black() {
            nonzero += 1;
        }
        let d = rel_diff(a, expect);
        if d > worst {
            worst = d;
            worst_pair = Some((wo, wi, a, expect));
        }
    }
    let form = if eta != 1.0 { "f(wo,wi)/f(wi,wo) = (eta_o/eta_i)^2" } else { "f(wo,wi) = f(wi,wo)" };
    if worst <= bsdf.tolerance() {
        CheckResult {
            name: "reciprocity",
            status: Status::Pass,
            detail: format!("{form}: max relative error {worst:.1e} over {nonzero} non-zero pairs"),
        }
    } else {
        let (wo, wi, a, e) = worst_pair.unwrap();
        CheckResult {
            name: "reciprocity",
            status: Status::Fail,
            detail: format!("{form}: relative error {worst:.2e} at wo {wo}, wi {wi}: {a} vs {e}"),
        }
    }
}

/// The importance-mode BSDF is the adjoint of the radiance-mode one: f*(wo, wi) = f(wi, wo).
/// (Delta lobes have f = 0 here; their weights are checked against closed forms in the tests.)
pub fn check_adjoint(bsdf: &dyn Scatter, opts: &CheckOptions) -> CheckResult {
    if !bsdf.flags().has_non_specular() {
        return CheckResult { name: "adjoint", status: Status::NotApplicable, detail: "delta lobes only".into() };
    }
    let mut worst = 0.0f64;
    let mut at = String::new();
    for (wo, wi) in pairs_for(bsdf, opts, 0x22) {
        let a = bsdf.f(wo, wi, TransportMode::Importance);
        let b = bsdf.f(wi, wo, TransportMode::Radiance);
        let d = rel_diff(a, b);
        if d > worst {
            worst = d;
            at = format!("wo {wo}, wi {wi}: {a} vs {b}");
        }
    }
    if worst <= bsdf.tolerance() {
        CheckResult {
            name: "adjoint",
            status: Status::Pass,
            detail: format!("importance f*(wo,wi) = f(wi,wo): max relative error {worst:.1e}"),
        }
    } else {
        CheckResult { name: "adjoint", status: Status::Fail, detail: format!("relative error {worst:.2e} at {at}") }
    }
}

// ---------------------------------------------------------------------------------------------
// Energy

/// Monte Carlo estimate of rho(wo) with its standard error, per channel, by sampling.
pub fn albedo_estimate(bsdf: &dyn Scatter, wo: Vec3, mode: TransportMode, n: usize, seed: u64) -> (Rgb, Rgb) {
    let mut s = Sampler::new(seed, 5);
    let mut sum = Rgb::ZERO;
    let mut sum2 = Rgb::ZERO;
    for _ in 0..n {
        let uc = s.next_1d();
        let u = s.next_2d();
        if let Some(smp) = bsdf.sample_f(wo, uc, u, mode) {
            let w = smp.weight();
            sum += w;
            sum2 += w * w;
        }
    }
    let nf = n.max(1) as f64;
    let mean = sum / nf;
    let var = (sum2 / nf - mean * mean).map(|v| v.max(0.0));
    (mean, (var / nf).sqrt())
}

/// White furnace: the power scattered for light arriving from any direction is at most the
/// power arriving, i.e. the importance-mode albedo ∫ f*(wo, wi) |cos theta_i| dwi <= 1.
pub fn check_energy(bsdf: &dyn Scatter, opts: &CheckOptions) -> CheckResult {
    let mut dirs = Vec::new();
    for &t in &opts.energy_theta_o {
        for phi in [0.0, 0.25 * PI, 0.5 * PI] {
            dirs.push(spherical_direction(t.to_radians(), phi));
            if has_transmission(bsdf) {
                dirs.push(spherical_direction(PI - t.to_radians(), phi));
            }
        }
    }
    let results: Vec<(Vec3, Rgb, Rgb)> = dirs
        .par_iter()
        .enumerate()
        .map(|(i, &wo)| {
            let (m, e) =
                albedo_estimate(bsdf, wo, TransportMode::Importance, opts.energy_samples, opts.seed + i as u64);
            (wo, m, e)
        })
        .collect();
    let mut worst = (Vec3::Z, Rgb::ZERO, Rgb::ZERO, f64::NEG_INFINITY);
    let mut failed = None;
    for &(wo, m, e) in &results {
        for c in 0..3 {
            // Fail only where the estimate exceeds 1 by more than its noise.
            let excess = (m[c] - 1.0) / (4.0 * e[c] + 1e-3);
            if m[c] > worst.3 {
                worst = (wo, m, e, m[c]);
            }
            if excess > 1.0 && failed.is_none() {
                failed = Some((wo, m, e));
            }
        }
    }
    let theta = |w: Vec3| crate::geometry::theta(w).to_degrees();
    match failed {
        None => CheckResult {
            name: "energy",
            status: Status::Pass,
            detail: format!(
                "max albedo {:.4} (+-{:.4}) at theta_o {:.0} deg, {} directions",
                worst.3,
                worst.2.max_component(),
                theta(worst.0),
                results.len()
            ),
        },
        Some((wo, m, e)) => CheckResult {
            name: "energy",
            status: Status::Fail,
            detail: format!("albedo {m} (+-{:.4}) > 1 at theta_o {:.1} deg", e.max_component(), theta(wo)),
        },
    }
}

// ---------------------------------------------------------------------------------------------
// Sampling consistency

/// How far a sample's f and pdf lie outside the values f() and pdf() take within the rounding of
/// the sampled direction (`Scatter::direction_error` on each component, either way), relative to
/// the larger magnitude: 0 when some direction the returned wi may stand for gives them.
fn distance_within_rounding(bsdf: &dyn Scatter, wo: Vec3, wi: Vec3, f: Rgb, pdf: f64, mode: TransportMode) -> f64 {
    let e = bsdf.direction_error();
    let at = |w: Vec3| {
        let v = bsdf.f(wo, w, mode);
        [v[0], v[1], v[2], bsdf.pdf(wo, w)]
    };
    let (mut lo, mut hi) = (at(wi), at(wi));
    for k in 0..3 {
        for s in [-1.0, 1.0] {
            let mut w = wi;
            w[k] += s * e;
            for (c, v) in at(w).into_iter().enumerate() {
                lo[c] = lo[c].min(v);
                hi[c] = hi[c].max(v);
            }
        }
    }
    let outside = |v: f64, l: f64, h: f64| {
        let m = v.abs().max(h.abs());
        if m > 0.0 { ((l - v).max(v - h).max(0.0)) / m } else { 0.0 }
    };
    [f[0], f[1], f[2], pdf].into_iter().enumerate().map(|(c, v)| outside(v, lo[c], hi[c])).fold(0.0, f64::max)
}

/// sample_f's returned f and pdf equal f() and pdf() at the sampled direction.
pub fn check_sampling_consistency(bsdf: &dyn Scatter, opts: &CheckOptions) -> CheckResult {
    let mut s = Sampler::new(opts.seed, 13);
    let mut worst = 0.0f64;
    let mut at = String::new();
    let mut count = 0usize;
    let mut specular = 0usize;
    for (wo, _) in random_pairs(opts.pairs * 2, opts.seed ^ 0x44, has_transmission(bsdf)) {
        for mode in [TransportMode::Radiance, TransportMode::Importance] {
            let Some(smp) = bsdf.sample_f(wo, s.next_1d(), s.next_2d(), mode) else { continue };
            if smp.is_specular() {
                specular += 1;
                continue;
            }
            count += 1;
            let f = bsdf.f(wo, smp.wi, mode);
            let p = bsdf.pdf(wo, smp.wi);
            let mut d = rel_diff(smp.f, f).max(rel_diff(Rgb::splat(smp.pdf), Rgb::splat(p)));
            if d > bsdf.tolerance() && bsdf.direction_error() > 0.0 {
                d = d.min(distance_within_rounding(bsdf, wo, smp.wi, smp.f, smp.pdf, mode));
            }
            if d > worst {
                worst = d;
                at = format!("wo {wo}, wi {}: f {} vs {f}, pdf {} vs {p}", smp.wi, smp.f, smp.pdf);
            }
        }
    }
    if count == 0 {
        return CheckResult {
            name: "sample-consistency",
            status: Status::NotApplicable,
            detail: format!("delta lobes only ({specular} specular samples)"),
        };
    }
    if worst <= bsdf.tolerance() {
        CheckResult {
            name: "sample-consistency",
            status: Status::Pass,
            detail: format!("{count} samples: max relative difference {worst:.1e}"),
        }
    } else {
        CheckResult {
            name: "sample-consistency",
            status: Status::Fail,
            detail: format!("relative difference {worst:.2e} at {at}"),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Chi-square

/// The outcome of one chi-square test of `sample_f` against `pdf`.
#[derive(Clone, Debug)]
pub struct Chi2Outcome {
    pub wo: Vec3,
    pub statistic: f64,
    pub dof: usize,
    pub p_value: f64,
    /// ∫ pdf over the grid.
    pub pdf_integral: f64,
    /// Fraction of samples that produced a non-delta direction.
    pub sampled_fraction: f64,
    /// A sample landed where the integrated pdf is zero.
    pub impossible_sample: bool,
}

/// Pearson's chi-square test of the directions produced by `sample_f(wo)` against the density
/// `pdf(wo, .)` integrated over a (theta, phi) grid, as in pbrt-v3's and Mitsuba 3's BSDF tests.
/// Delta-lobe samples are left out (their probability is absent from the pdf as well).
pub fn chi2_test(bsdf: &dyn Scatter, wo: Vec3, opts: &CheckOptions, seed: u64) -> Chi2Outcome {
    let sphere = has_transmission(bsdf);
    let nt = if sphere { 2 * opts.chi2_theta_res } else { opts.chi2_theta_res };
    let np = opts.chi2_phi_res;
    let theta_max = if sphere { PI } else { 0.5 * PI };
    let (dt, dp) = (theta_max / nt as f64, 2.0 * PI / np as f64);
    let cell_of = |w: Vec3| -> Option<usize> {
        let t = crate::geometry::theta(w);
        let p = crate::geometry::phi(w);
        if t > theta_max || !t.is_finite() || !p.is_finite() {
            return None;
        }
        let i = ((t / dt) as usize).min(nt - 1);
        let j = ((p / dp) as usize).min(np - 1);
        Some(i * np + j)
    };
    // Histogram, in parallel chunks with their own streams.
    let chunks = 16usize;
    let per = opts.chi2_samples.div_ceil(chunks);
    let (hist, sampled) = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut s = Sampler::new(seed, 1000 + c as u64);
            let mut h = vec![0u64; nt * np];
            let mut ok = 0u64;
            let n = per.min(opts.chi2_samples.saturating_sub(c * per));
            for _ in 0..n {
                let uc = s.next_1d();
                let u = s.next_2d();
                if let Some(smp) = bsdf.sample_f(wo, uc, u, TransportMode::Radiance) {
                    if smp.is_specular() {
                        continue;
                    }
                    if let Some(k) = cell_of(smp.wi) {
                        h[k] += 1;
                        ok += 1;
                    }
                }
            }
            (h, ok)
        })
        .reduce(
            || (vec![0u64; nt * np], 0u64),
            |(mut a, na), (b, nb)| {
                a.iter_mut().zip(&b).for_each(|(x, y)| *x += y);
                (a, na + nb)
            },
        );
    // Expected frequencies.
    let n = opts.chi2_samples as f64;
    let expected: Vec<f64> = (0..nt * np)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k / np, k % np);
            let (t0, t1) = (i as f64 * dt, (i + 1) as f64 * dt);
            let (p0, p1) = (j as f64 * dp, (j + 1) as f64 * dp);
            let f = |t: f64, p: f64| bsdf.quadrature_pdf(wo, spherical_direction(t, p)) * t.sin();
            integrate::adaptive_simpson_2d(&f, t0, t1, p0, p1, 1e-7, 12, 4) * n
        })
        .collect();
    pearson(&hist, &expected, wo, n, sampled as f64 / n)
}

fn pearson(hist: &[u64], expected: &[f64], wo: Vec3, n: f64, sampled_fraction: f64) -> Chi2Outcome {
    let pdf_integral = expected.iter().sum::<f64>() / n;
    let mut impossible = false;
    // Pool cells with small expected counts (pbrt-v3's approach).
    let mut cells: Vec<(f64, f64)> = hist.iter().zip(expected).map(|(&o, &e)| (o as f64, e)).collect();
    cells.sort_by(|a, b| a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal));
    let mut stat = 0.0;
    let mut dof = 0usize;
    let (mut pool_o, mut pool_e) = (0.0, 0.0);
    for &(o, e) in &cells {
        if e <= 0.0 {
            if o > 0.0 {
                impossible = true;
            }
            continue;
        }
        if e < 5.0 {
            pool_o += o;
            pool_e += e;
            if pool_e >= 5.0 {
                stat += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
                dof += 1;
                pool_o = 0.0;
                pool_e = 0.0;
            }
            continue;
        }
        stat += (o - e) * (o - e) / e;
        dof += 1;
    }
    if pool_e > 0.0 {
        stat += (pool_o - pool_e) * (pool_o - pool_e) / pool_e.max(5.0);
        dof += 1;
    }
    let dof = dof.saturating_sub(1).max(1);
    let p_value = match ChiSquared::new(dof as f64) {
        Ok(d) => 1.0 - d.cdf(stat),
        Err(_) => 0.0,
    };
    Chi2Outcome { wo, statistic: stat, dof, p_value, pdf_integral, sampled_fraction, impossible_sample: impossible }
}

/// The chi-square tests of a BSDF at the configured outgoing directions.
pub fn chi2_outcomes(bsdf: &dyn Scatter, opts: &CheckOptions) -> Vec<Chi2Outcome> {
    let mut out = Vec::new();
    let mut k = 0u64;
    for &t in &opts.chi2_theta_o {
        let mut dirs = vec![spherical_direction(t.to_radians(), 0.7)];
        if has_transmission(bsdf) {
            dirs.push(spherical_direction(PI - t.to_radians(), 2.1));
        }
        for wo in dirs {
            k += 1;
            out.push(chi2_test(bsdf, wo, opts, opts.seed.wrapping_mul(31).wrapping_add(k)));
        }
    }
    out
}

/// Chi-square check at the Sidak-corrected per-test level `alpha`.
pub fn check_chi2(bsdf: &dyn Scatter, opts: &CheckOptions, alpha: f64) -> CheckResult {
    if !bsdf.flags().has_non_specular() {
        return CheckResult {
            name: "chi2",
            status: Status::NotApplicable,
            detail: "delta lobes only: no density to test".into(),
        };
    }
    let outs = chi2_outcomes(bsdf, opts);
    let theta = |w: Vec3| crate::geometry::theta(w).to_degrees();
    let mut fails = Vec::new();
    for o in &outs {
        if o.impossible_sample {
            fails.push(format!("theta_o {:.0}: a sample landed where the pdf is zero", theta(o.wo)));
        } else if o.p_value < alpha {
            fails.push(format!(
                "theta_o {:.0}: p = {:.2e} < {:.1e} (chi2 {:.0}, dof {})",
                theta(o.wo),
                o.p_value,
                alpha,
                o.statistic,
                o.dof
            ));
        } else if (o.pdf_integral - o.sampled_fraction).abs() > 0.01 + 5.0 / (opts.chi2_samples as f64).sqrt() {
            fails.push(format!(
                "theta_o {:.0}: pdf integrates to {:.4} but {:.4} of the samples are non-delta",
                theta(o.wo),
                o.pdf_integral,
                o.sampled_fraction
            ));
        }
    }
    let min_p = outs.iter().map(|o| o.p_value).fold(1.0, f64::min);
    if fails.is_empty() {
        CheckResult {
            name: "chi2",
            status: Status::Pass,
            detail: format!("{} tests, min p = {:.3} (level {:.1e}, Sidak)", outs.len(), min_p, alpha),
        }
    } else {
        CheckResult { name: "chi2", status: Status::Fail, detail: fails.join("; ") }
    }
}
