//! numpy arrays in: rows of 3 (or `width`) numbers, float32 or float64, any strides, a single
//! row broadcast against many; and the checks that name the argument.

use super::value_error;
use numpy::ndarray::{ArrayView2, Axis, Ix2};
use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A borrowed input array, kept alive (and borrowed read-only) while its rows are read.
pub enum Held<'py> {
    F32(PyReadonlyArrayDyn<'py, f32>),
    F64(PyReadonlyArrayDyn<'py, f64>),
}

/// An input argument: its array and how many rows it has (1 for a single row, which
/// broadcasts).
pub struct Input<'py> {
    held: Held<'py>,
    pub rows: usize,
    pub name: &'static str,
    width: usize,
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!("({})", s.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// Read `x` (an ndarray, or a sequence of numbers that `numpy.asarray(x, float64)` accepts) as
/// rows of `width` numbers: shape (N, width) or (width,), dtype float32 or float64.
pub fn input<'py>(py: Python<'py>, x: &Bound<'py, PyAny>, name: &'static str, width: usize) -> PyResult<Input<'py>> {
    let want = format!("{name} must be an array of shape (N, {width}) or ({width},) of float32 or float64");
    let arr: Bound<'py, PyUntypedArray> = match x.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let a = py
                .import("numpy")?
                .call_method1("asarray", (x, "float64"))
                .map_err(|e| value_error(format!("{want}: {e}")))?;
            a.cast_into::<PyUntypedArray>().map_err(|_| value_error(want.clone()))?
        }
    };
    let shape = arr.shape().to_vec();
    let rows = match shape.as_slice() {
        [w] if *w == width => 1,
        [n, w] if *w == width => *n,
        _ => return Err(value_error(format!("{want}, got shape {}", shape_text(&shape)))),
    };
    let dt = arr.dtype();
    let held = if dt.is_equiv_to(&numpy::dtype::<f32>(py)) {
        let a = arr.cast::<PyArrayDyn<f32>>()?;
        Held::F32(a.try_readonly().map_err(|e| value_error(format!("{name}: {e}")))?)
    } else if dt.is_equiv_to(&numpy::dtype::<f64>(py)) {
        let a = arr.cast::<PyArrayDyn<f64>>()?;
        Held::F64(a.try_readonly().map_err(|e| value_error(format!("{name}: {e}")))?)
    } else {
        return Err(value_error(format!("{name} must be float32 or float64, got dtype {dt}")));
    };
    Ok(Input { held, rows, name, width })
}

impl Input<'_> {
    pub fn is_f64(&self) -> bool {
        matches!(self.held, Held::F64(_))
    }

    /// A view of the rows that can cross threads.
    pub fn src(&self) -> Src<'_> {
        fn two<T>(v: numpy::ndarray::ArrayViewD<'_, T>) -> ArrayView2<'_, T> {
            if v.ndim() == 1 {
                v.into_dimensionality::<numpy::ndarray::Ix1>().expect("1-D").insert_axis(Axis(0))
            } else {
                v.into_dimensionality::<Ix2>().expect("2-D")
            }
        }
        let data = match &self.held {
            Held::F32(a) => {
                let v = two(a.as_array());
                match v.to_slice() {
                    Some(s) => Data::F32(s),
                    None => Data::S32(v),
                }
            }
            Held::F64(a) => {
                let v = two(a.as_array());
                match v.to_slice() {
                    Some(s) => Data::F64(s),
                    None => Data::S64(v),
                }
            }
        };
        Src { data, one: self.rows == 1, width: self.width }
    }
}

enum Data<'a> {
    F32(&'a [f32]),
    F64(&'a [f64]),
    S32(ArrayView2<'a, f32>),
    S64(ArrayView2<'a, f64>),
}

/// Rows of an input, read from any thread; a single row broadcasts.
pub struct Src<'a> {
    data: Data<'a>,
    one: bool,
    width: usize,
}

impl Src<'_> {
    /// Element `j` of row `k` (row 0 for a broadcast row), as f32.
    #[inline(always)]
    pub fn get32(&self, k: usize, j: usize) -> f32 {
        let k = if self.one { 0 } else { k };
        match &self.data {
            Data::F32(s) => s[k * self.width + j],
            Data::F64(s) => s[k * self.width + j] as f32,
            Data::S32(v) => v[[k, j]],
            Data::S64(v) => v[[k, j]] as f32,
        }
    }

    /// Element `j` of row `k`, as f64.
    #[inline(always)]
    pub fn get64(&self, k: usize, j: usize) -> f64 {
        let k = if self.one { 0 } else { k };
        match &self.data {
            Data::F32(s) => s[k * self.width + j] as f64,
            Data::F64(s) => s[k * self.width + j],
            Data::S32(v) => v[[k, j]] as f64,
            Data::S64(v) => v[[k, j]],
        }
    }

    /// The C-contiguous float32 data, when that is what the array is.
    pub fn f32_slice(&self) -> Option<&[f32]> {
        match &self.data {
            Data::F32(s) if !self.one => Some(s),
            _ => None,
        }
    }

    pub fn row64(&self, k: usize) -> [f64; 3] {
        [self.get64(k, 0), self.get64(k, 1), self.get64(k, 2)]
    }
}

/// The common number of rows of several inputs: each has N rows or one.
pub fn broadcast(inputs: &[&Input<'_>]) -> PyResult<usize> {
    let mut n = 1;
    let mut by: Option<&Input> = None;
    for i in inputs {
        if i.rows == 1 {
            continue;
        }
        match by {
            None => {
                n = i.rows;
                by = Some(i);
            }
            Some(b) if i.rows != n => {
                return Err(value_error(format!(
                    "{} has {} rows and {} has {}: they must have the same number of rows, or one of them a single row",
                    b.name, b.rows, i.name, i.rows
                )));
            }
            Some(_) => {}
        }
    }
    Ok(n)
}

/// What is wrong with a direction of an input: `None` when it is finite and not zero.
pub fn direction_problem(v: [f64; 3]) -> Option<&'static str> {
    if !v.iter().all(|c| c.is_finite()) {
        Some("is not finite")
    } else if v[0] * v[0] + v[1] * v[1] + v[2] * v[2] == 0.0 {
        Some("has zero length and cannot be normalised")
    } else {
        None
    }
}

/// The first bad direction of `src` (its first `n` rows), as a ValueError naming it.
fn bad_direction(src: &Src, name: &str, n: usize) -> Option<PyErr> {
    let n = if src.one { 1 } else { n };
    for k in 0..n {
        let v = src.row64(k);
        if let Some(p) = direction_problem(v) {
            let at = if src.one { name.to_string() } else { format!("{name}[{k}]") };
            return Some(value_error(format!("{at} {p} (got [{}, {}, {}])", v[0], v[1], v[2])));
        }
    }
    None
}

/// The error for the first bad direction among the inputs (in argument order).
pub fn bad_directions(srcs: &[(&Src, &str)], n: usize) -> PyErr {
    srcs.iter()
        .find_map(|(s, name)| bad_direction(s, name, n))
        .unwrap_or_else(|| value_error("a direction is not finite or has zero length"))
}
