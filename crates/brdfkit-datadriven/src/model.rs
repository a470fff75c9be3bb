//! The linear model: a database's mapped tables, mean-centred, reduced by the SVD.
//!
//! With X the N x M matrix of mapped, mean-centred tables (M = 3 x bins used, bin-major with the
//! channels fastest), the SVD X = V S U^T is found from the N x N Gram matrix G = X X^T = V S^2 V^T
//! (exact for a small N: one symmetric eigendecomposition, faer), and the basis is
//! U = X^T V S^-1 (M x K, the first K columns). The coordinates of table i on component k are
//! V[i, k] S[k]; a table x projects to c = U^T (x - mean) and reconstructs as mean + U c.
//!
//! # The model file
//! A safetensors file (readable with numpy through `safetensors.numpy.load_file`) whose
//! `__metadata__` holds one key, `brdfkit_datadriven`, a JSON object ([`Meta`]: the names, the
//! mapping, the number of components, the bins left out...), and the tensors:
//!
//! | tensor | dtype | shape | what |
//! | --- | --- | --- | --- |
//! | `mask` | U8 | [90, 90, 180] | 1 for a bin used (theta_h, theta_d, phi_d order, as MERL's blocks) |
//! | `mean` | F32 | [M] | the mean mapped table; M = 3 x the used bins, bin-major, red-green-blue fastest |
//! | `basis` | F32 | [M, K] | the K principal directions, one column a component |
//! | `median` | F32 | [M] | rho_med of the Nielsen mapping (only with `nielsen`) |
//! | `singular_values` | F64 | [N-1] | every singular value of the centred matrix (rank N-1 after centring) |
//! | `coordinates` | F64 | [N, N-1] | each material's coordinates on every component |
//! | `embed.*` | F64 | | the nonlinear embedding, when built (see `embed`) |

use crate::embed::{EmbedOptions, Embedding};
use crate::linalg;
use crate::mapping::Mapping;
use crate::source::Source;
use crate::{Error, Progress, Result};
use brdfkit::measured::merl::{BINS, MerlTable, PHI_D_RES, THETA_D_RES, THETA_H_RES};
use faer::Mat;
use rayon::prelude::*;
use safetensors::Dtype;
use safetensors::tensor::TensorView;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

/// The metadata key of the model file.
pub const META_KEY: &str = "brdfkit_datadriven";
/// The format name in the metadata.
pub const FORMAT: &str = "brdfkit-datadriven-model";
/// The format version.
pub const VERSION: u32 = 1;
/// Columns a chunk of the Gram and basis products covers.
const CHUNK: usize = 4096;

/// How `db build` runs.
#[derive(Clone, Debug)]
pub struct BuildOptions {
    pub mapping: Mapping,
    /// Components kept (at most N - 1).
    pub components: usize,
    /// Learn a nonlinear embedding too.
    pub embed: Option<EmbedOptions>,
}

impl Default for BuildOptions {
    fn default() -> BuildOptions {
        BuildOptions { mapping: Mapping::Nielsen, components: 45, embed: None }
    }
}

/// Bins left out of the model.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct LeftOut {
    /// Bins no table can hold (centre below the surface for tabulated materials).
    pub never_measured: usize,
    /// Bin indices (theta_h x 16200 + theta_d x 180 + phi_d) that some table could hold but at
    /// least one table marks invalid (negative marker, NaN).
    pub invalid: Vec<u32>,
    /// Per table with invalid bins: its name and how many.
    pub invalid_per_table: Vec<(String, usize)>,
}

/// The model file's JSON metadata.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Meta {
    pub format: String,
    pub version: u32,
    pub names: Vec<String>,
    pub mapping: String,
    pub epsilon: f64,
    pub cos_min: f64,
    pub components: usize,
    pub bins_used: usize,
    pub source: String,
    pub layout: String,
    pub left_out: LeftOut,
    #[serde(default)]
    pub embedding: Option<crate::embed::EmbedMeta>,
}

enum Store {
    Owned(Vec<f32>),
    Mapped { map: memmap2::Mmap, start: usize, len: usize },
}

/// A data-driven model (see the module docs).
pub struct Model {
    pub names: Vec<String>,
    pub mapping: Mapping,
    /// Used bin indices, ascending.
    pub bins: Vec<u32>,
    /// The Nielsen cosine weight of each used bin.
    pub cos: Vec<f32>,
    /// rho_med per column (Nielsen), empty for `log`.
    pub median: Vec<f32>,
    pub mean: Vec<f32>,
    basis: Store,
    /// Components in the basis.
    pub k: usize,
    /// All singular values (N - 1).
    pub singular_values: Vec<f64>,
    /// N x (N - 1) row-major.
    pub coordinates: Vec<f64>,
    pub source: String,
    pub left_out: LeftOut,
    pub embedding: Option<Embedding>,
    /// The file the model was read from (None: built in memory), named by the errors about its
    /// basis.
    origin: Option<String>,
}

/// What `build` did, besides the model.
#[derive(Clone, Debug)]
pub struct BuildReport {
    pub candidates: usize,
    pub used: usize,
    /// Components asked for and kept.
    pub components_asked: usize,
    pub components_kept: usize,
}

fn tv(dtype: Dtype, shape: Vec<usize>, data: &[u8]) -> Result<TensorView<'_>> {
    TensorView::new(dtype, shape, data).map_err(|e| Error::new(format!("internal: tensor: {e}")))
}

impl Model {
    /// Columns (3 x bins used).
    pub fn columns(&self) -> usize {
        self.mean.len()
    }

    /// Tables in the database.
    pub fn n(&self) -> usize {
        self.names.len()
    }

    /// The rank of the centred matrix: the number of singular values.
    pub fn rank(&self) -> usize {
        self.singular_values.len()
    }

    /// The basis, M x K row-major (`basis[m * k + j]`).
    pub fn basis(&self) -> &[f32] {
        match &self.basis {
            Store::Owned(v) => v,
            Store::Mapped { map, start, len } => bytemuck::cast_slice(&map[*start..*start + *len]),
        }
    }

    /// An error unless every value of the basis is finite. `project_mapped`, `reconstruct_mapped`
    /// and `decode` check the rows they read as they read them (a non-finite value of a row
    /// makes the sums it enters non-finite), so a corrupt model file is an error of the first
    /// command that reads its basis; other readers of `basis()` call this first.
    pub fn check_basis(&self) -> Result<()> {
        if all_finite(self.basis()) { Ok(()) } else { Err(self.basis_error()) }
    }

    fn basis_error(&self) -> Error {
        match &self.origin {
            Some(name) => {
                Error::new(format!("'{name}': not a valid brdfkit model file: non-finite values in the basis"))
            }
            None => Error::new("internal: non-finite values in the basis of a model built in memory"),
        }
    }

    /// The coordinates of table `i` on all `rank` components.
    pub fn coords_of(&self, i: usize) -> &[f64] {
        let r = self.rank();
        &self.coordinates[i * r..(i + 1) * r]
    }

    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Fraction of the variance explained by the first k components, for k = 1..=rank.
    pub fn cumulative_variance(&self) -> Vec<f64> {
        let total: f64 = self.singular_values.iter().map(|s| s * s).sum();
        let mut acc = 0.0;
        self.singular_values
            .iter()
            .map(|s| {
                acc += s * s;
                if total > 0.0 { acc / total } else { 1.0 }
            })
            .collect()
    }

    fn med(&self, m: usize) -> f64 {
        if self.median.is_empty() { 0.0 } else { self.median[m] as f64 }
    }

    /// The BRDF values of a table at the used bins (3 per bin); an error naming the table if a
    /// used bin is missing in it.
    pub fn values_of_table(&self, table: &MerlTable, name: &str) -> Result<Vec<f32>> {
        let row = crate::source::table_row(table, &self.bins);
        let missing = row.chunks(3).filter(|v| v.iter().any(|x| !x.is_finite())).count();
        if missing > 0 {
            return Err(Error::new(format!(
                "'{name}': {missing} of the {} bins the model uses are missing in this table",
                self.bins.len()
            )));
        }
        Ok(row)
    }

    /// Map BRDF values (3 per used bin) to the model's space.
    pub fn map(&self, rho: &[f32]) -> Vec<f32> {
        let mut x = vec![0f32; rho.len()];
        x.par_chunks_mut(3 * 1024).enumerate().for_each(|(ci, out)| {
            for (o, v) in out.iter_mut().enumerate() {
                let m = ci * 3 * 1024 + o;
                *v = self.mapping.forward_f32(rho[m] as f64, self.cos[m / 3] as f64, self.med(m));
            }
        });
        x
    }

    /// BRDF values (unclamped) of mapped values.
    pub fn unmap(&self, x: &[f32]) -> Vec<f32> {
        let mut rho = x.to_vec();
        self.unmap_in_place(&mut rho, false);
        rho
    }

    /// Mapped values replaced by their BRDF values in one parallel pass, negative ones by 0 with
    /// `clamp`.
    fn unmap_in_place(&self, x: &mut [f32], clamp: bool) {
        x.par_chunks_mut(3 * 1024).enumerate().for_each(|(ci, out)| {
            for (o, v) in out.iter_mut().enumerate() {
                let m = ci * 3 * 1024 + o;
                let rho = self.mapping.inverse(*v as f64, self.cos[m / 3] as f64, self.med(m)) as f32;
                *v = if clamp { rho.max(0.0) } else { rho };
            }
        });
    }

    /// The coordinates of mapped values on the first `k` components: U^T (x - mean); an error
    /// when the basis read holds a non-finite value.
    pub fn project_mapped(&self, x: &[f32], k: usize) -> Result<Vec<f64>> {
        let kk = self.k;
        let k = k.min(kk);
        let basis = self.basis();
        let chunk = 8192;
        let n = self.mean.len();
        let c = (0..n.div_ceil(chunk))
            .into_par_iter()
            .fold(
                || vec![0f64; k],
                |mut acc, ci| {
                    let a = ci * chunk;
                    let b = (a + chunk).min(n);
                    for m in a..b {
                        let d = x[m] as f64 - self.mean[m] as f64;
                        let row = &basis[m * kk..m * kk + k];
                        for (p, u) in acc.iter_mut().zip(row) {
                            *p += d * *u as f64;
                        }
                    }
                    acc
                },
            )
            .reduce(|| vec![0f64; k], |a, b| a.iter().zip(&b).map(|(x, y)| x + y).collect());
        if c.iter().all(|v| v.is_finite()) {
            Ok(c)
        } else if x.iter().any(|v| !v.is_finite()) {
            Err(Error::new("internal: non-finite mapped values projected"))
        } else {
            Err(self.basis_error())
        }
    }

    /// The mapped table of coordinates `c` (its length at most K): mean + U c; an error when
    /// the basis read holds a non-finite value.
    pub fn reconstruct_mapped(&self, c: &[f64]) -> Result<Vec<f32>> {
        if c.iter().any(|v| !v.is_finite()) {
            return Err(Error::new("internal: non-finite coordinates reconstructed"));
        }
        let kk = self.k;
        let k = c.len().min(kk);
        let cf = &c[..k];
        let basis = self.basis();
        let mut x = vec![0f32; self.mean.len()];
        let finite = x
            .par_chunks_mut(4096)
            .enumerate()
            .map(|(ci, out)| {
                let mut finite = true;
                for (o, v) in out.iter_mut().enumerate() {
                    let m = ci * 4096 + o;
                    let row = &basis[m * kk..m * kk + k];
                    // Four partial sums: with one, the loop waits on each addition's latency.
                    let mut s = [0f64; 4];
                    for (u, c) in row.chunks_exact(4).zip(cf.chunks_exact(4)) {
                        for j in 0..4 {
                            s[j] += u[j] as f64 * c[j];
                        }
                    }
                    let tail = k - k % 4;
                    let rest: f64 = row[tail..].iter().zip(&cf[tail..]).map(|(u, c)| *u as f64 * c).sum();
                    let sum = self.mean[m] as f64 + ((s[0] + s[1]) + (s[2] + s[3]) + rest);
                    finite &= sum.is_finite();
                    *v = sum as f32;
                }
                finite
            })
            .reduce(|| true, |a, b| a && b);
        if finite { Ok(x) } else { Err(self.basis_error()) }
    }

    /// A MERL table of BRDF values at the used bins (negative values clamped to 0; bins the
    /// model does not use are marked missing).
    pub fn to_table(&self, rho: &[f32]) -> MerlTable {
        let mut index = vec![u32::MAX; BINS];
        for (j, &b) in self.bins.iter().enumerate() {
            index[b as usize] = j as u32;
        }
        MerlTable::from_fn(|bin| {
            let j = index[bin.index()];
            if j == u32::MAX {
                return None;
            }
            let j = j as usize;
            Some(brdfkit::Rgb::new(
                (rho[3 * j] as f64).max(0.0),
                (rho[3 * j + 1] as f64).max(0.0),
                (rho[3 * j + 2] as f64).max(0.0),
            ))
        })
    }

    /// The BRDF values (3 per used bin, clamped to 0) of coordinates `c`.
    pub fn decode(&self, c: &[f64]) -> Result<Vec<f32>> {
        let mut rho = self.reconstruct_mapped(c)?;
        self.unmap_in_place(&mut rho, true);
        Ok(rho)
    }

    // -----------------------------------------------------------------------------------------
    // Building

    /// Build the model of a database.
    pub fn build(src: &Source, opts: &BuildOptions, progress: &Progress) -> Result<(Model, BuildReport)> {
        let n = src.len();
        let candidates = src.candidates();
        let nc = candidates.len();
        // 1. The tables, one row each over the candidate bins.
        (progress.start)("tabulate", n as u64);
        let mut rows: Vec<Vec<f32>> = if src.from_files() {
            (0..n)
                .into_par_iter()
                .with_max_len(1)
                .map(|i| {
                    let r = src.row(i);
                    (progress.inc)(1);
                    r
                })
                .collect::<Result<_>>()?
        } else {
            let mut v = Vec::with_capacity(n);
            for i in 0..n {
                v.push(src.row(i)?);
                (progress.inc)(1);
            }
            v
        };
        // 2. The bins valid in every table.
        (progress.start)("mask", 1);
        let valid: Vec<bool> = (0..nc)
            .into_par_iter()
            .map(|j| rows.iter().all(|r| r[3 * j..3 * j + 3].iter().all(|v| v.is_finite())))
            .collect();
        let mut invalid_per_table = Vec::new();
        for (i, r) in rows.iter().enumerate() {
            let bad = r.chunks(3).filter(|v| v.iter().any(|x| !x.is_finite())).count();
            if bad > 0 && bad < nc {
                invalid_per_table.push((src.names[i].clone(), bad));
            }
        }
        // A bin that every table marks missing is a bin that is never measured (MERL's bins
        // below the horizon); one that only some do is invalid data.
        let never: Vec<bool> = (0..nc)
            .into_par_iter()
            .map(|j| rows.iter().all(|r| r[3 * j..3 * j + 3].iter().any(|v| !v.is_finite())))
            .collect();
        let used_idx: Vec<usize> = (0..nc).filter(|&j| valid[j]).collect();
        if used_idx.is_empty() {
            return Err(Error::new(format!("no bin is valid in every table of '{}'", src.description)));
        }
        let left_out = LeftOut {
            never_measured: (BINS - nc) + never.iter().filter(|&&b| b).count(),
            invalid: (0..nc).filter(|&j| !valid[j] && !never[j]).map(|j| candidates[j]).collect(),
            invalid_per_table,
        };
        let bins: Vec<u32> = used_idx.iter().map(|&j| candidates[j]).collect();
        let nu = bins.len();
        let m_cols = 3 * nu;
        if nu < nc {
            rows.par_iter_mut().for_each(|r| {
                for (w, &j) in used_idx.iter().enumerate() {
                    r.copy_within(3 * j..3 * j + 3, 3 * w);
                }
                r.truncate(m_cols);
                r.shrink_to_fit();
            });
        }
        drop(used_idx);
        let cos: Vec<f32> = crate::mapping::cos_weights(&bins);
        // 3. Medians (Nielsen), the mapping, the mean; centre.
        (progress.start)("map", 3);
        let median: Vec<f32> = if opts.mapping == Mapping::Nielsen {
            column_chunks(m_cols)
                .into_par_iter()
                .flat_map_iter(|(a, b)| {
                    let mut buf = vec![0f32; n];
                    let mut out = Vec::with_capacity(b - a);
                    for m in a..b {
                        for (i, r) in rows.iter().enumerate() {
                            buf[i] = r[m];
                        }
                        out.push(crate::mapping::median(&mut buf));
                    }
                    out
                })
                .collect()
        } else {
            Vec::new()
        };
        (progress.inc)(1);
        let mapping = opts.mapping;
        rows.par_iter_mut().for_each(|r| {
            for (m, v) in r.iter_mut().enumerate() {
                let med = if median.is_empty() { 0.0 } else { median[m] as f64 };
                *v = mapping.forward(*v as f64, cos[m / 3] as f64, med) as f32;
            }
        });
        (progress.inc)(1);
        let mean64: Vec<f64> = column_chunks(m_cols)
            .into_par_iter()
            .flat_map_iter(|(a, b)| {
                (a..b).map(|m| rows.iter().map(|r| r[m] as f64).sum::<f64>() / n as f64).collect::<Vec<_>>()
            })
            .collect();
        rows.par_iter_mut().for_each(|r| {
            for (v, mu) in r.iter_mut().zip(&mean64) {
                *v = (*v as f64 - mu) as f32;
            }
        });
        let mean: Vec<f32> = mean64.iter().map(|&v| v as f32).collect();
        drop(mean64);
        (progress.inc)(1);
        // 4. The Gram matrix and its eigendecomposition.
        let chunks = column_chunks(m_cols);
        (progress.start)("gram", chunks.len() as u64);
        let gram = chunks
            .par_iter()
            .fold(
                || Mat::<f64>::zeros(n, n),
                |mut g, &(a, b)| {
                    let blk = Mat::from_fn(n, b - a, |i, m| rows[i][a + m] as f64);
                    faer::linalg::matmul::matmul(
                        g.as_mut(),
                        faer::Accum::Add,
                        blk.as_ref(),
                        blk.transpose(),
                        1.0,
                        faer::Par::Seq,
                    );
                    (progress.inc)(1);
                    g
                },
            )
            .reduce(|| Mat::<f64>::zeros(n, n), |a, b| a + b);
        let (lambda, v) = linalg::sym_eigen_desc(&gram)
            .ok_or_else(|| Error::new("the Gram matrix has non-finite entries (a table with huge values?)"))?;
        let rank = n - 1;
        let singular_values: Vec<f64> = lambda[..rank].iter().map(|&l| l.max(0.0).sqrt()).collect();
        let tol = singular_values[0] * 1e-9;
        let nonzero = singular_values.iter().filter(|&&s| s > tol).count();
        let k = opts.components.min(nonzero).max(1).min(rank);
        if singular_values[0] <= 0.0 {
            return Err(Error::new("every table of the database is the same: there is nothing to reduce"));
        }
        let mut coordinates = vec![0f64; n * rank];
        for i in 0..n {
            for c in 0..rank {
                coordinates[i * rank + c] = v[(i, c)] * singular_values[c];
            }
        }
        // 5. The basis U = X^T V S^-1.
        (progress.start)("basis", chunks.len() as u64);
        let w = Mat::from_fn(n, k, |i, c| v[(i, c)] / singular_values[c]);
        let mut basis = vec![0f32; m_cols * k];
        basis.par_chunks_mut(CHUNK * k).enumerate().for_each(|(ci, out)| {
            let a = ci * CHUNK;
            let b = (a + CHUNK).min(m_cols);
            let blk = Mat::from_fn(n, b - a, |i, m| rows[i][a + m] as f64);
            let u = linalg::mul(blk.transpose(), w.as_ref());
            for m in 0..b - a {
                for c in 0..k {
                    out[m * k + c] = u[(m, c)] as f32;
                }
            }
            (progress.inc)(1);
        });
        drop(rows);
        let mut model = Model {
            names: src.names.clone(),
            mapping: opts.mapping,
            bins,
            cos,
            median,
            mean,
            basis: Store::Owned(basis),
            k,
            singular_values,
            coordinates,
            source: src.description.clone(),
            left_out,
            embedding: None,
            origin: None,
        };
        if let Some(e) = &opts.embed {
            (progress.start)("embed", 1);
            model.embedding = Some(Embedding::learn(&model.coordinate_matrix(k), e)?);
            (progress.inc)(1);
        }
        Ok((model, BuildReport { candidates: nc, used: nu, components_asked: opts.components, components_kept: k }))
    }

    /// The N x k matrix of the materials' first k coordinates.
    pub fn coordinate_matrix(&self, k: usize) -> Mat<f64> {
        let r = self.rank();
        Mat::from_fn(self.n(), k.min(r), |i, c| self.coordinates[i * r + c])
    }

    // -----------------------------------------------------------------------------------------
    // The file

    pub fn meta(&self) -> Meta {
        Meta {
            format: FORMAT.into(),
            version: VERSION,
            names: self.names.clone(),
            mapping: self.mapping.name().into(),
            epsilon: crate::mapping::EPSILON,
            cos_min: crate::mapping::COS_MIN,
            components: self.k,
            bins_used: self.bins.len(),
            source: self.source.clone(),
            layout: "mean, median: [M]; basis: [M, K]; M = 3 x bins used, the used bins in ascending index \
                     (mask == 1, flattened theta_h, theta_d, phi_d), red, green, blue fastest"
                .into(),
            left_out: self.left_out.clone(),
            embedding: self.embedding.as_ref().map(|e| e.meta()),
        }
    }

    /// Write the model file (through a temporary file renamed into place).
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut mask = vec![0u8; BINS];
        for &b in &self.bins {
            mask[b as usize] = 1;
        }
        let m = self.columns();
        let n = self.n();
        let r = self.rank();
        let mut tensors: Vec<(String, TensorView<'_>)> = Vec::new();
        tensors.push(("mask".into(), tv(Dtype::U8, vec![THETA_H_RES, THETA_D_RES, PHI_D_RES], &mask)?));
        tensors.push(("mean".into(), tv(Dtype::F32, vec![m], bytemuck::cast_slice(&self.mean))?));
        tensors.push(("basis".into(), tv(Dtype::F32, vec![m, self.k], bytemuck::cast_slice(self.basis()))?));
        if !self.median.is_empty() {
            tensors.push(("median".into(), tv(Dtype::F32, vec![m], bytemuck::cast_slice(&self.median))?));
        }
        tensors.push(("singular_values".into(), tv(Dtype::F64, vec![r], bytemuck::cast_slice(&self.singular_values))?));
        tensors.push(("coordinates".into(), tv(Dtype::F64, vec![n, r], bytemuck::cast_slice(&self.coordinates))?));
        let embed_tensors = self.embedding.as_ref().map(|e| e.tensors()).unwrap_or_default();
        for (name, shape, data) in &embed_tensors {
            tensors.push((format!("embed.{name}"), tv(Dtype::F64, shape.clone(), bytemuck::cast_slice(data))?));
        }
        let meta = serde_json::to_string(&self.meta()).map_err(|e| Error::new(format!("internal: {e}")))?;
        let info = HashMap::from([(META_KEY.to_string(), meta)]);
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !dir.is_dir() {
            return Err(Error::new(format!(
                "cannot write '{}': the folder '{}' does not exist",
                path.display(),
                dir.display()
            )));
        }
        // Through a registered temporary (brdfkit::fileio): a failure or a signal leaves nothing.
        let tmp = brdfkit::fileio::Temporary::beside(path, "tmp");
        safetensors::serialize_to_file(tensors, Some(info), tmp.path())
            .map_err(|e| Error::new(format!("cannot write '{}': {e}", path.display())))?;
        if let Ok(f) = std::fs::File::open(tmp.path()) {
            brdfkit::fileio::keep_permissions(path, &f);
        }
        tmp.persist(path)
            .map_err(|e| Error::new(format!("cannot write '{}': {}", path.display(), brdfkit::fileio::reason(&e))))
    }

    /// Read a model file (the basis stays memory-mapped).
    pub fn load(path: &Path) -> Result<Model> {
        let name = path.display().to_string();
        let bad = |what: String| Error::new(format!("'{name}': not a valid brdfkit model file: {what}"));
        let file = std::fs::File::open(path)
            .map_err(|e| Error::new(format!("cannot read '{name}': {}", brdfkit::material::io_reason(&e))))?;
        if file.metadata().map(|m| m.is_dir()).unwrap_or(false) {
            return Err(Error::new(format!("'{name}' is a folder, not a model file")));
        }
        // SAFETY: the file is only read; a concurrent writer could change what we read, which
        // the checks (shapes, finite values) turn into an error rather than UB on values.
        // Not populated: the first pass over the basis faults its pages in on every core (with
        // the old separate check of a 620 MB basis, 51 ms for faults and check against 74 to
        // 104 ms populated, where one thread in the kernel maps every page first).
        let map = unsafe { memmap2::Mmap::map(&file) }
            .map_err(|e| Error::new(format!("cannot read '{name}': {}", brdfkit::material::io_reason(&e))))?;
        let (hn, metadata) = safetensors::SafeTensors::read_metadata(&map).map_err(|e| bad(format!("{e:?}")))?;
        let data_start = 8 + hn;
        let meta_json = metadata
            .metadata()
            .as_ref()
            .and_then(|m| m.get(META_KEY))
            .ok_or_else(|| bad(format!("no '{META_KEY}' metadata")))?;
        let meta: Meta = serde_json::from_str(meta_json).map_err(|e| bad(format!("metadata: {e}")))?;
        if meta.format != FORMAT || meta.version != VERSION {
            return Err(bad(format!(
                "format '{}' version {} (this brdfkit reads {FORMAT} {VERSION})",
                meta.format, meta.version
            )));
        }
        let mapping =
            Mapping::from_name(&meta.mapping).ok_or_else(|| bad(format!("unknown mapping '{}'", meta.mapping)))?;
        let n = meta.names.len();
        if n < 2 {
            return Err(bad(format!("{n} materials")));
        }
        let r = n - 1;
        let k = meta.components;
        let tensor = |tname: &str, dtype: Dtype, shape: &[usize]| -> Result<(usize, usize)> {
            let info = metadata.info(tname).ok_or_else(|| bad(format!("no tensor '{tname}'")))?;
            if info.dtype != dtype || info.shape != shape {
                return Err(bad(format!(
                    "tensor '{tname}' is {:?} {:?}, expected {dtype:?} {shape:?}",
                    info.dtype, info.shape
                )));
            }
            let (a, b) = info.data_offsets;
            Ok((data_start + a, b - a))
        };
        let (ms, ml) = tensor("mask", Dtype::U8, &[THETA_H_RES, THETA_D_RES, PHI_D_RES])?;
        let mask = &map[ms..ms + ml];
        if mask.iter().any(|&v| v > 1) {
            return Err(bad("tensor 'mask' holds values other than 0 and 1".into()));
        }
        let bins: Vec<u32> = (0..BINS as u32).filter(|&b| mask[b as usize] == 1).collect();
        if bins.len() != meta.bins_used || bins.is_empty() {
            return Err(bad(format!("the mask has {} bins, the metadata {}", bins.len(), meta.bins_used)));
        }
        let m = 3 * bins.len();
        if k == 0 || k > r {
            return Err(bad(format!("{k} components for {n} materials")));
        }
        // In parallel: the mean and the medians are 14 MB each for the 100 materials, and their
        // pages are faulted in here.
        let f32s = |(a, l): (usize, usize)| -> Vec<f32> {
            map[a..a + l].par_chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().expect("4"))).collect()
        };
        let f64s = |(a, l): (usize, usize)| -> Vec<f64> {
            map[a..a + l].chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8"))).collect()
        };
        let mean = f32s(tensor("mean", Dtype::F32, &[m])?);
        let median = if mapping == Mapping::Nielsen { f32s(tensor("median", Dtype::F32, &[m])?) } else { Vec::new() };
        let singular_values = f64s(tensor("singular_values", Dtype::F64, &[r])?);
        let coordinates = f64s(tensor("coordinates", Dtype::F64, &[n, r])?);
        let (bs, bl) = tensor("basis", Dtype::F32, &[m, k])?;
        if !all_finite(&mean)
            || !all_finite(&median)
            || singular_values.iter().chain(&coordinates).any(|v| !v.is_finite())
        {
            return Err(bad("non-finite values".into()));
        }
        if median.par_iter().any(|&v| v < 0.0) || singular_values.iter().any(|&v| v < 0.0) {
            return Err(bad("negative medians or singular values".into()));
        }
        let embedding = match &meta.embedding {
            Some(em) => {
                let mut get = |tname: &str, shape: &[usize]| -> Result<Vec<f64>> {
                    Ok(f64s(tensor(&format!("embed.{tname}"), Dtype::F64, shape)?))
                };
                let mut e = Embedding::from_tensors(em, k, &mut get).map_err(|e| bad(e.0))?;
                let pts = get("points", &[n, em.dim])?;
                if pts.iter().any(|v| !v.is_finite()) {
                    return Err(bad("non-finite embedded points".into()));
                }
                e.set_points(n, &pts);
                Some(e)
            }
            None => None,
        };
        let aligned = (map.as_ptr() as usize + bs) % 4 == 0;
        let basis = if aligned {
            Store::Mapped { map, start: bs, len: bl }
        } else {
            Store::Owned(
                map[bs..bs + bl].chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().expect("4"))).collect(),
            )
        };
        let cos: Vec<f32> = crate::mapping::cos_weights(&bins);
        let model = Model {
            names: meta.names.clone(),
            mapping,
            bins,
            cos,
            median,
            mean,
            basis,
            k,
            singular_values,
            coordinates,
            source: meta.source.clone(),
            left_out: meta.left_out.clone(),
            embedding,
            origin: Some(name.clone()),
        };
        // The basis is checked where it is read (see `check_basis`): a separate pass over a
        // 620 MB basis here was a tenth of `db reconstruct`.
        Ok(model)
    }
}

/// Whether every value is finite, in parallel: a branch-free test of the exponent bits a block,
/// which vectorises (an early-exit `any` a value does not).
fn all_finite(v: &[f32]) -> bool {
    let non_finite =
        |c: &[f32]| c.iter().fold(0u32, |acc, v| acc | u32::from(v.to_bits() & 0x7f80_0000 == 0x7f80_0000));
    !v.par_chunks(1 << 16).any(|c| non_finite(c) != 0)
}

/// Column ranges of `CHUNK` columns.
fn column_chunks(m: usize) -> Vec<(usize, usize)> {
    (0..m.div_ceil(CHUNK)).map(|c| (c * CHUNK, ((c + 1) * CHUNK).min(m))).collect()
}
