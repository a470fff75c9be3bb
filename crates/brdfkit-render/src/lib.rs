//! brdfkit-render: pictures of reflection models.
//!
//! Spheres under point, directional and environment lights (`scene`, `env`), three integrators
//! (`render`, written once over the number types of `brdfkit::lanes` and run at every SIMD level,
//! with the random numbers of `samples`), EXR and PNG output (`image`), labels in a small built-in bitmap font (`font`),
//! polar plots, curves and half/difference-angle slices (`plot`), and the composite pictures of
//! the command line: parameter sweeps and the gallery (`compose`).
#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > 0.0)` deliberately treats NaN as failing.

pub mod compose;
pub mod env;
pub mod font;
pub mod image;
pub mod plot;
pub mod render;
pub mod samples;
pub mod scene;

pub use env::EnvMap;
pub use image::{Image, ToneMap};
pub use render::{Integrator, Rendered, Settings, render, render_at, render_scalar};
pub use scene::{Camera, Light, Scene, Sphere};

/// An error with a one-line, user-facing message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error(pub String);

impl Error {
    /// An error with the given message.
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
