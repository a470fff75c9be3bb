//! `brdfkit.Material`: a material description built into a BSDF, with evaluation, density,
//! sampling, albedo and the validation suite over numpy arrays.

use super::arrays::{bad_directions, broadcast, input};
use super::kernels::{eval32, eval64, pdf32, pdf64, sample64};
use super::measured::MerlTable;
use super::{json_to_py, py_to_json, value_error};
use brdfkit::geometry::spherical_direction;
use brdfkit::material::{MaterialDesc, load_material};
use brdfkit::measured::{Measured, TableBxdf};
use brdfkit::sampling::Sampler;
use brdfkit::validation::{CheckOptions, Status, albedo_estimate, check_bsdf};
use brdfkit::{Bsdf, Bxdf, BxdfFlags, TransportMode};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// The output array: `out` checked (dtype, shape, C-contiguous, writable), or a new array.
fn output<'py, T: super::pool::Pooled>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let want = || {
        let s = if shape.len() == 1 { format!("({},)", shape[0]) } else { format!("({}, {})", shape[0], shape[1]) };
        format!("out must be a C-contiguous writable array of shape {s} and dtype {}", numpy::dtype::<T>(py))
    };
    match out {
        // Every element is written before the array is returned (or it is dropped).
        None => super::pool::new_array::<T>(py, shape),
        Some(o) => {
            let a = o.cast::<PyArrayDyn<T>>().map_err(|_| value_error(want()))?;
            if a.shape() != shape || !a.is_c_contiguous() {
                return Err(value_error(want()));
            }
            Ok(a.clone())
        }
    }
}

/// The most rows `sample` draws numbers for in one call.
const MAX_SAMPLES: usize = 1_000_000_000;

/// A material: one reflection model with its parameters, or a mix, built and validated.
#[pyclass(frozen, module = "brdfkit", name = "Material")]
pub struct Material {
    pub bsdf: Arc<Bsdf>,
    /// The description; None for a table in memory.
    pub desc: Option<MaterialDesc>,
    /// Folder of the description file, against which its relative paths resolve.
    pub base: Option<PathBuf>,
    /// What `load_material` was given (inline JSON or a path), as the command line would be.
    pub arg: Option<String>,
    /// A MERL table in memory this material was made from.
    pub table: Option<Arc<brdfkit::measured::MerlTable>>,
    pub source: String,
}

/// The output array of `shape` (`out`, or a new one) filled by `fill` with the GIL released; a
/// fill that meets a bad direction returns false, and the call raises `bad()`.
fn filled<'py, T: super::pool::Pooled>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    shape: &[usize],
    fill: impl FnOnce(&mut [T]) -> bool + Send,
    bad: impl FnOnce() -> PyErr,
) -> PyResult<Bound<'py, PyAny>> {
    let arr = output::<T>(py, out, shape)?;
    let mut rw = arr.try_readwrite().map_err(|e| value_error(format!("out: {e}")))?;
    let o = rw.as_slice_mut().map_err(|e| value_error(format!("out: {e}")))?;
    if !py.detach(|| fill(o)) {
        return Err(bad());
    }
    drop(rw);
    Ok(arr.into_any())
}

pub fn parse_mode(mode: &str) -> PyResult<TransportMode> {
    match mode {
        "radiance" => Ok(TransportMode::Radiance),
        "importance" => Ok(TransportMode::Importance),
        _ => Err(value_error(format!("mode must be 'radiance' or 'importance', got '{mode}'"))),
    }
}

const FLAG_NAMES: &[(BxdfFlags, &str)] = &[
    (BxdfFlags::REFLECTION, "reflection"),
    (BxdfFlags::TRANSMISSION, "transmission"),
    (BxdfFlags::DIFFUSE, "diffuse"),
    (BxdfFlags::GLOSSY, "glossy"),
    (BxdfFlags::SPECULAR, "specular"),
];

/// The names of the flags set in `bits`.
#[pyfunction]
pub fn flag_names(bits: u32) -> Vec<&'static str> {
    FLAG_NAMES.iter().filter(|(f, _)| bits & f.bits() as u32 != 0).map(|(_, n)| *n).collect()
}

/// A path-like object as a string, or None.
fn fspath(obj: &Bound<'_, PyAny>) -> PyResult<Option<String>> {
    if obj.hasattr("__fspath__")? {
        let p = obj.py().import("os")?.call_method1("fspath", (obj,))?;
        return Ok(Some(p.extract::<String>()?));
    }
    Ok(None)
}

impl Material {
    /// Load `arg` as the command line does: inline JSON or a .json/.toml path.
    fn from_arg(arg: &str) -> PyResult<Material> {
        let loaded = load_material(arg).map_err(value_error)?;
        let bsdf = loaded.build().map_err(value_error)?;
        Ok(Material {
            bsdf: Arc::new(bsdf),
            desc: Some(loaded.desc),
            base: loaded.base,
            arg: Some(arg.to_string()),
            table: None,
            source: loaded.source,
        })
    }

    /// A measured data file (.binary, .brdf, .csv) as a `measured` material.
    fn from_measured_file(path: &str) -> PyResult<Material> {
        let v = serde_json::json!({ "type": "measured", "file": path });
        let desc = MaterialDesc::from_value(v).map_err(value_error)?;
        let bsdf = desc.build().map_err(value_error)?;
        Ok(Material {
            bsdf: Arc::new(bsdf),
            desc: Some(desc.clone()),
            base: None,
            arg: Some(desc.to_json()),
            table: None,
            source: path.to_string(),
        })
    }

    pub fn from_table(t: &MerlTable) -> PyResult<Material> {
        if let Some(p) = &t.path {
            return Material::from_measured_file(p);
        }
        let bxdf = Bxdf::Measured(Measured::Table(TableBxdf::new(t.table.clone(), false)));
        Ok(Material {
            bsdf: Arc::new(Bsdf::single(bxdf)),
            desc: None,
            base: None,
            arg: None,
            table: Some(t.table.clone()),
            source: "a MerlTable in memory".into(),
        })
    }

    /// A material from anything `Material(...)` accepts.
    pub fn from_any(obj: &Bound<'_, PyAny>) -> PyResult<Material> {
        if let Ok(m) = obj.cast::<Material>() {
            let m = m.get();
            return Ok(Material {
                bsdf: m.bsdf.clone(),
                desc: m.desc.clone(),
                base: m.base.clone(),
                arg: m.arg.clone(),
                table: m.table.clone(),
                source: m.source.clone(),
            });
        }
        if let Ok(t) = obj.cast::<MerlTable>() {
            return Material::from_table(t.get());
        }
        let path = if let Ok(s) = obj.cast::<PyString>() {
            let s: String = s.extract()?;
            if s.trim_start().starts_with('{') {
                return Material::from_arg(&s);
            }
            s
        } else if let Some(p) = fspath(obj)? {
            p
        } else if obj.cast::<PyDict>().is_ok() {
            let text = py_to_json(obj).map_err(|e| value_error(format!("the description: {e}")))?;
            return Material::from_arg(&text);
        } else {
            return Err(value_error(format!(
                "a material is a dict, a JSON string, a .json/.toml path, a measured-data path, a MerlTable or a \
                 Material, got {}",
                obj.get_type().name()?
            )));
        };
        let ext = std::path::Path::new(&path).extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("binary" | "brdf" | "csv") => Material::from_measured_file(&path),
            _ => Material::from_arg(&path),
        }
    }
}

#[pymethods]
impl Material {
    /// Material(desc): `desc` is a dict, a JSON string, the path of a .json or .toml
    /// description, the path of measured data (.binary, .brdf, .csv), a MerlTable or a Material.
    /// Any error of the description raises ValueError with the command line's message.
    #[new]
    fn new(desc: &Bound<'_, PyAny>) -> PyResult<Material> {
        Material::from_any(desc)
    }

    /// The lobes this material has: a tuple of 'reflection', 'transmission', 'diffuse',
    /// 'glossy', 'specular'.
    #[getter]
    fn flags(&self) -> Vec<&'static str> {
        flag_names(self.bsdf.flags().bits() as u32)
    }

    /// Where the material came from: the file, "inline JSON" or "a MerlTable in memory".
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    /// The description as a dict (what `Material(d)` accepts back).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match &self.desc {
            Some(d) => json_to_py(py, &d.to_value()),
            None => Err(value_error(
                "a material made from a MerlTable in memory has no description: save the table and load the file",
            )),
        }
    }

    fn __repr__(&self) -> String {
        match &self.desc {
            Some(d) => format!("brdfkit.Material({})", d.to_json()),
            None => "brdfkit.Material(<MerlTable in memory>)".to_string(),
        }
    }

    /// f(wo, wi) for each pair: wo and wi are (N, 3) or (3,) arrays (broadcast against each
    /// other) of unit or unnormalised local directions (z = normal), float32 or float64. Returns
    /// an (N, 3) array of RGB values (without the cosine): float32 inputs run the float32
    /// batch path (SIMD) on all cores; float64 (or mixed) inputs run the f64 path on all cores
    /// and give what `brdfkit eval` prints. `out`, if given, is a C-contiguous writable (N, 3)
    /// array of the result's dtype that receives the values (and is returned).
    #[pyo3(signature = (wo, wi, mode = "radiance", out = None))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        wo: &Bound<'py, PyAny>,
        wi: &Bound<'py, PyAny>,
        mode: &str,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mode = parse_mode(mode)?;
        let (a, b) = (input(py, wo, "wo", 3)?, input(py, wi, "wi", 3)?);
        let n = broadcast(&[&a, &b])?;
        let (sa, sb) = (a.src(), b.src());
        let bsdf = &*self.bsdf;
        let bad = || bad_directions(&[(&sa, "wo"), (&sb, "wi")], n);
        if a.is_f64() || b.is_f64() {
            filled::<f64>(py, out, &[n, 3], |o| eval64(bsdf, &sa, &sb, mode, o), bad)
        } else {
            filled::<f32>(py, out, &[n, 3], |o| eval32(bsdf, &sa, &sb, mode, o), bad)
        }
    }

    /// The solid-angle density of sampling wi given wo, for each pair: an (N,) array, float32
    /// or float64 as the inputs (as `eval`); `out` as for `eval`, of shape (N,).
    #[pyo3(signature = (wo, wi, out = None))]
    fn pdf<'py>(
        &self,
        py: Python<'py>,
        wo: &Bound<'py, PyAny>,
        wi: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (a, b) = (input(py, wo, "wo", 3)?, input(py, wi, "wi", 3)?);
        let n = broadcast(&[&a, &b])?;
        let (sa, sb) = (a.src(), b.src());
        let bsdf = &*self.bsdf;
        let bad = || bad_directions(&[(&sa, "wo"), (&sb, "wi")], n);
        if a.is_f64() || b.is_f64() {
            filled::<f64>(py, out, &[n], |o| pdf64(bsdf, &sa, &sb, o), bad)
        } else {
            filled::<f32>(py, out, &[n], |o| pdf32(bsdf, &sa, &sb, o), bad)
        }
    }

    /// One sample of wi for each row of wo. `u` is an (N, 3) array of numbers in [0, 1) (uc
    /// picks the lobe, u1 and u2 the direction); without it they are drawn from `seed` exactly
    /// as `brdfkit sample --seed` draws them (so the samples equal the command's). `n` gives
    /// the number of samples when wo is a single direction and u is not given. Returns
    /// Sample(wi (N,3), weight (N,3) = f |cos theta_i| / pdf, pdf (N,), flags (N,)), float64;
    /// rows without a sample are 0 (flags 0); for a specular lobe pdf is its discrete
    /// probability.
    #[pyo3(signature = (wo, u = None, seed = 0, n = None, mode = "radiance"))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        wo: &Bound<'py, PyAny>,
        u: Option<&Bound<'py, PyAny>>,
        seed: u64,
        n: Option<usize>,
        mode: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mode = parse_mode(mode)?;
        let a = input(py, wo, "wo", 3)?;
        let numbers: Vec<[f64; 3]> = match u {
            Some(u) => {
                let ui = input(py, u, "u", 3)?;
                let count = broadcast(&[&a, &ui])?;
                if let Some(n) = n
                    && n != count
                {
                    return Err(value_error(format!("n is {n} but wo and u give {count} rows")));
                }
                let s = ui.src();
                let mut v = Vec::with_capacity(count);
                for k in 0..count {
                    let r = s.row64(k);
                    if !r.iter().all(|x| (0.0..1.0).contains(x)) {
                        let at = if ui.rows == 1 { "u".to_string() } else { format!("u[{k}]") };
                        return Err(value_error(format!(
                            "{at} must hold numbers in [0, 1), got [{}, {}, {}]",
                            r[0], r[1], r[2]
                        )));
                    }
                    v.push(r);
                }
                v
            }
            None => {
                let count = n.unwrap_or(a.rows);
                if a.rows != 1 && count != a.rows {
                    return Err(value_error(format!("n is {count} but wo has {} rows", a.rows)));
                }
                if count > MAX_SAMPLES {
                    return Err(value_error(format!("n must be at most {MAX_SAMPLES}, got {count}")));
                }
                let mut s = Sampler::new(seed, 0);
                (0..count)
                    .map(|_| {
                        let uc = s.next_1d();
                        let u2 = s.next_2d();
                        [uc, u2.x, u2.y]
                    })
                    .collect()
            }
        };
        let count = numbers.len();
        let sa = a.src();
        let bsdf = &*self.bsdf;
        let out =
            py.detach(|| sample64(bsdf, &sa, &numbers, mode)).ok_or_else(|| bad_directions(&[(&sa, "wo")], count))?;
        let wi = Array2::from_shape_vec((count, 3), out.wi).expect("n x 3").into_pyarray(py);
        let weight = Array2::from_shape_vec((count, 3), out.weight).expect("n x 3").into_pyarray(py);
        let pdf = Array1::from_vec(out.pdf).into_pyarray(py);
        let flags = Array1::from_vec(out.flags).into_pyarray(py);
        py.import("brdfkit._types")?.getattr("Sample")?.call1((wi, weight, pdf, flags))
    }

    /// The hemispherical-directional reflectance rho(theta_o) by Monte Carlo, as `brdfkit
    /// albedo` computes it: for each angle theta_o (degrees, in [0, 90)) at azimuth `phi`
    /// (degrees), `samples` importance samples with seed `seed + i` for the i-th angle. Returns
    /// Albedo(theta_o_degrees (K,), value (K, 3), stderr (K, 3)).
    #[pyo3(signature = (theta_o_degrees, samples = 100_000, phi = 0.0, seed = 1, mode = "radiance"))]
    fn albedo<'py>(
        &self,
        py: Python<'py>,
        theta_o_degrees: &Bound<'py, PyAny>,
        samples: usize,
        phi: f64,
        seed: u64,
        mode: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mode = parse_mode(mode)?;
        let np = py.import("numpy")?;
        let arr = np
            .call_method1("asarray", (theta_o_degrees, "float64"))
            .and_then(|a| np.call_method1("atleast_1d", (a,)))
            .map_err(|e| value_error(format!("theta_o_degrees must be numbers: {e}")))?;
        let arr = arr.cast_into::<numpy::PyArrayDyn<f64>>()?;
        if arr.ndim() != 1 {
            return Err(value_error("theta_o_degrees must be a number or a 1-D array of numbers"));
        }
        let thetas: Vec<f64> = arr.readonly().as_array().iter().copied().collect();
        if let Some(t) = thetas.iter().find(|t| !(**t >= 0.0 && **t < 90.0)) {
            return Err(value_error(format!("theta_o_degrees must be angles in [0, 90), got {t}")));
        }
        if samples == 0 || samples > 1_000_000_000 {
            return Err(value_error(format!("samples must be in [1, 1e9], got {samples}")));
        }
        if !phi.is_finite() {
            return Err(value_error("phi must be a finite angle in degrees"));
        }
        let bsdf = &*self.bsdf;
        let rows: Vec<(brdfkit::Rgb, brdfkit::Rgb)> = py.detach(|| {
            thetas
                .par_iter()
                .enumerate()
                .map(|(i, t)| {
                    let wo = spherical_direction(t.to_radians(), phi.to_radians());
                    albedo_estimate(bsdf, wo, mode, samples, seed + i as u64)
                })
                .collect()
        });
        let k = rows.len();
        let flat = |f: &dyn Fn(&(brdfkit::Rgb, brdfkit::Rgb)) -> brdfkit::Rgb| {
            Array2::from_shape_vec((k, 3), rows.iter().flat_map(|r| (0..3).map(move |c| f(r)[c])).collect())
                .expect("k x 3")
        };
        let value = flat(&|r| r.0).into_pyarray(py);
        let stderr = flat(&|r| r.1).into_pyarray(py);
        let t = Array1::from_vec(thetas).into_pyarray(py);
        py.import("brdfkit._types")?.getattr("Albedo")?.call1((t, value, stderr))
    }

    /// The validation suite (`brdfkit check MATERIAL`): finiteness, reciprocity, adjointness,
    /// energy, sampling consistency and chi-square tests of sampling against the pdf. Returns
    /// {"passed": bool, "results": [{"name", "status" ('pass', 'FAIL' or 'n/a'), "detail"}],
    /// "chi2_samples", "chi2_tests", "significance"}.
    #[pyo3(signature = (quick = false, samples = None, seed = 1))]
    fn check<'py>(
        &self,
        py: Python<'py>,
        quick: bool,
        samples: Option<usize>,
        seed: u64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut opts = if quick { CheckOptions::quick() } else { CheckOptions::default() };
        if let Some(n) = samples {
            if !(1000..=1_000_000_000).contains(&n) {
                return Err(value_error(format!("samples must be in [1000, 1e9], got {n}")));
            }
            opts.chi2_samples = n;
        }
        opts.seed = seed;
        let bsdf = &*self.bsdf;
        opts.sidak_tests = opts.chi2_tests_for(bsdf).max(1);
        let report = py.detach(|| check_bsdf(bsdf, &opts));
        let results: Vec<serde_json::Value> = report
            .results
            .iter()
            .map(|r| serde_json::json!({"name": r.name, "status": r.status.label(), "detail": r.detail}))
            .collect();
        let v = serde_json::json!({
            "passed": report.passed(),
            "failed": report.results.iter().filter(|r| r.status == Status::Fail).map(|r| r.name).collect::<Vec<_>>(),
            "results": results,
            "chi2_samples": opts.chi2_samples,
            "chi2_tests": opts.sidak_tests,
            "significance": opts.significance,
        });
        json_to_py(py, &v)
    }
}

/// The catalogue of models (`brdfkit list`): a list of {"name", "summary", "example" (a
/// description dict), "params": [{"name", "kind", "range", "doc", and per kind "min", "max",
/// "default", "options", "types"}]}.
#[pyfunction]
pub fn models<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    use brdfkit::catalog::{Kind, MODELS};
    let list = PyList::empty(py);
    for m in MODELS {
        let params: Vec<serde_json::Value> = m
            .params
            .iter()
            .map(|p| {
                let mut v = serde_json::json!({"name": p.name, "range": p.describe(), "doc": p.doc});
                let extra = match p.kind {
                    Kind::Number { min, max, default, .. } => {
                        serde_json::json!({"kind": "number", "min": min, "max": max, "default": default})
                    }
                    Kind::Color { min, max, default, .. } => {
                        serde_json::json!({"kind": "color", "min": min, "max": max, "default": default})
                    }
                    Kind::Bool { default } => serde_json::json!({"kind": "bool", "default": default}),
                    Kind::Eta => serde_json::json!({"kind": "eta", "min": 0.001, "max": 100.0}),
                    Kind::Choice { options, default } => {
                        serde_json::json!({"kind": "choice", "options": options, "default": default})
                    }
                    Kind::Object { types } => serde_json::json!({"kind": "object", "types": types}),
                    Kind::List => serde_json::json!({"kind": "list"}),
                    Kind::File => serde_json::json!({"kind": "file"}),
                };
                if let (Some(o), serde_json::Value::Object(e)) = (v.as_object_mut(), extra) {
                    o.extend(e);
                }
                v
            })
            .collect();
        let example: serde_json::Value = serde_json::from_str(m.example).unwrap_or(serde_json::Value::Null);
        let v = serde_json::json!({"name": m.name, "summary": m.summary, "params": params, "example": example});
        list.append(json_to_py(py, &v)?)?;
    }
    Ok(list)
}

/// The built-in gallery (what `brdfkit check` runs by default): {name: description dict}.
#[pyfunction]
pub fn gallery<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, json) in brdfkit::catalog::GALLERY {
        let v: serde_json::Value = serde_json::from_str(json).map_err(|e| value_error(e.to_string()))?;
        d.set_item(name, json_to_py(py, &v)?)?;
    }
    Ok(d)
}
