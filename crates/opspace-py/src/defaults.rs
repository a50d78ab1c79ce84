//! The default options of the Python API, in one place. The bindings'
//! signatures use them, and `opspace._core.defaults()` hands them to the Python
//! package (the dataclasses of `opspace.control`, `opspace.sim.plane`), which
//! writes none of its own. Where the core has a `Default` (the IK options, the
//! simulator configuration) that is the source; the rest are the bindings'
//! choices, written only here.

use opspace::ik::{IkMethod, IkOptions};
use opspace::linalg::inverse::Damping;
use opspace::sim::{Integrator, SimConfig};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// Gains of a frame task (position rows; the rotation gains default to these).
pub const TASK_KP: f64 = 100.0;
pub const TASK_KV: f64 = 20.0;
/// The law of a frame task.
pub const TASK_LAW: &str = "goal";
/// The position rows of a frame task (world x, y, z).
pub const TASK_ROWS: [usize; 3] = [0, 1, 2];
/// Singularity treatment of Λ (the core's, `opspace::task::dynamics`): the default kind of a
/// control task (the core's `Regularization::default()`, the blend), the ratio threshold at
/// which a treatment engages (the blend's upper end), the blend's lower end and the damping
/// k of "damped" (relative to the largest eigenvalue).
pub const REGULARIZATION_KIND: &str = "blended";
pub const REGULARIZATION_THRESHOLD: f64 = opspace::task::dynamics::BLEND_UPPER;
pub const REGULARIZATION_LOWER: f64 = opspace::task::dynamics::BLEND_LOWER;
pub const REGULARIZATION_K: f64 = opspace::task::dynamics::DAMPING_K;
/// Gains of the posture in the tasks' nullspace.
pub const POSTURE_KP: f64 = 10.0;
pub const POSTURE_KV: f64 = 5.0;
/// Gains of force control and the simulator contact that measures the force.
pub const FORCE_KPF: f64 = 1.0;
pub const FORCE_KIF: f64 = 0.0;
pub const FORCE_KVF: f64 = 10.0;
pub const FORCE_CONTACT: usize = 0;
/// The compliant plane of the simulator (N/m, N s/m, N s/m).
pub const PLANE_STIFFNESS: f64 = 1e4;
pub const PLANE_DAMPING: f64 = 100.0;
pub const PLANE_FRICTION: f64 = 0.0;

/// The core's default IK options.
pub fn ik() -> IkOptions {
    IkOptions::default()
}

/// The adaptive damping (k_max, epsilon) of `inverse_kinematics(method="damped")` when
/// neither `k` nor `k_max`/`epsilon` is given (the default method is "lm", the core's
/// `IkMethod::default()`).
pub const IK_SR_K_MAX: f64 = 2.5e-3;
pub const IK_SR_EPSILON: f64 = 0.05;

/// The floor k of the core's default method (Levenberg–Marquardt: `Damped(Fixed(k))`).
pub fn ik_lm_floor() -> f64 {
    match IkMethod::default() {
        IkMethod::Damped(Damping::Fixed(k)) => k,
        // the core's default is Levenberg–Marquardt; a change there must be mirrored in Robot.inverse_kinematics
        _ => unreachable!("IkMethod::default() is Damped(Fixed(k))"),
    }
}

/// The core's default simulator configuration.
pub fn sim() -> SimConfig {
    SimConfig::default()
}

/// The name of an integrator, as `simulate(integrator=...)` takes it.
pub fn integrator_name(i: Integrator) -> &'static str {
    match i {
        Integrator::Rk4 => "rk4",
        Integrator::SemiImplicitEuler => "euler",
    }
}

/// `defaults()`: {"task": {...}, "regularization": {...}, "posture": {...},
/// "force": {...}, "contact": {...}, "com_task": {...}, "margins": {...}, "plane": {...},
/// "sim": {...}, "ik": {...}}, the default
/// options of the Python API (read by `opspace.control` and `opspace.sim`).
#[pyfunction]
pub fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let group = |items: &[(&str, Bound<'_, PyAny>)]| -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in items {
            d.set_item(*k, v)?;
        }
        Ok(d)
    };
    let f = |x: f64| -> Bound<'_, PyAny> { x.into_pyobject(py).expect("float").into_any() };
    let u = |x: usize| -> Bound<'_, PyAny> { x.into_pyobject(py).expect("int").into_any() };
    let b = |x: bool| -> Bound<'_, PyAny> { x.into_pyobject(py).expect("bool").to_owned().into_any() };
    let out = PyDict::new(py);
    out.set_item(
        "task",
        group(&[
            ("kp", f(TASK_KP)),
            ("kv", f(TASK_KV)),
            ("law", TASK_LAW.into_pyobject(py)?.into_any()),
            ("rows", pyo3::types::PyTuple::new(py, TASK_ROWS)?.into_any()),
        ])?,
    )?;
    out.set_item(
        "regularization",
        group(&[
            ("kind", REGULARIZATION_KIND.into_pyobject(py)?.into_any()),
            ("threshold", f(REGULARIZATION_THRESHOLD)),
            ("lower", f(REGULARIZATION_LOWER)),
            ("k", f(REGULARIZATION_K)),
        ])?,
    )?;
    out.set_item("posture", group(&[("kp", f(POSTURE_KP)), ("kv", f(POSTURE_KV))])?)?;
    out.set_item("force", group(&[("kpf", f(FORCE_KPF)), ("kif", f(FORCE_KIF)), ("kvf", f(FORCE_KVF)), ("contact", u(FORCE_CONTACT))])?)?;
    // the whole-body layer's: the core's constants and Margins::default()
    {
        use opspace::control::{com_task, contact, Margins};
        out.set_item(
            "contact",
            group(&[("kind", "point".into_pyobject(py)?.into_any()), ("friction", f(contact::DEFAULT_FRICTION)), ("kp", f(contact::DEFAULT_KP)), ("kv", f(contact::DEFAULT_KV))])?,
        )?;
        out.set_item(
            "com_task",
            group(&[("kp", f(com_task::DEFAULT_KP)), ("kv", f(com_task::DEFAULT_KV)), ("rows", pyo3::types::PyTuple::new(py, com_task::DEFAULT_ROWS)?.into_any())])?,
        )?;
        let m = Margins::default();
        out.set_item(
            "margins",
            group(&[("min_normal_fraction", f(m.min_normal_fraction)), ("friction", f(m.friction)), ("cop", f(m.cop)), ("moment_length", f(m.moment_length))])?,
        )?;
    }
    out.set_item("plane", group(&[("stiffness", f(PLANE_STIFFNESS)), ("damping", f(PLANE_DAMPING)), ("friction", f(PLANE_FRICTION))])?)?;
    let s = sim();
    out.set_item(
        "sim",
        group(&[
            ("dt", f(s.dt)),
            ("integrator", integrator_name(s.integrator).into_pyobject(py)?.into_any()),
            ("joint_limits", b(s.joint_limits)),
            ("torque_limits", b(s.torque_limits)),
            ("max_speed", f(s.max_speed)),
            ("max_position", f(s.max_position)),
        ])?,
    )?;
    let o = ik();
    let weights = PyList::new(py, o.weights)?.into_any();
    let budget = match o.time_budget {
        Some(t) => f(t),
        None => py.None().into_bound(py),
    };
    out.set_item(
        "ik",
        group(&[
            ("k", f(ik_lm_floor())),
            ("error_damping", f(o.error_damping)),
            ("linear_damping", f(o.linear_damping)),
            ("weights", weights),
            ("time_budget", budget),
            ("budget_clock", o.budget_clock.name().into_pyobject(py)?.into_any()),
            ("restarts", u(o.restarts)),
            ("seed", o.seed.into_pyobject(py)?.into_any()),
            ("tol_position", f(o.tol_position)),
            ("tol_rotation", f(o.tol_rotation)),
            ("max_iterations", u(o.max_iterations)),
            ("max_step", f(o.max_step)),
            ("gain", f(o.gain)),
            ("posture_gain", f(o.posture_gain)),
            ("joint_limit_gain", f(o.joint_limit_gain)),
            ("respect_limits", b(o.respect_limits)),
        ])?,
    )?;
    Ok(out)
}

/// Registers `defaults`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(defaults, m)?)
}
