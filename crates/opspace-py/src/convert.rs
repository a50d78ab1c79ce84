//! Conversions between numpy and the core, errors to exceptions, and the
//! batching machinery every binding uses.
//!
//! A binding describes its inputs (name, Python object, width) and its output
//! shapes, and gives a closure `f(model, data, inputs, outputs)` that computes
//! one item. [`run`] then calls it once (1-D inputs) or, for 2-D inputs of
//! shape (N, width), N times in parallel on all cores with the GIL released,
//! each thread with its own `Data`; outputs are stacked on a leading axis.

use numpy::ndarray::IxDyn;
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};

/// Most array inputs one binding takes.
pub const MAX_ARGS: usize = 8;
use opspace::spatial::{Mat3, Vec3};
use opspace::{Data, Model};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyString, PyType};
use rayon::prelude::*;

static ERRORS: PyOnceLock<Py<PyModule>> = PyOnceLock::new();
static NUMPY: PyOnceLock<Py<PyModule>> = PyOnceLock::new();

/// The exception class (in `opspace._errors`) of each error variant.
fn class_name(e: &opspace::Error) -> &'static str {
    use opspace::Error::*;
    match e {
        Xml { .. } | Urdf { .. } => "UrdfError",
        Topology(_) | Inertia { .. } | InvalidModel(_) | Dh { .. } => "ModelError",
        Shape { .. } => "ShapeError",
        NonFinite { .. } => "NonFiniteError",
        UnknownFrame { .. } | FrameIndex { .. } => "FrameError",
        UnknownModel { .. } => "UnknownModelError",
        InvalidArgument { .. } => "InvalidArgumentError",
        Singular(_) => "SingularityError",
        Io { .. } => "FileError",
        Diverged { .. } => "SimulationDiverged",
        Quaternion { .. } => "QuaternionError",
        OutOfMemory { .. } => "OutOfMemoryError",
    }
}

/// Builds the Python exception of a core error (with an optional prefix such as
/// the batch item).
pub fn to_pyerr(e: &opspace::Error, prefix: Option<String>) -> PyErr {
    let msg = match prefix {
        Some(p) => format!("{p}: {e}"),
        None => e.to_string(),
    };
    error_of_class(class_name(e), msg)
}

/// Builds an exception of the named class of `opspace._errors`.
pub fn error_of_class(class: &str, msg: String) -> PyErr {
    Python::attach(|py| {
        let module = match ERRORS.get_or_try_init(py, || py.import("opspace._errors").map(|m| m.unbind())) {
            Ok(m) => m.bind(py).clone(),
            Err(err) => return err,
        };
        match module.getattr(class).and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from)) {
            Ok(cls) => PyErr::from_type(cls, msg),
            Err(err) => err,
        }
    })
}

/// `result.py()?` turns a core error into its Python exception.
pub trait PyResultExt<T> {
    fn py(self) -> PyResult<T>;
}
impl<T> PyResultExt<T> for opspace::Result<T> {
    #[inline]
    fn py(self) -> PyResult<T> {
        self.map_err(|e| to_pyerr(&e, None))
    }
}

/// Refuses an input whose conversion to float64 would lose something: complex
/// values (their imaginary part), a masked array's mask, dates and durations
/// (datetime64, timedelta64 are not numbers).
fn check_lossless(name: &str, obj: &Bound<'_, PyAny>, np: &Bound<'_, PyModule>) -> PyResult<()> {
    let Ok(dtype) = obj.getattr("dtype") else { return Ok(()) };
    let kind: String = dtype.getattr("kind").and_then(|k| k.extract()).unwrap_or_default();
    let why = match kind.as_str() {
        "c" => "complex values (converting them would drop the imaginary part)",
        "M" | "m" => "dates or durations, not numbers",
        _ => "",
    };
    if !why.is_empty() {
        return Err(error_of_class("InvalidArgumentError", format!("{name}: dtype {} holds {why}", dtype.str()?)));
    }
    let ma = np.getattr("ma")?;
    if ma.call_method1("isMaskedArray", (obj,))?.is_truthy()? && ma.call_method1("getmaskarray", (obj,))?.call_method0("any")?.is_truthy()? {
        return Err(error_of_class(
            "InvalidArgumentError",
            format!("{name}: a masked array with masked entries (their values would be used): fill or drop them first"),
        ));
    }
    Ok(())
}

/// A C-contiguous float64 numpy array of `obj` (no copy when it already is
/// one). A 0-d input stays 0-d (numpy's ascontiguousarray would make it (1,));
/// lossy input is refused ([`check_lossless`]).
pub fn as_f64_array<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    // the fast path: an exact ndarray (no subclass such as a masked array) of float64, C order
    if let Ok(a) = obj.cast_exact::<PyArrayDyn<f64>>() {
        if a.is_c_contiguous() {
            return Ok(a.clone());
        }
    }
    let py = obj.py();
    let np = NUMPY.get_or_try_init(py, || py.import("numpy").map(|m| m.unbind()))?.bind(py);
    check_lossless(name, obj, np)?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    kwargs.set_item("order", "C")?;
    let converted = np
        .getattr("asarray")?
        .call((obj,), Some(&kwargs))
        .map_err(|e| error_of_class("InvalidArgumentError", format!("{name}: expected an array of numbers ({e})")))?;
    converted
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| error_of_class("InvalidArgumentError", format!("{name}: expected an array of numbers")))
}

/// One input of a binding: its name (for errors), the object, its width.
pub struct Input<'a, 'py> {
    pub name: &'a str,
    pub obj: &'a Bound<'py, PyAny>,
    pub width: usize,
}

pub fn input<'a, 'py>(name: &'a str, obj: &'a Bound<'py, PyAny>, width: usize) -> Input<'a, 'py> {
    Input { name, obj, width }
}

fn shape_str(s: &[usize]) -> String {
    match s.len() {
        1 => format!("({},)", s[0]),
        _ => format!("({})", s.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// Checked inputs: `batch` is None for single items, Some(N) for stacks.
pub struct Prepared<'py> {
    pub batch: Option<usize>,
    pub arrays: Vec<(Bound<'py, PyArrayDyn<f64>>, usize)>,
}

/// Converts and checks the shapes of the inputs: each is (width,) or (N, width), all alike.
pub fn prepare<'py>(inputs: &[Input<'_, 'py>]) -> PyResult<Prepared<'py>> {
    assert!(inputs.len() <= MAX_ARGS, "at most {MAX_ARGS} array inputs");
    let mut batch: Option<Option<usize>> = None;
    let mut arrays = Vec::with_capacity(inputs.len());
    for inp in inputs {
        let a = as_f64_array(inp.name, inp.obj)?;
        let shape = a.shape();
        let this = match shape.len() {
            1 if shape[0] == inp.width => None,
            2 if shape[1] == inp.width => Some(shape[0]),
            _ => {
                return Err(error_of_class(
                    "ShapeError",
                    format!("{}: expected shape ({},) or (N, {}), got {}", inp.name, inp.width, inp.width, shape_str(shape)),
                ))
            }
        };
        match batch {
            None => batch = Some(this),
            Some(b) if b != this => {
                let first = inputs[0].name;
                return Err(error_of_class(
                    "ShapeError",
                    format!(
                        "{} and {} must both be single or both batches of the same length: got {} and {}",
                        first,
                        inp.name,
                        shape_str(arrays.first().map(|(x, _): &(Bound<'py, PyArrayDyn<f64>>, usize)| x.shape()).unwrap_or(&[])),
                        shape_str(shape)
                    ),
                ));
            }
            _ => {}
        }
        arrays.push((a, inp.width));
    }
    Ok(Prepared { batch: batch.flatten(), arrays })
}

struct SendPtr(*mut f64);
unsafe impl Send for SendPtr {}
unsafe impl Sync for SendPtr {}

pub fn guarded<T, F: FnOnce() -> opspace::Result<T>>(f: F) -> opspace::Result<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            Err(opspace::Error::invalid("internal error (please report)", msg))
        }
    }
}

/// Runs `f` on single or batched inputs; returns one numpy array per output shape.
///
/// `f(model, data, inputs, outputs)`: `inputs[k]` is the k-th input item,
/// `outputs[k]` the k-th output item (row-major, of `out_shapes[k]`).
pub fn run_multi<'py, F>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    prepared: &Prepared<'py>,
    out_shapes: &[&[usize]],
    f: F,
) -> PyResult<Vec<Bound<'py, PyArrayDyn<f64>>>>
where
    F: Fn(&Model, &mut Data, &[&[f64]], &mut [&mut [f64]]) -> opspace::Result<()> + Sync,
{
    match prepared.batch {
        None => {
            // Fresh outputs, filled with zeros (some algorithms write only non-zero entries).
            let outs: Vec<Bound<'py, PyArrayDyn<f64>>> =
                out_shapes.iter().map(|s| PyArrayDyn::<f64>::zeros(py, IxDyn(s), false)).collect();
            assert!(outs.len() <= MAX_ARGS, "at most {MAX_ARGS} outputs");
            let ins = item_inputs(prepared);
            let mut outs_sl: [&mut [f64]; MAX_ARGS] = Default::default();
            for (slot, a) in outs_sl.iter_mut().zip(&outs) {
                // SAFETY: a fresh C-contiguous array that nothing else refers to yet.
                *slot = unsafe { a.as_slice_mut().expect("contiguous") };
            }
            guarded(|| f(model, data, &ins[..prepared.arrays.len()], &mut outs_sl[..outs.len()])).py()?;
            Ok(outs)
        }
        Some(n) => {
            let sizes: Vec<usize> = out_shapes.iter().map(|s| s.iter().product()).collect();
            let outs: Vec<Bound<'py, PyArrayDyn<f64>>> = out_shapes
                .iter()
                .map(|s| {
                    let mut d = vec![n];
                    d.extend_from_slice(s);
                    PyArrayDyn::<f64>::zeros(py, IxDyn(&d), false)
                })
                .collect();
            let inputs: Vec<(Vec<f64>, usize)> = prepared
                .arrays
                .iter()
                .map(|(a, w)| (unsafe { a.as_slice().expect("contiguous") }.to_vec(), *w))
                .collect();
            let ptrs: Vec<SendPtr> = outs.iter().map(|a| SendPtr(unsafe { a.as_slice_mut().expect("contiguous") }.as_mut_ptr())).collect();
            let nin = inputs.len();
            let nout = ptrs.len();
            assert!(nout <= MAX_ARGS, "at most {MAX_ARGS} outputs");
            batch_map(py, model, n, || (), |d, _, k| {
                const EMPTY: &[f64] = &[];
                let mut ins: [&[f64]; MAX_ARGS] = [EMPTY; MAX_ARGS];
                for (slot, (v, w)) in ins.iter_mut().zip(&inputs) {
                    *slot = &v[k * w..(k + 1) * w];
                }
                let mut outs_sl: [&mut [f64]; MAX_ARGS] = Default::default();
                for ((slot, p), &s) in outs_sl.iter_mut().zip(&ptrs).zip(&sizes) {
                    // SAFETY: item k writes only its own disjoint slice of each output.
                    *slot = unsafe { std::slice::from_raw_parts_mut(p.0.add(k * s), s) };
                }
                f(model, d, &ins[..nin], &mut outs_sl[..nout])
            })?;
            Ok(outs)
        }
    }
}

/// The thread pool of the batches, one per process. rayon's global pool does not
/// survive `fork` (the child has none of its threads and would wait for them
/// forever): a child makes its own pool on first use, and the parent's is leaked
/// there (its threads exist only in the parent).
pub fn pool() -> std::sync::Arc<rayon::ThreadPool> {
    use std::sync::{Arc, Mutex};
    static POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);
    let pid = std::process::id();
    let mut slot = POOL.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((p, pool)) = slot.as_ref() {
        if *p == pid {
            return pool.clone();
        }
    }
    if let Some(stale) = slot.take() {
        std::mem::forget(stale);
    }
    let pool = Arc::new(rayon::ThreadPoolBuilder::new().build().expect("a thread pool"));
    *slot = Some((pid, pool.clone()));
    pool
}

/// The one batch loop of the bindings: `f(data, extra, k)` for the items
/// k = 0..n in parallel with the GIL released, a few chunks per thread and one
/// workspace (a `Data` and `new_extra()`) per chunk (a workspace per item would
/// cost more than the item for large models). Panics become errors; the first
/// error is raised naming its batch item. Returns the items' results in order.
pub fn batch_map<X, T, F>(py: Python<'_>, model: &Model, n: usize, new_extra: impl Fn() -> X + Sync, f: F) -> PyResult<Vec<T>>
where
    F: Fn(&mut Data, &mut X, usize) -> opspace::Result<T> + Sync,
    T: Send,
{
    let pool = pool();
    let chunk = n.div_ceil(4 * pool.current_num_threads()).max(1);
    let result = py.detach(|| {
        pool.install(|| (0..n.div_ceil(chunk))
            .into_par_iter()
            .map(|c| {
                let (mut d, mut x) = (Data::new(model), new_extra());
                (c * chunk..((c + 1) * chunk).min(n)).map(|k| guarded(|| f(&mut d, &mut x, k)).map_err(|e| (k, e))).collect::<Result<Vec<T>, _>>()
            })
            .collect::<Result<Vec<Vec<T>>, (usize, opspace::Error)>>())
    });
    match result {
        Ok(chunks) => Ok(chunks.into_iter().flatten().collect()),
        Err((k, e)) => Err(to_pyerr(&e, Some(format!("batch item {k}")))),
    }
}

/// [`batch_map`] for a batch of `n` (`batch` Some(n)), or for a single item on
/// the caller's `data` (GIL held, errors without an item prefix).
pub fn map_items<X, T, F>(py: Python<'_>, model: &Model, data: &mut Data, batch: Option<usize>, new_extra: impl Fn() -> X + Sync, f: F) -> PyResult<Vec<T>>
where
    F: Fn(&mut Data, &mut X, usize) -> opspace::Result<T> + Sync,
    T: Send,
{
    match batch {
        None => Ok(vec![guarded(|| f(data, &mut new_extra(), 0)).py()?]),
        Some(n) => batch_map(py, model, n, new_extra, f),
    }
}

/// [`run_multi`] with one output.
pub fn run<'py, F>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    prepared: &Prepared<'py>,
    out_shape: &[usize],
    f: F,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
where
    F: Fn(&Model, &mut Data, &[&[f64]], &mut [f64]) -> opspace::Result<()> + Sync,
{
    if prepared.batch.is_none() {
        // one item with the GIL held: one fresh zeroed array, no batch machinery
        let out = PyArrayDyn::<f64>::zeros(py, IxDyn(out_shape), false);
        let ins = item_inputs(prepared);
        // SAFETY: a fresh C-contiguous array that nothing else refers to yet.
        let o = unsafe { out.as_slice_mut().expect("contiguous") };
        guarded(|| f(model, data, &ins[..prepared.arrays.len()], o)).py()?;
        return Ok(out);
    }
    let mut v = run_multi(py, model, data, prepared, &[out_shape], |m, d, i, o| f(m, d, i, &mut *o[0]))?;
    Ok(v.pop().expect("one output"))
}

/// [`run`] for an algorithm that leaves its whole result in the workspace: `f` computes
/// one item into `data`, `result(data)` is the result (every entry of `out_shape`,
/// row-major). A single item is copied into a fresh, uninitialised array (no zero fill
/// before the copy: for Talos, A is 11.5 kB); a batch goes through [`run`].
pub fn run_copy<'py, F>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    prepared: &Prepared<'py>,
    out_shape: &[usize],
    f: F,
    result: for<'d> fn(&'d Data) -> &'d [f64],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
where
    F: Fn(&Model, &mut Data, &[&[f64]]) -> opspace::Result<()> + Sync,
{
    if prepared.batch.is_some() {
        return run(py, model, data, prepared, out_shape, |m, d, i, o| {
            f(m, d, i)?;
            o.copy_from_slice(result(d));
            Ok(())
        });
    }
    let ins = item_inputs(prepared);
    guarded(|| f(model, data, &ins[..prepared.arrays.len()])).py()?;
    let r = result(data);
    let len: usize = out_shape.iter().product();
    if r.len() != len {
        return Err(to_pyerr(&opspace::Error::invalid("internal error (please report)", format!("a result of {} entries for shape {out_shape:?}", r.len())), None));
    }
    // SAFETY: a fresh C-contiguous array of `len` f64, written whole through its raw
    // pointer (no reference to the uninitialised memory is made) before Python sees it.
    unsafe {
        let out = PyArrayDyn::<f64>::new(py, IxDyn(out_shape), false);
        std::ptr::copy_nonoverlapping(r.as_ptr(), out.data(), len);
        Ok(out)
    }
}

/// The inputs of a single (unbatched) call as slices, the first `prepared.arrays.len()` set.
#[inline]
fn item_inputs<'a>(prepared: &'a Prepared<'_>) -> [&'a [f64]; MAX_ARGS] {
    const EMPTY: &[f64] = &[];
    let mut ins: [&[f64]; MAX_ARGS] = [EMPTY; MAX_ARGS];
    for (slot, (a, _)) in ins.iter_mut().zip(&prepared.arrays) {
        // SAFETY: `prepare` made every input a C-contiguous float64 array; we hold the GIL.
        *slot = unsafe { a.as_slice().expect("contiguous") };
    }
    ins
}

/// [`run`] for a scalar result: a float for single inputs, an (N,) array for batches.
pub fn run_scalar<'py, F>(py: Python<'py>, model: &Model, data: &mut Data, prepared: &Prepared<'py>, f: F) -> PyResult<Bound<'py, PyAny>>
where
    F: Fn(&Model, &mut Data, &[&[f64]]) -> opspace::Result<f64> + Sync,
{
    if prepared.batch.is_none() {
        // one item: the float itself, no 0-d array in between
        let ins = item_inputs(prepared);
        let x = guarded(|| f(model, data, &ins[..prepared.arrays.len()])).py()?;
        return Ok(x.into_pyobject(py)?.into_any());
    }
    let a = run(py, model, data, prepared, &[], |m, d, i, o| {
        o[0] = f(m, d, i)?;
        Ok(())
    })?;
    Ok(a.into_any())
}

/// Remembers the last frame name looked up (holding a reference to the str
/// object, so identity is a safe key): repeated calls with the same name skip
/// the hash lookup.
#[derive(Default)]
pub struct FrameCache(Option<(Py<PyString>, usize)>);

/// A frame argument: a name or an index.
pub fn frame_arg(model: &Model, frame: &Bound<'_, PyAny>) -> PyResult<usize> {
    frame_arg_cached(model, frame, &mut FrameCache::default())
}

/// [`frame_arg`] with a per-robot cache. The cache must be reset when the model's frames change.
pub fn frame_arg_cached(model: &Model, frame: &Bound<'_, PyAny>, cache: &mut FrameCache) -> PyResult<usize> {
    if let Some((s, id)) = &cache.0 {
        if frame.is(s.bind(frame.py())) {
            return Ok(*id);
        }
    }
    if let Ok(s) = frame.cast::<PyString>() {
        let id = model.frame_id(&s.to_cow()?).py()?;
        cache.0 = Some((s.clone().unbind(), id));
        return Ok(id);
    }
    if frame.is_instance_of::<pyo3::types::PyBool>() {
        return Err(error_of_class("InvalidArgumentError", "frame: expected a frame name (str) or index (int), got a bool".into()));
    }
    if let Ok(i) = frame.extract::<usize>() {
        model.check_frame(i).py()?;
        return Ok(i);
    }
    let got = frame.get_type().name().map(|n| n.to_string()).unwrap_or_default();
    Err(error_of_class("InvalidArgumentError", format!("frame: expected a frame name (str) or index (int), got a {got}")))
}

/// A fixed-size float vector argument (e.g. a point), checked for shape and finiteness.
pub fn vec_arg<const N: usize>(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<[f64; N]> {
    let a = as_f64_array(name, obj)?;
    let s = unsafe { a.as_slice()? };
    if a.ndim() != 1 || s.len() != N {
        return Err(error_of_class("ShapeError", format!("{name}: expected shape ({N},), got {}", shape_str(a.shape()))));
    }
    opspace::error::check_finite(name, s).py()?;
    let mut out = [0.0; N];
    out.copy_from_slice(s);
    Ok(out)
}

/// A (rows, cols) float matrix argument, row-major, checked for shape and finiteness.
pub fn matrix_arg(name: &str, obj: &Bound<'_, PyAny>, rows: Option<usize>, cols: Option<usize>) -> PyResult<nalgebra::DMatrix<f64>> {
    let a = as_f64_array(name, obj)?;
    let shape = a.shape().to_vec();
    let want = format!(
        "({}, {})",
        rows.map_or("m".to_string(), |r| r.to_string()),
        cols.map_or("n".to_string(), |c| c.to_string())
    );
    if shape.len() != 2 || rows.is_some_and(|r| r != shape[0]) || cols.is_some_and(|c| c != shape[1]) {
        return Err(error_of_class("ShapeError", format!("{name}: expected shape {want}, got {}", shape_str(&shape))));
    }
    let s = unsafe { a.as_slice()? };
    opspace::error::check_finite(name, s).py()?;
    Ok(nalgebra::DMatrix::from_row_slice(shape[0], shape[1], s))
}

/// Writes a column-major nalgebra matrix into a row-major output slice.
#[inline]
pub fn write_row_major(m: &nalgebra::DMatrix<f64>, out: &mut [f64]) {
    let (r, c) = m.shape();
    for i in 0..r {
        for j in 0..c {
            out[i * c + j] = m[(i, j)];
        }
    }
}

/// A mutable nalgebra view of a row-major (rows, cols) output slice.
#[inline]
pub fn row_major_view(out: &mut [f64], rows: usize, cols: usize) -> nalgebra::DMatrixViewMut<'_, f64, nalgebra::Dyn, nalgebra::Dyn> {
    nalgebra::DMatrixViewMut::from_slice_with_strides_mut(out, rows, cols, cols, 1)
}

// ---------------------------------------------------------------- small arguments and results

/// An `InvalidArgumentError` with `msg`.
pub fn invalid(msg: String) -> PyErr {
    error_of_class("InvalidArgumentError", msg)
}

/// A row-major (rows, cols) numpy array of a matrix.
pub fn mat_out<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> PyResult<Bound<'py, PyAny>> {
    let mut v = vec![0.0; m.len()];
    write_row_major(m, &mut v);
    Ok(numpy::PyArray1::from_vec(py, v).reshape([m.nrows(), m.ncols()])?.into_any())
}

/// A 1-D numpy array of a slice.
pub fn vec_out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyAny> {
    numpy::PyArray1::from_slice(py, v).into_any()
}

/// A (3, 3) numpy array of a 3×3 matrix.
pub fn mat3_out<'py>(py: Python<'py>, m: &Mat3) -> PyResult<Bound<'py, PyAny>> {
    mat_out(py, &nalgebra::DMatrix::from_column_slice(3, 3, m.as_slice()))
}

/// A 3-vector argument, checked for shape and finiteness.
pub fn vec3_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec3> {
    let a = vec_arg::<3>(name, obj)?;
    Ok(Vec3::new(a[0], a[1], a[2]))
}

/// A (3, 3) matrix argument, checked for shape and finiteness.
pub fn mat3_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Mat3> {
    let m = matrix_arg(name, obj, Some(3), Some(3))?;
    Ok(Mat3::from_column_slice(m.as_slice()))
}

/// A rotation-matrix argument: a (3, 3) matrix that is a rotation.
pub fn rotation_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Mat3> {
    let r = mat3_arg(name, obj)?;
    opspace::task::rotation::check_rotation(&r).py()?;
    Ok(r)
}

/// A 1-D float vector of any length, checked for finiteness.
pub fn dyn_vec_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let a = as_f64_array(name, obj)?;
    if a.ndim() != 1 {
        return Err(error_of_class("ShapeError", format!("{name}: expected a 1-D array, got {} dimensions", a.ndim())));
    }
    let s = unsafe { a.as_slice()? }.to_vec();
    opspace::error::check_finite(name, &s).py()?;
    Ok(s)
}
