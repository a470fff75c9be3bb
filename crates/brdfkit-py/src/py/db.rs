//! `brdfkit.db`: the data-driven model, as the `brdfkit db` subcommands: build, info, project,
//! reconstruct, error, directions, compare, map, traits, classify and navigate.

use super::measured::MerlTable;
use super::{json_to_py, value_error};
use brdfkit_datadriven::embed::{EmbedOptions, check_dims, leave_one_out, random_validity};
use brdfkit_datadriven::metrics::errors_by_components;
use brdfkit_datadriven::pictures::{SphereStyle, model_map};
use brdfkit_datadriven::source::Source;
use brdfkit_datadriven::traits::{Labels, TraitSet, navigate};
use brdfkit_datadriven::{BuildOptions, Mapping, Model, Progress, sparse};
use numpy::IntoPyArray;
use numpy::ndarray::{Array1, Array2};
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
    let p: PathBuf = obj.extract().map_err(|_| value_error("table must be a MerlTable or a .binary path"))?;
    let t = brdfkit::measured::MerlTable::read(&p).map_err(value_error)?;
    Ok((Arc::new(t), p.display().to_string()))
}

impl DbModel {
    fn k(&self, components: Option<usize>) -> PyResult<usize> {
        match components {
            None => Ok(self.model.k),
            Some(0) => Err(value_error("components must be at least 1")),
            Some(k) if k > self.model.k => Err(value_error(format!(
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
            let c = model.project_mapped(&x, model.k).map_err(value_error)?;
            e.encode(&c[..e.input_dim])
        } else {
            model.project_mapped(&x, k).map_err(value_error)?
        };
        Ok(Array1::from_vec(coords).into_pyarray(py).into_any())
    }

    /// The table of coordinates (on the first components, or in the embedding with
    /// `embedded`), as `brdfkit db reconstruct --coords` writes it.
    #[pyo3(signature = (coords, embedded = false))]
    fn reconstruct(&self, coords: Vec<f64>, embedded: bool) -> PyResult<MerlTable> {
        let model = &self.model;
        if !coords.iter().all(|c| c.is_finite()) {
            return Err(value_error("coords must be finite numbers"));
        }
        let c = if embedded {
            let e = model.embedding.as_ref().ok_or_else(|| self.no_embedding())?;
            if coords.len() != e.dim {
                return Err(value_error(format!("{} coordinates, the embedding has {}", coords.len(), e.dim)));
            }
            e.decode(&coords)
        } else {
            if coords.is_empty() || coords.len() > model.k {
                return Err(value_error(format!("{} coordinates, the model has 1 to {}", coords.len(), model.k)));
            }
            coords
        };
        let rho = model.decode(&c).map_err(value_error)?;
        Ok(MerlTable { table: Arc::new(model.to_table(&rho)), path: None })
    }

    /// The errors of reconstructing a table from its first k coordinates, k = 0 (the mean table)
    /// to `components`, as `brdfkit db error --json` gives them: a list of dicts with
    /// "components", "mapped" (RMS in the mapped space), "ngan" and "log".
    fn errors<'py>(&self, py: Python<'py>, table: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (t, name) = table_of(table)?;
        let model = &self.model;
        let rho = model.values_of_table(&t, &name).map_err(value_error)?;
        let errs = py.detach(|| errors_by_components(model, &rho)).map_err(value_error)?;
        let v: Vec<serde_json::Value> = errs
            .iter()
            .enumerate()
            .map(|(k, e)| serde_json::json!({"components": k, "mapped": e.mapped, "ngan": e.ngan, "log": e.log}))
            .collect();
        json_to_py(py, &serde_json::Value::Array(v))
    }

    /// Measurement directions that determine a material's first `components` coordinates best
    /// (`brdfkit db directions`): Directions(directions (n, 6) float64 rows wi_x, wi_y, wi_z,
    /// wo_x, wo_y, wo_z at bin centres, condition, random_condition), the condition numbers of
    /// the chosen design and of as many random bins.
    #[pyo3(signature = (n, components = None, lambda_ = 0.01, candidates = 4000, seed = 0))]
    fn directions<'py>(
        &self,
        py: Python<'py>,
        n: usize,
        components: Option<usize>,
        lambda_: f64,
        candidates: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let k = self.k(components)?;
        if n == 0 || n > 100_000 {
            return Err(value_error(format!("n must be in [1, 100000], got {n}")));
        }
        if !(lambda_ > 0.0 && lambda_.is_finite()) {
            return Err(value_error(format!("lambda_ must be a positive number, got {lambda_}")));
        }
        if candidates < n || candidates > 1_000_000 {
            return Err(value_error(format!("candidates must be in [n, 1000000], got {candidates}")));
        }
        let model = &self.model;
        let p = py.detach(|| sparse::propose(model, n, k, lambda_, candidates, seed)).map_err(value_error)?;
        let mut d = Array2::<f64>::zeros((p.directions.len(), 6));
        for (r, (wi, wo)) in p.directions.iter().enumerate() {
            for (c, v) in [wi.x, wi.y, wi.z, wo.x, wo.y, wo.z].into_iter().enumerate() {
                d[(r, c)] = v;
            }
        }
        py.import("brdfkit._types")?.getattr("Directions")?.call1((d.into_pyarray(py), p.condition, p.random_condition))
    }

    /// The nonlinear embedding against PCA (`brdfkit db compare --json`): leave-one-out over
    /// the database at each dimension of `dims`, and the validity of `random` points drawn from
    /// each space (0: skip it). A dict with "leave_one_out" and "random_points".
    #[pyo3(signature = (dims = vec![5, 10, 15], random = 100, seed = 0))]
    fn compare<'py>(&self, py: Python<'py>, dims: Vec<usize>, random: usize, seed: u64) -> PyResult<Bound<'py, PyAny>> {
        let model = &self.model;
        check_dims(model, &dims).map_err(|e| value_error(format!("dims: {e}")))?;
        if random > 100_000 {
            return Err(value_error(format!("random must be at most 100000, got {random}")));
        }
        let (loo, validity) = py
            .detach(|| {
                let coords = model.coordinate_matrix(model.rank());
                let loo = leave_one_out(&coords, model.k, &dims, model.columns(), &Progress::none());
                let validity = if random > 0 {
                    random_validity(model, &dims, random, seed, &Progress::none())
                } else {
                    Ok(Vec::new())
                };
                validity.map(|v| (loo, v))
            })
            .map_err(value_error)?;
        json_to_py(py, &serde_json::json!({"leave_one_out": loo, "random_points": validity}))
    }

    /// Write the map of the model's materials (`brdfkit db map`): each material's sphere at its
    /// first two coordinates, or embedding coordinates with `embedded`, as a PNG.
    #[pyo3(signature = (out, embedded = false, width = 1400, height = 1000, cell = 72, spp = 16))]
    #[allow(clippy::too_many_arguments)]
    fn map(
        &self,
        py: Python<'_>,
        out: PathBuf,
        embedded: bool,
        width: usize,
        height: usize,
        cell: usize,
        spp: usize,
    ) -> PyResult<()> {
        if out.extension().and_then(|e| e.to_str()) != Some("png") {
            return Err(value_error(format!("out '{}' must end in .png", out.display())));
        }
        for (name, v, lo, hi) in [
            ("width", width, 200, 8000),
            ("height", height, 200, 8000),
            ("cell", cell, 16, 512),
            ("spp", spp, 1, 1 << 16),
        ] {
            if !(lo..=hi).contains(&v) {
                return Err(value_error(format!("{name} must be in [{lo}, {hi}], got {v}")));
            }
        }
        let model = &self.model;
        let pic = py
            .detach(|| model_map(model, embedded, (width, height), SphereStyle { cell, spp }))
            .map_err(value_error)?;
        pic.save_png(&out).map_err(value_error)
    }

    /// Train one linear SVM a trait (`brdfkit db traits`) from a CSV of labels (header
    /// material,trait1,...; one row a material with yes, no or unclear) on the first
    /// `components` coordinates; saved to `out` when given.
    #[pyo3(signature = (labels, components = 5, c = 1.0, custom_traits = false, out = None))]
    fn traits(
        &self,
        py: Python<'_>,
        labels: PathBuf,
        components: usize,
        c: f64,
        custom_traits: bool,
        out: Option<PathBuf>,
    ) -> PyResult<Traits> {
        let model = &self.model;
        if components == 0 || components > model.rank() {
            return Err(value_error(format!("components must be in [1, {}], got {components}", model.rank())));
        }
        let name = labels.display().to_string();
        let text = std::fs::read_to_string(&labels)
            .map_err(|e| value_error(format!("cannot read '{name}': {}", brdfkit::material::io_reason(&e))))?;
        let labels = Labels::parse(&text, &name, model, custom_traits).map_err(value_error)?;
        let set =
            py.detach(|| TraitSet::train(model, &labels, components, c, &Progress::none())).map_err(value_error)?;
        let traits = Traits { set, model: model.clone() };
        if let Some(p) = &out {
            traits.save(p.clone())?;
        }
        Ok(traits)
    }

    /// Each trained trait's SVM decision value for a table (`brdfkit db classify`): a dict
    /// trait -> value, positive where the trait is present.
    fn classify<'py>(
        &self,
        py: Python<'py>,
        table: &Bound<'py, PyAny>,
        traits: &Traits,
    ) -> PyResult<Bound<'py, PyAny>> {
        let set = traits.for_model(&self.model)?;
        let (t, name) = table_of(table)?;
        let rho = self.model.values_of_table(&t, &name).map_err(value_error)?;
        let d = pyo3::types::PyDict::new(py);
        for (t, s) in set.classify(&self.model, &rho).map_err(value_error)? {
            d.set_item(&t.name, s)?;
        }
        Ok(d.into_any())
    }

    /// Move a material along a trait (`brdfkit db navigate`): from `table` (a MerlTable or a
    /// .binary path) or the database's `material`, `amount` units of the trait's decision value
    /// in `steps` steps (through the embedding with `manifold`). A list of NavigationStep(table,
    /// score, max_albedo, energy_scale, clamped_negative), one a step.
    #[pyo3(signature = (traits, trait_name, amount, table = None, material = None, steps = 1, manifold = false))]
    #[allow(clippy::too_many_arguments)]
    fn navigate<'py>(
        &self,
        py: Python<'py>,
        traits: &Traits,
        trait_name: &str,
        amount: f64,
        table: Option<&Bound<'py, PyAny>>,
        material: Option<&str>,
        steps: usize,
        manifold: bool,
    ) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let model = &self.model;
        let set = traits.for_model(model)?;
        let t = set.get(trait_name).map_err(value_error)?;
        let start = match (table, material) {
            (Some(table), None) => {
                let (t, name) = table_of(table)?;
                let rho = model.values_of_table(&t, &name).map_err(value_error)?;
                model.project_mapped(&model.map(&rho), model.k).map_err(value_error)?
            }
            (None, Some(m)) => {
                let i = model.index_of(m).ok_or_else(|| value_error(format!("material '{m}' is not in the model")))?;
                model.coords_of(i)[..model.k].to_vec()
            }
            _ => return Err(value_error("give a table or a material name to start from, not both")),
        };
        let out = py.detach(|| navigate(model, &set, t, &start, amount, steps, manifold)).map_err(value_error)?;
        let step = py.import("brdfkit._types")?.getattr("NavigationStep")?;
        out.into_iter()
            .map(|s| {
                let table = MerlTable { table: Arc::new(model.to_table(&s.rho)), path: None };
                step.call1((table, s.score, s.max_albedo, s.energy_scale, s.clamped_negative))
            })
            .collect()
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
        value_error(format!(
            "'{}' has no embedding (build it with embed=D)",
            self.path.as_deref().unwrap_or("the model")
        ))
    }
}

/// Perceptual traits trained on a model (`brdfkit db traits`): one linear SVM a trait over the
/// model's first coordinates, as TRAITS.json holds them.
#[pyclass(frozen, module = "brdfkit.db", name = "Traits")]
pub struct Traits {
    set: TraitSet,
    model: Arc<Model>,
}

impl Traits {
    /// The set, checked against `model` when it is not the model it was trained or read with.
    fn for_model(&self, model: &Arc<Model>) -> PyResult<TraitSet> {
        if Arc::ptr_eq(&self.model, model) {
            return Ok(self.set.clone());
        }
        let text = serde_json::to_string(&self.set).map_err(value_error)?;
        TraitSet::parse(&text, "traits", model).map_err(value_error)
    }
}

#[pymethods]
impl Traits {
    /// Read TRAITS.json (`brdfkit db traits --out`) for `model`.
    #[staticmethod]
    fn load(path: PathBuf, model: &DbModel) -> PyResult<Traits> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| value_error(format!("cannot read '{name}': {}", brdfkit::material::io_reason(&e))))?;
        let set = TraitSet::parse(&text, &name, &model.model).map_err(value_error)?;
        Ok(Traits { set, model: model.model.clone() })
    }

    /// The trait names, in the file's order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.set.traits.iter().map(|t| t.name.clone()).collect()
    }

    /// The coordinates the SVMs read.
    #[getter]
    fn components(&self) -> usize {
        self.set.components
    }

    /// Every trait with its label counts, leave-one-out accuracy (None when untrained) and why
    /// it is untrained: a list of dicts, as `brdfkit db traits` prints them.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<serde_json::Value> = self
            .set
            .traits
            .iter()
            .map(|t| {
                serde_json::json!({"name": t.name, "yes": t.yes, "no": t.no, "loo_accuracy": t.loo_accuracy, "untrained": t.untrained})
            })
            .collect();
        json_to_py(py, &serde_json::Value::Array(v))
    }

    /// Write TRAITS.json (through a temporary file).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        let json = serde_json::to_string_pretty(&self.set).map_err(value_error)?;
        brdfkit_render::image::write_atomic(&path, json.as_bytes()).map_err(value_error)
    }

    fn __repr__(&self) -> String {
        let trained = self.set.traits.iter().filter(|t| t.untrained.is_none()).count();
        format!(
            "brdfkit.db.Traits({} traits, {trained} trained, {} components)",
            self.set.traits.len(),
            self.set.components
        )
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
    let mapping = Mapping::from_name(mapping)
        .ok_or_else(|| value_error(format!("mapping '{mapping}': must be one of {}", Mapping::NAMES.join(", "))))?;
    if components == 0 {
        return Err(value_error("components must be at least 1"));
    }
    let src = Source::open(&source, &exclude).map_err(value_error)?;
    if let Some(d) = embed
        && (d == 0 || d > components.min(src.len() - 1) || d + 2 > src.len())
    {
        return Err(value_error(format!(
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
