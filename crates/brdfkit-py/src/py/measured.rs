//! `brdfkit.MerlTable` (MERL `.binary` tables) and `brdfkit.tabulate`.

use super::material::Material;
use super::value_error;
use brdfkit::TransportMode;
use brdfkit::measured::merl::{BINS, PHI_D_RES, SCALE, THETA_D_RES, THETA_H_RES};
use brdfkit::measured::tabulate::tabulate_fn;
use numpy::ndarray::{Array4, ArrayView4, Ix4};
use numpy::{IntoPyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::Path;
use std::sync::Arc;

/// A MERL BRDF table (Matusik et al. 2003): 90 theta_h x 90 theta_d x 180 phi_d bins of RGB.
#[pyclass(frozen, module = "brdfkit", name = "MerlTable")]
pub struct MerlTable {
    pub table: Arc<brdfkit::measured::MerlTable>,
    /// The file it was read from or last saved to, if any.
    pub path: Option<String>,
}

#[pymethods]
impl MerlTable {
    /// Read a MERL `.binary` file.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<MerlTable> {
        let t = py.detach(|| brdfkit::measured::MerlTable::read(&path)).map_err(value_error)?;
        Ok(MerlTable { table: Arc::new(t), path: Some(path.display().to_string()) })
    }

    /// A table from BRDF values of shape (3, 90, 90, 180) (channel, theta_h, theta_d,
    /// phi_d), as `values` gives them; NaN or a negative value marks a missing bin.
    #[staticmethod]
    fn from_values(values: &Bound<'_, PyAny>) -> PyResult<MerlTable> {
        let shape_err = || {
            value_error(format!(
                "values must be an array of shape (3, {THETA_H_RES}, {THETA_D_RES}, {PHI_D_RES}) of float32 or float64"
            ))
        };
        let arr = values.cast::<PyUntypedArray>().map_err(|_| shape_err())?;
        if arr.shape() != [3, THETA_H_RES, THETA_D_RES, PHI_D_RES] {
            return Err(shape_err());
        }
        let py = values.py();
        let borrow = |e: numpy::BorrowError| value_error(format!("values: {e}"));
        let bytes = if arr.dtype().is_equiv_to(&numpy::dtype::<f64>(py)) {
            let a = arr.cast::<PyArrayDyn<f64>>()?.try_readonly().map_err(borrow)?;
            encode_view(a.as_array().into_dimensionality::<Ix4>().map_err(|_| shape_err())?)
        } else if arr.dtype().is_equiv_to(&numpy::dtype::<f32>(py)) {
            let a = arr.cast::<PyArrayDyn<f32>>()?.try_readonly().map_err(borrow)?;
            encode_view(a.as_array().into_dimensionality::<Ix4>().map_err(|_| shape_err())?)
        } else {
            return Err(shape_err());
        };
        let t = brdfkit::measured::MerlTable::from_bytes(&bytes, "values").map_err(value_error)?;
        Ok(MerlTable { table: Arc::new(t), path: None })
    }

    /// Write the table as a MERL `.binary` file (through a temporary file renamed into place).
    fn save(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let t = self.table.clone();
        py.detach(|| t.write(&path)).map_err(value_error)
    }

    /// The BRDF values, scale applied, as a new read-only float64 array of shape (3, 90, 90,
    /// 180): channel, theta_h, theta_d, phi_d bin; NaN where a bin has no data.
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let stored = self.table.stored_values();
        let mut v = vec![0f64; 3 * BINS];
        for (c, block) in v.chunks_exact_mut(BINS).enumerate() {
            for (slot, s) in block.iter_mut().zip(stored) {
                *slot = if s[c] < 0.0 { f64::NAN } else { s[c] as f64 * SCALE[c] };
            }
        }
        let a =
            Array4::from_shape_vec((3, THETA_H_RES, THETA_D_RES, PHI_D_RES), v).expect("table shape").into_pyarray(py);
        a.call_method1("setflags", (false,))?;
        Ok(a.into_any())
    }

    /// Bins with a missing channel.
    #[getter]
    fn missing_bins(&self) -> usize {
        self.table.missing_bins()
    }

    /// The file it was read from, or None for a table made in memory.
    #[getter]
    fn path(&self) -> Option<String> {
        self.path.clone()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<MerlTable>() {
            Ok(o) => *o.get().table == *self.table,
            Err(_) => false,
        }
    }

    fn __repr__(&self) -> String {
        match &self.path {
            Some(p) => format!("brdfkit.MerlTable('{p}', {} missing bins)", self.table.missing_bins()),
            None => format!("brdfkit.MerlTable(<in memory>, {} missing bins)", self.table.missing_bins()),
        }
    }
}

/// The `.binary` encoding of values indexed (channel, theta_h, theta_d, phi_d).
fn encode_view<T: Copy + Into<f64>>(v: ArrayView4<'_, T>) -> Vec<u8> {
    encode(|c, i| v[[c, i / (THETA_D_RES * PHI_D_RES), (i / PHI_D_RES) % THETA_D_RES, i % PHI_D_RES]].into())
}

/// The `.binary` encoding of BRDF values `value(channel, bin index)`: NaN or negative is -1
/// (missing), the rest divided by MERL's scale.
fn encode(value: impl Fn(usize, usize) -> f64) -> Vec<u8> {
    let mut out = Vec::with_capacity(12 + 24 * BINS);
    for d in [THETA_H_RES, THETA_D_RES, PHI_D_RES] {
        out.extend_from_slice(&(d as i32).to_le_bytes());
    }
    for (c, scale) in SCALE.iter().enumerate() {
        for i in 0..BINS {
            let v = value(c, i);
            let x = if v.is_nan() || v < 0.0 { -1.0 } else { v / scale };
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    out
}

/// Tabulate a material into a MERL table (`brdfkit tabulate MATERIAL`): f at each bin's
/// centre; bins whose centre lies below the horizon are missing.
#[pyfunction]
pub fn tabulate(py: Python<'_>, material: &Bound<'_, PyAny>) -> PyResult<MerlTable> {
    let m = Material::from_any(material)?;
    let bsdf = m.bsdf.clone();
    let (table, _) = py.detach(|| tabulate_fn(&|wo, wi| bsdf.f(wo, wi, TransportMode::Radiance)));
    Ok(MerlTable { table: Arc::new(table), path: None })
}

/// Read a linear-RGB OpenEXR image (what `brdfkit render --out F.exr` writes) as an (H, W, 3)
/// float32 array.
#[pyfunction]
pub fn read_exr<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let img = brdfkit_render::Image::read_exr(Path::new(&path)).map_err(value_error)?;
    Ok(super::render::image_array(py, &img))
}
