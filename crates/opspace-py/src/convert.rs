//! Conversions between numpy and the core, errors to exceptions, and the
//! inputs of the batch runner (`prepare`; the runner itself is `batch.rs`, re-exported
//! here): a binding describes its inputs (name, Python object, width) and its output
//! shapes, and gives a closure `f(model, data, inputs, outputs)` for one item.

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};

/// Most array inputs one binding takes.
pub const MAX_ARGS: usize = 8;
use opspace::spatial::{Mat3, Vec3};
use opspace::Model;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyString, PyType};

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
    let text = python_text(e);
    let msg = match prefix {
        Some(p) => format!("{p}: {text}"),
        None => text,
    };
    error_of_class(class_name(e), msg)
}

/// The message of a core error for a Python user: a singular task names the Python
/// argument that treats it (the core's message names the treatments language-neutrally).
fn python_text(e: &opspace::Error) -> String {
    use opspace::task::dynamics::SINGULAR_TASK;
    match e {
        opspace::Error::Singular(m) if m.starts_with(SINGULAR_TASK) => {
            format!("singular: {SINGULAR_TASK}; pass regularization=\"blended\" (the default of control.task), regularization=\"damped\" or regularization=\"truncated\"")
        }
        _ => e.to_string(),
    }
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
    // the fast paths: an exact ndarray (no subclass such as a masked array) of float64, C order;
    // first by pointer and flag reads only (`plain_f64`), then through numpy's C API
    if let Some(a) = crate::output::plain_f64(obj) {
        if a.is_c_contiguous() {
            return Ok(a.clone());
        }
    }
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

/// A float64 numpy array of `obj`, read in place when it already is one (aligned,
/// native byte order, any strides: a batch reads its items where numpy holds them),
/// else converted by [`as_f64_array`].
#[inline]
pub fn as_f64_strided<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    match crate::output::plain_f64(obj) {
        Some(a) => Ok(a.clone()), // (the common case, decided without numpy's C API)
        None => as_f64_strided_other(name, obj),
    }
}

#[inline(never)]
fn as_f64_strided_other<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        // (the cast accepts native byte order only: a '>f8' array is converted)
        if a.is_exact_instance_of::<numpy::PyUntypedArray>() && a.is_aligned() {
            return Ok(a.clone());
        }
    }
    as_f64_array(name, obj)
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

/// Checked inputs: `batch` is None for single items, Some(N) for stacks. The arrays sit
/// in a fixed-capacity vector: a call allocates nothing for its inputs.
pub struct Prepared<'py> {
    pub batch: Option<usize>,
    pub arrays: arrayvec::ArrayVec<(Bound<'py, PyArrayDyn<f64>>, usize), MAX_ARGS>,
}

/// Converts and checks the shapes of the inputs: each is (width,) or (N, width), all alike.
#[inline]
pub fn prepare<'py>(inputs: &[Input<'_, 'py>]) -> PyResult<Prepared<'py>> {
    assert!(inputs.len() <= MAX_ARGS, "at most {MAX_ARGS} array inputs");
    let mut batch: Option<Option<usize>> = None;
    let mut arrays = arrayvec::ArrayVec::new();
    for inp in inputs {
        let a = as_f64_strided(inp.name, inp.obj)?;
        let shape = a.shape();
        let this = match shape.len() {
            1 if shape[0] == inp.width => None,
            2 if shape[1] == inp.width => Some(shape[0]),
            _ => return Err(shape_error(inp, shape)),
        };
        match batch {
            None => batch = Some(this),
            Some(b) if b != this => return Err(mismatch_error(inputs, &arrays, inp, shape)),
            _ => {}
        }
        arrays.push((a, inp.width));
    }
    Ok(Prepared { batch: batch.flatten(), arrays })
}

#[cold]
fn shape_error(inp: &Input<'_, '_>, shape: &[usize]) -> PyErr {
    error_of_class("ShapeError", format!("{}: expected shape ({},) or (N, {}), got {}", inp.name, inp.width, inp.width, shape_str(shape)))
}

#[cold]
fn mismatch_error<'py>(inputs: &[Input<'_, 'py>], arrays: &[(Bound<'py, PyArrayDyn<f64>>, usize)], inp: &Input<'_, 'py>, shape: &[usize]) -> PyErr {
    error_of_class(
        "ShapeError",
        format!(
            "{} and {} must both be single or both batches of the same length: got {} and {}",
            inputs[0].name,
            inp.name,
            shape_str(arrays.first().map(|(x, _)| x.shape()).unwrap_or(&[])),
            shape_str(shape)
        ),
    )
}

pub use crate::batch::{batch_map, guarded, interruptible, map_items, run, run_copied, run_multi, run_multi_with, run_scalar, run_scalar_with, run_with};

/// A frame argument: a name or an index.
pub fn frame_arg(model: &Model, frame: &Bound<'_, PyAny>) -> PyResult<usize> {
    if let Ok(s) = frame.cast::<PyString>() {
        return model.frame_id(&s.to_cow()?).py();
    }
    if frame.is_instance_of::<pyo3::types::PyBool>() {
        return Err(error_of_class("InvalidArgumentError", "frame: expected a frame name (str) or index (int), got a bool".into()));
    }
    if let Ok(i) = frame.extract::<usize>() {
        model.check_frame(i).py()?;
        return Ok(i);
    }
    if let Some(i) = python_index(frame) {
        // an integer out of usize's range: negative or huge
        let count = model.frames.len();
        return Err(error_of_class("FrameError", format!("frame index {i} out of range (the model has {count} frames: 0 to {})", count.saturating_sub(1))));
    }
    let got = frame.get_type().name().map(|n| n.to_string()).unwrap_or_default();
    Err(error_of_class("InvalidArgumentError", format!("frame: expected a frame name (str) or index (int), got a {got}")))
}

/// `operator.index(obj)` (a Python int, a numpy integer; not a float), or None.
fn python_index<'py>(obj: &Bound<'py, PyAny>) -> Option<Bound<'py, pyo3::types::PyInt>> {
    let py = obj.py();
    let op = py.import("operator").ok()?;
    op.call_method1("index", (obj,)).ok()?.cast_into::<pyo3::types::PyInt>().ok()
}

/// A non-negative integer argument `name` at most `max`: a Python int or a numpy integer, not
/// a bool. Negative or too large: InvalidArgumentError naming the argument and the accepted
/// range (never OverflowError, and never a wrap-around); not an integer: TypeError.
pub fn uint_arg(name: &str, obj: &Bound<'_, PyAny>, max: u64) -> PyResult<u64> {
    if obj.is_instance_of::<pyo3::types::PyBool>() || obj.get_type().name().is_ok_and(|n| n == "bool" || n == "bool_") {
        return Err(invalid(format!("{name}: expected an integer in [0, {max}], got a bool ({})", obj.repr()?)));
    }
    let Some(i) = python_index(obj) else {
        let got = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
        return Err(pyo3::exceptions::PyTypeError::new_err(format!("{name}: expected an integer, got a {got}")));
    };
    match i.extract::<u64>() {
        Ok(v) if v <= max => Ok(v),
        _ => Err(invalid(format!("{name}: expected an integer in [0, {max}], got {i}"))),
    }
}

/// The name and the largest accepted value of a non-negative integer argument ([`UInt`]).
pub trait IntArg {
    const NAME: &'static str;
    const MAX: u64;
}

/// A non-negative integer argument of a binding's signature, read by [`uint_arg`] with the
/// name and range of `A` (pyo3 itself would raise OverflowError for -1 or 2**64).
pub struct UInt<A>(pub u64, std::marker::PhantomData<A>);

impl<A> UInt<A> {
    pub const fn new(v: u64) -> Self {
        UInt(v, std::marker::PhantomData)
    }
    /// The value as a usize (every `MAX` below fits in one on 64-bit targets).
    pub fn get(&self) -> usize {
        self.0 as usize
    }
}

impl<'a, 'py, A: IntArg> FromPyObject<'a, 'py> for UInt<A> {
    type Error = PyErr;
    fn extract(obj: pyo3::Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        uint_arg(A::NAME, &obj, A::MAX).map(UInt::new)
    }
}

macro_rules! int_args {
    ($($(#[$doc:meta])* $t:ident = $name:literal, $max:expr;)*) => {
        $($(#[$doc])* pub enum $t {}
        impl IntArg for $t {
            const NAME: &'static str = $name;
            const MAX: u64 = $max;
        })*
    };
}

int_args! {
    /// A random seed (any 64-bit value).
    Seed = "seed", u64::MAX;
    /// A number of configurations (the largest array length numpy allows).
    Count = "n", isize::MAX as u64;
    /// IK restarts and iterations.
    Restarts = "restarts", u32::MAX as u64;
    MaxIterations = "max_iterations", u32::MAX as u64;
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
