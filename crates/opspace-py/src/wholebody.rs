//! Bindings of the whole-body layer: the centre of mass on `Robot`, `contact_dynamics`,
//! and `whole_body_controller` (a `Controller` whose last tick can be read).

use crate::control::{field, float_field, frame_task, required, trajectory_field, PyController};
use crate::convert::{dyn_vec_arg, frame_arg, guarded, input, invalid, matrix_arg, prepare, run, row_major_view, vec3_arg, vec_arg, PyResultExt};
use crate::robot::PyRobot;
use nalgebra::{DMatrix, DVector};
use numpy::{PyArray1, PyArray2, PyArrayDyn};
use opspace::control::{ComTask, Contact, ContactKind, Controller, Margins, Tension, WholeBodyController, WholeBodyTask};
use opspace::kinematics::{self, Expressed};
use opspace::model::Model;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::{Arc, Mutex};

/// A support from an `opspace.control.Contact`.
pub(crate) fn contact_arg(model: &Model, d: &Bound<'_, PyAny>) -> PyResult<Contact> {
    const C: &str = "Contact";
    let f = frame_arg(model, &required(d, C, "frame")?)?;
    let name = model.frames[f].name.clone();
    let kind: String = required(d, C, "kind")?.extract()?;
    let size = match field(d, C, "size")? {
        Some(s) => {
            let a = vec_arg::<2>("size", &s)?;
            Some((a[0], a[1]))
        }
        None => None,
    };
    let kind = match kind.as_str() {
        "point" if size.is_none() => ContactKind::Point,
        "point" => return Err(invalid("contact: 'size' is for surface contacts".into())),
        "surface" => ContactKind::Surface { size },
        other => return Err(invalid(format!("contact kind must be 'point' or 'surface', got '{other}'"))),
    };
    let point = field(d, C, "point")?.map(|p| vec3_arg("point", &p)).transpose()?;
    let mut c = Contact::new(model, &name, kind, float_field(d, C, "friction")?, point).py()?;
    if let Some(n) = field(d, C, "normal")? {
        let n = vec3_arg("normal", &n)?;
        if !(n.norm() > 1e-9) {
            return Err(invalid("contact: 'normal' must be non-zero".into()));
        }
        c.normal = n.normalize();
    }
    c.kp = float_field(d, C, "kp")?;
    c.kv = float_field(d, C, "kv")?;
    opspace::control::check_gain("contact kp", c.kp).py()?;
    opspace::control::check_gain("contact kv", c.kv).py()?;
    Ok(c)
}

/// A centre-of-mass task from an `opspace.control.ComTask`.
fn com_task_arg(model: &Model, d: &Bound<'_, PyAny>) -> PyResult<ComTask> {
    const T: &str = "ComTask";
    let rows: Vec<usize> = required(d, T, "rows")?.extract()?;
    let t = ComTask::new(model, &rows).py()?.with_gains(float_field(d, T, "kp")?, float_field(d, T, "kv")?).py()?;
    match (field(d, T, "goal")?, trajectory_field(d, T, "trajectory")?) {
        (Some(g), None) => t.with_goal(&dyn_vec_arg("com goal", &g)?).py(),
        (None, Some(tr)) => t.with_target(tr).py(),
        _ => Err(invalid("com task: give exactly one of 'goal' and 'trajectory'".into())),
    }
}

/// The controller behind the Python object (shared with the `Controller` base so that the
/// simulators drive it and Python reads its last tick).
struct Shared(Arc<Mutex<WholeBodyController>>);

impl Controller for Shared {
    fn torque(&mut self, t: f64, q: &[f64], v: &[f64], out: &mut [f64]) -> opspace::Result<()> {
        self.0.lock().map_err(|_| opspace::Error::invalid("controller", "poisoned lock"))?.torque(t, q, v, out)
    }
    fn task_dim(&self) -> usize {
        self.0.lock().map(|c| c.task_dim()).unwrap_or(0)
    }
    fn task_state(&self, x: &mut [f64], x_d: &mut [f64]) {
        if let Ok(c) = self.0.lock() {
            c.task_state(x, x_d)
        }
    }
}

#[pyclass(name = "WholeBodyController", module = "opspace._core", extends = PyController)]
pub struct PyWholeBody {
    inner: Arc<Mutex<WholeBodyController>>,
}

impl PyWholeBody {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, WholeBodyController>> {
        self.inner.lock().map_err(|_| invalid("controller: poisoned lock".into()))
    }
}

fn mat<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows()).map(|r| m.row(r).iter().copied().collect()).collect();
    PyArray2::from_vec2(py, &rows).expect("rectangular")
}

#[pymethods]
impl PyWholeBody {
    /// The wrench the ground applies at each support at the last tick: a list of (3,)
    /// forces (point) or (6,) [force; moment about the frame origin] (surface), world axes.
    #[getter]
    fn contact_forces<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray1<f64>>>> {
        let c = self.lock()?;
        let mut out = Vec::new();
        let mut o = 0;
        for ct in &c.contacts {
            out.push(PyArray1::from_slice(py, &c.contact_wrenches.as_slice()[o..o + ct.dim()]));
            o += ct.dim();
        }
        Ok(out)
    }
    /// Λ*_{k|p} of task k at the last tick (m × m).
    fn task_lambda<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let c = self.lock()?;
        let lv = c.levels.get(k).ok_or_else(|| invalid(format!("task index {k} out of range ({} tasks)", c.levels.len())))?;
        Ok(mat(py, &lv.dynamics.lambda))
    }
    /// J*_{k|p} = J_{k|p} \overline{U N_s} of task k at the last tick (m × (nv − 6)).
    fn task_jacobian<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let c = self.lock()?;
        let lv = c.levels.get(k).ok_or_else(|| invalid(format!("task index {k} out of range ({} tasks)", c.levels.len())))?;
        Ok(mat(py, &opspace::task::support::support_consistent_jacobian(&c.support_analysis().py()?, &lv.jp).py()?))
    }
    /// N_s of the last tick (nv × nv).
    #[getter]
    fn support_nullspace<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(mat(py, &self.lock()?.support_analysis().py()?.support.nullspace))
    }
    /// The tensions (N) of the predicted contact forces at the last tick, in the order of
    /// `internal_forces` (t_ab = ½ (f_b − f_a)·e_ab, e_ab the unit vector from a to b).
    #[getter]
    fn internal_tensions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let c = self.lock()?;
        Ok(PyArray1::from_slice(py, c.distribution.tensions.as_ref().map(|t| t.measured.as_slice()).unwrap_or(&[])))
    }
    /// Sets the desired tensions (N), in the order of `internal_forces` (between ticks).
    fn set_internal_forces(&self, values: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = dyn_vec_arg("internal_forces", values)?;
        let mut c = self.lock()?;
        match c.distribution.tensions.as_mut() {
            Some(t) => t.set_values(&v).py(),
            None => Err(invalid("set_internal_forces: the controller was built without internal_forces".into())),
        }
    }
    /// The distribution QP's report at the last tick: dict(sweeps, converged, active, max_violation).
    #[getter]
    fn distribution_status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.lock()?.distribution.status;
        let d = PyDict::new(py);
        d.set_item("sweeps", s.sweeps)?;
        d.set_item("converged", s.converged)?;
        d.set_item("active", s.active)?;
        d.set_item("max_violation", s.max_violation)?;
        Ok(d)
    }
}

/// One end of a tension: a contact's index in the list, or the name of its frame.
fn tension_end(model: &Model, contacts: &[Contact], end: &Bound<'_, PyAny>) -> PyResult<usize> {
    if let Ok(i) = end.extract::<usize>() {
        return if i < contacts.len() { Ok(i) } else { Err(invalid(format!("internal_forces: contact index {i} out of range ({} contacts)", contacts.len()))) };
    }
    let f = frame_arg(model, end)?;
    contacts.iter().position(|c| c.frame == f).ok_or_else(|| invalid(format!("internal_forces: '{}' is not one of the contacts", model.frames[f].name)))
}

/// The desired tensions: a mapping {(a, b): t} or a sequence of (a, b, t), a and b contacts
/// (index or frame name), t in N.
fn tensions_arg(model: &Model, contacts: &[Contact], spec: &Bound<'_, PyAny>) -> PyResult<Vec<Tension>> {
    let msg = "internal_forces: expected desired tensions {(contact_a, contact_b): tension} or [(contact_a, contact_b, tension)] (the distribution's margins go to margins=)";
    let items: Vec<(Bound<'_, PyAny>, Bound<'_, PyAny>, Bound<'_, PyAny>)> = if let Ok(d) = spec.cast::<PyDict>() {
        let mut v = Vec::new();
        for (k, val) in d.iter() {
            let (a, b): (Bound<'_, PyAny>, Bound<'_, PyAny>) = k.extract().map_err(|_| invalid(format!("{msg}; got the key {k}")))?;
            v.push((a, b, val));
        }
        v
    } else {
        let mut v = Vec::new();
        for it in spec.try_iter().map_err(|_| invalid(msg.into()))? {
            let it = it?;
            v.push(it.extract().map_err(|_| invalid(format!("{msg}; got {it}")))?);
        }
        v
    };
    let mut out = Vec::new();
    for (a, b, t) in items {
        let value: f64 = t.extract().map_err(|_| invalid(format!("internal_forces: a tension must be a number (N), got {t}")))?;
        out.push(Tension { a: tension_end(model, contacts, &a)?, b: tension_end(model, contacts, &b)?, value });
    }
    Ok(out)
}

/// The distribution's margins from a dict (missing keys: the core's defaults).
fn margins_arg(f: &Bound<'_, PyDict>) -> PyResult<Margins> {
    let dm = Margins::default();
    for k in f.keys() {
        let k: String = k.extract()?;
        if !["min_normal_fraction", "friction", "cop", "moment_length"].contains(&k.as_str()) {
            return Err(invalid(format!("margins: unknown key '{k}' (known: min_normal_fraction, friction, cop, moment_length)")));
        }
    }
    let get = |k: &str, dflt: f64| -> PyResult<f64> { Ok(f.get_item(k)?.map(|x| x.extract::<f64>()).transpose()?.unwrap_or(dflt)) };
    let m = Margins {
        min_normal_fraction: get("min_normal_fraction", dm.min_normal_fraction)?,
        friction: get("friction", dm.friction)?,
        cop: get("cop", dm.cop)?,
        moment_length: get("moment_length", dm.moment_length)?,
    };
    m.validate().py()?;
    Ok(m)
}

/// The whole-body controller: supports (`control.Contact` objects), tasks (`control.Task`
/// and `control.ComTask` objects, decreasing priority), a posture, the desired internal
/// tensions, and the distribution's margins.
#[pyfunction]
#[pyo3(signature = (robot, contacts, tasks, posture=None, internal_forces=None, margins=None))]
pub fn whole_body_controller(
    py: Python<'_>,
    robot: &Bound<'_, PyRobot>,
    contacts: &Bound<'_, PyList>,
    tasks: &Bound<'_, PyList>,
    posture: Option<&Bound<'_, PyAny>>,
    internal_forces: Option<&Bound<'_, PyAny>>,
    margins: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyWholeBody>> {
    let m = crate::control::robot_model(robot);
    let nv = m.nv;
    let mut cs = Vec::new();
    for c in contacts.iter() {
        cs.push(contact_arg(&m, &c)?);
    }
    let tensions = match internal_forces {
        Some(spec) if !spec.is_none() => tensions_arg(&m, &cs, spec)?,
        _ => Vec::new(),
    };
    let mut w = WholeBodyController::new(m.clone(), cs).py()?;
    for t in tasks.iter() {
        let is_com = t.get_type().name()?.to_string() == "ComTask";
        let task = if is_com { WholeBodyTask::Com(com_task_arg(&m, &t)?) } else { WholeBodyTask::Frame(frame_task(&m, &t)?) };
        w = w.with_task(task).py()?;
    }
    if let Some(p) = posture {
        if !p.is_none() {
            w = w.with_posture(crate::control::posture(p)?).py()?;
        }
    }
    if let Some(f) = margins {
        w.distribution.margins = margins_arg(f)?;
    }
    let WholeBodyController { distribution, contacts: supports, .. } = &mut w;
    distribution.set_tensions(supports, &tensions).py()?;
    let inner = Arc::new(Mutex::new(w));
    let args = (contacts, tasks, posture, internal_forces, margins).into_pyobject(py)?;
    let base = PyController::new(Box::new(Shared(inner.clone())), "whole_body", nv).built_by("whole_body_controller", robot, args)?;
    Py::new(py, (PyWholeBody { inner }, base))
}


// ---- the centre of mass and the contact dynamics on Robot

#[pymethods]
impl PyRobot {
    /// The centre of mass c(q) (3,), world axes. Batchable.
    #[pyo3(signature = (q, *, out=None))]
    fn com<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run(py, &r, &p, &[3], out, |m, d, i, o| {
            kinematics::forward_kinematics(m, d, i[0])?;
            o.copy_from_slice(kinematics::center_of_mass(m, d)?.as_slice());
            Ok(())
        })
    }

    /// The centre-of-mass Jacobian J_c(q) (3, nv): ċ = J_c q̇. Batchable.
    #[pyo3(signature = (q, *, out=None))]
    fn com_jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let nv = r.model.nv;
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run(py, &r, &p, &[3, nv], out, |m, d, i, o| {
            kinematics::forward_kinematics(m, d, i[0])?;
            kinematics::center_of_mass(m, d)?;
            let mut view = row_major_view(o, 3, nv);
            kinematics::com_jacobian(m, d, &mut view)
        })
    }

    /// J̇_c q̇ (3,): the centre of mass's acceleration at q̈ = 0. Batchable.
    #[pyo3(signature = (q, v, *, out=None))]
    fn com_jacobian_dot_times_v<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, v: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let p = prepare(&[input("q", q, r.model.nq), input("v", v, r.model.nv)])?;
        run(py, &r, &p, &[3], out, |m, d, i, o| {
            kinematics::forward_kinematics_with_velocity(m, d, i[0], i[1])?;
            kinematics::center_of_mass(m, d)?;
            o.copy_from_slice(kinematics::com_jacobian_dot_times_v(m, d).as_slice());
            Ok(())
        })
    }

    /// The centroidal momentum h_G = [M ċ; k_G] (6,): linear momentum, then the angular
    /// momentum about the centre of mass (world axes). Batchable.
    #[pyo3(signature = (q, v, *, out=None))]
    fn centroidal_momentum<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, v: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let p = prepare(&[input("q", q, r.model.nq), input("v", v, r.model.nv)])?;
        run(py, &r, &p, &[6], out, |m, d, i, o| {
            kinematics::forward_kinematics_with_velocity(m, d, i[0], i[1])?;
            kinematics::center_of_mass(m, d)?;
            let (l, a) = kinematics::centroidal_momentum(m, d);
            o[..3].copy_from_slice(l.as_slice());
            o[3..].copy_from_slice(a.as_slice());
            Ok(())
        })
    }

    /// The centroidal momentum matrix A_G(q) (6, nv), h_G = A_G q̇. Batchable.
    #[pyo3(signature = (q, *, out=None))]
    fn centroidal_momentum_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let nv = r.model.nv;
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run(py, &r, &p, &[6, nv], out, |m, d, i, o| {
            kinematics::forward_kinematics(m, d, i[0])?;
            kinematics::center_of_mass(m, d)?;
            let mut view = row_major_view(o, 6, nv);
            kinematics::centroidal_momentum_matrix(m, d, &mut view)
        })
    }

    /// Λ*, μ*, p*, J*, N_s of a task of the robot held by `contacts` (`control.Contact`
    /// objects, as `control.whole_body` takes), and the predicted ground wrenches for
    /// Γ = J*ᵀ(μ* + p*). `task` ([`task_rows`]): a `control.task(...)`, a
    /// `control.com_task(...)` (its `rows`), a `control.contact(...)` (its 3 or 6 rows), a
    /// frame (its 6-D Jacobian at the origin), "com" (3 rows), or a Jacobian (m, nv) with
    /// `jdot_v`. A dict; batchable: q (N, nq) and v (N, nv) give a list of N dicts.
    #[pyo3(signature = (q, v, contacts, task, jdot_v=None))]
    fn contact_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        contacts: &Bound<'py, PyAny>,
        task: &Bound<'py, PyAny>,
        jdot_v: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = self.snap();
        let cs = contacts_arg(&r.model, contacts)?;
        // a batch: q (N, nq) and v (N, nv) give a list of N dicts, one state at a time
        let p = prepare(&[input("q", q, r.model.nq), input("v", v, r.model.nv)])?;
        match p.batch {
            None => Ok(contact_dynamics_at(py, &r, q, v, &cs, task, jdot_v)?.into_any()),
            Some(n) => {
                let out = PyList::empty(py);
                for k in 0..n {
                    let (qk, vk) = (p.arrays[0].0.get_item(k)?, p.arrays[1].0.get_item(k)?);
                    out.append(contact_dynamics_at(py, &r, &qk, &vk, &cs, task, jdot_v)?)?;
                }
                Ok(out.into_any())
            }
        }
    }
}

/// `Robot.contact_dynamics` at one state.
fn contact_dynamics_at<'py>(
    py: Python<'py>,
    r: &crate::robot::Snap<'_>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    cs: &[Contact],
    task: &Bound<'py, PyAny>,
    jdot_v: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    {
        let m: &opspace::Model = &r.model;
        let qv = dyn_vec_arg("q", q)?;
        let vv = dyn_vec_arg("v", v)?;
        m.check_q(&qv).py()?;
        m.check_v("v", &vv).py()?;
        let res = r.with_data(|d| -> PyResult<_> {
            let (j, h) = task_rows(m, d, &qv, &vv, task, jdot_v)?;
            guarded(|| opspace::control::contact_dynamics(m, d, &qv, &vv, cs, &j, &h)).py()
        })?;
        let out = PyDict::new(py);
        out.set_item("Lambda", mat(py, &res.lambda))?;
        out.set_item("mu", PyArray1::from_slice(py, res.mu.as_slice()))?;
        out.set_item("p", PyArray1::from_slice(py, res.p.as_slice()))?;
        out.set_item("Jstar", mat(py, &res.jstar))?;
        out.set_item("Ns", mat(py, &res.ns))?;
        let mut forces = Vec::new();
        let mut o = 0;
        for c in cs {
            forces.push(PyArray1::from_slice(py, &res.forces.as_slice()[o..o + c.dim()]));
            o += c.dim();
        }
        out.set_item("forces", forces)?;
        Ok(out)
    }
}

/// The supports: a sequence of `control.Contact` objects.
fn contacts_arg(model: &Model, contacts: &Bound<'_, PyAny>) -> PyResult<Vec<Contact>> {
    let it = contacts.try_iter().map_err(|_| invalid("contacts: expected a sequence of control.contact(...) objects".into()))?;
    it.map(|c| contact_arg(model, &c?)).collect()
}

/// The rows (J, J̇q̇) of a `contact_dynamics` task at (q, v), by the controller's own code
/// for the API's objects (`FrameTask::update`, `ComTask::update`, the support Jacobian), so
/// that `contact_dynamics` and `whole_body`'s `task_lambda`, `task_jacobian` agree.
fn task_rows(m: &Model, d: &mut opspace::Data, q: &[f64], v: &[f64], task: &Bound<'_, PyAny>, jdot_v: Option<&Bound<'_, PyAny>>) -> PyResult<(DMatrix<f64>, Vec<f64>)> {
    let kind = task.get_type().name()?.to_string();
    let object = matches!(kind.as_str(), "Task" | "ComTask" | "Contact") || task.extract::<String>().is_ok() || task.extract::<usize>().is_ok();
    if object && jdot_v.is_some() {
        return Err(invalid("contact_dynamics: 'jdot_v' is for a Jacobian task only".into()));
    }
    kinematics::forward_kinematics_with_velocity(m, d, q, v).py()?;
    match kind.as_str() {
        "ComTask" => {
            kinematics::center_of_mass(m, d).py()?;
            let mut t = com_task_arg(m, task)?;
            t.update(m, d, 0.0, v).py()?;
            return Ok((t.j, t.jdot_v.as_slice().to_vec()));
        }
        "Task" => {
            let mut t = frame_task(m, task)?;
            t.update(m, d, 0.0, v).py()?;
            return Ok((t.j, t.jdot_v.as_slice().to_vec()));
        }
        "Contact" => {
            let c = contact_arg(m, task)?;
            let (mut j, mut h, mut j6) = (DMatrix::zeros(c.dim(), m.nv), DVector::zeros(c.dim()), DMatrix::zeros(6, m.nv));
            let mut pose = [opspace::spatial::Transform::identity()];
            opspace::control::support_jacobian(m, d, std::slice::from_ref(&c), &mut j6, &mut j, &mut h, &mut pose).py()?;
            return Ok((j, h.as_slice().to_vec()));
        }
        _ => {}
    }
    if matches!(task.extract::<String>(), Ok(ref s) if s == "com") {
        kinematics::center_of_mass(m, d).py()?;
        let mut j = DMatrix::zeros(3, m.nv);
        kinematics::com_jacobian(m, d, &mut j).py()?;
        return Ok((j, kinematics::com_jacobian_dot_times_v(m, d).as_slice().to_vec()));
    }
    if object {
        // a frame name or index: a wrong one gets frame_arg's error
        let f = frame_arg(m, task)?;
        let mut j = DMatrix::zeros(6, m.nv);
        let o = opspace::spatial::Vec3::zeros();
        kinematics::frame_jacobian(m, d, f, &o, Expressed::World, &mut j).py()?;
        let h = kinematics::frame_jacobian_dot_times_v(m, d, f, &o, Expressed::World).py()?;
        return Ok((j, h.as_slice().to_vec()));
    }
    if !matches!(kind.as_str(), "ndarray" | "list" | "tuple") {
        return Err(invalid(format!(
            "contact_dynamics: task must be a control.task(...), control.com_task(...) or control.contact(...) object, a frame (name or index), \"com\", or a Jacobian (m, {}) with jdot_v; got {kind}",
            m.nv
        )));
    }
    let j = matrix_arg("task", task, None, Some(m.nv))?;
    match jdot_v {
        Some(x) => Ok((j, dyn_vec_arg("jdot_v", x)?)),
        None => Err(invalid("contact_dynamics: a Jacobian task needs jdot_v".into())),
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWholeBody>()?;
    m.add_function(wrap_pyfunction!(whole_body_controller, m)?)?;
    Ok(())
}
