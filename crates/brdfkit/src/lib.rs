//! brdfkit: reflection models — evaluate, sample and validate analytic BRDFs and BSDFs.
#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > 0.0)` deliberately treats NaN as failing.

pub mod fileio;
pub mod fresnel;
pub mod geometry;
pub mod lanes;
pub mod math;
pub mod spectrum;
pub mod text;

pub use geometry::{Frame, Vec2, Vec3};
pub use spectrum::Rgb;
pub mod batch;
pub mod bsdf;
pub mod bxdf;
pub mod microfacet;
pub mod sampling;

pub use bsdf::Bsdf;
pub use bxdf::{BsdfSample, BxDF, Bxdf, BxdfFlags, TransportMode};
pub mod catalog;
pub mod material;
pub mod measured;
pub mod pairs;
pub mod validation;
