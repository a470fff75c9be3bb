//! `brdfkit.fit` and `brdfkit.fit_all`: `brdfkit fit DATA --model TEMPLATE [--report F.png]` and
//! `brdfkit fit DATA --all-models` (brdfkit-fit).

use super::material::Material;
use super::measured::MerlTable;
use super::{json_to_py, py_to_json, value_error};
use brdfkit_fit::data::Data;
use brdfkit_fit::metric::Metric;
use brdfkit_fit::rank::{self, Row};
use brdfkit_fit::{FitOptions, Template};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;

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
            (None, None) => return Err(value_error("data: this material cannot be fitted to")),
        }
    } else if let Ok(t) = obj.cast::<MerlTable>() {
        from_table(t.get())
    } else if let Ok(s) = obj.cast::<PyString>() {
        Data::load(&s.extract::<String>()?)
    } else if obj.cast::<PyDict>().is_ok() {
        Data::load(&py_to_json(obj).map_err(|e| value_error(format!("data: {e}")))?)
    } else if obj.hasattr("__fspath__")? {
        let p: String = obj.py().import("os")?.call_method1("fspath", (obj,))?.extract()?;
        Data::load(&p)
    } else {
        return Err(value_error(format!(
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
/// report: a .png path for the report picture (renders, slices and lobes of the data and the
/// fit, as `--report`). Returns (Material, report): the fitted material and the report `--json`
/// prints.
#[pyfunction]
#[pyo3(signature = (data, template, metric = "ngan", starts = 2, seed = 0, max_samples = 32768, report = None))]
#[allow(clippy::too_many_arguments)]
pub fn fit<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    template: &Bound<'py, PyAny>,
    metric: &str,
    starts: usize,
    seed: u64,
    max_samples: usize,
    report: Option<PathBuf>,
) -> PyResult<(Material, Bound<'py, PyAny>)> {
    let opts = options(metric, starts, seed, max_samples)?;
    if let Some(p) = &report
        && p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() != Some("png")
    {
        return Err(value_error(format!("report '{}' must end in .png", p.display())));
    }
    let template = if let Ok(s) = template.cast::<PyString>() {
        s.extract::<String>()?
    } else if template.cast::<PyDict>().is_ok() {
        py_to_json(template).map_err(|e| value_error(format!("template: {e}")))?
    } else {
        return Err(value_error("template must be a built-in name, a description dict or JSON string"));
    };
    let template = Template::load(&template).map_err(value_error)?;
    let data = data_of(data)?;
    let result = py.detach(|| brdfkit_fit::fit(&data, &template, &opts)).map_err(value_error)?;
    if let Some(p) = &report {
        py.detach(|| brdfkit_fit::report::write_report(&data, &result, p, None)).map_err(value_error)?;
    }
    let material = Material::from_any(PyString::new(py, &result.material.to_string()).as_any())?;
    Ok((material, json_to_py(py, &result.to_json())?))
}

/// The fitter's options from the arguments `fit` and `fit_all` share.
fn options(metric: &str, starts: usize, seed: u64, max_samples: usize) -> PyResult<FitOptions> {
    let metric = Metric::from_name(metric)
        .ok_or_else(|| value_error(format!("metric must be one of {}, got '{metric}'", Metric::NAMES.join(", "))))?;
    if starts > 1000 {
        return Err(value_error(format!("starts must be at most 1000, got {starts}")));
    }
    if max_samples != 0 && max_samples < 64 {
        return Err(value_error(format!("max_samples must be 0 (all) or at least 64, got {max_samples}")));
    }
    Ok(FitOptions { metric, random_starts: starts, seed, fit_samples: max_samples, ..Default::default() })
}

/// Fit every built-in template to the data and rank them by error, as `brdfkit fit DATA
/// --all-models`. data as for `fit`, or a folder of data files (each file ranked on its own;
/// a file that cannot be read is a row with its error). Returns a list of dicts sorted by
/// error within each data file: "data", "model", and either "error", "material" (a
/// Material) and "report" (what `fit` returns as its report), or "failure" (the message).
#[pyfunction]
#[pyo3(signature = (data, metric = "ngan", starts = 2, seed = 0, max_samples = 32768))]
pub fn fit_all<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    metric: &str,
    starts: usize,
    seed: u64,
    max_samples: usize,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let opts = options(metric, starts, seed, max_samples)?;
    // A path is ranked as the command ranks it (a folder file by file); other data (a
    // description, a Material, a MerlTable) as one data set.
    let rows: Vec<Row> = match data.extract::<PathBuf>().ok().filter(|p| p.exists()) {
        Some(path) => py.detach(|| rank::rank_path(&path, &opts, &|_, _| {})).map_err(value_error)?,
        None => {
            let d = data_of(data)?;
            let mut r = py.detach(|| rank::rank(&d, &opts, &|_| {}));
            r.iter_mut().for_each(|row| row.data = "data".into());
            r
        }
    };
    rows.into_iter()
        .map(|row| {
            let d = PyDict::new(py);
            d.set_item("data", &row.data)?;
            d.set_item("model", &row.model)?;
            match &row.result {
                Ok(r) => {
                    d.set_item("error", r.error)?;
                    d.set_item("material", Material::from_any(PyString::new(py, &r.material.to_string()).as_any())?)?;
                    d.set_item("report", json_to_py(py, &r.to_json())?)?;
                }
                Err(e) => d.set_item("failure", e.to_string())?,
            }
            Ok(d.into_any())
        })
        .collect()
}
