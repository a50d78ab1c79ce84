//! The outputs of a call: fresh numpy arrays (numpy's, or for a large batch output over a
//! mapping of [`crate::outbuf`]), the caller's `out=` checked, a single call's dropped result
//! handed out again ([`OutputCache`]), and the non-temporal stores of large outputs; with numpy's
//! facts looked up once, which the input fast path ([`plain_f64`]) reads too.

use crate::convert::{error_of_class, Prepared, MAX_ARGS};
use numpy::npyffi::{self, npy_intp, NPY_ARRAY_ALIGNED, NPY_ARRAY_WRITEABLE, PY_ARRAY_API};
use numpy::{Element, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

// ---------------------------------------------------------------- numpy's facts, looked up once

/// numpy's ndarray type and its float64 descriptor (a static object of numpy's: every array
/// that numpy makes as float64 in native byte order points to it), looked up once per process:
/// the per-call checks compare pointers instead of asking numpy's C API.
struct NumpyFacts {
    array_type: Py<pyo3::types::PyType>,
    f64_descr: Py<numpy::PyArrayDescr>,
}

static FACTS: pyo3::sync::PyOnceLock<NumpyFacts> = pyo3::sync::PyOnceLock::new();

#[inline]
fn facts(py: Python<'_>) -> &NumpyFacts {
    FACTS.get_or_init(py, || NumpyFacts {
        // SAFETY: numpy's type object, a static that lives as long as the process
        array_type: unsafe { Bound::from_borrowed_ptr(py, npyffi::get_type_object(py, npyffi::NpyTypes::PyArray_Type).cast()).cast_into_unchecked().unbind() },
        f64_descr: f64::get_dtype(py).unbind(),
    })
}

/// `obj` as a float64 array when it is the common case, an exact ndarray of numpy's own float64
/// descriptor, aligned (what [`crate::convert::as_f64_strided`] reads in place, decided by three
/// pointer and flag reads); None otherwise (the general path decides).
#[inline]
pub fn plain_f64<'a, 'py>(obj: &'a Bound<'py, PyAny>) -> Option<&'a Bound<'py, PyArrayDyn<f64>>> {
    let f = facts(obj.py());
    let p = obj.as_ptr();
    // SAFETY: the type pointer of a live object; the fields of an object of numpy's exact ndarray type
    unsafe {
        if pyo3::ffi::Py_TYPE(p) != f.array_type.as_ptr().cast() {
            return None;
        }
        let a = &(*p.cast::<npyffi::PyArrayObject>()).fields;
        if a.descr != f.f64_descr.as_ptr().cast() || a.flags & NPY_ARRAY_ALIGNED == 0 {
            return None;
        }
        Some(obj.cast_unchecked())
    }
}

/// A cell read and written only with the GIL held: every Python call holds it when it
/// starts and the GIL serialises them, so no lock (and no atomic operation) is needed;
/// the code that runs without the GIL (batches, IK, the simulator) works on the model
/// snapshot its call took. (A robot's state, a controller's output cache.)
pub(crate) struct GilCell<T>(std::cell::UnsafeCell<T>);

// SAFETY: the cell is only accessed through `with`, which needs a `Python` token (the GIL
// held; this crate is built for the GIL-ful ABI, abi3), and `with`'s closures run no Python
// code, so no other access can happen while one is in progress.
unsafe impl<T: Send> Sync for GilCell<T> {}

impl<T> GilCell<T> {
    pub(crate) fn new(v: T) -> Self {
        GilCell(std::cell::UnsafeCell::new(v))
    }
    /// `f` must not run Python code (that could re-enter the cell).
    pub(crate) fn with<R>(&self, _py: Python<'_>, f: impl FnOnce(&mut T) -> R) -> R {
        // SAFETY: see the `Sync` impl
        f(unsafe { &mut *self.0.get() })
    }
}

/// What keeps an [`OutputCache`] for its single calls (a robot, a controller).
pub(crate) trait OutputOwner {
    /// `f` of the cache (`f` must not run Python code).
    fn outputs<R>(&self, py: Python<'_>, f: impl FnOnce(&mut OutputCache) -> R) -> R;
}

/// How many outputs of single calls a robot keeps for reuse ([`OutputCache`]).
const OUTPUT_SLOTS: usize = 8;
/// The largest output (bytes) kept for reuse: a robot holds at most `OUTPUT_SLOTS` of them.
const OUTPUT_MAX_BYTES: usize = 1 << 16;

/// The outputs of a robot's single calls, handed out again once nobody holds them.
///
/// Making and freeing a numpy array (the object, its shape, its data; numpy's memory handler
/// looked up in a context variable each time) is ~700 instructions, more than the work of a
/// small call. A result that its caller dropped (the cache's reference is its only one) and
/// that is still what it was made as (shape, strides, dtype, flags: `shape`, `strides` and
/// `dtype` can be set in place; no base, no weak reference) cannot be observed by anyone: it is
/// handed out again as the next result of its shape, as if freshly made. A result still held
/// (a variable, a view, a memoryview, a weak reference) is never touched. Read and written with
/// the GIL held only (the robot's GIL cell).
#[derive(Default)]
pub struct OutputCache {
    slots: [Option<Py<PyArrayDyn<f64>>>; OUTPUT_SLOTS],
    next: usize,
}

/// Whether `a` is an array of this cache that nobody else holds, unchanged since it was made as
/// a C-contiguous float64 array of shape `dims`.
fn unused(a: &Py<PyArrayDyn<f64>>, f: &NumpyFacts, dims: &[usize]) -> bool {
    use npyffi::{NPY_ARRAY_C_CONTIGUOUS, NPY_ARRAY_OWNDATA, NPY_ARRAY_WRITEBACKIFCOPY};
    const FRESH: std::ffi::c_int = NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_OWNDATA | NPY_ARRAY_ALIGNED | NPY_ARRAY_WRITEABLE;
    let p = a.as_ptr();
    // SAFETY: a live object (the cache holds a reference) of numpy's exact ndarray type (checked first)
    unsafe {
        if pyo3::ffi::Py_REFCNT(p) != 1 || pyo3::ffi::Py_TYPE(p) != f.array_type.as_ptr().cast() {
            return false;
        }
        let a = &(*p.cast::<npyffi::PyArrayObject>()).fields;
        if a.flags & FRESH != FRESH || a.flags & NPY_ARRAY_WRITEBACKIFCOPY != 0 || !a.base.is_null() || !a.weakreflist.is_null() || a.descr != f.f64_descr.as_ptr().cast() || a.nd as usize != dims.len() {
            return false;
        }
        // numpy's C-order strides of a fresh array (a zero dimension counts as one)
        let mut stride = 8 as npy_intp;
        for k in (0..dims.len()).rev() {
            if *a.dimensions.add(k) != dims[k] as npy_intp || *a.strides.add(k) != stride {
                return false;
            }
            stride *= (dims[k] as npy_intp).max(1);
        }
        true
    }
}

impl OutputCache {
    /// An unused array of shape `dims` from the cache (a new reference), or None.
    fn take<'py>(&mut self, py: Python<'py>, dims: &[usize]) -> Option<Bound<'py, PyArrayDyn<f64>>> {
        let f = facts(py);
        self.slots.iter().flatten().find(|a| unused(a, f, dims)).map(|a| a.bind(py).clone())
    }
    /// Keeps `a` (a fresh output) for reuse, in a free slot, else in the slot of an unused array,
    /// else in the next slot in turn; returns the reference it replaces (to be dropped outside the cell).
    fn keep(&mut self, a: &Bound<'_, PyArrayDyn<f64>>) -> Option<Py<PyArrayDyn<f64>>> {
        // SAFETY: reference counts of live objects (the GIL is held)
        let k = self
            .slots
            .iter()
            .position(|s| s.as_ref().is_none_or(|x| unsafe { pyo3::ffi::Py_REFCNT(x.as_ptr()) } == 1))
            .unwrap_or_else(|| {
                self.next = (self.next + 1) % OUTPUT_SLOTS;
                self.next
            });
        self.slots[k].replace(a.clone().unbind())
    }
}

/// An output of a single call of shape `dims`: an unused one of the owner's ([`OutputCache`]: a
/// robot's, a controller's), or a fresh one ([`new_output`]) that it keeps for reuse when it is small.
pub(crate) fn single_output<'py>(py: Python<'py>, robot: &impl OutputOwner, dims: &[usize]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Some(a) = robot.outputs(py, |c| c.take(py, dims)) {
        return Ok(a);
    }
    let a = new_output(py, dims)?;
    if a.len().saturating_mul(8) <= OUTPUT_MAX_BYTES {
        let replaced = robot.outputs(py, |c| c.keep(&a));
        drop(replaced); // (outside the cell: freeing an array is numpy code)
    }
    Ok(a)
}

/// The bytes an array spans: [lowest, highest] address (for the overlap test of `out=`).
fn span(a: &Bound<'_, PyArrayDyn<f64>>) -> Option<(isize, isize)> {
    if a.len() == 0 {
        return None;
    }
    let (mut lo, mut hi) = (a.data() as isize, a.data() as isize + 7);
    for (&n, &s) in a.shape().iter().zip(a.strides()) {
        let d = (n as isize - 1) * s;
        if d < 0 {
            lo += d;
        } else {
            hi += d;
        }
    }
    Some((lo, hi))
}

fn shape_text(d: &[usize]) -> String {
    match d.len() {
        1 => format!("({},)", d[0]),
        _ => format!("({})", d.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// The bytes of a float64 array of shape `dims`, None when they overflow (or exceed isize).
fn bytes_of(dims: &[usize]) -> Option<usize> {
    dims.iter().try_fold(8usize, |a, &d| a.checked_mul(d)).filter(|&b| b <= isize::MAX as usize)
}

/// A C-contiguous float64 ndarray of shape `dims` over `data` (null: numpy allocates it).
///
/// SAFETY: a non-null `data` holds at least the array's bytes, 16-byte aligned, and outlives it.
unsafe fn new_array<'py>(py: Python<'py>, dims: &[usize], data: *mut f64) -> PyResult<Bound<'py, PyAny>> {
    assert!(dims.len() <= MAX_ARGS, "at most {MAX_ARGS} dimensions");
    let mut d = [0 as npy_intp; MAX_ARGS];
    for (x, &n) in d.iter_mut().zip(dims) {
        *x = n as npy_intp;
    }
    let f = facts(py);
    let flags = if data.is_null() { 0 } else { npyffi::NPY_ARRAY_CARRAY };
    // SAFETY: the numpy C API with a new reference to the float64 descriptor (the call steals it)
    let ptr = unsafe {
        PY_ARRAY_API.PyArray_NewFromDescr(
            py,
            f.array_type.as_ptr().cast(),
            f.f64_descr.clone_ref(py).into_bound(py).into_dtype_ptr(),
            dims.len() as std::ffi::c_int,
            d.as_mut_ptr(),
            std::ptr::null_mut(),
            data.cast(),
            flags,
            std::ptr::null_mut(),
        )
    };
    unsafe { Bound::from_owned_ptr_or_err(py, ptr) }
}

/// A fresh uninitialised C-contiguous float64 array of shape `dims`; MemoryError
/// (naming the shape) when its size overflows or it cannot be allocated.
pub fn new_output<'py>(py: Python<'py>, dims: &[usize]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if bytes_of(dims).is_none() {
        return Err(pyo3::exceptions::PyMemoryError::new_err(format!("an output of shape {} does not fit in memory", shape_text(dims))));
    }
    // SAFETY: numpy allocates the data
    let a = unsafe { new_array(py, dims, std::ptr::null_mut()) }.map_err(|e| {
        if e.is_instance_of::<pyo3::exceptions::PyMemoryError>(py) {
            pyo3::exceptions::PyMemoryError::new_err(format!("an output of shape {} does not fit in memory ({e})", shape_text(dims)))
        } else {
            e
        }
    })?;
    // SAFETY: PyArray_NewFromDescr made a float64 ndarray
    Ok(unsafe { a.cast_into_unchecked() })
}

/// A fresh output of a batch, of shape `dims`, and whether its pages may already be there: of
/// [`BIG_BYTES`](crate::outbuf::BIG_BYTES) or more over a mapping of [`crate::outbuf`] (a spare
/// one: true), smaller (or when no mapping can be made) numpy's ([`new_output`]: false).
pub(crate) fn batch_output<'py>(py: Python<'py>, dims: &[usize]) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, bool)> {
    let Some((m, resident)) = bytes_of(dims).filter(|&b| b >= crate::outbuf::BIG_BYTES).and_then(crate::outbuf::take) else {
        return Ok((new_output(py, dims)?, false));
    };
    let data = m.ptr();
    // the array's base: the mapping goes back to `outbuf` when the array is freed
    let base = pyo3::types::PyCapsule::new_with_value_and_destructor(py, m, c"opspace batch output", |m, _| crate::outbuf::give_back(m))?;
    // SAFETY: the mapping holds at least the array's bytes, aligned to 2 MB, and lives as long as
    // `base`, which the array holds from here on
    let a = unsafe { new_array(py, dims, data) }?;
    // SAFETY: a fresh array; the call steals the reference to `base` (also on failure)
    if unsafe { PY_ARRAY_API.PyArray_SetBaseObject(py, a.as_ptr().cast(), base.into_ptr()) } != 0 {
        return Err(PyErr::fetch(py));
    }
    // SAFETY: PyArray_NewFromDescr made a float64 ndarray
    Ok((unsafe { a.cast_into_unchecked() }, resident))
}

/// The caller's `out=` array for an output of shape `dims`: a writeable, aligned,
/// C-contiguous float64 ndarray of exactly that shape, overlapping no input.
pub(crate) fn out_arg<'py>(out: &Bound<'py, PyAny>, dims: &[usize], prepared: &Prepared<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let bad = |m: String| error_of_class("InvalidArgumentError", format!("out: {m}"));
    let a = out.cast::<PyArrayDyn<f64>>().map_err(|_| bad(format!("expected a float64 numpy array of shape {}", shape_text(dims))))?;
    if a.shape() != dims {
        return Err(error_of_class("ShapeError", format!("out: expected shape {}, got {}", shape_text(dims), shape_text(a.shape()))));
    }
    // SAFETY: reads the flags of a live array
    let flags = unsafe { (*a.as_array_ptr()).fields.flags };
    if flags & NPY_ARRAY_WRITEABLE == 0 || flags & NPY_ARRAY_ALIGNED == 0 || !a.is_c_contiguous() || !a.dtype().is_native_byteorder().unwrap_or(false) {
        return Err(bad("must be writeable, aligned, C-contiguous and in native byte order".into()));
    }
    if let Some((lo, hi)) = span(a) {
        for (inp, _) in &prepared.arrays {
            if let Some((a0, a1)) = span(inp) {
                if a0 <= hi && lo <= a1 {
                    return Err(bad("shares memory with an input (give a separate array)".into()));
                }
            }
        }
    }
    Ok(a.clone())
}

/// Whether batches stream their large `out=` arrays (x86-64: SSE2's non-temporal stores).
pub(crate) const STREAMING: bool = cfg!(target_arch = "x86_64");
/// The smallest batch output (bytes) that is streamed: twice this core's L2 (a smaller one
/// stays in the caches, where ordinary stores are cheaper).
pub(crate) const STREAM_MIN_BYTES: usize = 8 << 20;
/// The smallest item (bytes) of an output that is streamed. An item's first and last cache lines
/// are shared with its neighbours, written one item (hundreds of ns) apart: streamed, each is two
/// partial-line writes to memory. Measured (CPU per state, order rotated): Panda mass matrices
/// (392 B) streamed 900–960 ns against 580–730 with ordinary stores, at 3.9 MB and at 15.7 MB;
/// Panda Jacobians (432 B) 240–260 against 260–280; Talos Jacobians (1.8 KB) 415 against 680.
pub(crate) const STREAM_MIN_ITEM_BYTES: usize = 1024;

/// Copies `src` to `dst` with non-temporal stores where `dst` is 16-byte aligned (the ends
/// with ordinary stores); the same numbers, bit for bit.
///
/// SAFETY: `dst` is valid for `src.len()` writes that nothing else reads or writes meanwhile.
#[inline]
pub(crate) unsafe fn stream_copy(dst: *mut f64, src: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    unsafe {
        use std::arch::x86_64::{_mm_loadu_pd, _mm_stream_pd};
        let n = src.len();
        let mut i = 0;
        if !(dst as usize).is_multiple_of(16) && n > 0 {
            *dst = src[0];
            i = 1;
        }
        while i + 2 <= n {
            _mm_stream_pd(dst.add(i), _mm_loadu_pd(src.as_ptr().add(i)));
            i += 2;
        }
        if i < n {
            *dst.add(i) = src[i];
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    unsafe {
        std::ptr::copy_nonoverlapping(src.as_ptr(), dst, src.len())
    }
}

/// Orders a thread's non-temporal stores before its later stores (x86-64's sfence): a chunk
/// of a batch runs it before it reports its results.
#[inline]
pub(crate) fn store_fence() {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: an instruction of SSE, baseline on x86-64
    unsafe {
        std::arch::x86_64::_mm_sfence()
    }
}
