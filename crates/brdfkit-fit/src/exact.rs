//! Exact Jacobians by forward-mode automatic differentiation: the material is built with its
//! fitted fields as dual-number variables (`brdfkit::catalog::Seeds`, `brdfkit::lanes::Dual`)
//! and evaluated through the models' own code over `Dual`, so that every residual carries its
//! derivatives with respect to the parameters, exact to rounding. A `Dual` carries
//! [`DUAL_N`] derivatives, so a problem with more parameters takes one pass over the samples per
//! [`DUAL_N`] of them. The derivative of the bounds map x(u) and of the metric complete the chain
//! rule.
//!
//! The energy penalty rows differentiate the albedo estimate of [`crate::solve::albedo`] with its
//! canonical samples fixed: the sampled directions, the lobe probabilities and the densities
//! carry derivatives; which lobe a sample takes is decided on values, a step of the estimate
//! that its derivative does not see.

use crate::FitError;
use crate::solve::{JacobianMethod, Mode, Problem, albedo_of};
use brdfkit::bxdf::Model;
use brdfkit::catalog::Seeds;
use brdfkit::lanes::{DUAL_N, Dual, Real, Scalar, V3};
use brdfkit::material::{MaterialDesc, join};
use brdfkit::{Bxdf, Rgb, TransportMode};
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde_json::Value;
use std::path::Path;
use std::sync::atomic::Ordering;

/// Samples handed to one task.
const CHUNK: usize = 1024;

/// The material as weighted BxDFs of parameters `P` (a mix flattened, the weights of nested
/// mixes multiplied), each fitted field seeded as `seeds` says.
pub fn parts<P: Scalar>(v: &Value, base: Option<&Path>, seeds: &Seeds) -> Result<Vec<(Rgb<P>, Bxdf<P>)>, FitError> {
    let mut out = Vec::new();
    flatten(v, "", Rgb([P::one(); 3]), base, seeds, &mut out)?;
    Ok(out)
}

fn flatten<P: Scalar>(
    v: &Value,
    path: &str,
    w: Rgb<P>,
    base: Option<&Path>,
    seeds: &Seeds,
    out: &mut Vec<(Rgb<P>, Bxdf<P>)>,
) -> Result<(), FitError> {
    if v["type"] == "mix"
        && let Some(cs) = v["components"].as_array()
    {
        let cpath = join(path, "components");
        for (i, c) in cs.iter().enumerate() {
            let p = format!("{cpath}[{i}]");
            let cw = match &c["weight"] {
                Value::Array(a) if a.len() == 3 => Rgb([0, 1, 2].map(|k| a[k].as_f64().unwrap_or(0.0))),
                x => Rgb::splat(x.as_f64().unwrap_or(0.0)),
            };
            let cw = seeds.color::<P>(&join(&p, "weight"), cw);
            flatten(&c["bsdf"], &join(&p, "bsdf"), w.zip_p(cw, |a, b| a * b), base, seeds, out)?;
        }
        return Ok(());
    }
    let bxdf = MaterialDesc::from_value(v.clone())
        .and_then(|d| d.build_bxdf::<P>(path, base, seeds))
        .map_err(|e| FitError::new(e.to_string()))?;
    out.push((w, bxdf));
    Ok(())
}

/// f of the weighted parts at every sample of the problem, per channel.
fn eval_all(p: &Problem, parts: &[(Rgb<Dual>, Bxdf<Dual>)]) -> [Vec<Dual>; 3] {
    let s = p.samples;
    let n = s.len();
    let zero = Dual::constant(0.0);
    let mut out = [vec![zero; n], vec![zero; n], vec![zero; n]];
    let [r, g, b] = &mut out;
    r.par_chunks_mut(CHUNK).zip(g.par_chunks_mut(CHUNK)).zip(b.par_chunks_mut(CHUNK)).enumerate().for_each(
        |(t, ((r, g), b))| {
            for k in 0..r.len() {
                let i = t * CHUNK + k;
                let d = |c: &[Vec<f32>; 3]| {
                    V3::new(Dual::c(c[0][i] as f64), Dual::c(c[1][i] as f64), Dual::c(c[2][i] as f64))
                };
                let (wo, wi) = (d(&s.wo), d(&s.wi));
                let mut f = [zero; 3];
                for (w, m) in parts {
                    let v = m.eval::<Dual>(wo, wi, TransportMode::Radiance);
                    for c in 0..3 {
                        f[c] += w[c] * v.0[c];
                    }
                }
                (r[k], g[k], b[k]) = (f[0], f[1], f[2]);
            }
        },
    );
    out
}

/// The Jacobian by dual numbers through the models (see the module's documentation).
pub struct DualNumbers;

impl DualNumbers {
    /// The residuals at `u` with their derivatives with respect to the problem's parameters
    /// `vars` (at most [`DUAL_N`], in slot order), in the rows' order of `Problem::residuals`.
    fn residuals(p: &Problem, x: &[f64], vars: &[usize]) -> Result<Vec<Dual>, FitError> {
        let mut seeds = Seeds::default();
        let fields = p.variables();
        for (slot, &i) in vars.iter().enumerate() {
            let (path, channel) = &fields[i];
            seeds.seed(path.clone(), *channel, slot);
        }
        p.evaluations.fetch_add(1, Ordering::Relaxed);
        let parts = parts::<Dual>(&p.material(x), p.template.base_dir.as_deref(), &seeds)?;
        let f = eval_all(p, &parts);
        let s = p.samples;
        let n = s.len();
        let chans = p.channels();
        let scale = 1.0 / (chans.len() as f64).sqrt();
        let mut r = vec![Dual::constant(0.0); p.n_rows()];
        for (b, &c) in chans.iter().enumerate() {
            r[b * n..(b + 1) * n].par_iter_mut().enumerate().with_min_len(4096).for_each(|(k, out)| {
                let v = p.metric.residual_dual(f[c][k], s.value[c][k], s.cos_i[k]);
                let w = scale * s.sqrt_w[k];
                *out = if v.v.is_finite() { v * Dual::c(w) } else { Dual::constant(w * 1e3) };
            });
        }
        if p.penalty > 0.0 {
            let refs: Vec<(Rgb<Dual>, &Bxdf<Dual>)> = parts.iter().map(|(w, m)| (*w, m)).collect();
            let rho = albedo_of(&refs);
            let nd = rho.len();
            for (b, &c) in chans.iter().enumerate() {
                for (j, a) in rho.iter().enumerate() {
                    let excess = (a[c] - Dual::c(p.energy_limit)).max(Dual::constant(0.0));
                    r[chans.len() * n + b * nd + j] = excess * Dual::c(p.penalty);
                }
            }
        }
        Ok(r)
    }
}

impl JacobianMethod for DualNumbers {
    fn jacobian(&self, p: &Problem, u: &[f64]) -> Result<DMatrix<f64>, FitError> {
        let x = p.x_of(u);
        // dx/du of the logistic bounds map x = lo + (hi - lo) s(u): (x - lo)(hi - x) / (hi - lo).
        let dxdu: Vec<f64> = x.iter().zip(&p.bounds).map(|(&x, &(lo, hi))| (x - lo) * (hi - x) / (hi - lo)).collect();
        let all: Vec<usize> = (0..p.n_params()).collect();
        let mut j = DMatrix::<f64>::zeros(p.n_rows(), p.n_params());
        for vars in all.chunks(DUAL_N) {
            let r = Self::residuals(p, &x, vars)?;
            for (slot, &i) in vars.iter().enumerate() {
                let mut col = j.column_mut(i);
                for (row, v) in r.iter().enumerate() {
                    col[row] = v.d[slot] * dxdu[i];
                }
            }
        }
        Ok(j)
    }
    fn name(&self) -> &'static str {
        "dual numbers (forward-mode automatic differentiation through the models)"
    }
}

/// The (path, channel) of each parameter of a problem: a colour's channels in a joint fit, the
/// whole (grey) field in a fit of one channel.
pub(crate) fn variables(p: &Problem) -> Vec<(String, Option<usize>)> {
    let mut v = Vec::new();
    for f in &p.template.fields {
        match p.mode {
            Mode::Joint if f.spec.rgb => v.extend((0..3).map(|c| (f.path.clone(), Some(c)))),
            _ => v.push((f.path.clone(), None)),
        }
    }
    v
}
