//! The fit: several starts, each minimised on a coarse subsample, the best refined on the fit
//! sample set, the result checked for energy conservation and its error measured on all the
//! valid samples.
//!
//! 1. Starts: a deterministic spread (the centre of every field's start range, then points of a
//!    Halton sequence over the fields' start ranges, see [`crate::template::start_range`]) and
//!    `random_starts` points drawn uniformly in the same ranges from `seed`.
//! 2. Each start is minimised on `coarse_samples` samples (a systematic subsample); the
//!    `refine` best are minimised again on `fit_samples` samples (all valid samples when 0), and
//!    the best of those is the fit.
//! 3. Channels: a template whose fitted fields are all colours is fitted channel by channel,
//!    the three fits in parallel; one with a fitted number shared by the channels (a roughness,
//!    an exponent, an index) is fitted jointly. Starts run in parallel, and every evaluation is
//!    parallel over the samples.
//! 4. Energy: a minimum whose albedo exceeds the limit at any direction of the energy test is
//!    minimised again with the penalty on, its weight raised tenfold until the albedo is within
//!    bounds. The fit is finally run through the finite and energy checks of `brdfkit check`
//!    (`brdfkit::validation`); a material that fails them is never returned.

use crate::FitError;
use crate::data::{Data, SampleSet, Skipped};
use crate::eval::Evaluator;
use crate::exact::DualNumbers;
use crate::metric::Metric;
use crate::solve::{self, JacobianMethod, Mode, Problem, Solution};
use crate::template::Template;
use brdfkit::material::MaterialDesc;
use brdfkit::validation::{self, CheckOptions, Status};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::sync::atomic::Ordering;
use std::time::Instant;

/// Settings of a fit.
#[derive(Clone, Debug)]
pub struct FitOptions {
    pub metric: Metric,
    /// Deterministic starts (at least 1: the centre).
    pub deterministic_starts: usize,
    /// Random starts, drawn from `seed`.
    pub random_starts: usize,
    pub seed: u64,
    /// Samples of the first minimisation of every start.
    pub coarse_samples: usize,
    /// Samples of the refinement (0: all valid samples).
    pub fit_samples: usize,
    /// How many of the best starts are refined.
    pub refine: usize,
    /// Residual evaluations allowed per minimisation besides those of the Jacobians, in units of
    /// (parameters + 1): about that many iterations per parameter.
    pub coarse_patience: usize,
    pub fine_patience: usize,
}

impl Default for FitOptions {
    fn default() -> FitOptions {
        FitOptions {
            metric: Metric::Ngan,
            deterministic_starts: 4,
            random_starts: 2,
            seed: 0,
            coarse_samples: 2048,
            fit_samples: 32768,
            refine: 1,
            coarse_patience: 6,
            fine_patience: 3,
        }
    }
}

/// A fit and what it took.
#[derive(Clone, Debug)]
pub struct FitResult {
    /// The template's name.
    pub template: String,
    /// The fitted material: a complete, valid description.
    pub material: Value,
    pub metric: Metric,
    /// The metric on every valid sample of the data.
    pub error: f64,
    pub error_per_channel: [f64; 3],
    /// The metric on every valid sample at the start the fit came from.
    pub start_error: f64,
    /// Residual evaluations (each over a sample set), finite differences included.
    pub evaluations: usize,
    pub seconds: f64,
    /// Valid samples of the data, and the subsample sizes used.
    pub samples: usize,
    pub coarse_samples: usize,
    pub fit_samples: usize,
    pub considered: usize,
    pub skipped: Skipped,
    /// Starts tried.
    pub starts: usize,
    /// The fitted fields: (path, value).
    pub params: Vec<(String, Value)>,
    /// Largest albedo at the directions of `brdfkit check`'s energy test (the largest channel),
    /// by the BSDF's own 4,096-sample estimate (`Bsdf::rho_hd`).
    pub max_albedo: f64,
    /// How the derivatives were computed.
    pub derivatives: &'static str,
}

impl FitResult {
    /// The fitted parameters as one line, e.g. `c0.reflectance=(0.1,0.2,0.3) c1.alpha=0.05`.
    pub fn params_line(&self) -> String {
        self.params.iter().map(|(p, v)| format!("{}={}", short_path(p), short_value(v))).collect::<Vec<_>>().join(" ")
    }

    /// The `--json` object.
    pub fn to_json(&self) -> Value {
        json!({
            "template": self.template,
            "material": self.material,
            "metric": self.metric.name(),
            "error": self.error,
            "error_per_channel": self.error_per_channel,
            "start_error": self.start_error,
            "evaluations": self.evaluations,
            "seconds": self.seconds,
            "samples": self.samples,
            "fit_samples": self.fit_samples,
            "coarse_samples": self.coarse_samples,
            "considered": self.considered,
            "skipped": {
                "total": self.skipped.total(),
                "missing": self.skipped.missing,
                "below_horizon": self.skipped.below_horizon,
                "invalid_value": self.skipped.invalid_value,
            },
            "starts": self.starts,
            "max_albedo": self.max_albedo,
            "derivatives": self.derivatives,
            "params": self.params.iter().map(|(p, v)| (p.clone(), v.clone())).collect::<serde_json::Map<_, _>>(),
        })
    }
}

/// `components[1].bsdf.distribution.alpha` -> `c1.alpha`.
pub fn short_path(p: &str) -> String {
    let mut s = p.to_string();
    while let Some(i) = s.find("components[") {
        let rest = &s[i + "components[".len()..];
        let Some(j) = rest.find(']') else { break };
        let idx = rest[..j].to_string();
        let after = rest[j + 1..].trim_start_matches(".bsdf").to_string();
        s = format!("{}c{idx}{after}", &s[..i]);
    }
    s.replace("distribution.", "").replace("fresnel.", "")
}

fn short_value(v: &Value) -> String {
    let f = |x: f64| {
        let s = format!("{x:.4}");
        if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e5) { format!("{x:.3e}") } else { s }
    };
    match v {
        Value::Array(a) => {
            format!("({})", a.iter().map(|x| f(x.as_f64().unwrap_or(f64::NAN))).collect::<Vec<_>>().join(","))
        }
        v => f(v.as_f64().unwrap_or(f64::NAN)),
    }
}

/// The n-th point of the Halton sequence in base `b`.
fn halton(mut i: usize, b: usize) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= b as f64;
        r += f * (i % b) as f64;
        i /= b;
    }
    r
}

const PRIMES: [usize; 24] =
    [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89];

/// Start points in the unit cube of the fields' start ranges.
pub fn start_design(n_fields: usize, deterministic: usize, random: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut out = vec![vec![0.5; n_fields]];
    for i in 1..deterministic.max(1) {
        out.push((0..n_fields).map(|d| halton(i, PRIMES[d % PRIMES.len()])).collect());
    }
    let mut s = brdfkit::sampling::Sampler::new(seed, 0xf17);
    for _ in 0..random {
        out.push((0..n_fields).map(|_| s.next_1d()).collect());
    }
    out
}

/// The metric's error of a full parameter vector on a sample set: (E, E per channel).
pub fn errors(
    template: &Template,
    samples: &SampleSet,
    metric: Metric,
    x: &[f64],
) -> Result<(f64, [f64; 3]), FitError> {
    let ev = Evaluator::new(&template.material(x), template.base_dir.as_deref())?;
    Ok(errors_of(&ev, samples, metric))
}

/// The metric's error of an evaluator on a sample set.
pub fn errors_of(ev: &Evaluator, s: &SampleSet, metric: Metric) -> (f64, [f64; 3]) {
    let f = ev.eval(s);
    let mut per = [0.0; 3];
    for c in 0..3 {
        per[c] = (0..s.len())
            .into_par_iter()
            .with_min_len(4096)
            .map(|k| {
                let r = s.sqrt_w[k] * metric.residual(f[c][k] as f64, s.value[c][k], s.cos_i[k]);
                r * r
            })
            .sum::<f64>();
    }
    let total = ((per[0] + per[1] + per[2]) / 3.0).sqrt();
    (total, per.map(f64::sqrt))
}

/// Largest albedo over the energy directions of the given channels.
fn max_albedo(p: &Problem, x: &[f64]) -> Result<f64, FitError> {
    let ev = Evaluator::new(&p.material(x), p.template.base_dir.as_deref())?;
    let chans: &[usize] = match p.mode {
        Mode::Joint => &[0, 1, 2],
        Mode::Channel(c) => &[[0], [1], [2]][c],
    };
    Ok(solve::albedo(&ev).iter().flat_map(|a| chans.iter().map(|&c| a[c])).fold(0.0, f64::max))
}

/// Estimated albedo above which a fit is run through the full energy test of `brdfkit check`.
pub const ENERGY_CHECK_FROM: f64 = 0.9;

/// Albedo accepted after the penalised minimisation, above the penalty's limit.
const ENERGY_SLACK: f64 = 0.005;

/// One minimisation with the energy constraint enforced; None if it cannot be met. With
/// `penalised` the penalty is on from `x0`, without a first unconstrained minimisation. The flag
/// says whether the penalty was needed.
fn minimise_feasible(
    p: &Problem,
    method: &dyn JacobianMethod,
    x0: &[f64],
    patience: usize,
    evaluations: &std::sync::atomic::AtomicUsize,
    penalised: bool,
) -> Result<(Option<Solution>, bool), FitError> {
    let accept = p.energy_limit + ENERGY_SLACK;
    let sol = if penalised {
        let r = p.residuals(x0)?;
        Solution { cost: r.iter().map(|v| v * v).sum::<f64>().sqrt(), x: x0.to_vec() }
    } else {
        solve::minimise(p, method, x0, patience)?
    };
    if !penalised && max_albedo(p, &sol.x)? <= accept {
        return Ok((Some(sol), false));
    }
    // A 1% excess costs what a model that is zero everywhere does (the scale of the data in the
    // metric), then ten, a hundred and a thousand times that.
    let mut mu = sol.cost.max(p.zero_cost()).max(1e-12) / 0.01;
    let mut x = sol.x;
    for _ in 0..4 {
        let mut q = Problem::new(p.template, p.samples, p.metric, p.mode);
        q.penalty = mu;
        q.energy_limit = p.energy_limit;
        let s = solve::minimise(&q, method, &x, patience)?;
        evaluations.fetch_add(q.evaluations.load(Ordering::Relaxed), Ordering::Relaxed);
        x = s.x;
        if std::env::var_os("BRDFKIT_FIT_DEBUG").is_some() {
            eprintln!("penalty {mu:e}: cost {} max albedo {}", s.cost, max_albedo(p, &x)?);
        }
        if max_albedo(p, &x)? <= accept {
            let r = p.residuals(&x)?;
            return Ok((Some(Solution { cost: r.iter().map(|v| v * v).sum::<f64>().sqrt(), x }), true));
        }
        mu *= 10.0;
    }
    Ok((None, true))
}

struct Solved {
    x: Vec<f64>,
    start: Vec<f64>,
}

/// Multi-start minimisation of one problem mode; parameters in the problem's order.
#[allow(clippy::too_many_arguments)]
fn solve_mode(
    template: &Template,
    coarse: &SampleSet,
    fine: &SampleSet,
    opts: &FitOptions,
    mode: Mode,
    starts: &[Vec<f64>],
    energy_limit: f64,
    evaluations: &std::sync::atomic::AtomicUsize,
) -> Result<Solved, FitError> {
    let method = DualNumbers;
    let pa = Problem::new(template, coarse, opts.metric, mode);
    let to_problem = |x: Vec<f64>| -> Vec<f64> {
        match mode {
            Mode::Joint => x,
            // One value per field: the channel's component.
            Mode::Channel(c) => {
                let mut out = Vec::new();
                let mut k = 0;
                for f in &template.fields {
                    out.push(x[k + if f.spec.rgb { c } else { 0 }]);
                    k += f.len();
                }
                out
            }
        }
    };
    let x0s: Vec<Vec<f64>> = starts.iter().map(|u| to_problem(template.start_point(u))).collect();
    // Coarse minimisations without the energy constraint (its albedo estimates cost more than
    // the data at this size); the constraint is enforced in the refinement.
    let coarse_runs: Vec<Result<(Solution, usize), FitError>> = x0s
        .par_iter()
        .enumerate()
        .map(|(i, x0)| Ok((solve::minimise(&pa, &method, x0, opts.coarse_patience)?, i)))
        .collect();
    let mut found = coarse_runs.into_iter().collect::<Result<Vec<_>, _>>()?;
    evaluations.fetch_add(pa.evaluations.load(Ordering::Relaxed), Ordering::Relaxed);
    found.sort_by(|a, b| a.0.cost.total_cmp(&b.0.cost));
    if std::env::var_os("BRDFKIT_FIT_DEBUG").is_some() {
        eprintln!(
            "coarse: {} evals, costs {:?}",
            pa.evaluations.load(Ordering::Relaxed),
            found.iter().map(|f| f.0.cost).collect::<Vec<_>>()
        );
    }
    // Refine the best `refine` coarse minima. Where the best refinement had to be made to
    // conserve energy, the next ones too, while it is worse than their coarse cost (their
    // energy may cost them less).
    let mut pb = Problem::new(template, fine, opts.metric, mode);
    pb.energy_limit = energy_limit;
    let mut best: Option<(Solution, usize, bool)> = None;
    for batch in found.chunks(opts.refine.max(1)) {
        if best.as_ref().is_some_and(|b| !b.2 || b.0.cost <= batch[0].0.cost) {
            break;
        }
        let runs: Vec<Result<Option<(Solution, usize, bool)>, FitError>> = batch
            .par_iter()
            .map(|(s, i)| {
                // A minimum that does not conserve energy may sit in an unphysical basin that the
                // penalty climbs out of badly: its start is minimised again with the penalty on
                // from the beginning, and the better of the two kept.
                let (f, penalised) = minimise_feasible(&pb, &method, &s.x, opts.fine_patience, evaluations, false)?;
                let f = if penalised {
                    let (g, _) = minimise_feasible(&pb, &method, &x0s[*i], opts.fine_patience, evaluations, true)?;
                    match (f, g) {
                        (Some(f), Some(g)) => Some(if g.cost < f.cost { g } else { f }),
                        (f, g) => f.or(g),
                    }
                } else {
                    f
                };
                Ok(f.map(|f| (f, *i, penalised)))
            })
            .collect();
        for r in runs {
            if let Some((s, i, penalised)) = r?
                && best.as_ref().is_none_or(|b| s.cost < b.0.cost)
            {
                best = Some((s, i, penalised));
            }
        }
    }
    evaluations.fetch_add(pb.evaluations.load(Ordering::Relaxed), Ordering::Relaxed);
    if std::env::var_os("BRDFKIT_FIT_DEBUG").is_some() {
        eprintln!("fine: {} evals, cost {:?}", pb.evaluations.load(Ordering::Relaxed), best.as_ref().map(|b| b.0.cost));
    }
    let Some((s, i, _)) = best else {
        return Err(FitError::new(
            "no start led to a material that conserves energy (albedo <= 1): narrow the template's bounds",
        ));
    };
    Ok(Solved { x: s.x, start: x0s[i].clone() })
}

/// The directions of `brdfkit check`'s energy test.
fn energy_check_directions() -> Vec<brdfkit::Vec3> {
    let opts = CheckOptions::default();
    let mut d = Vec::new();
    for t in &opts.energy_theta_o {
        for phi in [0.0f64, 45.0, 90.0] {
            d.push(brdfkit::geometry::spherical_direction(t.to_radians(), phi.to_radians()));
        }
    }
    d
}

/// Every channel: jointly, or channel by channel in parallel. Returns the full parameter
/// vector and the start it came from.
fn solve_all(
    template: &Template,
    coarse: &SampleSet,
    fine: &SampleSet,
    opts: &FitOptions,
    starts: &[Vec<f64>],
    energy_limit: f64,
    evaluations: &std::sync::atomic::AtomicUsize,
) -> Result<(Vec<f64>, Vec<f64>), FitError> {
    if template.has_shared() {
        let s = solve_mode(template, coarse, fine, opts, Mode::Joint, starts, energy_limit, evaluations)?;
        return Ok((s.x, s.start));
    }
    let per: Vec<Result<Solved, FitError>> = (0..3)
        .into_par_iter()
        .map(|c| solve_mode(template, coarse, fine, opts, Mode::Channel(c), starts, energy_limit, evaluations))
        .collect();
    let per: Vec<Solved> = per.into_iter().collect::<Result<_, _>>()?;
    let assemble = |get: &dyn Fn(&Solved) -> &Vec<f64>| {
        let mut x = Vec::new();
        for i in 0..template.fields.len() {
            for s in &per {
                x.push(get(s)[i]);
            }
        }
        x
    };
    Ok((assemble(&|s| &s.x), assemble(&|s| &s.start)))
}

/// Fit `template` to `data`.
pub fn fit(data: &Data, template: &Template, opts: &FitOptions) -> Result<FitResult, FitError> {
    let t0 = Instant::now();
    let debug = std::env::var_os("BRDFKIT_FIT_DEBUG").is_some();
    let coarse = data.samples.subsample(opts.coarse_samples);
    let fine = data.samples.subsample(opts.fit_samples);
    let starts = start_design(template.fields.len(), opts.deterministic_starts, opts.random_starts, opts.seed);
    let evaluations = std::sync::atomic::AtomicUsize::new(0);
    let mut energy_limit = solve::ENERGY_LIMIT;
    let mut attempt = 0;
    let (x, x_start, material, desc, max_albedo) = loop {
        let (x, x_start) = solve_all(template, &coarse, &fine, opts, &starts, energy_limit, &evaluations)?;
        if debug {
            eprintln!("solved at {:.2}s (energy limit {energy_limit})", t0.elapsed().as_secs_f64());
        }
        let material = template.material(&x);
        // The output must be valid and pass the parameter-dependent checks of `brdfkit check`.
        let desc =
            MaterialDesc::from_value(material.clone()).map_err(|e| FitError::new(format!("fitted material: {e}")))?;
        let bsdf = desc
            .build_with_base(template.base_dir.as_deref())
            .map_err(|e| FitError::new(format!("fitted material: {e}")))?;
        let copts = CheckOptions::default();
        let finite = validation::check_finite(&bsdf, &copts);
        if finite.status == Status::Fail {
            return Err(FitError::new(format!("the best fit fails the finite check ({})", finite.detail)));
        }
        // The energy test of `brdfkit check` (100,000 samples at each of 21 directions) where
        // the BSDF's own 4,096-sample estimate of the albedo at those directions comes within
        // 10% of the bound.
        let max_albedo = energy_check_directions()
            .iter()
            .map(|&wo| bsdf.rho_hd(wo, brdfkit::TransportMode::Importance).max_component())
            .fold(0.0, f64::max);
        if max_albedo <= ENERGY_CHECK_FROM {
            break (x, x_start, material, desc, max_albedo);
        }
        let energy = validation::check_energy(&bsdf, &copts);
        if energy.status != Status::Fail {
            break (x, x_start, material, desc, max_albedo);
        }
        // The fit's estimates (a few hundred samples a direction) missed an excess: fit again
        // with a lower limit.
        attempt += 1;
        if attempt > 3 {
            return Err(FitError::new(format!(
                "the best fit fails the energy check ({}): narrow the template's bounds",
                energy.detail
            )));
        }
        if debug {
            eprintln!("energy check failed ({}), refitting", energy.detail);
        }
        energy_limit *= 0.93;
    };
    if debug {
        eprintln!("checked at {:.2}s", t0.elapsed().as_secs_f64());
    }
    let (error, error_per_channel) = errors(template, &data.samples, opts.metric, &x)?;
    let (start_error, _) = errors(template, &data.samples, opts.metric, &x_start)?;
    let params = template.fields.iter().map(|f| (f.path.clone(), field_value(&material, &f.path))).collect();
    Ok(FitResult {
        template: template.name.clone(),
        material: desc.to_value(),
        metric: opts.metric,
        error,
        error_per_channel,
        start_error,
        evaluations: evaluations.load(Ordering::Relaxed),
        seconds: t0.elapsed().as_secs_f64(),
        samples: data.samples.len(),
        coarse_samples: coarse.len(),
        fit_samples: fine.len(),
        considered: data.considered,
        skipped: data.skipped,
        starts: starts.len(),
        params,
        max_albedo,
        derivatives: DualNumbers.name(),
    })
}

/// The value at a field path of a description.
pub fn field_value(v: &Value, path: &str) -> Value {
    let mut cur = v;
    for part in path.split('.') {
        let (key, idx) = match part.find('[') {
            Some(i) => (&part[..i], part[i + 1..part.len() - 1].parse::<usize>().ok()),
            None => (part, None),
        };
        cur = &cur[key];
        if let Some(i) = idx {
            cur = &cur[i];
        }
    }
    cur.clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_paths_are_short() {
        assert_eq!(short_path("components[1].bsdf.distribution.alpha"), "c1.alpha");
        assert_eq!(short_path("components[0].weight"), "c0.weight");
        assert_eq!(short_path("lobes[1].cx"), "lobes[1].cx");
        assert_eq!(short_path("components[1].bsdf.fresnel.eta"), "c1.eta");
    }

    #[test]
    fn the_design_starts_at_the_centre_and_stays_in_the_cube() {
        let d = start_design(4, 6, 3, 7);
        assert_eq!(d.len(), 9);
        assert_eq!(d[0], vec![0.5; 4]);
        assert!(d.iter().flatten().all(|u| (0.0..1.0).contains(u)));
        assert_eq!(start_design(4, 6, 3, 7), d, "deterministic for a seed");
        assert_ne!(start_design(4, 6, 3, 8)[8], d[8]);
    }
}
