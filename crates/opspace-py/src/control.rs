//! `opspace.control`: the built-in controllers (`Controller`), each on its own
//! model estimate (the robot it was built from), from typed task, posture and
//! force objects (`opspace.control.Task`, `Posture`, `Force`). No algorithm lives here.

use crate::convert::*;
use crate::robot::PyRobot;
use crate::task::regularization;
use crate::trajectory::{PyOrientationTrajectory, PyTrajectory};
use crate::output::{single_output, GilCell, OutputCache, OutputOwner};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use opspace::control::orientation::OrientationError;
use opspace::control::trajectory::ConstantOrientation;
use opspace::control::{ComputedTorque, Controller, ForceControl, FrameTask, JointPd, Law, OpspaceController, Posture, TaskPd};
use opspace::spatial::Vec3;
use opspace::Model;
use pyo3::prelude::*;
use crate::pickle::{call_core, reduce_call, Call};
use pyo3::types::{PyList, PyTuple};
use std::sync::Mutex;

// ---------------------------------------------------------------- controllers

/// A built-in controller running in Rust on its own model estimate (the robot
/// it was built from). Build with the functions of `opspace.control`.
#[pyclass(name = "Controller", module = "opspace._core", subclass)]
pub struct PyController {
    pub(crate) inner: Mutex<Box<dyn Controller>>,
    kind: &'static str,
    pub(crate) nv: usize,
    /// The constructor call (pickling rebuilds the controller from it, in its initial state).
    call: Option<Call>,
    /// Dropped torque arrays, handed out again (see `output::OutputCache`).
    outputs: GilCell<OutputCache>,
}

impl OutputOwner for PyController {
    fn outputs<R>(&self, py: Python<'_>, f: impl FnOnce(&mut OutputCache) -> R) -> R {
        self.outputs.with(py, f)
    }
}

impl PyController {
    pub(crate) fn new(c: Box<dyn Controller>, kind: &'static str, nv: usize) -> Self {
        PyController { inner: Mutex::new(c), kind, nv, call: None, outputs: GilCell::new(OutputCache::default()) }
    }
    /// Remembers the constructor call `opspace._core.<function>(robot, *args)` (the robot as
    /// it is now: a later change to it does not change this controller).
    pub(crate) fn built_by<'py>(mut self, function: &'static str, robot: &Bound<'py, PyRobot>, args: Bound<'py, PyTuple>) -> PyResult<Self> {
        let py = robot.py();
        let mut items: Vec<Bound<'py, PyAny>> = vec![robot.get().snapshot(py)?.into_any().into_bound(py)];
        items.extend(args.iter());
        let all = PyTuple::new(py, items)?;
        self.call = Some(Call::new(function, all));
        Ok(self)
    }
}

/// The largest nv whose ticks run with the GIL held: an arm's tick takes 1–3 µs, of which
/// releasing and re-taking the GIL would be a measurable part, and in that time no other
/// Python thread is kept waiting long (the interpreter's switch interval is 5 ms).
const GIL_HELD_MAX_NV: usize = 12;

/// How often a reader waiting for a controller's lock checks for signals.
const LOCK_POLL: std::time::Duration = std::time::Duration::from_micros(200);

impl PyController {
    /// Runs `f` on the controller. A simulation on another thread holds the controller's
    /// lock for its whole run with the GIL released: wait for the lock without the GIL
    /// (other Python threads keep running) and honour Ctrl-C while waiting. `f` is short
    /// (it reads the last tick) and runs with the GIL held.
    fn with_lock<R>(&self, py: Python<'_>, f: impl FnOnce(&mut dyn Controller) -> R) -> PyResult<R> {
        let mut c = self.lock(py)?;
        Ok(f(&mut **c))
    }

    /// Whether a tick releases the GIL: the whole-body controller (its QP) and robots above
    /// [`GIL_HELD_MAX_NV`] dofs, whose ticks are long enough for other threads to gain more
    /// than the release costs.
    fn releases_gil(&self) -> bool {
        self.kind == "whole_body" || self.nv > GIL_HELD_MAX_NV
    }

    /// The controller's lock, waited for without the GIL and with Ctrl-C checks.
    fn lock(&self, py: Python<'_>) -> PyResult<std::sync::MutexGuard<'_, Box<dyn Controller>>> {
        loop {
            match self.inner.try_lock() {
                Ok(c) => return Ok(c),
                Err(std::sync::TryLockError::Poisoned(_)) => return Err(invalid("controller: poisoned lock".into())),
                Err(std::sync::TryLockError::WouldBlock) => {
                    py.detach(|| std::thread::sleep(LOCK_POLL));
                    py.check_signals()?;
                }
            }
        }
    }
}

#[pymethods]
impl PyController {
    /// Γ (nv,) at time t and state (q, v) — one control tick.
    fn torque<'py>(&self, py: Python<'py>, t: f64, q: &Bound<'py, PyAny>, v: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        opspace::error::check_finite("t", &[t]).py()?;
        let qa = crate::convert::as_f64_array("q", q)?;
        let va = crate::convert::as_f64_array("v", v)?;
        // an uninitialised (or reused) output: every `Controller::torque` writes all of `out_tau`
        // when it succeeds, and on an error the array is not returned
        let out = single_output(py, self, &[self.nv])?;
        {
            let (qs, vs) = unsafe { (qa.as_slice()?, va.as_slice()?) };
            let o = unsafe { out.as_slice_mut()? };
            // wait for the lock without the GIL (a simulation on another thread holds it with the
            // GIL released, and needs the GIL back to return); then tick, without the GIL only
            // where the tick is long enough for that to pay (see `releases_gil`)
            let mut guard = self.lock(py)?;
            let c: &mut dyn Controller = &mut **guard;
            if self.releases_gil() {
                py.detach(|| guarded(|| c.torque(t, qs, vs, o))).py()?;
            } else {
                guarded(|| c.torque(t, qs, vs, o)).py()?;
            }
        }
        Ok(out)
    }
    /// Number of task coordinates logged (x, x_d).
    #[getter]
    fn task_dim(&self, py: Python<'_>) -> PyResult<usize> {
        self.with_lock(py, |c| c.task_dim())
    }
    /// (x, x_d) (task_dim,) each: the task coordinates and their desired values at the
    /// last ``torque`` call (what a simulation logs).
    fn task_state<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        let (x, xd) = self.with_lock(py, |c| {
            let n = c.task_dim();
            let (mut x, mut xd) = (vec![0.0; n], vec![0.0; n]);
            c.task_state(&mut x, &mut xd);
            (x, xd)
        })?;
        Ok((PyArray1::from_vec(py, x), PyArray1::from_vec(py, xd)))
    }
    /// Gives the controller the measured contact forces (ncontacts, 3): world axes,
    /// applied by the environment on the robot, one row per contact (force control
    /// reads row ``contact``). Simulators call it before each ``torque``.
    fn sense_contacts(&self, forces: &Bound<'_, PyAny>) -> PyResult<()> {
        let m = matrix_arg("forces", forces, None, Some(3))?;
        let f: Vec<Vec3> = (0..m.nrows()).map(|r| Vec3::new(m[(r, 0)], m[(r, 1)], m[(r, 2)])).collect();
        self.with_lock(forces.py(), |c| c.sense_contacts(&f))
    }
    /// What the singularity treatment did to each task at the last ``torque`` call: a list
    /// of dicts (task, applied, singular: the number of singular directions, dropped,
    /// min_ratio, directions: (singular, m) unit vectors in task coordinates by increasing
    /// ratio, ratios, weights: the fraction of each direction's inertia the task kept, the
    /// rest went to the nullspace). Empty for controllers without operational-space tasks.
    fn singularity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let reports = self.with_lock(py, |c| c.singularity())?;
        let out = PyList::empty(py);
        for r in reports {
            let d = pyo3::types::PyDict::new(py);
            d.set_item("task", r.task)?;
            d.set_item("applied", r.status.applied)?;
            d.set_item("singular", r.status.singular)?;
            d.set_item("dropped", r.status.dropped)?;
            d.set_item("min_ratio", r.status.min_ratio)?;
            let m = r.dim;
            let flat: Vec<f64> = r.directions.concat();
            d.set_item("directions", numpy::PyArray1::from_vec(py, flat).reshape([r.directions.len(), m])?)?;
            d.set_item("ratios", PyArray1::from_vec(py, r.ratios))?;
            d.set_item("weights", PyArray1::from_vec(py, r.weights))?;
            out.append(d)?;
        }
        Ok(out)
    }
    fn __repr__(&self) -> String {
        format!("<opspace.Controller {}>", self.kind)
    }
    /// Pickles the controller as its constructor call (unpickled in its initial state).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (&'static str, Py<PyTuple>))> {
        reduce_call(&py.get_type::<PyController>(), self.call.as_ref(), "Controller")
    }
    #[classmethod]
    fn _rebuild<'py>(cls: &Bound<'py, pyo3::types::PyType>, function: &str, args: &Bound<'py, PyTuple>) -> PyResult<Bound<'py, PyAny>> {
        call_core(cls.py(), function, args)
    }
}

/// Attribute `name` of a typed argument object (`what` names it in errors):
/// None when the attribute is None. The objects are the frozen dataclasses of
/// `opspace.control` / `opspace.sim`, which carry every field with its default.
pub(crate) fn field<'py>(obj: &Bound<'py, PyAny>, what: &str, name: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    let v = obj.getattr(name).map_err(|_| invalid(format!("{what}: expected an opspace {what} object (no attribute '{name}'), got {}", type_name(obj))))?;
    Ok(if v.is_none() { None } else { Some(v) })
}

/// A required field.
pub(crate) fn required<'py>(obj: &Bound<'py, PyAny>, what: &str, name: &str) -> PyResult<Bound<'py, PyAny>> {
    field(obj, what, name)?.ok_or_else(|| invalid(format!("{what}: '{name}' is required")))
}

/// A required float field.
pub(crate) fn float_field(obj: &Bound<'_, PyAny>, what: &str, name: &str) -> PyResult<f64> {
    required(obj, what, name)?.extract::<f64>().map_err(|_| invalid(format!("{what}.{name}: expected a float")))
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

pub(crate) fn trajectory_field(obj: &Bound<'_, PyAny>, what: &str, name: &str) -> PyResult<Option<Box<dyn opspace::control::trajectory::Trajectory>>> {
    field(obj, what, name)?
        .map(|tr| {
            let tr = tr.cast::<PyTrajectory>().map_err(|_| invalid(format!("{what}.{name}: expected an opspace Trajectory")))?;
            Ok(tr.get().kind.boxed())
        })
        .transpose()
}

/// A frame task from an `opspace.control.Task`.
pub(crate) fn frame_task(model: &Model, task: &Bound<'_, PyAny>) -> PyResult<FrameTask> {
    const T: &str = "Task";
    let f = frame_arg(model, &required(task, T, "frame")?)?;
    let name = model.frames[f].name.clone();
    let point = match field(task, T, "point")? {
        Some(p) => vec3_arg("point", &p)?,
        None => Vec3::zeros(),
    };
    let rows: Vec<usize> = required(task, T, "rows")?.extract()?;
    let orientation = match field(task, T, "orientation")? {
        Some(o) => Some(o.extract::<String>()?.parse::<OrientationError>().py()?),
        None => None,
    };
    let mut t = FrameTask::new(model, &name, point, &rows, orientation).py()?;
    if let Some(g) = field(task, T, "goal")? {
        t = t.with_goal(&dyn_vec_arg("goal", &g)?).py()?;
    }
    if let Some(tr) = trajectory_field(task, T, "trajectory")? {
        t = t.with_position_target(tr).py()?;
    }
    if let Some(r) = field(task, T, "orientation_goal")? {
        t = t.with_orientation_target(Box::new(ConstantOrientation(rotation_arg("orientation_goal", &r)?)));
    }
    if let Some(tr) = field(task, T, "orientation_trajectory")? {
        let tr = tr.cast::<PyOrientationTrajectory>().map_err(|_| invalid("orientation_trajectory: expected an opspace OrientationTrajectory".into()))?;
        t = t.with_orientation_target(tr.get().kind.boxed());
    }
    let (kp, kv) = (float_field(task, T, "kp")?, float_field(task, T, "kv")?);
    t = t.with_gains(kp, kv).py()?;
    let or = |name: &str, default: f64| -> PyResult<f64> { Ok(field(task, T, name)?.map(|x| x.extract::<f64>()).transpose()?.unwrap_or(default)) };
    t = t.with_rotation_gains(or("kp_rot", kp)?, or("kv_rot", kv)?).py()?;
    let law: String = required(task, T, "law")?.extract()?;
    let law = match law.as_str() {
        "goal" => Law::Goal,
        "tracking" => Law::Tracking,
        "velocity_saturation" => Law::VelocitySaturation { v_max: or("v_max", f64::INFINITY)?, w_max: or("w_max", f64::INFINITY)? },
        other => return Err(invalid(format!("law: '{other}' is none of 'goal', 'tracking', 'velocity_saturation'"))),
    };
    t = t.with_law(law).py()?;
    let reg: Option<String> = field(task, T, "regularization")?.map(|r| r.extract()).transpose()?;
    let reg = regularization(reg.as_deref(), float_field(task, T, "threshold")?, float_field(task, T, "lower")?, float_field(task, T, "k")?)?;
    t.with_regularization(reg).py()
}

/// The nullspace posture from an `opspace.control.Posture`.
pub(crate) fn posture(p: &Bound<'_, PyAny>) -> PyResult<Posture> {
    const P: &str = "Posture";
    let (kp, kv) = (float_field(p, P, "kp")?, float_field(p, P, "kv")?);
    match (field(p, P, "q")?, trajectory_field(p, P, "trajectory")?) {
        (Some(q), None) => Posture::new(&dyn_vec_arg("posture q", &q)?, kp, kv).py(),
        (None, Some(tr)) => Posture::tracking(tr, kp, kv).py(),
        _ => Err(invalid("posture: give exactly one of 'q' and 'trajectory'".into())),
    }
}

/// Force control on a first task of `m` coordinates from an `opspace.control.Force`.
fn force_control(m: usize, f: &Bound<'_, PyAny>) -> PyResult<ForceControl> {
    const F: &str = "Force";
    let dirs: Vec<Vec<f64>> = required(f, F, "directions")?.extract()?;
    let f_d = dyn_vec_arg("f_d", &required(f, F, "f_d")?)?;
    let contact: usize = required(f, F, "contact")?.extract()?;
    ForceControl::new(m, &dirs, &f_d, float_field(f, F, "kpf")?, float_field(f, F, "kif")?, float_field(f, F, "kvf")?, contact).py()
}

pub(crate) fn robot_model(robot: &Bound<'_, PyRobot>) -> Model {
    (*robot.get().model()).clone()
}

/// Joint-space PD with gravity compensation on the estimate `robot`.
#[pyfunction]
pub fn joint_pd(robot: &Bound<'_, PyRobot>, q_goal: &Bound<'_, PyAny>, kp: f64, kv: f64) -> PyResult<PyController> {
    let m = robot_model(robot);
    let nv = m.nv;
    let c = JointPd::new(m, &dyn_vec_arg("q_goal", q_goal)?, kp, kv).py()?;
    PyController::new(Box::new(c), "joint_pd", nv).built_by("joint_pd", robot, (q_goal, kp, kv).into_pyobject(robot.py())?)
}

/// Computed-torque tracking of a joint trajectory on the estimate `robot`.
#[pyfunction]
pub fn computed_torque(robot: &Bound<'_, PyRobot>, trajectory: &Bound<'_, PyTrajectory>, kp: f64, kv: f64) -> PyResult<PyController> {
    let m = robot_model(robot);
    let nv = m.nv;
    let c = ComputedTorque::new(m, trajectory.get().kind.boxed(), kp, kv).py()?;
    PyController::new(Box::new(c), "computed_torque", nv).built_by("computed_torque", robot, (trajectory, kp, kv).into_pyobject(robot.py())?)
}

/// Task-oriented Γ = JᵀF, F = −kp(x − x_g) − kv ẋ + p̂ (no decoupling), for an `opspace.control.Task`.
#[pyfunction]
pub fn task_pd(robot: &Bound<'_, PyRobot>, task: &Bound<'_, PyAny>) -> PyResult<PyController> {
    let m = robot_model(robot);
    let nv = m.nv;
    let t = frame_task(&m, task)?;
    PyController::new(Box::new(TaskPd::new(m, t).py()?), "task_pd", nv).built_by("task_pd", robot, (task,).into_pyobject(robot.py())?)
}

/// The operational-space controller: tasks (`opspace.control.Task`, decreasing
/// priority), an optional `Posture` and an optional `Force` on the first task.
#[pyfunction]
#[pyo3(signature = (robot, tasks, posture=None, force=None))]
pub fn opspace_controller(
    robot: &Bound<'_, PyRobot>,
    tasks: &Bound<'_, PyList>,
    posture: Option<&Bound<'_, PyAny>>,
    force: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyController> {
    let m = robot_model(robot);
    let nv = m.nv;
    let mut c = OpspaceController::new(m.clone());
    let mut first_m = None;
    for t in tasks.iter() {
        let task = frame_task(&m, &t)?;
        first_m.get_or_insert(task.m);
        c.push_task(task).py()?;
    }
    if let Some(p) = posture.filter(|p| !p.is_none()) {
        c = c.with_posture(self::posture(p)?).py()?;
    }
    if let Some(f) = force.filter(|f| !f.is_none()) {
        let mt = first_m.ok_or_else(|| invalid("force: the controller needs a first task".into()))?;
        c = c.with_force_control(force_control(mt, f)?).py()?;
    }
    PyController::new(Box::new(c), "opspace", nv).built_by("opspace_controller", robot, (tasks, posture, force).into_pyobject(robot.py())?)
}

/// Registers the classes and functions of `opspace.control`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    crate::wholebody::register(m)?;
    for f in [
        wrap_pyfunction!(joint_pd, m)?,
        wrap_pyfunction!(computed_torque, m)?,
        wrap_pyfunction!(task_pd, m)?,
        wrap_pyfunction!(opspace_controller, m)?,
    ] {
        m.add_function(f)?;
    }
    Ok(())
}
