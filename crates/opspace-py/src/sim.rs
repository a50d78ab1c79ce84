//! `opspace.sim`: the Rust simulator in closed loop with a built-in controller
//! (GIL released) or a Python callable `f(t, q, v) -> tau`; returns a `SimLog`
//! (numpy arrays, `to_csv`). No algorithm lives here.

use crate::control::{float_field, required, PyController};
use crate::defaults;
use crate::convert::*;
use crate::batch::SIGNAL_POLL;
use crate::robot::PyRobot;
use numpy::{PyArray1, PyArrayMethods};
use opspace::control::Controller;
use opspace::sim::{Integrator, Log, Plane, SimConfig, Simulator};
use opspace::spatial::Vec3;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

/// A Python callable `f(t, q, v) -> tau` as a controller (runs with the GIL).
struct Callback {
    f: Py<PyAny>,
    error: Option<PyErr>,
}

impl Controller for Callback {
    fn torque(&mut self, t: f64, q: &[f64], v: &[f64], out: &mut [f64]) -> opspace::Result<()> {
        let r: PyResult<()> = Python::attach(|py| {
            let qa = PyArray1::from_slice(py, q);
            let va = PyArray1::from_slice(py, v);
            let tau = self.f.bind(py).call1((t, qa, va))?;
            let a = crate::convert::as_f64_array("controller output", &tau)?;
            let s = unsafe { a.as_slice()? };
            if s.len() != out.len() {
                return Err(error_of_class("ShapeError", format!("controller output: expected shape ({},), got ({},)", out.len(), s.len())));
            }
            out.copy_from_slice(s);
            Ok(())
        });
        r.map_err(|e| {
            let msg = e.to_string();
            self.error = Some(e);
            opspace::Error::invalid("Python controller", msg)
        })
    }
}

// ---------------------------------------------------------------- simulation

/// Steps between two reads of the clock for the signal check of a run (a read is ~25 ns).
const STEPS_PER_CLOCK_READ: u32 = 8;

/// A simulation log: one row per step (t, q, v, tau, task x and x_d, contact forces).
#[pyclass(name = "SimLog", module = "opspace._core", frozen)]
pub struct PyLog {
    log: Log,
}

fn rows<'py>(py: Python<'py>, a: &[f64], n: usize, w: usize) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_slice(py, a).reshape([n, w])?.into_any())
}

#[pymethods]
impl PyLog {
    /// Times (N,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.log.t)
    }
    /// Configurations (N, nq).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows(py, &self.log.q, self.log.len(), self.log.nq)
    }
    /// Velocities (N, nv).
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows(py, &self.log.v, self.log.len(), self.log.nv)
    }
    /// Applied torques (N, nv).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows(py, &self.log.tau, self.log.len(), self.log.nv)
    }
    /// Task coordinates (N, ntask) (position rows, then rotation vectors).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows(py, &self.log.x, self.log.len(), self.log.ntask)
    }
    /// Desired task coordinates (N, ntask).
    #[getter]
    fn x_d<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows(py, &self.log.x_d, self.log.len(), self.log.ntask)
    }
    /// Contact forces on the robot, world axes (N, ncontacts, 3).
    #[getter]
    fn contact_force<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyArray1::from_slice(py, &self.log.contact_force).reshape([self.log.len(), self.log.ncontact, 3])?.into_any())
    }
    fn __len__(&self) -> usize {
        self.log.len()
    }
    /// Writes the log as CSV (header: t, q0.., v0.., tau0.., x0.., xd0.., f0_x, ...).
    fn to_csv(&self, path: std::path::PathBuf) -> PyResult<()> {
        self.log.to_csv(&path.to_string_lossy()).py()
    }
    fn __repr__(&self) -> String {
        format!("<opspace.SimLog {} rows, nq={}, nv={}, task={}, contacts={}>", self.log.len(), self.log.nq, self.log.nv, self.log.ntask, self.log.ncontact)
    }
}

/// Simulators kept between calls (a short run's `Data` and buffers cost as much as 20 of
/// its steps to allocate and free); one is reused by a call of the same model (the same
/// `Arc`), [`Simulator::reset`] making it as new. At most [`SPARES`], the last ones used.
static SPARE: std::sync::Mutex<Vec<Simulator>> = std::sync::Mutex::new(Vec::new());
const SPARES: usize = 2;

/// A simulator of `model` with `config`: a spare one reset, or a new one. Never waits for
/// the spares' lock (a call holding it is another thread's, for a moment).
fn spare_simulator(model: &std::sync::Arc<opspace::Model>, config: SimConfig) -> PyResult<Simulator> {
    let spare = SPARE.try_lock().ok().and_then(|mut s| {
        let i = s.iter().position(|sim| std::sync::Arc::ptr_eq(&sim.model, model))?;
        Some(s.swap_remove(i))
    });
    match spare {
        Some(mut sim) => {
            sim.reset(config).py()?;
            Ok(sim)
        }
        None => Simulator::new(model.clone(), config).py(),
    }
}

/// Keeps `sim` (its log taken) for a next call, dropping the oldest spare beyond [`SPARES`].
fn keep_spare(sim: Simulator) {
    if let Ok(mut s) = SPARE.try_lock() {
        if s.len() >= SPARES {
            s.remove(0);
        }
        s.push(sim);
    }
}

/// Simulates `robot` (the true model) in closed loop with `controller` (a
/// built-in Controller, or a callable f(t, q, v) -> tau) from (q0, v0) for
/// `duration` seconds; see the module doc of `opspace.sim`.
#[pyfunction]
#[pyo3(signature = (robot, controller, q0, duration, v0=None, dt=defaults::sim().dt, integrator=defaults::integrator_name(defaults::sim().integrator),
                    joint_limits=defaults::sim().joint_limits, torque_limits=defaults::sim().torque_limits, contacts=None, plane=None,
                    max_speed=defaults::sim().max_speed, max_position=defaults::sim().max_position, t0=0.0))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    robot: &Bound<'_, PyRobot>,
    controller: &Bound<'_, PyAny>,
    q0: &Bound<'_, PyAny>,
    duration: f64,
    v0: Option<&Bound<'_, PyAny>>,
    dt: f64,
    integrator: &str,
    joint_limits: bool,
    torque_limits: bool,
    contacts: Option<&Bound<'_, PyList>>,
    plane: Option<&Bound<'_, PyAny>>,
    max_speed: f64,
    max_position: f64,
    t0: f64,
) -> PyResult<PyLog> {
    // the robot's current model, shared with the simulator (no copy)
    let model = robot.get().model();
    let integrator: Integrator = integrator.parse().py()?;
    let cfg = SimConfig { dt, integrator, joint_limits, torque_limits, max_speed, max_position };
    let mut sim = spare_simulator(&model, cfg)?;
    let q0 = dyn_vec_arg("q0", q0)?;
    let v0 = match v0 {
        Some(v) => dyn_vec_arg("v0", v)?,
        None => vec![0.0; model.nv],
    };
    sim.set_state(&q0, &v0, t0).py()?;
    if let Some(cs) = contacts {
        for c in cs.iter() {
            let (frame, point): (Bound<'_, PyAny>, Option<Bound<'_, PyAny>>) = if let Ok(t) = c.cast::<PyTuple>() {
                (t.get_item(0)?, if t.len() > 1 { Some(t.get_item(1)?) } else { None })
            } else {
                (c.clone(), None)
            };
            let f = frame_arg(&model, &frame)?;
            let p = match point {
                Some(p) => vec3_arg("contact point", &p)?,
                None => Vec3::zeros(),
            };
            sim.add_contact(&model.frames[f].name, p).py()?;
        }
    }
    if let Some(pl) = plane.filter(|p| !p.is_none()) {
        const P: &str = "Plane";
        let point = vec3_arg("plane point", &required(pl, P, "point")?)?;
        let normal = vec3_arg("plane normal", &required(pl, P, "normal")?)?;
        let p = Plane::new(point, normal, float_field(pl, P, "stiffness")?, float_field(pl, P, "damping")?, float_field(pl, P, "friction")?).py()?;
        sim.set_plane(p);
    }
    let result = if let Ok(c) = controller.cast::<PyController>() {
        let c = c.borrow();
        if c.nv != model.nv {
            return Err(error_of_class("ShapeError", format!("controller: built for nv = {}, the robot has nv = {}", c.nv, model.nv)));
        }
        // the built-in controllers and the simulator are plain Rust: the run goes on in the calling
        // thread with the GIL released, taking and releasing the controller's lock without it
        // (another thread may wait for the lock holding the GIL). Ctrl-C stops it between steps:
        // every SIGNAL_POLL of the run, the GIL is taken back for a signal check (as
        // `interruptible` does while it waits; a pool thread's hand-off cost 16 µs per call)
        let s = &mut sim;
        let inner = &c.inner;
        let mut signal: Option<PyErr> = None;
        let sig = &mut signal;
        let r = py.detach(move || {
            guarded(|| {
                let mut guard = inner.lock().map_err(|_| opspace::Error::invalid("controller", "poisoned lock"))?;
                let mut last = std::time::Instant::now();
                let mut k = 0u32;
                Ok(s.run_polled(&mut **guard, duration, || {
                    k = k.wrapping_add(1);
                    if !k.is_multiple_of(STEPS_PER_CLOCK_READ) || last.elapsed() < SIGNAL_POLL {
                        return true;
                    }
                    last = std::time::Instant::now();
                    match Python::attach(|py| py.check_signals()) {
                        Ok(()) => true,
                        Err(e) => {
                            *sig = Some(e);
                            false
                        }
                    }
                }))
            })
        });
        if let Some(e) = signal {
            return Err(e);
        }
        r.py()?
    } else if controller.is_callable() {
        let mut cb = Callback { f: controller.clone().unbind(), error: None };
        let r = guarded(|| sim.run(&mut cb, duration));
        if let (Err(_), Some(e)) = (&r, cb.error.take()) {
            return Err(e);
        }
        r
    } else {
        return Err(invalid("controller: expected an opspace Controller or a callable f(t, q, v) -> tau".into()));
    };
    let log = PyLog { log: std::mem::take(&mut sim.log) };
    if result.is_ok() {
        keep_spare(sim);
    }
    match result {
        Ok(()) => Ok(log),
        Err(e) => {
            let err = to_pyerr(&e, None);
            if let opspace::Error::Diverged { time, step, .. } = &e {
                let v = err.value(py);
                v.setattr("time", *time)?;
                v.setattr("step", *step)?;
                v.setattr("log", Py::new(py, log)?)?;
            }
            Err(err)
        }
    }
}


/// Registers the classes and functions of `opspace.sim`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLog>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)
}
