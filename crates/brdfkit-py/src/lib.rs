//! The `brdfkit` Python package's native module (`brdfkit._brdfkit`), built with PyO3 and
//! maturin. The whole module sits behind the `python` feature, which maturin turns on (see the
//! repository's `pyproject.toml`): without it this crate is empty, so that the Rust workspace
//! builds and tests without Python.
//!
//! Everything here is a thin layer over the library's public API and the functions the command
//! line calls: descriptions go through `brdfkit::material::load_material`, evaluation through
//! `brdfkit::batch` (float32) or `Bsdf::f`/`pdf`/`sample_f` (float64), rendering through
//! `brdfkit_render::render`, fitting through `brdfkit_fit::fit`, the data-driven model through
//! `brdfkit_datadriven::Model`.

#[cfg(feature = "python")]
mod py;
