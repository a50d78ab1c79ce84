//! The one batch runner of the bindings, and the long calls' Ctrl-C.
//!
//! A binding describes its inputs ([`prepare`]) and output shapes and gives a closure
//! `f(model, data, inputs, outputs)` for one item. [`run_multi`] calls it once (1-D
//! inputs, on the robot's workspace, GIL held) or, for (N, width) inputs, N times on
//! the thread pool with the GIL released for the whole batch:
//!
//! * inputs are read in place (no copy of what numpy holds): an item whose numbers are
//!   not contiguous (a Fortran-order or strided array) is gathered into a small buffer;
//! * outputs are fresh uninitialised numpy arrays (every kernel writes all its output,
//!   so each entry is written exactly once; a batch's of 4 MB or more over a mapping of
//!   [`crate::outbuf`], which keeps a bounded spare of dropped ones) or the caller's `out=`
//!   array; those whose pages are already there, of 8 MB or more and items of 1 KB or more, are written with
//!   non-temporal stores; their sizes
//!   are computed with checked arithmetic and an allocation that fails is a MemoryError;
//!   a single call's output is the array of an earlier result that its caller dropped when
//!   there is one of its shape ([`crate::output::OutputCache`]: nobody can see the difference);
//! * the items are cut into chunks (several per thread, for the balance on a loaded
//!   machine), each chunk with its own `Data`;
//! * the calling thread waits with the GIL released and checks for signals every
//!   [`SIGNAL_POLL`]: on Ctrl-C the workers stop at their next item and the call raises
//!   KeyboardInterrupt ([`interruptible`], also used by IK; the simulator polls for
//!   signals itself in the calling thread, `Simulator::run_polled`).

use crate::convert::{error_of_class, to_pyerr, PyResultExt, MAX_ARGS};
use crate::output::{batch_output, out_arg, single_output, store_fence, stream_copy, STREAMING, STREAM_MIN_BYTES, STREAM_MIN_ITEM_BYTES};
use crate::robot::Snap;
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use opspace::cancel::Cancel;
use opspace::{Data, Model};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

pub use crate::convert::{input, prepare, Input, Prepared};

/// The output arrays of a call, in a fixed-capacity vector (no allocation besides the arrays).
pub type Outputs<'py> = arrayvec::ArrayVec<Bound<'py, PyArrayDyn<f64>>, MAX_ARGS>;

/// How often a thread waiting for a long call checks for signals.
pub const SIGNAL_POLL: Duration = Duration::from_millis(20);

/// Chunks per pool thread of a batch: enough for the balance when another process
/// takes a core for a while, few enough that a chunk's `Data` costs nothing.
const CHUNKS_PER_THREAD: usize = 8;

/// The thread pool of the batches, one per process. rayon's global pool does not
/// survive `fork` (the child has none of its threads and would wait for them
/// forever): a child makes its own pool on first use, and the parent's is leaked
/// there (its threads exist only in the parent). A pool that cannot start (no threads or
/// address space left for their stacks) is an OutOfMemoryError, and the next call tries again.
pub fn pool() -> PyResult<std::sync::Arc<rayon::ThreadPool>> {
    use std::sync::{Arc, Mutex};
    static POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);
    let pid = std::process::id();
    let mut slot = POOL.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((p, pool)) = slot.as_ref() {
        if *p == pid {
            return Ok(pool.clone());
        }
    }
    if let Some(stale) = slot.take() {
        std::mem::forget(stale);
    }
    let pool = rayon::ThreadPoolBuilder::new().build().map_err(|e| {
        error_of_class("OutOfMemoryError", format!("out of memory: the thread pool of the batches cannot start ({e}): no threads or address space left"))
    })?;
    let pool = Arc::new(pool);
    *slot = Some((pid, pool.clone()));
    Ok(pool)
}

/// Runs `work(cancel)` on the pool with the GIL released; the calling thread waits,
/// taking the GIL back every [`SIGNAL_POLL`] to check for signals. On a signal
/// (Ctrl-C) it sets `cancel`, waits for `work` to return (the work checks `cancel`
/// between its units: items, restarts, steps) and raises the signal's exception
/// (KeyboardInterrupt). Panics in `work` are caught (an opspace error).
pub fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&Cancel) -> opspace::Result<T> + Send) -> PyResult<T> {
    let cancel = Cancel::new();
    let pool = pool()?;
    let (tx, rx) = std::sync::mpsc::sync_channel(1);
    let (result, signal) = py.detach(move || {
        let mut signal: Option<PyErr> = None;
        let r = pool.in_place_scope(|s| {
            let c = cancel.clone();
            s.spawn(move |_| {
                let _ = tx.send(guarded(|| work(&c)));
            });
            loop {
                match rx.recv_timeout(SIGNAL_POLL) {
                    Ok(r) => return r,
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if signal.is_none() {
                            if let Err(e) = Python::attach(|py| py.check_signals()) {
                                signal = Some(e);
                                cancel.set();
                            }
                        }
                    }
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                        return Err(opspace::Error::invalid("internal error (please report)", "the worker ended without a result"))
                    }
                }
            }
        });
        (r, signal)
    });
    match signal {
        Some(e) => Err(e),
        None => result.py(),
    }
}

/// Runs `f`, turning a panic into an opspace error (no PanicException reaches Python).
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

// ---------------------------------------------------------------- views of numpy arrays

/// Where batch items stopped (an error of the core at item k, or Ctrl-C).
enum Stop {
    Failed(usize, opspace::Error),
    Cancelled,
}

/// The one batch loop of the bindings: `f(data, extra, k)` for the items k = 0..n in
/// parallel with the GIL released (see the module doc), one workspace (a `Data` and
/// `new_extra()`) per chunk. Panics become errors; the error of the lowest failing
/// item is raised, naming it. Returns the items' results in order.
pub fn batch_map<X, T, F>(py: Python<'_>, model: &Model, n: usize, new_extra: impl Fn() -> X + Sync, f: F) -> PyResult<Vec<T>>
where
    F: Fn(&mut Data, &mut X, usize) -> opspace::Result<T> + Sync,
    T: Send,
{
    if n == 0 {
        return Ok(Vec::new());
    }
    let pool = pool()?;
    let chunk = n.div_ceil(CHUNKS_PER_THREAD * pool.current_num_threads()).max(1);
    let first_failed = AtomicUsize::new(usize::MAX);
    let chunks = interruptible(py, |cancel| {
        Ok((0..n.div_ceil(chunk))
            .into_par_iter()
            .map(|c| {
                let items = c * chunk..((c + 1) * chunk).min(n);
                let mut done = Vec::with_capacity(items.len());
                if cancel.is_set() || items.start > first_failed.load(Ordering::Relaxed) {
                    return Ok(done);
                }
                let (mut d, mut x) = (Data::new(model), new_extra());
                for k in items {
                    if cancel.is_set() {
                        return Err(Stop::Cancelled);
                    }
                    if k > first_failed.load(Ordering::Relaxed) {
                        break; // a lower item failed: this result is not needed
                    }
                    match guarded(|| f(&mut d, &mut x, k)) {
                        Ok(t) => done.push(t),
                        Err(e) => {
                            store_fence();
                            first_failed.fetch_min(k, Ordering::Relaxed);
                            return Err(Stop::Failed(k, e));
                        }
                    }
                }
                store_fence(); // (the chunk's streamed outputs are visible before it reports)
                Ok(done)
            })
            .collect::<Vec<Result<Vec<T>, Stop>>>())
    })?;
    let mut failed: Option<(usize, opspace::Error)> = None;
    let mut all = Vec::with_capacity(n);
    for c in chunks {
        match c {
            Ok(v) => all.extend(v),
            Err(Stop::Failed(k, e)) if failed.as_ref().is_none_or(|(j, _)| k < *j) => failed = Some((k, e)),
            Err(_) => {}
        }
    }
    match failed {
        Some((k, e)) => Err(to_pyerr(&e, Some(format!("batch item {k}")))),
        None if all.len() == n => Ok(all),
        None => Err(error_of_class("InvalidArgumentError", "the batch was cancelled".into())),
    }
}

/// [`batch_map`] for a batch of `n` (`batch` Some(n)), or for a single item on the
/// robot's workspace (GIL held, errors without an item prefix).
pub fn map_items<X, T, F>(py: Python<'_>, robot: &Snap<'_>, batch: Option<usize>, new_extra: impl Fn() -> X + Sync, f: F) -> PyResult<Vec<T>>
where
    F: Fn(&mut Data, &mut X, usize) -> opspace::Result<T> + Sync,
    T: Send,
{
    match batch {
        None => Ok(vec![robot.with_data(|d| guarded(|| f(d, &mut new_extra(), 0))).py()?]),
        Some(n) => batch_map(py, &robot.model, n, new_extra, f),
    }
}

/// A read-only view of one prepared input, read in place: `width` numbers per item,
/// strides in elements (a 1-D input is one item).
#[derive(Clone, Copy)]
pub struct InView {
    ptr: *const f64,
    items: usize,
    width: usize,
    item_stride: isize,
    stride: isize,
}
// SAFETY: the views only read arrays that the call keeps alive until the batch ends.
unsafe impl Send for InView {}
unsafe impl Sync for InView {}

impl InView {
    const NONE: InView = InView { ptr: std::ptr::null(), items: 0, width: 0, item_stride: 0, stride: 0 };
    /// The view of input `i` of `prepared` (which must outlive every use of the view).
    pub fn of(prepared: &Prepared<'_>, i: usize) -> Self {
        let (a, width) = &prepared.arrays[i];
        let s = a.strides();
        // aligned float64 arrays only (as_f64_strided): byte strides are multiples of 8
        let (items, item_stride, stride) = match s.len() {
            1 => (1, 0, s[0] / 8),
            _ => (a.shape()[0], s[0] / 8, s[1] / 8),
        };
        InView { ptr: a.data(), items, width: *width, item_stride, stride }
    }
    /// Item k: in place when its numbers are contiguous, else gathered into `buf`.
    ///
    /// # Safety
    /// The array outlives `'a` (k is checked).
    pub unsafe fn item<'a>(&self, k: usize, buf: &'a mut Vec<f64>) -> &'a [f64] {
        assert!(k < self.items, "batch item {k} of {}", self.items);
        if self.width == 0 {
            return &[];
        }
        let p = unsafe { self.ptr.offset(k as isize * self.item_stride) };
        if self.stride == 1 {
            return unsafe { std::slice::from_raw_parts(p, self.width) };
        }
        buf.clear();
        buf.extend((0..self.width as isize).map(|i| unsafe { *p.offset(i * self.stride) }));
        buf
    }
}

/// The views of every input of `prepared` (the first `prepared.arrays.len()` set).
fn views(prepared: &Prepared<'_>) -> [InView; MAX_ARGS] {
    let mut v = [InView::NONE; MAX_ARGS];
    for (i, slot) in v.iter_mut().take(prepared.arrays.len()).enumerate() {
        *slot = InView::of(prepared, i);
    }
    v
}

/// Item k of each input: in place, or gathered into its buffer of `bufs`.
///
/// SAFETY: k is within every view's items (checked) and the arrays outlive `'a`.
unsafe fn item_inputs<'a>(views: &[InView], bufs: &'a mut [Vec<f64>; MAX_ARGS], k: usize) -> [&'a [f64]; MAX_ARGS] {
    const EMPTY: &[f64] = &[];
    let mut ins: [&[f64]; MAX_ARGS] = [EMPTY; MAX_ARGS];
    for ((slot, v), buf) in ins.iter_mut().zip(views).zip(bufs.iter_mut()) {
        *slot = unsafe { v.item(k, buf) };
    }
    ins
}

/// An output's memory for the workers: item k owns `[k·item, (k+1)·item)`.
#[derive(Clone, Copy)]
struct OutView(*mut f64, usize);
// SAFETY: items write disjoint ranges of arrays that the call keeps alive.
unsafe impl Send for OutView {}
unsafe impl Sync for OutView {}

/// Runs `f` on single or batched inputs; returns one array per output shape: fresh
/// ones, or for the first output the caller's `out` (see the module doc).
///
/// `f(model, data, inputs, outputs)`: `inputs[k]` is the k-th input item,
/// `outputs[k]` the k-th output item (row-major, of `out_shapes[k]`), to be written whole.
pub fn run_multi<'py, F>(
    py: Python<'py>,
    robot: &Snap<'_>,
    prepared: &Prepared<'py>,
    out_shapes: &[&[usize]],
    out: Option<&Bound<'py, PyAny>>,
    f: F,
) -> PyResult<Outputs<'py>>
where
    F: Fn(&Model, &mut Data, &[&[f64]], &mut [&mut [f64]]) -> opspace::Result<()> + Sync,
{
    run_multi_with(py, robot, prepared, out_shapes, out, || (), |m, d, _, i, o| f(m, d, i, o))
}

/// [`run_multi`] with a scratch `new_extra()` beside the `Data`: made once for a single
/// item and once per chunk of a batch (as the `Data` of a chunk), not per item.
pub fn run_multi_with<'py, X, F>(
    py: Python<'py>,
    robot: &Snap<'_>,
    prepared: &Prepared<'py>,
    out_shapes: &[&[usize]],
    out: Option<&Bound<'py, PyAny>>,
    new_extra: impl Fn() -> X + Sync,
    f: F,
) -> PyResult<Outputs<'py>>
where
    F: Fn(&Model, &mut Data, &mut X, &[&[f64]], &mut [&mut [f64]]) -> opspace::Result<()> + Sync,
{
    match prepared.batch {
        None => run_one(py, robot, prepared, out_shapes, out, new_extra, f),
        Some(n) => run_batch(py, robot, prepared, n, out_shapes, out, new_extra, false, |m, d, x, i, o| f(m, d, x, i, o).map(|()| None)),
    }
}

/// [`run`] for a kernel whose result is a slice of its workspace (A, b, g): `f` returns it and
/// the runner copies it into the output (a streamed output straight from the workspace, with
/// no staging copy: for the Talos mass matrix 11.5 KB per item).
pub fn run_copied<'py, F>(py: Python<'py>, robot: &Snap<'_>, prepared: &Prepared<'py>, out_shape: &[usize], out: Option<&Bound<'py, PyAny>>, f: F) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
where
    F: for<'d> Fn(&Model, &'d mut Data, &[&[f64]]) -> opspace::Result<&'d [f64]> + Sync,
{
    let mut v = match prepared.batch {
        None => run_one(py, robot, prepared, &[out_shape], out, || (), |m, d, _, i, o| {
            o[0].copy_from_slice(f(m, d, i)?);
            Ok(())
        })?,
        Some(n) => run_batch(py, robot, prepared, n, &[out_shape], out, || (), true, |m, d, _, i, _| f(m, d, i).map(Some))?,
    };
    Ok(v.pop().expect("one output"))
}

/// The batch of [`run_multi_with`] (n items). `copied`: `f` writes nothing and returns the
/// numbers of the single output (Some), which are copied (or streamed) into it here.
#[allow(clippy::too_many_arguments)]
fn run_batch<'py, X, F>(
    py: Python<'py>,
    robot: &Snap<'_>,
    prepared: &Prepared<'py>,
    n: usize,
    out_shapes: &[&[usize]],
    out: Option<&Bound<'py, PyAny>>,
    new_extra: impl Fn() -> X + Sync,
    copied: bool,
    f: F,
) -> PyResult<Outputs<'py>>
where
    F: for<'d> Fn(&Model, &'d mut Data, &mut X, &[&[f64]], &mut [&mut [f64]]) -> opspace::Result<Option<&'d [f64]>> + Sync,
{
    let (nin, nout) = (prepared.arrays.len(), out_shapes.len());
    assert!(nout <= MAX_ARGS && nin <= MAX_ARGS, "at most {MAX_ARGS} inputs and outputs");
    assert!(!copied || nout == 1, "a copied result is one output");
    // fixed-size arrays, not vectors: the batch's bookkeeping allocates nothing per item
    let (ins, mut ptrs) = (views(prepared), [OutView(std::ptr::null_mut(), 0); MAX_ARGS]);
    // which outputs are written with non-temporal stores, each item through a staging buffer:
    // a large one whose pages are already there (the caller's `out=`, a spare mapping): no
    // read of its lines from memory before they are written, half the memory traffic. (Not
    // pages that are new: the kernel zeroes them through the cache on first touch, where
    // ordinary stores find them; measured, streaming made the fresh Talos A batch slower.)
    let mut stream = [false; MAX_ARGS];
    let mut outs = Outputs::new();
    for (i, s) in out_shapes.iter().enumerate() {
        let mut dims = [0usize; MAX_ARGS];
        assert!(s.len() < MAX_ARGS, "at most {MAX_ARGS} dimensions");
        dims[0] = n;
        dims[1..1 + s.len()].copy_from_slice(s);
        let dims = &dims[..1 + s.len()];
        let (a, resident) = match out.filter(|o| i == 0 && !o.is_none()) {
            Some(o) => (out_arg(o, dims, prepared)?, true),
            None => batch_output(py, dims)?,
        };
        let item: usize = s.iter().product();
        stream[i] = STREAMING && resident && item * 8 >= STREAM_MIN_ITEM_BYTES && item.saturating_mul(n).saturating_mul(8) >= STREAM_MIN_BYTES;
        ptrs[i] = OutView(a.data(), item);
        outs.push(a);
    }
    let model = &robot.model;
    let stage_len: usize = if copied { 0 } else { ptrs[..nout].iter().zip(&stream).filter(|(_, s)| **s).map(|(p, _)| p.1).sum() };
    // gather buffers (they allocate only for an input whose items are not contiguous), the staging buffer
    let scratch = || -> ([Vec<f64>; MAX_ARGS], Vec<f64>, X) { (std::array::from_fn(|_| Vec::new()), vec![0.0; stage_len], new_extra()) };
    let item = |d: &mut Data, (bufs, stage, x): &mut ([Vec<f64>; MAX_ARGS], Vec<f64>, X), k: usize| {
        // SAFETY: k < the batch; the inputs live until the call returns
        let in_sl = unsafe { item_inputs(&ins[..nin], bufs, k) };
        let mut out_sl: [&mut [f64]; MAX_ARGS] = Default::default();
        if copied {
            let src = f(model, d, x, &in_sl[..nin], &mut [])?.expect("a copied result");
            let p = ptrs[0];
            assert!(src.len() == p.1, "a result of {} numbers for an output of {}", src.len(), p.1);
            // SAFETY: item k writes only its own disjoint range of the output
            unsafe {
                if stream[0] {
                    stream_copy(p.0.add(k * p.1), src)
                } else {
                    std::ptr::copy_nonoverlapping(src.as_ptr(), p.0.add(k * p.1), p.1)
                }
            }
            return Ok(());
        }
        let mut rest = &mut stage[..];
        for ((slot, p), &st) in out_sl.iter_mut().zip(&ptrs[..nout]).zip(&stream) {
            if st {
                let (a, b) = std::mem::take(&mut rest).split_at_mut(p.1);
                *slot = a;
                rest = b;
            } else {
                // SAFETY: item k writes only its own disjoint range of each output
                *slot = unsafe { std::slice::from_raw_parts_mut(p.0.add(k * p.1), p.1) };
            }
        }
        f(model, d, x, &in_sl[..nin], &mut out_sl[..nout])?;
        if stage_len > 0 {
            for ((o, p), _) in out_sl[..nout].iter().zip(&ptrs[..nout]).zip(&stream).filter(|(_, s)| **s) {
                // SAFETY: item k writes only its own disjoint range of each output
                unsafe { stream_copy(p.0.add(k * p.1), o) };
            }
        }
        Ok(())
    };
    batch_map(py, model, n, scratch, item)?;
    Ok(outs)
}

/// The single item of [`run_multi_with`] (1-D inputs), on the robot's workspace with the GIL
/// held: the inputs read in place (a strided one gathered), the outputs fresh or the caller's.
/// Its own code, not the batch's with n = 1: no views of every input slot, no per-item
/// closure, no array of eight gather buffers (a single call's bookkeeping is most of its cost
/// for the small models).
#[inline]
fn run_one<'py, X, F>(
    py: Python<'py>,
    robot: &Snap<'_>,
    prepared: &Prepared<'py>,
    out_shapes: &[&[usize]],
    out: Option<&Bound<'py, PyAny>>,
    new_extra: impl Fn() -> X,
    f: F,
) -> PyResult<Outputs<'py>>
where
    F: Fn(&Model, &mut Data, &mut X, &[&[f64]], &mut [&mut [f64]]) -> opspace::Result<()>,
{
    let mut outs = Outputs::new();
    for (i, s) in out_shapes.iter().enumerate() {
        outs.push(match out.filter(|o| i == 0 && !o.is_none()) {
            Some(o) => out_arg(o, s, prepared)?,
            None => single_output(py, robot, s)?,
        });
    }
    let mut gathered: [Vec<f64>; MAX_ARGS] = Default::default();
    let ins = one_item(prepared, &mut gathered);
    let mut out_sl: [&mut [f64]; MAX_ARGS] = Default::default();
    for (slot, a) in out_sl.iter_mut().zip(&outs) {
        // SAFETY: a C-contiguous float64 array of the call's (fresh, or checked by out_arg)
        *slot = unsafe { std::slice::from_raw_parts_mut(a.data(), a.len()) };
    }
    let nin = prepared.arrays.len();
    robot.with_data(|d| guarded(|| f(&robot.model, d, &mut new_extra(), &ins[..nin], &mut out_sl[..outs.len()]))).py()?;
    Ok(outs)
}

/// The numbers of each single (1-D) input of `prepared`: in place when contiguous, else
/// gathered into its buffer of `gathered`.
#[inline]
fn one_item<'a>(prepared: &'a Prepared<'_>, gathered: &'a mut [Vec<f64>; MAX_ARGS]) -> [&'a [f64]; MAX_ARGS] {
    const EMPTY: &[f64] = &[];
    let mut ins: [&[f64]; MAX_ARGS] = [EMPTY; MAX_ARGS];
    for ((slot, (a, width)), buf) in ins.iter_mut().zip(&prepared.arrays).zip(gathered.iter_mut()) {
        let stride = a.strides().first().map_or(8, |s| *s / 8);
        // SAFETY: a 1-D aligned float64 array of `width` numbers (prepare checked), alive for 'a
        *slot = unsafe {
            if *width == 0 {
                EMPTY
            } else if stride == 1 {
                std::slice::from_raw_parts(a.data(), *width)
            } else {
                buf.extend((0..*width as isize).map(|i| *a.data().offset(i * stride)));
                buf
            }
        };
    }
    ins
}

/// [`run_multi`] with one output (`out`: the caller's array for it, or None).
pub fn run<'py, F>(
    py: Python<'py>,
    robot: &Snap<'_>,
    prepared: &Prepared<'py>,
    out_shape: &[usize],
    out: Option<&Bound<'py, PyAny>>,
    f: F,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
where
    F: Fn(&Model, &mut Data, &[&[f64]], &mut [f64]) -> opspace::Result<()> + Sync,
{
    run_with(py, robot, prepared, out_shape, out, || (), |m, d, _, i, o| f(m, d, i, o))
}

/// [`run_multi_with`] with one output.
pub fn run_with<'py, X, F>(
    py: Python<'py>,
    robot: &Snap<'_>,
    prepared: &Prepared<'py>,
    out_shape: &[usize],
    out: Option<&Bound<'py, PyAny>>,
    new_extra: impl Fn() -> X + Sync,
    f: F,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
where
    F: Fn(&Model, &mut Data, &mut X, &[&[f64]], &mut [f64]) -> opspace::Result<()> + Sync,
{
    let mut v = run_multi_with(py, robot, prepared, &[out_shape], out, new_extra, |m, d, x, i, o| f(m, d, x, i, &mut *o[0]))?;
    Ok(v.pop().expect("one output"))
}

/// [`run`] for a scalar result: a float for single inputs, an (N,) array for batches
/// (or the caller's `out`).
pub fn run_scalar<'py, F>(py: Python<'py>, robot: &Snap<'_>, prepared: &Prepared<'py>, out: Option<&Bound<'py, PyAny>>, f: F) -> PyResult<Bound<'py, PyAny>>
where
    F: Fn(&Model, &mut Data, &[&[f64]]) -> opspace::Result<f64> + Sync,
{
    run_scalar_with(py, robot, prepared, out, || (), |m, d, _, i| f(m, d, i))
}

/// [`run_with`] for a scalar result.
pub fn run_scalar_with<'py, X, F>(
    py: Python<'py>,
    robot: &Snap<'_>,
    prepared: &Prepared<'py>,
    out: Option<&Bound<'py, PyAny>>,
    new_extra: impl Fn() -> X + Sync,
    f: F,
) -> PyResult<Bound<'py, PyAny>>
where
    F: Fn(&Model, &mut Data, &mut X, &[&[f64]]) -> opspace::Result<f64> + Sync,
{
    let given = out.is_some_and(|o| !o.is_none());
    if prepared.batch.is_none() && !given {
        // one item: the float itself, no 0-d array in between
        let nin = prepared.arrays.len();
        let mut gathered: [Vec<f64>; MAX_ARGS] = Default::default();
        let ins = one_item(prepared, &mut gathered);
        let x = robot.with_data(|d| guarded(|| f(&robot.model, d, &mut new_extra(), &ins[..nin]))).py()?;
        return Ok(x.into_pyobject(py)?.into_any());
    }
    let a = run_with(py, robot, prepared, &[], out, new_extra, |m, d, x, i, o| {
        o[0] = f(m, d, x, i)?;
        Ok(())
    })?;
    if prepared.batch.is_some() || given {
        Ok(a.into_any())
    } else {
        // SAFETY: a fresh 0-d array of one float
        let x: f64 = unsafe { *a.data() };
        Ok(x.into_pyobject(py)?.into_any())
    }
}
