//! The `brdfkit._brdfkit` extension module.

mod arrays;
mod db;
mod fit;
mod kernels;
mod material;
mod measured;
mod pool;
mod render;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// An error of the library as a ValueError with its one-line message (the command line's
/// `error: ...` line without `error: `).
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(brdfkit::text::one_line(&e.to_string()))
}

/// A JSON value as Python objects (through the json module, which keeps key order).
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

/// Python objects as JSON text (NaN and infinities refused).
pub fn py_to_json(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    let kw = pyo3::types::PyDict::new(obj.py());
    kw.set_item("allow_nan", false)?;
    obj.py().import("json")?.call_method("dumps", (obj,), Some(&kw))?.extract()
}

/// The SIMD level the float32 batch path runs at, and how many threads it uses.
#[pyfunction]
fn simd_level() -> String {
    format!("{} ({} threads)", brdfkit::lanes::Level::active(), rayon::current_num_threads())
}

#[pymodule]
fn _brdfkit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<material::Material>()?;
    m.add_class::<measured::MerlTable>()?;
    m.add_class::<db::DbModel>()?;
    m.add_class::<db::Traits>()?;
    m.add_function(wrap_pyfunction!(material::models, m)?)?;
    m.add_function(wrap_pyfunction!(material::gallery, m)?)?;
    m.add_function(wrap_pyfunction!(material::flag_names, m)?)?;
    m.add_function(wrap_pyfunction!(measured::tabulate, m)?)?;
    m.add_function(wrap_pyfunction!(measured::read_exr, m)?)?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(fit::fit, m)?)?;
    m.add_function(wrap_pyfunction!(fit::fit_all, m)?)?;
    m.add_function(wrap_pyfunction!(db::build, m)?)?;
    m.add_function(wrap_pyfunction!(simd_level, m)?)?;
    m.add_function(wrap_pyfunction!(pool::pool_state, m)?)?;
    m.add_function(wrap_pyfunction!(pool::release_buffers, m)?)?;
    use brdfkit::BxdfFlags as F;
    for (name, f) in [
        ("REFLECTION", F::REFLECTION),
        ("TRANSMISSION", F::TRANSMISSION),
        ("DIFFUSE", F::DIFFUSE),
        ("GLOSSY", F::GLOSSY),
        ("SPECULAR", F::SPECULAR),
    ] {
        m.add(name, f.bits() as u32)?;
    }
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
