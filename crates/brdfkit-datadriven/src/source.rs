//! A database of MERL tables: a folder of `.binary` files, or a `.jsonl` of
//! `{"name": ..., "material": ...}` lines, each material tabulated in memory at the bins' centres
//! through the batch path ([`brdfkit::Bsdf::f_batch`]), as `brdfkit tabulate` does through the
//! scalar one.
//!
//! A table is handed on as one row of `3 x candidates` f32 BRDF values (bin-major, red, green,
//! blue), NaN where the bin is invalid (MERL's negative markers, a non-finite value). Candidates
//! are the bins that can hold data: for tabulated materials, those whose centre directions are
//! both above the surface; for files, every bin.

use crate::{Error, Result};
use brdfkit::material::MaterialDesc;
use brdfkit::measured::merl::{BINS, Bin, MerlTable, PHI_D_RES, SCALE, THETA_D_RES, THETA_H_RES, directions};
use brdfkit::{Bsdf, TransportMode};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Bins a batch call evaluates.
const BATCH: usize = 8192;

/// The unit directions of the centres of a set of bins, structure of arrays in f32.
pub struct BinDirections {
    pub bins: Vec<u32>,
    pub wi: [Vec<f32>; 3],
    pub wo: [Vec<f32>; 3],
}

impl BinDirections {
    /// The centres of `bins`.
    pub fn of(bins: Vec<u32>) -> BinDirections {
        let dirs: Vec<([f32; 3], [f32; 3])> = bins
            .par_iter()
            .map(|&b| {
                let (th, td, pd) = Bin::from_index(b as usize).centre();
                let (wi, wo) = directions(th, td, pd);
                ([wi.x as f32, wi.y as f32, wi.z as f32], [wo.x as f32, wo.y as f32, wo.z as f32])
            })
            .collect();
        let pick = |f: &dyn Fn(&([f32; 3], [f32; 3])) -> f32| dirs.iter().map(f).collect::<Vec<f32>>();
        BinDirections {
            wi: [pick(&|d| d.0[0]), pick(&|d| d.0[1]), pick(&|d| d.0[2])],
            wo: [pick(&|d| d.1[0]), pick(&|d| d.1[1]), pick(&|d| d.1[2])],
            bins,
        }
    }

    /// Every bin whose centre directions are both above the surface.
    pub fn above_horizon() -> BinDirections {
        let bins: Vec<u32> = (0..BINS as u32)
            .into_par_iter()
            .filter(|&b| {
                let (th, td, pd) = Bin::from_index(b as usize).centre();
                let (wi, wo) = directions(th, td, pd);
                wi.z > 0.0 && wo.z > 0.0
            })
            .collect();
        BinDirections::of(bins)
    }

    pub fn len(&self) -> usize {
        self.bins.len()
    }

    pub fn is_empty(&self) -> bool {
        self.bins.is_empty()
    }

    /// f(wo, wi) of `bsdf` at every bin (rows of `3 x len` values; NaN where not finite,
    /// negative values clamped to 0 as `tabulate` does), by the batch path, in parallel.
    pub fn tabulate(&self, bsdf: &Bsdf) -> Vec<f32> {
        let n = self.len();
        let mut row = vec![0f32; 3 * n];
        row.par_chunks_mut(3 * BATCH).enumerate().for_each(|(ci, out)| {
            let a = ci * BATCH;
            let b = (a + BATCH).min(n);
            let m = b - a;
            let (mut r, mut g, mut bl) = (vec![0f32; m], vec![0f32; m], vec![0f32; m]);
            bsdf.f_batch(
                [&self.wo[0][a..b], &self.wo[1][a..b], &self.wo[2][a..b]],
                [&self.wi[0][a..b], &self.wi[1][a..b], &self.wi[2][a..b]],
                TransportMode::Radiance,
                [&mut r, &mut g, &mut bl],
            );
            for j in 0..m {
                for (c, v) in [r[j], g[j], bl[j]].into_iter().enumerate() {
                    out[3 * j + c] = if v.is_finite() { v.max(0.0) } else { f32::NAN };
                }
            }
        });
        row
    }
}

/// A row of BRDF values at `bins` from a MERL table: stored value times scale, NaN where missing.
pub fn table_row(table: &MerlTable, bins: &[u32]) -> Vec<f32> {
    let stored = table.stored_values();
    let mut row = vec![0f32; 3 * bins.len()];
    row.par_chunks_mut(3).zip(bins.par_iter()).for_each(|(out, &b)| {
        let s = stored[b as usize];
        for c in 0..3 {
            out[c] = if s[c] >= 0.0 && s[c].is_finite() { (s[c] as f64 * SCALE[c]) as f32 } else { f32::NAN };
        }
    });
    row
}

enum Kind {
    Materials(Vec<Bsdf>, BinDirections),
    Files(Vec<PathBuf>),
}

/// The tables of a database, read one at a time.
pub struct Source {
    pub names: Vec<String>,
    /// What SOURCE was, for the model's metadata.
    pub description: String,
    kind: Kind,
}

impl Source {
    /// Open SOURCE: a folder of `.binary` tables or a `.jsonl` file. `exclude` names materials to
    /// leave out (each must exist).
    pub fn open(path: &Path, exclude: &[String]) -> Result<Source> {
        let meta = std::fs::metadata(path).map_err(|e| {
            Error::new(format!("cannot read '{}': {}", path.display(), brdfkit::material::io_reason(&e)))
        })?;
        let mut src = if meta.is_dir() { Source::folder(path)? } else { Source::jsonl(path)? };
        for x in exclude {
            let Some(i) = src.names.iter().position(|n| n == x) else {
                return Err(Error::new(format!("--exclude: no material '{x}' in '{}'", path.display())));
            };
            src.names.remove(i);
            match &mut src.kind {
                Kind::Materials(m, _) => {
                    m.remove(i);
                }
                Kind::Files(f) => {
                    f.remove(i);
                }
            }
        }
        if src.names.len() < 2 {
            return Err(Error::new(format!(
                "'{}' gives {} table(s); a database needs at least 2",
                path.display(),
                src.names.len()
            )));
        }
        Ok(src)
    }

    fn folder(dir: &Path) -> Result<Source> {
        let rd = std::fs::read_dir(dir).map_err(|e| {
            Error::new(format!("cannot read '{}': {}", dir.display(), brdfkit::material::io_reason(&e)))
        })?;
        let mut files: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.is_file() && p.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("binary"))
            })
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(Error::new(format!("the folder '{}' holds no MERL table (no .binary file)", dir.display())));
        }
        // Every table must have the same size (and MERL's), checked from the headers before
        // anything is read.
        let mut first: Option<([i32; 3], &Path)> = None;
        for f in &files {
            let dims = read_dims(f)?;
            match first {
                None => first = Some((dims, f)),
                Some((d0, f0)) if d0 != dims => {
                    return Err(Error::new(format!(
                        "tables of different sizes: '{}' is {}x{}x{} but '{}' is {}x{}x{}",
                        f0.display(),
                        d0[0],
                        d0[1],
                        d0[2],
                        f.display(),
                        dims[0],
                        dims[1],
                        dims[2]
                    )));
                }
                _ => {}
            }
        }
        let (d0, f0) = first.expect("non-empty");
        if d0 != [THETA_H_RES as i32, THETA_D_RES as i32, PHI_D_RES as i32] {
            return Err(Error::new(format!(
                "'{}': the tables are {}x{}x{}; MERL tables are {THETA_H_RES}x{THETA_D_RES}x{PHI_D_RES}",
                f0.display(),
                d0[0],
                d0[1],
                d0[2]
            )));
        }
        let names = files.iter().map(|f| f.file_stem().unwrap_or_default().to_string_lossy().into_owned()).collect();
        Ok(Source { names, description: dir.display().to_string(), kind: Kind::Files(files) })
    }

    fn jsonl(path: &Path) -> Result<Source> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::new(format!("cannot read '{}': {}", path.display(), brdfkit::material::io_reason(&e)))
        })?;
        let base = path.parent().filter(|p| !p.as_os_str().is_empty()).map(Path::to_path_buf);
        let mut names = Vec::new();
        let mut bsdfs = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let at = format!("'{}' line {}", path.display(), i + 1);
            let v: serde_json::Value =
                serde_json::from_str(line).map_err(|e| Error::new(format!("{at}: invalid JSON: {e}")))?;
            let name = v
                .get("name")
                .and_then(|n| n.as_str())
                .filter(|n| !n.trim().is_empty())
                .ok_or_else(|| Error::new(format!("{at}: needs a \"name\" (a non-empty string)")))?;
            if names.iter().any(|n: &String| n == name) {
                return Err(Error::new(format!("{at}: the name '{name}' appears twice")));
            }
            let m = v.get("material").ok_or_else(|| Error::new(format!("{at}: needs a \"material\"")))?;
            let desc = MaterialDesc::from_value(m.clone()).map_err(|e| Error::new(format!("{at}: material: {e}")))?;
            let bsdf = desc.build_with_base(base.as_deref()).map_err(|e| Error::new(format!("{at}: material: {e}")))?;
            names.push(name.to_string());
            bsdfs.push(bsdf);
        }
        if names.is_empty() {
            return Err(Error::new(format!(
                "'{}' holds no material (no {{\"name\", \"material\"}} line)",
                path.display()
            )));
        }
        Ok(Source {
            names,
            description: path.display().to_string(),
            kind: Kind::Materials(bsdfs, BinDirections::above_horizon()),
        })
    }

    pub fn len(&self) -> usize {
        self.names.len()
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The bins a table can hold data in.
    pub fn candidates(&self) -> Vec<u32> {
        match &self.kind {
            Kind::Materials(_, d) => d.bins.clone(),
            Kind::Files(_) => (0..BINS as u32).collect(),
        }
    }

    /// Table `i` as a row over [`Source::candidates`].
    pub fn row(&self, i: usize) -> Result<Vec<f32>> {
        match &self.kind {
            Kind::Materials(m, d) => Ok(d.tabulate(&m[i])),
            Kind::Files(f) => {
                let t = MerlTable::read(&f[i]).map_err(|e| Error::new(e.to_string()))?;
                let all: Vec<u32> = (0..BINS as u32).collect();
                Ok(table_row(&t, &all))
            }
        }
    }

    /// Whether the tables are read from files (and so worth reading in parallel with care for
    /// memory) rather than tabulated.
    pub fn from_files(&self) -> bool {
        matches!(self.kind, Kind::Files(_))
    }
}

/// The three dimensions in a `.binary` file's header.
fn read_dims(path: &Path) -> Result<[i32; 3]> {
    use std::io::Read;
    let mut f = std::fs::File::open(path)
        .map_err(|e| Error::new(format!("cannot read '{}': {}", path.display(), brdfkit::material::io_reason(&e))))?;
    let mut h = [0u8; 12];
    f.read_exact(&mut h).map_err(|_| Error::new(format!("'{}': too short for a MERL table header", path.display())))?;
    Ok([0, 1, 2].map(|k| i32::from_le_bytes(h[4 * k..4 * k + 4].try_into().expect("4 bytes"))))
}
