//! Result arrays whose memory is reused.
//!
//! A new numpy array of 10^7 rows is 120 MB of fresh pages, which the kernel zeroes at first
//! touch: in a profile of `m.eval` without `out=`, page clearing took 29% of the time and the
//! batch loop 42%. The allocator hands such a block back to the system when numpy frees it, so a
//! loop of `f = m.eval(wo, wi)` pays that on every call. A large result array is therefore backed
//! by a buffer that goes back to this pool when numpy frees the array, and the next call of the
//! same size takes it again: its pages are already mapped.
//!
//! Only large buffers (at least `MIN_BYTES`) are kept, at most `MAX_KEPT` of them and
//! `MAX_KEPT_BYTES` in all, the oldest going first; smaller results come from numpy's own
//! allocator. A kept buffer is only memory that a freed array held a moment before.

use numpy::PyArrayDyn;
use numpy::ndarray::{ArrayViewD, IxDyn};
use pyo3::prelude::*;
use std::sync::Mutex;

/// Results smaller than this come from numpy's allocator.
const MIN_BYTES: usize = 4 << 20;
/// The most buffers the pool keeps.
const MAX_KEPT: usize = 2;
/// The most bytes the pool keeps.
const MAX_KEPT_BYTES: usize = 1 << 30;

/// A buffer: an anonymous map (page-aligned, its pages zeroed by the kernel at first touch,
/// advised to use huge pages as numpy's own large allocations are) holding `len` numbers of
/// `size` bytes.
struct Buf {
    map: memmap2::MmapMut,
    size: usize,
    len: usize,
}

impl Buf {
    fn bytes(&self) -> usize {
        self.size * self.len
    }
}

static POOL: Mutex<Vec<Buf>> = Mutex::new(Vec::new());

/// An element type of the result arrays.
pub trait Pooled: numpy::Element + Copy + Send {}
impl Pooled for f32 {}
impl Pooled for f64 {}

/// A kept buffer of `len` numbers of `size` bytes, or a new one.
fn take(size: usize, len: usize) -> PyResult<Buf> {
    let kept = {
        let mut pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
        pool.iter().position(|b| b.size == size && b.len == len).map(|k| pool.remove(k))
    };
    if let Some(b) = kept {
        return Ok(b);
    }
    let map = memmap2::MmapMut::map_anon(size * len)
        .map_err(|e| pyo3::exceptions::PyMemoryError::new_err(format!("cannot allocate {} bytes: {e}", size * len)))?;
    #[cfg(target_os = "linux")]
    let _ = map.advise(memmap2::Advice::HugePage); // advice only: without it the pages are 4 KiB
    Ok(Buf { map, size, len })
}

fn give_back(b: Buf) {
    if b.bytes() > MAX_KEPT_BYTES {
        return;
    }
    let mut pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
    pool.push(b);
    while pool.len() > MAX_KEPT || pool.iter().map(Buf::bytes).sum::<usize>() > MAX_KEPT_BYTES {
        pool.remove(0);
    }
}

/// The owner of a result array's memory (the array's base object): it returns the buffer to
/// the pool when numpy frees the array.
#[pyclass(frozen, module = "brdfkit")]
pub struct Recycled {
    buf: Option<Buf>,
}

impl Drop for Recycled {
    fn drop(&mut self) {
        if let Some(b) = self.buf.take() {
            give_back(b);
        }
    }
}

/// A new C-contiguous array of `shape`: a kept buffer of its size when there is one, numpy's
/// allocation when it is small. Its contents are unspecified (zero or an earlier result): the
/// caller writes every element.
pub fn new_array<'py, T: Pooled>(py: Python<'py>, shape: &[usize]) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let len: usize = shape.iter().product();
    let size = std::mem::size_of::<T>();
    if len * size < MIN_BYTES {
        // SAFETY: the caller writes every element before the array is seen.
        return Ok(unsafe { PyArrayDyn::<T>::new(py, shape, false) });
    }
    let mut b = take(size, len)?;
    let ptr = b.map.as_mut_ptr() as *mut T;
    let owner = Bound::new(py, Recycled { buf: Some(b) })?;
    // SAFETY: `ptr` is page-aligned and points at `len` numbers of `T` (any bit pattern is a
    // valid f32 or f64) in the map that `owner` holds; the map is never unmapped or moved
    // while `owner` lives (moving an `MmapMut` does not move its pages), and the array keeps
    // `owner` alive as its base object.
    let view = unsafe { ArrayViewD::from_shape_ptr(IxDyn(shape), ptr as *const T) };
    Ok(unsafe { PyArrayDyn::<T>::borrow_from_array(&view, owner.into_any()) })
}

/// How many buffers the pool holds and their bytes (for tests).
#[pyfunction]
pub fn pool_state() -> (usize, usize) {
    let pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
    (pool.len(), pool.iter().map(Buf::bytes).sum())
}

/// Drop the kept buffers.
#[pyfunction]
pub fn release_buffers() {
    POOL.lock().unwrap_or_else(|e| e.into_inner()).clear();
}
