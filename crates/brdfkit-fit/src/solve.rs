//! One least-squares problem and its solution by Levenberg-Marquardt.
//!
//! The solver is the `levenberg-marquardt` crate (a port of MINPACK's `lmder`, with its
//! scale-invariant diagonal scaling). It is unbounded, so bounds are enforced by the change of
//! variables x = lo + (hi - lo) s(u), s the logistic function: every u gives an x strictly
//! inside [lo, hi], and near a bound the step in x is proportional to the distance from it (a
//! logarithmic scale for wide ranges such as [0, 1e6]).
//!
//! The residuals are those of [`crate::metric`], weighted, stacked channel after channel (a
//! joint fit) or for one channel (a fit of one channel's parameters alone), followed by the
//! energy penalty rows when it is on: mu max(0, rho(wo_j) - limit) for each direction of
//! [`ENERGY_THETA_O`] and channel, rho the albedo of the material (see [`albedo`]).
//!
//! Derivatives come from one function, [`JacobianMethod::jacobian`]. The fit uses
//! [`crate::exact::DualNumbers`]: exact derivatives by dual numbers through the models' own
//! code. [`CentralDifferences`] (central differences in u, the parameters whose residual rows do
//! not overlap perturbed together) remains as the independent check of it.

use crate::FitError;
use crate::data::SampleSet;
use crate::eval::Evaluator;
use crate::metric::Metric;
use crate::template::Template;
use brdfkit::bxdf::Model;
use brdfkit::lanes::{Scalar, V3};
use brdfkit::{Bxdf, Rgb, TransportMode, Vec2, Vec3};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;
use serde_json::Value;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Polar angles (degrees) of the outgoing directions at which the energy constraint holds (the
/// directions of `brdfkit check`'s energy test), at azimuths 0 and 90 degrees.
pub const ENERGY_THETA_O: [f64; 7] = [0.0, 20.0, 40.0, 60.0, 75.0, 85.0, 89.0];
/// Samples per albedo estimate (a 16 x 16 stratified grid).
pub const ALBEDO_SAMPLES: usize = 256;

/// The logistic map of the bounds.
#[inline]
pub fn to_x(u: f64, lo: f64, hi: f64) -> f64 {
    // s(u) = 1 / (1 + e^-u), computed from the nearer end so that neither end loses precision.
    let x = if u < 0.0 {
        let e = u.exp();
        lo + (hi - lo) * (e / (1.0 + e))
    } else {
        let e = (-u).exp();
        hi - (hi - lo) * (e / (1.0 + e))
    };
    x.clamp(lo, hi)
}

/// The inverse of [`to_x`], for x strictly inside (lo, hi) (clamped a little inside).
#[inline]
pub fn to_u(x: f64, lo: f64, hi: f64) -> f64 {
    let span = hi - lo;
    let t = ((x - lo) / span).clamp(1e-12, 1.0 - 1e-12);
    (t / (1.0 - t)).ln()
}

/// Which channels a problem covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// All three, with every parameter of the template.
    Joint,
    /// One channel, with that channel's component of every (colour) field.
    Channel(usize),
}

/// A least-squares problem: a template's parameters against a sample set.
pub struct Problem<'a> {
    pub template: &'a Template,
    pub samples: &'a SampleSet,
    pub metric: Metric,
    pub mode: Mode,
    /// Bounds of the problem's parameters.
    pub bounds: Vec<(f64, f64)>,
    /// Groups of parameters perturbed together by finite differences (their rows are disjoint).
    pub groups: Vec<Vec<usize>>,
    /// The channel each parameter's rows belong to (None: every channel).
    pub channel_of: Vec<Option<usize>>,
    /// Energy penalty weight mu (0: off).
    pub penalty: f64,
    /// The albedo the penalty allows.
    pub energy_limit: f64,
    /// Residual evaluations so far.
    pub evaluations: AtomicUsize,
}

impl<'a> Problem<'a> {
    pub fn new(template: &'a Template, samples: &'a SampleSet, metric: Metric, mode: Mode) -> Problem<'a> {
        let (bounds, groups, channel_of) = match mode {
            Mode::Joint => {
                let mut groups = Vec::new();
                let mut k = 0;
                for f in &template.fields {
                    groups.push((k..k + f.len()).collect());
                    k += f.len();
                }
                (template.bounds(), groups, template.channels())
            }
            Mode::Channel(_) => {
                let n = template.fields.len();
                (
                    template.fields.iter().map(|f| (f.lo, f.hi)).collect(),
                    (0..n).map(|i| vec![i]).collect(),
                    vec![None; n],
                )
            }
        };
        Problem {
            template,
            samples,
            metric,
            mode,
            bounds,
            groups,
            channel_of,
            penalty: 0.0,
            energy_limit: ENERGY_LIMIT,
            evaluations: AtomicUsize::new(0),
        }
    }

    pub fn n_params(&self) -> usize {
        self.bounds.len()
    }

    /// The (path, channel) of each parameter, as `brdfkit::catalog::Seeds` names them.
    pub fn variables(&self) -> Vec<(String, Option<usize>)> {
        crate::exact::variables(self)
    }

    pub(crate) fn channels(&self) -> &'static [usize] {
        match self.mode {
            Mode::Joint => &[0, 1, 2],
            Mode::Channel(0) => &[0],
            Mode::Channel(1) => &[1],
            Mode::Channel(_) => &[2],
        }
    }

    /// Rows: data rows per channel, then penalty rows per channel.
    pub fn n_rows(&self) -> usize {
        let nc = self.channels().len();
        nc * self.samples.len() + if self.penalty > 0.0 { nc * energy_directions().len() } else { 0 }
    }

    /// Parameters (in the problem's order) from internal coordinates.
    pub fn x_of(&self, u: &[f64]) -> Vec<f64> {
        u.iter().zip(&self.bounds).map(|(&u, &(lo, hi))| to_x(u, lo, hi)).collect()
    }

    pub fn u_of(&self, x: &[f64]) -> Vec<f64> {
        x.iter().zip(&self.bounds).map(|(&x, &(lo, hi))| to_u(x, lo, hi)).collect()
    }

    /// The description for the problem's parameters.
    pub fn material(&self, x: &[f64]) -> Value {
        match self.mode {
            Mode::Joint => self.template.material(x),
            Mode::Channel(_) => self.template.material_grey(x),
        }
    }

    /// The residual vector at parameters `x`, or an error if the material does not build.
    pub fn residuals(&self, x: &[f64]) -> Result<Vec<f64>, FitError> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let ev = Evaluator::new(&self.material(x), self.template.base_dir.as_deref())?;
        let f = ev.eval(self.samples);
        let n = self.samples.len();
        let chans = self.channels();
        let scale = 1.0 / (chans.len() as f64).sqrt();
        let mut r = vec![0.0; self.n_rows()];
        let s = self.samples;
        let metric = self.metric;
        for (b, &c) in chans.iter().enumerate() {
            r[b * n..(b + 1) * n].par_iter_mut().enumerate().with_min_len(4096).for_each(|(k, out)| {
                let v = metric.residual(f[c][k] as f64, s.value[c][k], s.cos_i[k]);
                *out = scale * s.sqrt_w[k] * if v.is_finite() { v } else { 1e3 };
            });
        }
        if self.penalty > 0.0 {
            let rho = albedo(&ev);
            let nd = rho.len();
            for (b, &c) in chans.iter().enumerate() {
                for (j, a) in rho.iter().enumerate() {
                    r[chans.len() * n + b * nd + j] = self.penalty * (a[c] - self.energy_limit).max(0.0);
                }
            }
        }
        Ok(r)
    }

    /// The residual norm of a model that is zero everywhere: the scale of the data in the
    /// metric.
    pub fn zero_cost(&self) -> f64 {
        let s = self.samples;
        let chans = self.channels();
        let scale = 1.0 / (chans.len() as f64).sqrt();
        let mut sum = 0.0;
        for &c in chans {
            for k in 0..s.len() {
                let r = scale * s.sqrt_w[k] * self.metric.residual(0.0, s.value[c][k], s.cos_i[k]);
                sum += r * r;
            }
        }
        sum.sqrt()
    }

    /// The rows a parameter affects: its channel's data and penalty rows, or all.
    fn rows_of(&self, p: usize) -> Vec<std::ops::Range<usize>> {
        let n = self.samples.len();
        let nc = self.channels().len();
        let nd = if self.penalty > 0.0 { energy_directions().len() } else { 0 };
        match (self.mode, self.channel_of[p]) {
            (Mode::Joint, Some(c)) => vec![c * n..(c + 1) * n, nc * n + c * nd..nc * n + (c + 1) * nd],
            _ => vec![0..self.n_rows(), 0..0],
        }
    }
}

/// The largest albedo the penalty allows at first (below 1 to leave room for the error of the
/// estimate, about 1% for most lobes, and the noise of `brdfkit check`'s energy test); lowered
/// when a fit still fails that test.
pub const ENERGY_LIMIT: f64 = 0.98;

/// The directions of the energy constraint.
pub fn energy_directions() -> &'static [Vec3] {
    static DIRS: OnceLock<Vec<Vec3>> = OnceLock::new();
    DIRS.get_or_init(|| {
        let mut d = Vec::new();
        for t in ENERGY_THETA_O {
            for phi in [0.0f64, 90.0] {
                d.push(brdfkit::geometry::spherical_direction(t.to_radians(), phi.to_radians()));
            }
        }
        d
    })
}

/// Fixed stratified canonical samples: (component choice, 2D sample).
fn albedo_samples() -> &'static [(f64, Vec2)] {
    static S: OnceLock<Vec<(f64, Vec2)>> = OnceLock::new();
    S.get_or_init(|| {
        let side = (ALBEDO_SAMPLES as f64).sqrt() as usize;
        let mut s = brdfkit::sampling::Sampler::new(0xa1bed0, 3);
        (0..side * side)
            .map(|i| {
                let (a, b) = (i % side, i / side);
                let u = Vec2::new((a as f64 + s.next_1d()) / side as f64, (b as f64 + s.next_1d()) / side as f64);
                let uc =
                    ((i * 7919) % (side * side)) as f64 / (side * side) as f64 + s.next_1d() / (side * side) as f64;
                (uc.min(1.0 - 1e-12), u)
            })
            .collect()
    })
}

/// The albedo rho(wo) = ∫ f |cos theta_i| dwi (importance transport, what `brdfkit check`
/// bounds) at each direction of [`energy_directions`], per channel: each component of the
/// material by its own importance sampling with [`ALBEDO_SAMPLES`] fixed stratified samples, so
/// that the estimate is a smooth function of the parameters.
pub fn albedo(ev: &Evaluator) -> Vec<[f64; 3]> {
    let parts: Vec<(Rgb, &Bxdf)> =
        ev.parts().iter().map(|(w, b)| (Rgb(w.map(f64::from)), &b.components()[0].bxdf)).collect();
    albedo_of(&parts)
}

/// [`albedo`] of weighted BxDFs of parameters `P` (dual numbers for its derivatives).
pub fn albedo_of<P: Scalar>(parts: &[(Rgb<P>, &Bxdf<P>)]) -> Vec<[P; 3]> {
    let samples = albedo_samples();
    energy_directions()
        .par_iter()
        .map(|&wo| {
            let wo = V3::new(P::c(wo.x), P::c(wo.y), P::c(wo.z));
            let mut rho = [P::zero(); 3];
            for (w, bxdf) in parts {
                let mut sum = [P::zero(); 3];
                for &(uc, u) in samples {
                    let s = bxdf.sample::<P>(wo, P::c(uc), [P::c(u.x), P::c(u.y)], TransportMode::Importance);
                    if s.valid {
                        let wt = s.weight();
                        if wt.0.iter().all(|c| c.value().is_finite()) {
                            for c in 0..3 {
                                sum[c] += wt.0[c];
                            }
                        }
                    }
                }
                for c in 0..3 {
                    rho[c] += w[c] * sum[c] / P::c(samples.len() as f64);
                }
            }
            rho
        })
        .collect()
}

/// Where the Jacobian comes from.
pub trait JacobianMethod: Sync {
    /// The Jacobian of the residuals with respect to the internal coordinates `u`, rows by
    /// columns, or an error if the material does not build.
    fn jacobian(&self, p: &Problem, u: &[f64]) -> Result<DMatrix<f64>, FitError>;
    fn name(&self) -> &'static str;
}

/// Central differences in the internal coordinates, with step `step`.
pub struct CentralDifferences {
    pub step: f64,
}

impl Default for CentralDifferences {
    fn default() -> Self {
        CentralDifferences { step: 2e-3 }
    }
}

impl JacobianMethod for CentralDifferences {
    fn jacobian(&self, p: &Problem, u: &[f64]) -> Result<DMatrix<f64>, FitError> {
        let m = p.n_rows();
        let mut j = DMatrix::<f64>::zeros(m, p.n_params());
        for g in &p.groups {
            let mut up = u.to_vec();
            let mut dn = u.to_vec();
            for &i in g {
                up[i] += self.step;
                dn[i] -= self.step;
            }
            let rp = p.residuals(&p.x_of(&up))?;
            let rm = p.residuals(&p.x_of(&dn))?;
            for &i in g {
                let mut col = j.column_mut(i);
                for range in p.rows_of(i) {
                    for r in range {
                        col[r] = (rp[r] - rm[r]) / (2.0 * self.step);
                    }
                }
            }
        }
        Ok(j)
    }
    fn name(&self) -> &'static str {
        "central finite differences"
    }
}

/// The problem as the LM crate sees it.
struct Lm<'p, 'a> {
    problem: &'p Problem<'a>,
    method: &'p dyn JacobianMethod,
    u: DVector<f64>,
    failed: &'p std::sync::Mutex<Option<FitError>>,
    /// The lowest residual norm evaluated and where: what the minimisation returns, whatever
    /// point the solver stops at (a residual with kinks and Monte Carlo steps, the energy
    /// penalty's, can end it on a rejected trial).
    best: &'p std::sync::Mutex<(f64, Option<DVector<f64>>)>,
}

impl Lm<'_, '_> {
    fn fail(&self, e: FitError) {
        let mut f = self.failed.lock().unwrap_or_else(|p| p.into_inner());
        f.get_or_insert(e);
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Lm<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
    }
    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        match self.problem.residuals(&self.problem.x_of(self.u.as_slice())) {
            Ok(r) => {
                let cost = r.iter().map(|v| v * v).sum::<f64>();
                let mut b = self.best.lock().unwrap_or_else(|p| p.into_inner());
                if cost < b.0 {
                    *b = (cost, Some(self.u.clone()));
                }
                Some(DVector::from_vec(r))
            }
            Err(e) => {
                self.fail(e);
                None
            }
        }
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        match self.method.jacobian(self.problem, self.u.as_slice()) {
            Ok(j) => Some(j),
            Err(e) => {
                self.fail(e);
                None
            }
        }
    }
}

/// The outcome of one minimisation.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Parameters, in the problem's order.
    pub x: Vec<f64>,
    /// The residual norm ||r|| at `x` (the metric's error on the problem's samples, plus the
    /// penalty when on).
    pub cost: f64,
}

/// Minimise from `x0` with at most `patience` (n + 1) residual evaluations.
pub fn minimise(p: &Problem, method: &dyn JacobianMethod, x0: &[f64], patience: usize) -> Result<Solution, FitError> {
    let failed = std::sync::Mutex::new(None);
    let best = std::sync::Mutex::new((f64::INFINITY, None));
    let lm = Lm { problem: p, method, u: DVector::from_vec(p.u_of(x0)), failed: &failed, best: &best };
    let solver =
        LevenbergMarquardt::new().with_patience(patience.max(1)).with_ftol(1e-7).with_xtol(1e-7).with_gtol(1e-7);
    let (lm, _report) = solver.minimize(lm);
    let u = lm.u;
    if let Some(e) = failed.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    let x = p.x_of(u.as_slice());
    let r = p.residuals(&x)?;
    let cost = r.iter().map(|v| v * v).sum::<f64>();
    let best = best.lock().unwrap_or_else(|p| p.into_inner()).clone();
    match best {
        (c, Some(u)) if c < cost => Ok(Solution { x: p.x_of(u.as_slice()), cost: c.sqrt() }),
        _ => Ok(Solution { x, cost: cost.sqrt() }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bounds_map_is_inside_and_invertible() {
        for (lo, hi) in [(0.0, 1e6), (1e-4, 10.0), (-1e3, 1e3), (0.0, 90.0)] {
            for x in [lo + 1e-9 * (hi - lo), 0.3 * hi + 0.7 * lo, hi - 1e-6 * (hi - lo), 0.5] {
                if !(x > lo && x < hi) {
                    continue;
                }
                let u = to_u(x, lo, hi);
                assert!((to_x(u, lo, hi) - x).abs() <= 1e-9 * (hi - lo).max(x.abs()), "{lo} {hi} {x}");
            }
            for u in [-800.0, -40.0, -1.0, 0.0, 3.0, 40.0, 800.0] {
                let x = to_x(u, lo, hi);
                assert!(x >= lo && x <= hi && x.is_finite());
            }
        }
    }
}
