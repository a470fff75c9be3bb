//! The data-driven reflectance model of Matusik et al. 2003 ("A data-driven reflectance model",
//! SIGGRAPH 2003), with the log-relative mapping and the sparse reconstruction of Nielsen et al.
//! 2015 ("On optimal, minimal BRDF sampling for reflectance acquisition", SIGGRAPH Asia 2015).
//!
//! - [`source`]: a database of MERL tables, read from a folder of `.binary` files or tabulated
//!   in memory from a `.jsonl` of `{"name", "material"}` lines (through the batch path).
//! - [`mapping`]: the per-bin, per-channel mappings applied before the reduction (`log`, `nielsen`).
//! - [`model`]: the linear model: mean-centring and the SVD by the Gram-matrix method, the model
//!   file (safetensors with JSON metadata), projection and reconstruction.
//! - [`metrics`]: reconstruction errors, hemispherical albedo of a table, physical validity.
//! - [`sparse`]: a whole table from a handful of scattered measurements (Tikhonov-regularised
//!   least squares on the basis) and the choice of measurement directions.
//! - [`embed`]: the nonlinear reduction (Brand's charting) with its decoder, and the
//!   leave-one-out comparison with PCA.
//! - [`traits`]: one linear SVM a perceptual trait on the materials' coordinates, classification,
//!   and navigation along a trait's direction that keeps every step a valid BRDF.
//! - [`pictures`]: the map of the database and sweeps of navigation, as rendered spheres.

pub mod embed;
pub mod linalg;
pub mod mapping;
pub mod metrics;
pub mod model;
pub mod pictures;
pub mod source;
pub mod sparse;
pub mod traits;

pub use mapping::Mapping;
pub use model::{BuildOptions, Model};

/// A problem with the input, as one line naming what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error(pub String);

impl Error {
    pub fn new(msg: impl Into<String>) -> Error {
        Error(msg.into())
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Error {}

pub type Result<T> = std::result::Result<T, Error>;

/// Progress of long work: `start(what, total)` opens a stage, `inc(n)` advances it.
pub struct Progress<'a> {
    pub start: &'a (dyn Fn(&str, u64) + Sync),
    pub inc: &'a (dyn Fn(u64) + Sync),
}

impl Progress<'_> {
    /// No progress reported.
    pub fn none() -> Progress<'static> {
        Progress { start: &|_, _| {}, inc: &|_| {} }
    }
}
