//! brdfkit-fit: measure-then-fit. Fit any analytic model of brdfkit to measured data (MERL
//! tables, Cornell samples, CSV) or to another material, rank the models, and export the fit to
//! other renderers.
//!
//! - [`template`]: material descriptions with the numbers to fit marked `"?"` or
//!   `{"fit":[lo,hi]}`, the built-in templates, and the mapping between a parameter vector and a
//!   complete description; [`fields`] holds the fittable fields and their ranges.
//! - [`data`]: measured data or a material turned into weighted samples, invalid ones counted.
//! - [`metric`]: the error metrics (`ngan`, `log`, `relative`, `cube-root`).
//! - [`eval`]: evaluation of a material over the samples through `Bsdf::f_batch`.
//! - [`solve`]: one bounded least-squares problem, Levenberg-Marquardt, the Jacobian.
//! - [`exact`]: the exact Jacobian, by dual numbers through the models.
//! - [`fit`]: multi-start fitting, channels, the energy constraint, the result.
//! - [`rank`]: every built-in template on one data set or a folder, as a table.
//! - [`report`]: the report picture.
//! - [`export`]: Mitsuba 3 XML and dict, pbrt-v4.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > 0.0)` deliberately treats NaN as failing.

pub mod data;
pub mod eval;
pub mod exact;
pub mod export;
pub mod fields;
pub mod fit;
pub mod metric;
pub mod rank;
pub mod report;
pub mod solve;
pub mod template;

pub use data::Data;
pub use fit::{FitOptions, FitResult, fit};
pub use metric::Metric;
pub use template::Template;

/// A problem reaching the user: one line naming what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FitError(pub String);

impl FitError {
    pub fn new(msg: impl Into<String>) -> FitError {
        FitError(msg.into())
    }
}

impl std::fmt::Display for FitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FitError {}
