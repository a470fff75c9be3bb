//! Nonlinear reduction: Brand's charting (M. Brand, "Charting a manifold", NIPS 2002), as
//! Matusik et al. 2003 use it, in the space of the model's first K linear coordinates.
//!
//! 1. Charts: one local Gaussian at every material y_k, its covariance the kernel-weighted scatter
//!    of the database around y_k (weights exp(-|y_i - y_k|^2 / (2 s_k^2)), s_k the distance to the
//!    `neighbours`-th nearest material), kept as a probabilistic PCA (Tipping & Bishop 1999): the d
//!    leading directions W_k with their variances and one residual variance for the rest.
//! 2. Posteriors p_k(y) of the charts (equal priors; the log-densities tempered by d / P, without
//!    which every material's posterior is one-hot on its own chart in P = 45 dimensions and the
//!    charts' maps are left unconstrained), local coordinates u_k(y) = W_k^T (y - y_k).
//! 3. Connection: affine maps G_k (D x (d+1)) into one global space, minimising the disagreement
//!    sum_i sum_{j,k} p_j(y_i) p_k(y_i) |G_j [u_j; 1] - G_k [u_k; 1]|^2 subject to the
//!    normalisation G Dblk G^T = I (Dblk the block-diagonal sum_i p_k(y_i) [u;1][u;1]^T), a
//!    generalised eigenproblem; the translation (eigenvalue 1 of the equivalent maximisation) is
//!    dropped. Here d = D.
//! 4. Forward map (the encoder) z(y) = sum_k p_k(y) G_k [u_k(y); 1].
//! 5. The decoder, our alternative to Brand's reverse map (the charts' inverse affine maps mixed
//!    by the posteriors of their images, which on the 100 merl-fits materials decoded held-out
//!    materials further from themselves than the mean is): a mixture of local linear
//!    regressions, y(z) = sum_k q_k(z) (y_k + B_k (z - z_k)), z_k the embedded material k, B_k the
//!    ridge regression of y_i - y_k on z_i - z_k weighted by a Gaussian kernel around z_k (width:
//!    the distance to the `neighbours`-th nearest embedded material), q_k those kernels normalised.
//!
//! Brand's prior coupling neighbouring covariances is not used; a small ridge keeps every solve
//! well posed.

use crate::linalg;
use crate::{Error, Result};
use faer::Mat;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Settings of the embedding.
#[derive(Clone, Debug, PartialEq)]
pub struct EmbedOptions {
    /// D, the embedding's dimension.
    pub dim: usize,
    /// The neighbour whose distance sets a chart's kernel width.
    pub neighbours: usize,
}

impl EmbedOptions {
    pub fn new(dim: usize) -> EmbedOptions {
        EmbedOptions { dim, neighbours: (2 * dim).max(8) }
    }
}

/// What the model file's metadata says of the embedding.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct EmbedMeta {
    pub method: String,
    pub dim: usize,
    pub charts: usize,
    /// The dimension of the linear coordinates it works in.
    pub input_dim: usize,
    pub neighbours: usize,
}

/// One chart: a PPCA Gaussian.
#[derive(Clone, Debug)]
struct Chart {
    centre: Vec<f64>,
    /// P x d.
    w: Mat<f64>,
    var: Vec<f64>,
    residual: f64,
    /// -0.5 (sum ln var + (P-d) ln residual): the log-density's constant, less the 2 pi term.
    log_norm: f64,
    /// G_k: D x (d+1).
    g: Mat<f64>,
    /// The decoder's local linear map B_k (P x D) and squared kernel width h_k^2 in the embedding.
    dec: Mat<f64>,
    h2: f64,
}

/// A learned embedding with its encoder and decoder.
#[derive(Clone, Debug)]
pub struct Embedding {
    pub dim: usize,
    pub input_dim: usize,
    pub neighbours: usize,
    charts: Vec<Chart>,
    /// The embedded training points, N x D.
    pub points: Mat<f64>,
}

fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

fn log_softmax_weights(logs: &[f64]) -> Vec<f64> {
    let mx = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let e: Vec<f64> = logs.iter().map(|l| (l - mx).exp()).collect();
    let s: f64 = e.iter().sum();
    e.into_iter().map(|v| v / s).collect()
}

impl Embedding {
    /// Learn a `opts.dim`-dimensional embedding of the rows of `y` (N x P).
    pub fn learn(y: &Mat<f64>, opts: &EmbedOptions) -> Result<Embedding> {
        let (n, p) = (y.nrows(), y.ncols());
        let d = opts.dim;
        if d == 0 || d > p || d + 1 >= n {
            return Err(Error::new(format!(
                "--embed {d}: the embedding needs 1 <= D <= the components kept ({p}) and D + 2 <= the materials ({n})"
            )));
        }
        let rows: Vec<Vec<f64>> = (0..n).map(|i| (0..p).map(|c| y[(i, c)]).collect()).collect();
        let total_var: f64 = {
            let mean: Vec<f64> = (0..p).map(|c| rows.iter().map(|r| r[c]).sum::<f64>() / n as f64).collect();
            rows.iter().map(|r| sq_dist(r, &mean)).sum::<f64>() / (n as f64 * p as f64)
        };
        let floor = (1e-4 * total_var).max(1e-300);
        let nb = opts.neighbours.clamp(1, n - 1);
        // 1. Charts.
        let mut charts: Vec<Chart> = (0..n)
            .into_par_iter()
            .map(|k| {
                let c = &rows[k];
                let mut ds: Vec<f64> = rows.iter().map(|r| sq_dist(r, c)).collect();
                let mut sorted = ds.clone();
                sorted.sort_by(f64::total_cmp);
                let s2 = sorted[nb].max(floor);
                for v in &mut ds {
                    *v = (-*v / (2.0 * s2)).exp();
                }
                let wsum: f64 = ds.iter().sum();
                // The weighted scatter as one product: D^T D with D's rows sqrt(w_i / W) (y_i - y_k).
                let dm = Mat::from_fn(n, p, |i, a| (ds[i] / wsum).sqrt() * (rows[i][a] - c[a]));
                let cov = linalg::mul(dm.transpose(), dm.as_ref());
                let (vals, vecs) = linalg::sym_eigen_desc(&cov).expect("finite covariance");
                let var: Vec<f64> = vals[..d].iter().map(|&v| v.max(floor)).collect();
                let rest = if p > d { vals[d..].iter().map(|v| v.max(0.0)).sum::<f64>() / (p - d) as f64 } else { 0.0 };
                let residual = rest.max(floor);
                let w = Mat::from_fn(p, d, |a, b| vecs[(a, b)]);
                let log_norm = -0.5 * (var.iter().map(|v| v.ln()).sum::<f64>() + (p - d) as f64 * residual.ln());
                Chart {
                    centre: c.clone(),
                    w,
                    var,
                    residual,
                    log_norm,
                    g: Mat::zeros(d, d + 1),
                    dec: Mat::zeros(p, d),
                    h2: 1.0,
                }
            })
            .collect();
        let kc = charts.len();
        let b = d + 1;
        // 2. Posteriors and local coordinates of the training points.
        let post: Vec<Vec<f64>> = rows.par_iter().map(|r| posteriors(&charts, r)).collect();
        let local: Vec<Vec<Vec<f64>>> =
            rows.par_iter().map(|r| charts.iter().map(|ch| local_coords(ch, r)).collect()).collect();
        // 3. The block-diagonal normaliser and its Cholesky factors.
        let mut blocks: Vec<Mat<f64>> = (0..kc)
            .into_par_iter()
            .map(|k| {
                let mut m = Mat::<f64>::zeros(b, b);
                for i in 0..n {
                    let pk = post[i][k];
                    if pk < 1e-300 {
                        continue;
                    }
                    let u = &local[i][k];
                    for a in 0..b {
                        let ua = if a < d { u[a] } else { 1.0 };
                        for c in 0..b {
                            let uc = if c < d { u[c] } else { 1.0 };
                            m[(a, c)] += pk * ua * uc;
                        }
                    }
                }
                m
            })
            .collect();
        let tr_mean: f64 = blocks.iter().map(|m| (0..b).map(|i| m[(i, i)]).sum::<f64>()).sum::<f64>() / (kc * b) as f64;
        let ridge = 1e-6 * tr_mean.max(1e-300);
        let mut chol = Vec::with_capacity(kc);
        for m in &mut blocks {
            for i in 0..b {
                m[(i, i)] += ridge;
            }
            chol.push(
                linalg::cholesky_lower(m).ok_or_else(|| Error::new("charting: a chart's normaliser is singular"))?,
            );
        }
        // A = L^-1 M (kc*b x n), column i = blocks of L_k^-1 p_k(y_i) [u; 1].
        let mut amat = Mat::<f64>::zeros(kc * b, n);
        for i in 0..n {
            for k in 0..kc {
                let pk = post[i][k];
                if pk < 1e-300 {
                    continue;
                }
                let u = &local[i][k];
                let col = Mat::from_fn(b, 1, |a, _| pk * if a < d { u[a] } else { 1.0 });
                let s = linalg::solve_lower(&chol[k], &col);
                for a in 0..b {
                    amat[(k * b + a, i)] = s[(a, 0)];
                }
            }
        }
        let ata = linalg::mul(amat.transpose(), amat.as_ref());
        let (sv2, vecs) = linalg::sym_eigen_desc(&ata).ok_or_else(|| Error::new("charting: non-finite alignment"))?;
        if sv2.len() < d + 1 || sv2[d] <= 1e-12 * sv2[0] {
            return Err(Error::new(format!("charting: the charts do not connect into {d} dimensions")));
        }
        // Generalised eigenvectors g_j = L^-T A v_j / s_j, j = 1..=d (j = 0 is the translation).
        let mut gmat = Mat::<f64>::zeros(d, kc * b);
        for j in 0..d {
            let s = sv2[j + 1].sqrt();
            let v = Mat::from_fn(n, 1, |i, _| vecs[(i, j + 1)]);
            let w = linalg::mul(amat.as_ref(), v.as_ref());
            for k in 0..kc {
                let wk = Mat::from_fn(b, 1, |a, _| w[(k * b + a, 0)] / s);
                let gk = linalg::solve_lower_transpose(&chol[k], &wk);
                for a in 0..b {
                    gmat[(j, k * b + a)] = gk[(a, 0)];
                }
            }
        }
        for (k, ch) in charts.iter_mut().enumerate() {
            ch.g = Mat::from_fn(d, b, |r, c| gmat[(r, k * b + c)]);
        }
        let mut e = Embedding { dim: d, input_dim: p, neighbours: nb, charts, points: Mat::zeros(n, d) };
        let pts: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let mut z = vec![0.0; d];
                for (k, ch) in e.charts.iter().enumerate() {
                    let pk = post[i][k];
                    if pk < 1e-300 {
                        continue;
                    }
                    let zk = chart_forward(ch, &local[i][k]);
                    for (a, v) in z.iter_mut().zip(zk) {
                        *a += pk * v;
                    }
                }
                z
            })
            .collect();
        e.points = Mat::from_fn(n, d, |i, c| pts[i][c]);
        e.prepare_decoder();
        Ok(e)
    }

    /// The decoder: for chart k, centred at material k (y_k, embedded at z_k), the ridge
    /// regression B_k of y_i - y_k on z_i - z_k over the materials, weighted by a Gaussian kernel
    /// in the embedding whose width h_k is the distance from z_k to its `neighbours`-th nearest
    /// embedded material.
    fn prepare_decoder(&mut self) {
        let (d, p) = (self.dim, self.input_dim);
        let n = self.points.nrows();
        if n != self.charts.len() || n == 0 {
            return;
        }
        let z: Vec<Vec<f64>> = (0..n).map(|i| (0..d).map(|c| self.points[(i, c)]).collect()).collect();
        let ys: Vec<Vec<f64>> = self.charts.iter().map(|c| c.centre.clone()).collect();
        let nb = self.neighbours.clamp(1, n - 1);
        let decs: Vec<(Mat<f64>, f64)> = (0..n)
            .into_par_iter()
            .map(|k| {
                let dist: Vec<f64> = z.iter().map(|zi| sq_dist(zi, &z[k])).collect();
                let mut sorted = dist.clone();
                sorted.sort_by(f64::total_cmp);
                let h2 = sorted[nb].max(1e-300);
                let w: Vec<f64> = dist.iter().map(|&d2| (-d2 / (2.0 * h2)).exp()).collect();
                let zm = Mat::from_fn(n, d, |i, c| w[i].sqrt() * (z[i][c] - z[k][c]));
                let ym = Mat::from_fn(n, p, |i, c| w[i].sqrt() * (ys[i][c] - ys[k][c]));
                let mut ztz = linalg::mul(zm.transpose(), zm.as_ref());
                let tr = (0..d).map(|i| ztz[(i, i)]).sum::<f64>() / d as f64;
                for i in 0..d {
                    ztz[(i, i)] += 1e-3 * tr.max(1e-300);
                }
                let zty = linalg::mul(zm.transpose(), ym.as_ref());
                // B^T = (Z^T W Z + rho)^-1 Z^T W Y.
                let bt = linalg::solve_spd(&ztz, &zty).unwrap_or_else(|| Mat::zeros(d, p));
                (bt.transpose().to_owned(), h2)
            })
            .collect();
        for (ch, (b, h2)) in self.charts.iter_mut().zip(decs) {
            ch.dec = b;
            ch.h2 = h2;
        }
    }

    /// The embedding of a point y of the linear coordinates (length `input_dim`).
    pub fn encode(&self, y: &[f64]) -> Vec<f64> {
        let post = posteriors(&self.charts, y);
        let mut z = vec![0.0; self.dim];
        for (ch, pk) in self.charts.iter().zip(post) {
            if pk < 1e-300 {
                continue;
            }
            let zk = chart_forward(ch, &local_coords(ch, y));
            for (a, v) in z.iter_mut().zip(zk) {
                *a += pk * v;
            }
        }
        z
    }

    /// The linear coordinates (length `input_dim`) of a point z of the embedding:
    /// y(z) = sum_k q_k(z) (y_k + B_k (z - z_k)), q_k the normalised kernels of the charts.
    pub fn decode(&self, z: &[f64]) -> Vec<f64> {
        let d = self.dim;
        let n = self.points.nrows();
        let zk = |k: usize| (0..d).map(move |c| self.points[(k, c)]);
        let logs: Vec<f64> = (0..n)
            .map(|k| {
                let d2: f64 = zk(k).zip(z).map(|(a, b)| (a - b) * (a - b)).sum();
                -d2 / (2.0 * self.charts[k].h2) - 0.5 * d as f64 * self.charts[k].h2.ln()
            })
            .collect();
        let w = log_softmax_weights(&logs);
        let mut y = vec![0.0; self.input_dim];
        for (k, wk) in w.into_iter().enumerate() {
            if wk < 1e-300 {
                continue;
            }
            let ch = &self.charts[k];
            let dz: Vec<f64> = zk(k).zip(z).map(|(a, b)| b - a).collect();
            for (a, yv) in y.iter_mut().enumerate() {
                let mut v = ch.centre[a];
                for (j, dj) in dz.iter().enumerate() {
                    v += ch.dec[(a, j)] * dj;
                }
                *yv += wk * v;
            }
        }
        y
    }

    pub fn meta(&self) -> EmbedMeta {
        EmbedMeta {
            method: "charting (Brand 2002)".into(),
            dim: self.dim,
            charts: self.charts.len(),
            input_dim: self.input_dim,
            neighbours: self.neighbours,
        }
    }

    /// The tensors of the model file: (name, shape, row-major values).
    pub fn tensors(&self) -> Vec<(String, Vec<usize>, Vec<f64>)> {
        let (kc, p, d) = (self.charts.len(), self.input_dim, self.dim);
        let mut centres = Vec::with_capacity(kc * p);
        let mut dirs = Vec::with_capacity(kc * p * d);
        let mut vars = Vec::with_capacity(kc * d);
        let mut resid = Vec::with_capacity(kc);
        let mut maps = Vec::with_capacity(kc * d * (d + 1));
        for ch in &self.charts {
            centres.extend_from_slice(&ch.centre);
            for a in 0..p {
                for j in 0..d {
                    dirs.push(ch.w[(a, j)]);
                }
            }
            vars.extend_from_slice(&ch.var);
            resid.push(ch.residual);
            for r in 0..d {
                for c in 0..=d {
                    maps.push(ch.g[(r, c)]);
                }
            }
        }
        let n = self.points.nrows();
        let pts: Vec<f64> =
            (0..n).flat_map(|i| (0..d).map(move |c| (i, c))).map(|(i, c)| self.points[(i, c)]).collect();
        vec![
            ("centres".into(), vec![kc, p], centres),
            ("directions".into(), vec![kc, p, d], dirs),
            ("variances".into(), vec![kc, d], vars),
            ("residuals".into(), vec![kc], resid),
            ("maps".into(), vec![kc, d, d + 1], maps),
            ("points".into(), vec![n, d], pts),
        ]
    }

    /// Rebuild from the model file's tensors.
    pub fn from_tensors(
        meta: &EmbedMeta,
        components: usize,
        get: &mut dyn FnMut(&str, &[usize]) -> Result<Vec<f64>>,
    ) -> Result<Embedding> {
        let (kc, p, d) = (meta.charts, meta.input_dim, meta.dim);
        if p != components || d == 0 || d > p || kc < 2 {
            return Err(Error::new(format!("embedding of {d} dimensions over {p} coordinates with {kc} charts")));
        }
        let centres = get("centres", &[kc, p])?;
        let dirs = get("directions", &[kc, p, d])?;
        let vars = get("variances", &[kc, d])?;
        let resid = get("residuals", &[kc])?;
        let maps = get("maps", &[kc, d, d + 1])?;
        let all = [&centres, &dirs, &vars, &resid, &maps];
        if all.iter().any(|v| v.iter().any(|x| !x.is_finite())) || vars.iter().chain(&resid).any(|&v| v <= 0.0) {
            return Err(Error::new("the embedding holds non-finite or non-positive variances".to_string()));
        }
        let charts = (0..kc)
            .map(|k| {
                let var = vars[k * d..(k + 1) * d].to_vec();
                let residual = resid[k];
                Chart {
                    centre: centres[k * p..(k + 1) * p].to_vec(),
                    w: Mat::from_fn(p, d, |a, j| dirs[(k * p + a) * d + j]),
                    log_norm: -0.5 * (var.iter().map(|v| v.ln()).sum::<f64>() + (p - d) as f64 * residual.ln()),
                    var,
                    residual,
                    g: Mat::from_fn(d, d + 1, |r, c| maps[(k * d + r) * (d + 1) + c]),
                    dec: Mat::zeros(p, d),
                    h2: 1.0,
                }
            })
            .collect();
        Ok(Embedding { dim: d, input_dim: p, neighbours: meta.neighbours, charts, points: Mat::zeros(0, d) })
    }

    /// Set the embedded training points (after loading).
    pub fn set_points(&mut self, n: usize, v: &[f64]) {
        self.points = Mat::from_fn(n, self.dim, |i, c| v[i * self.dim + c]);
        self.prepare_decoder();
    }
}

/// Local coordinates W^T (y - centre).
fn local_coords(ch: &Chart, y: &[f64]) -> Vec<f64> {
    let d = ch.var.len();
    (0..d).map(|j| (0..y.len()).map(|a| ch.w[(a, j)] * (y[a] - ch.centre[a])).sum()).collect()
}

/// G_k [u; 1].
fn chart_forward(ch: &Chart, u: &[f64]) -> Vec<f64> {
    let d = ch.g.nrows();
    (0..d).map(|r| (0..u.len()).map(|c| ch.g[(r, c)] * u[c]).sum::<f64>() + ch.g[(r, u.len())]).collect()
}

/// The charts' posteriors at y (equal priors, PPCA densities).
fn posteriors(charts: &[Chart], y: &[f64]) -> Vec<f64> {
    let logs: Vec<f64> = charts
        .iter()
        .map(|ch| {
            let u = local_coords(ch, y);
            let r2 = sq_dist(y, &ch.centre);
            let u2: f64 = u.iter().map(|v| v * v).sum();
            let q: f64 = u.iter().zip(&ch.var).map(|(v, l)| v * v / l).sum::<f64>() + (r2 - u2).max(0.0) / ch.residual;
            // Tempered by P / d: in P dimensions the full PPCA densities make every material's
            // posterior one-hot on its own chart, leaving the charts' maps unconstrained.
            (ch.log_norm - 0.5 * q) * (u.len() as f64 / y.len() as f64)
        })
        .collect();
    log_softmax_weights(&logs)
}

/// One row of the leave-one-out comparison.
#[derive(Clone, Debug, Serialize)]
pub struct LooRow {
    pub dim: usize,
    /// Mean over the held-out materials of the RMS error per mapped value.
    pub pca_rms: f64,
    pub embed_rms: f64,
    /// Mean of |error| / |y - training mean| (the fraction of the material's variation not
    /// reproduced).
    pub pca_relative: f64,
    pub embed_relative: f64,
    /// Held-out materials whose embedding failed to learn (none expected).
    pub failures: usize,
}

/// Check the dimensions `leave_one_out` and `random_validity` are asked to compare: each in
/// [1, max], max the components the model keeps and at most its number of materials less 3.
pub fn check_dims(model: &crate::Model, dims: &[usize]) -> Result<()> {
    let max = model.k.min(model.n().saturating_sub(3));
    match dims.iter().find(|&&d| d == 0 || d > max) {
        Some(d) => Err(Error::new(format!(
            "{d} must be in [1, {max}] for this model ({} materials, {} components)",
            model.n(),
            model.k
        ))),
        None => Ok(()),
    }
}

/// Leave-one-out reconstruction of every material of a database from the others: PCA with D
/// components against the embedding of dimension D learned in the training set's first `k` PCA
/// coordinates. `coords` is N x r (all components); `columns` the model's M, for the RMS.
pub fn leave_one_out(
    coords: &Mat<f64>,
    k: usize,
    dims: &[usize],
    columns: usize,
    progress: &crate::Progress,
) -> Vec<LooRow> {
    let (n, r) = (coords.nrows(), coords.ncols());
    (progress.start)("leave-one-out", (n * dims.len()) as u64);
    let per: Vec<Vec<(f64, f64, f64, f64, bool)>> = (0..n)
        .into_par_iter()
        .map(|h| {
            let train: Vec<usize> = (0..n).filter(|&i| i != h).collect();
            let nt = train.len();
            let mean: Vec<f64> =
                (0..r).map(|c| train.iter().map(|&i| coords[(i, c)]).sum::<f64>() / nt as f64).collect();
            let tc = Mat::from_fn(nt, r, |i, c| coords[(train[i], c)] - mean[c]);
            let g = linalg::mul(tc.as_ref(), tc.transpose());
            let (lam, v) = linalg::sym_eigen_desc(&g).expect("finite");
            let rank = (nt - 1).min(r);
            // Principal axes in coordinate space: E = Tc^T V S^-1 (r x rank).
            let s: Vec<f64> = lam[..rank].iter().map(|l| l.max(0.0).sqrt()).collect();
            let tv = linalg::mul(tc.transpose(), v.as_ref());
            let e = Mat::from_fn(r, rank, |a, j| if s[j] > 0.0 { tv[(a, j)] / s[j] } else { 0.0 });
            let yh: Vec<f64> = (0..r).map(|c| coords[(h, c)] - mean[c]).collect();
            let proj: Vec<f64> = (0..rank).map(|j| (0..r).map(|a| e[(a, j)] * yh[a]).sum()).collect();
            let norm = yh.iter().map(|v| v * v).sum::<f64>().sqrt();
            let kk = k.min(rank);
            let ytrain = Mat::from_fn(nt, kk, |i, j| v[(i, j)] * s[j]);
            dims.iter()
                .map(|&dd| {
                    let dd = dd.min(rank);
                    // PCA: the first dd projections kept.
                    let pca_err2: f64 = proj[dd..].iter().map(|v| v * v).sum::<f64>();
                    // Embedding.
                    let (emb_err2, fail) = match Embedding::learn(&ytrain, &EmbedOptions::new(dd)) {
                        Ok(emb) => {
                            let yk = &proj[..kk];
                            let rec = emb.decode(&emb.encode(yk));
                            let in_k: f64 = yk.iter().zip(&rec).map(|(a, b)| (a - b) * (a - b)).sum();
                            (in_k + proj[kk..].iter().map(|v| v * v).sum::<f64>(), false)
                        }
                        Err(_) => (f64::NAN, true),
                    };
                    (progress.inc)(1);
                    let m = columns as f64;
                    ((pca_err2 / m).sqrt(), (emb_err2 / m).sqrt(), pca_err2.sqrt() / norm, emb_err2.sqrt() / norm, fail)
                })
                .collect()
        })
        .collect();
    dims.iter()
        .enumerate()
        .map(|(di, &dim)| {
            let ok: Vec<&(f64, f64, f64, f64, bool)> = per.iter().map(|p| &p[di]).filter(|t| !t.4).collect();
            let all: Vec<&(f64, f64, f64, f64, bool)> = per.iter().map(|p| &p[di]).collect();
            let mean = |f: &dyn Fn(&(f64, f64, f64, f64, bool)) -> f64, set: &[&(f64, f64, f64, f64, bool)]| {
                set.iter().map(|t| f(t)).sum::<f64>() / set.len().max(1) as f64
            };
            LooRow {
                dim,
                pca_rms: mean(&|t| t.0, &all),
                embed_rms: mean(&|t| t.1, &ok),
                pca_relative: mean(&|t| t.2, &all),
                embed_relative: mean(&|t| t.3, &ok),
                failures: all.len() - ok.len(),
            }
        })
        .collect()
}

/// The fraction of random points of a space that decode to a physically valid BRDF.
#[derive(Clone, Debug, Serialize)]
pub struct ValidityRow {
    /// "pca" or "charting".
    pub space: String,
    pub dim: usize,
    pub count: usize,
    pub valid: usize,
    pub non_negative: usize,
    pub energy_ok: usize,
}

/// Standard normal numbers (Box-Muller) from a seeded PCG stream.
pub struct Gaussian(rand_pcg::Pcg64Mcg);

impl Gaussian {
    pub fn new(seed: u64) -> Gaussian {
        Gaussian(rand_pcg::Pcg64Mcg::new(0x0dd5_eed0_0000_0000_0000_0000_0000_0001u128 ^ ((seed as u128) << 64)))
    }
    pub fn next(&mut self) -> f64 {
        use rand_core::Rng;
        let u1 = ((self.0.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        let u2 = ((self.0.next_u64() >> 11) as f64) / (1u64 << 53) as f64;
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Random points of the PCA space of each dimension of `dims` (and of all K components), drawn
/// from the database's Gaussian (component i with variance s_i^2 / (N - 1)), and of the charting
/// embedding of each dimension (drawn from the Gaussian of the embedded materials: their mean and
/// per-axis variance), decoded and checked with [`crate::metrics::validity`].
pub fn random_validity(
    model: &crate::Model,
    dims: &[usize],
    count: usize,
    seed: u64,
    progress: &crate::Progress,
) -> Result<Vec<ValidityRow>> {
    use crate::metrics::{AlbedoQuadrature, validity};
    // The points are decoded by a matrix product over the basis, which checks nothing.
    model.check_basis()?;
    let quad = AlbedoQuadrature::of(model);
    let n = model.n() as f64;
    let sd: Vec<f64> = model.singular_values.iter().map(|s| s / (n - 1.0).sqrt()).collect();
    let mut spaces: Vec<(String, usize)> = dims.iter().map(|&d| ("pca".to_string(), d.min(model.k))).collect();
    if !dims.contains(&model.k) {
        spaces.push(("pca".into(), model.k));
    }
    spaces.extend(dims.iter().map(|&d| ("charting".to_string(), d)));
    (progress.start)("random points", (spaces.len() * count) as u64);
    let mut rows = Vec::new();
    for (si, (space, d)) in spaces.iter().enumerate() {
        let mut g = Gaussian::new(seed.wrapping_add(si as u64));
        let points: Vec<Vec<f64>> = if space == "pca" {
            (0..count).map(|_| (0..*d).map(|j| g.next() * sd[j]).collect()).collect()
        } else {
            let e = Embedding::learn(&model.coordinate_matrix(model.k), &EmbedOptions::new(*d))?;
            let np = e.points.nrows();
            let mean: Vec<f64> = (0..*d).map(|c| (0..np).map(|i| e.points[(i, c)]).sum::<f64>() / np as f64).collect();
            let sdz: Vec<f64> = (0..*d)
                .map(|c| ((0..np).map(|i| (e.points[(i, c)] - mean[c]).powi(2)).sum::<f64>() / (np - 1) as f64).sqrt())
                .collect();
            (0..count).map(|_| e.decode(&(0..*d).map(|c| mean[c] + g.next() * sdz[c]).collect::<Vec<_>>())).collect()
        };
        let (mut valid, mut nonneg, mut energy) = (0, 0, 0);
        for batch in points.chunks(BATCH) {
            for rho in decode_batch(model, batch) {
                let v = validity(&quad, &rho);
                valid += v.valid as usize;
                nonneg += v.non_negative as usize;
                energy += (v.max_albedo <= 1.0 + crate::metrics::ALBEDO_TOLERANCE) as usize;
                (progress.inc)(1);
            }
        }
        rows.push(ValidityRow { space: space.clone(), dim: *d, count, valid, non_negative: nonneg, energy_ok: energy });
    }
    Ok(rows)
}

/// Points decoded together by [`decode_batch`].
const BATCH: usize = 8;

/// The BRDF values (unclamped) of several coordinate vectors at once: one matrix product of the
/// basis (f32, faer) instead of one pass over it a point.
fn decode_batch(model: &crate::Model, points: &[Vec<f64>]) -> Vec<Vec<f32>> {
    let (m, k) = (model.columns(), model.k);
    let b = points.len();
    let basis = faer::MatRef::from_row_major_slice(model.basis(), m, k);
    let c = Mat::<f32>::from_fn(k, b, |j, p| points[p].get(j).copied().unwrap_or(0.0) as f32);
    let mut out = Mat::<f32>::zeros(m, b);
    faer::linalg::matmul::matmul(out.as_mut(), faer::Accum::Replace, basis, c.as_ref(), 1.0f32, faer::Par::rayon(0));
    (0..b)
        .map(|p| {
            let col = out.col_as_slice(p);
            let x: Vec<f32> = col.iter().zip(&model.mean).map(|(v, mu)| v + mu).collect();
            model.unmap(&x)
        })
        .collect()
}
