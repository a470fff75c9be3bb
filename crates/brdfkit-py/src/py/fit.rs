//! `brdfkit.fit`: `brdfkit fit DATA --model TEMPLATE` (brdfkit-fit).

use super::material::Material;
use super::measured::MerlTable;
use super::{json_to_py, py_to_json, value_error};
use brdfkit_fit::data::Data;
use brdfkit_fit::metric::Metric;
use brdfkit_fit::{FitOptions, Template};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

/// Data as `brdfkit fit` reads its DATA argument.
fn data_of(obj: &Bound<'_, PyAny>) -> PyResult<Data> {
    let from_table = |t: &MerlTable| match &t.path {
        Some(p) => Data::load(p),
        None => Data::from_table(&t.table, "a MerlTable in memory"),
    };
    let r = if let Ok(m) = obj.cast::<Material>() {
        let m = m.get();
        match (&m.arg, &m.table) {
            (Some(a), _) => Data::load(a),
            (None, Some(t)) => Data::from_table(t, &m.source),
            (None, None) => return Err(PyValueError::new_err("data: this material cannot be fitted to")),
        }
    } else if let Ok(t) = obj.cast::<MerlTable>() {
        from_table(t.get())
    } else if let Ok(s) = obj.cast::<PyString>() {
        Data::load(&s.extract::<String>()?)
    } else if obj.cast::<PyDict>().is_ok() {
        Data::load(&py_to_json(obj).map_err(|e| PyValueError::new_err(format!("data: {e}")))?)
    } else if obj.hasattr("__fspath__")? {
        let p: String = obj.py().import("os")?.call_method1("fspath", (obj,))?.extract()?;
        Data::load(&p)
    } else {
        return Err(PyValueError::new_err(format!(
            "data must be a path, a description dict or JSON string, a Material or a MerlTable, got {}",
            obj.get_type().name()?
        )));
    };
    r.map_err(value_error)
}

/// Fit a template to measured data or a material, as `brdfkit fit DATA --model TEMPLATE`.
///
/// data: a MERL .binary, Cornell .brdf or angle .csv path, a description (dict, JSON string,
/// .json/.toml path), a Material or a MerlTable. template: a built-in name (`brdfkit list
/// --templates`) or a description (dict or JSON) with the numbers to fit written "?" or
/// {"fit": [lo, hi]}. metric: "ngan", "log", "relative" or "cube-root"; starts: random starts
/// besides the deterministic spread; max_samples: the refinement's subsample (0: all).
/// Returns (Material, report): the fitted material and the report `--json` prints.
#[pyfunction]
#[pyo3(signature = (data, template, metric = "ngan", starts = 2, seed = 0, max_samples = 32768))]
pub fn fit<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    template: &Bound<'py, PyAny>,
    metric: &str,
    starts: usize,
    seed: u64,
    max_samples: usize,
) -> PyResult<(Material, Bound<'py, PyAny>)> {
    let metric = Metric::from_name(metric).ok_or_else(|| {
        PyValueError::new_err(format!("metric must be one of {}, got '{metric}'", Metric::NAMES.join(", ")))
    })?;
    if starts > 1000 {
        return Err(PyValueError::new_err(format!("starts must be at most 1000, got {starts}")));
    }
    if max_samples != 0 && max_samples < 64 {
        return Err(PyValueError::new_err(format!("max_samples must be 0 (all) or at least 64, got {max_samples}")));
    }
    let template = if let Ok(s) = template.cast::<PyString>() {
        s.extract::<String>()?
    } else if template.cast::<PyDict>().is_ok() {
        py_to_json(template).map_err(|e| PyValueError::new_err(format!("template: {e}")))?
    } else {
        return Err(PyValueError::new_err("template must be a built-in name, a description dict or JSON string"));
    };
    let template = Template::load(&template).map_err(value_error)?;
    let data = data_of(data)?;
    let opts = FitOptions { metric, random_starts: starts, seed, fit_samples: max_samples, ..Default::default() };
    let result = py.detach(|| brdfkit_fit::fit(&data, &template, &opts)).map_err(value_error)?;
    let material = Material::from_any(PyString::new(py, &result.material.to_string()).as_any())?;
    Ok((material, json_to_py(py, &result.to_json())?))
}
