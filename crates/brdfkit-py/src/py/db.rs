//! `brdfkit.db`: the data-driven model (`brdfkit db build | info | project | reconstruct`).

use super::measured::MerlTable;
use super::{json_to_py, value_error};
use brdfkit_datadriven::embed::EmbedOptions;
use brdfkit_datadriven::source::Source;
use brdfkit_datadriven::{BuildOptions, Mapping, Model, Progress};
use numpy::IntoPyArray;
use numpy::ndarray::Array1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

fn nums(v: &[f64]) -> serde_json::Value {
    serde_json::Value::Array(
        v.iter().map(|&x| serde_json::Number::from_f64(x).map(Into::into).unwrap_or_default()).collect(),
    )
}

/// A data-driven reflectance model (Matusik et al. 2003): the SVD of a database of MERL tables
/// under a mapping, with an optional nonlinear embedding.
#[pyclass(frozen, module = "brdfkit.db", name = "Model")]
pub struct DbModel {
    model: Arc<Model>,
    path: Option<String>,
}

/// A table argument: a MerlTable or the path of a .binary file.
fn table_of(obj: &Bound<'_, PyAny>) -> PyResult<(Arc<brdfkit::measured::MerlTable>, String)> {
    if let Ok(t) = obj.cast::<MerlTable>() {
        let t = t.get();
        return Ok((t.table.clone(), t.path.clone().unwrap_or_else(|| "a MerlTable in memory".into())));
    }
    let p: PathBuf = obj.extract().map_err(|_| PyValueError::new_err("table must be a MerlTable or a .binary path"))?;
    let t = brdfkit::measured::MerlTable::read(&p).map_err(value_error)?;
    Ok((Arc::new(t), p.display().to_string()))
}

impl DbModel {
    fn k(&self, components: Option<usize>) -> PyResult<usize> {
        match components {
            None => Ok(self.model.k),
            Some(0) => Err(PyValueError::new_err("components must be at least 1")),
            Some(k) if k > self.model.k => Err(PyValueError::new_err(format!(
                "components {k}: the model keeps {} components (rebuild with more)",
                self.model.k
            ))),
            Some(k) => Ok(k),
        }
    }
}

#[pymethods]
impl DbModel {
    /// Read a model file (`brdfkit db build --out`).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<DbModel> {
        let m = Model::load(&path).map_err(value_error)?;
        Ok(DbModel { model: Arc::new(m), path: Some(path.display().to_string()) })
    }

    /// The material names, in the order of their coordinates.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.model.names.clone()
    }

    /// Components kept.
    #[getter]
    fn components(&self) -> usize {
        self.model.k
    }

    /// What `brdfkit db info --json` prints, as a dict.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = &self.model;
        let v = serde_json::json!({
            "materials": m.names,
            "mapping": m.mapping.name(),
            "components": m.k,
            "bins_used": m.bins.len(),
            "bins_left_out": {
                "never_measured": m.left_out.never_measured,
                "invalid": m.left_out.invalid,
                "invalid_per_table": m.left_out.invalid_per_table,
            },
            "singular_values": nums(&m.singular_values),
            "cumulative_explained_variance": nums(&m.cumulative_variance()),
            "source": m.source,
            "embedding": m.embedding.as_ref().map(|e| serde_json::to_value(e.meta()).unwrap_or_default()),
        });
        json_to_py(py, &v)
    }

    /// The coordinates of a table (a MerlTable or a .binary path) on the first `components`
    /// components, or in the embedding (`brdfkit db project`).
    #[pyo3(signature = (table, components = None, embedded = false))]
    fn project<'py>(
        &self,
        py: Python<'py>,
        table: &Bound<'py, PyAny>,
        components: Option<usize>,
        embedded: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let k = self.k(components)?;
        let (t, name) = table_of(table)?;
        let model = &self.model;
        let rho = model.values_of_table(&t, &name).map_err(value_error)?;
        let x = model.map(&rho);
        let coords = if embedded {
            let e = model.embedding.as_ref().ok_or_else(|| self.no_embedding())?;
            let c = model.project_mapped(&x, model.k);
            e.encode(&c[..e.input_dim])
        } else {
            model.project_mapped(&x, k)
        };
        Ok(Array1::from_vec(coords).into_pyarray(py).into_any())
    }

    /// The table of coordinates (on the first components, or in the embedding with
    /// `embedded`), as `brdfkit db reconstruct --coords` writes it.
    #[pyo3(signature = (coords, embedded = false))]
    fn reconstruct(&self, coords: Vec<f64>, embedded: bool) -> PyResult<MerlTable> {
        let model = &self.model;
        if !coords.iter().all(|c| c.is_finite()) {
            return Err(PyValueError::new_err("coords must be finite numbers"));
        }
        let c = if embedded {
            let e = model.embedding.as_ref().ok_or_else(|| self.no_embedding())?;
            if coords.len() != e.dim {
                return Err(PyValueError::new_err(format!(
                    "{} coordinates, the embedding has {}",
                    coords.len(),
                    e.dim
                )));
            }
            e.decode(&coords)
        } else {
            if coords.is_empty() || coords.len() > model.k {
                return Err(PyValueError::new_err(format!(
                    "{} coordinates, the model has 1 to {}",
                    coords.len(),
                    model.k
                )));
            }
            coords
        };
        let rho = model.decode(&c);
        Ok(MerlTable { table: Arc::new(model.to_table(&rho)), path: None })
    }

    /// Save the model (safetensors).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.model.save(&path).map_err(value_error)
    }

    fn __repr__(&self) -> String {
        format!(
            "brdfkit.db.Model({}, {} materials, {} components, mapping {})",
            self.path.as_deref().unwrap_or("<in memory>"),
            self.model.n(),
            self.model.k,
            self.model.mapping.name()
        )
    }
}

impl DbModel {
    fn no_embedding(&self) -> PyErr {
        PyValueError::new_err(format!(
            "'{}' has no embedding (build it with embed=D)",
            self.path.as_deref().unwrap_or("the model")
        ))
    }
}

/// Build a model from a folder of MERL tables or a .jsonl of {"name", "material"} lines, as
/// `brdfkit db build SOURCE`; saved to `out` when given.
#[pyfunction]
#[pyo3(signature = (source, out = None, mapping = "nielsen", components = 45, embed = None, exclude = Vec::new()))]
pub fn build(
    py: Python<'_>,
    source: PathBuf,
    out: Option<PathBuf>,
    mapping: &str,
    components: usize,
    embed: Option<usize>,
    exclude: Vec<String>,
) -> PyResult<DbModel> {
    let mapping = Mapping::from_name(mapping).ok_or_else(|| {
        PyValueError::new_err(format!("mapping '{mapping}': must be one of {}", Mapping::NAMES.join(", ")))
    })?;
    if components == 0 {
        return Err(PyValueError::new_err("components must be at least 1"));
    }
    let src = Source::open(&source, &exclude).map_err(value_error)?;
    if let Some(d) = embed
        && (d == 0 || d > components.min(src.len() - 1) || d + 2 > src.len())
    {
        return Err(PyValueError::new_err(format!(
            "embed {d}: must be in [1, {}] for {} tables and {} components",
            components.min(src.len() - 1).min(src.len().saturating_sub(2)),
            src.len(),
            components
        )));
    }
    let opts = BuildOptions { mapping, components, embed: embed.map(EmbedOptions::new) };
    let (model, _) = py.detach(|| Model::build(&src, &opts, &Progress::none())).map_err(value_error)?;
    if let Some(p) = &out {
        model.save(p).map_err(value_error)?;
    }
    Ok(DbModel { model: Arc::new(model), path: out.map(|p| p.display().to_string()) })
}
