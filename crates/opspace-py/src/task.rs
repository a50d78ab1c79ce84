//! The task (operational-space) layer on `Robot`: task coordinates and task
//! Jacobians of a representation, and Λ, μ, p, J̄, N (`opspace_dynamics`).
//! No algorithm lives here.

use crate::convert::*;
use crate::defaults;
use crate::representations::task_rep;
use crate::robot::PyRobot;
use nalgebra::DMatrix;
use numpy::{PyArrayMethods, PyUntypedArrayMethods};
use opspace::kinematics;
use opspace::task::dynamics::{self as osd, Regularization, TaskSpec};
use opspace::task::task_jacobian::{task_coordinates, task_jacobian_into, TaskJacobianWorkspace, TaskRepresentation};
use opspace::spatial::Vec3;
use opspace::{Data, Model};
use pyo3::prelude::*;

/// The core's treatment named `kind` (None or "none": refuse a singular task, "damped",
/// "truncated", "blended") with its relative thresholds.
pub(crate) fn regularization(kind: Option<&str>, threshold: f64, lower: f64, k: f64) -> PyResult<Regularization> {
    let r = match kind {
        None | Some("none") => Regularization::None,
        Some("damped") => Regularization::Damped { threshold, k },
        Some("truncated") => Regularization::Truncated { threshold },
        Some("blended") => Regularization::Blended { lower, upper: threshold },
        Some(other) => return Err(invalid(format!("regularization: '{other}' is none of None, 'blended', 'damped', 'truncated'"))),
    };
    r.validate().py()?;
    Ok(r)
}

/// The shared arguments (frame, position, rotation, point) of `task_coordinates`
/// and `task_jacobian`.
struct TaskArgs {
    frame: usize,
    rep: TaskRepresentation,
    point: Vec3,
}

impl TaskArgs {
    fn parse(robot: &crate::robot::Snap<'_>, frame: &Bound<'_, PyAny>, position: &str, rotation: Option<&str>, point: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Ok(TaskArgs { frame: robot.frame(frame)?, rep: task_rep(position, rotation)?, point: crate::robot::point_arg(point)? })
    }
}

/// Λ, μ, p, J̄, N of a task (see `Robot.opspace_dynamics`).
#[pyclass(name = "OpspaceDynamics", module = "opspace._core", frozen)]
pub struct PyOpspaceDynamics {
    /// Λ (m, m) (stacked (N, m, m) for a batch).
    #[pyo3(get, name = "Lambda")]
    lambda: Py<PyAny>,
    /// μ (m,).
    #[pyo3(get)]
    mu: Py<PyAny>,
    /// p (m,).
    #[pyo3(get)]
    p: Py<PyAny>,
    /// J̄ = A⁻¹JᵀΛ (nv, m).
    #[pyo3(get, name = "Jbar")]
    jbar: Py<PyAny>,
    /// N = I − J̄J (nv, nv).
    #[pyo3(get, name = "N")]
    nullspace: Py<PyAny>,
    /// Whether the singularity treatment changed Λ (a bool, or an array for a batch).
    #[pyo3(get)]
    regularized: Py<PyAny>,
    /// The number of singular directions (ratio below the threshold; an int, or an array).
    #[pyo3(get)]
    singular: Py<PyAny>,
    /// The singular directions: (singular, m) unit vectors in task coordinates, by
    /// increasing ratio (a list of such arrays for a batch).
    #[pyo3(get)]
    singular_directions: Py<PyAny>,
}

#[pymethods]
impl PyOpspaceDynamics {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let shape = self.lambda.bind(py).getattr("shape")?.repr()?.to_string();
        Ok(format!("<opspace.OpspaceDynamics Lambda{shape}>"))
    }
}

/// A `Robot` method of (q, frame, position="cartesian", rotation="quaternion",
/// point=None), the signature written once: the output `$shape` (may read
/// `$dim`, the representation's dimension, and `$nv`) and the body
/// `|model, data, frame, point, representation, out|` after FK.
macro_rules! task_rep_method {
    ($(#[$doc:meta])* $name:ident, |$dim:ident, $nv:ident| $shape:expr, $body:expr) => {
        #[pymethods]
        impl PyRobot {
            $(#[$doc])*
            #[pyo3(signature = (q, frame, position="cartesian", rotation=Some("quaternion"), point=None, *, out=None), text_signature = "($self, q, frame, position=\"cartesian\", rotation=\"quaternion\", point=None, *, out=None)")]
            #[allow(clippy::too_many_arguments)]
            fn $name<'py>(
                &self,
                py: Python<'py>,
                q: &Bound<'py, PyAny>,
                frame: &Bound<'py, PyAny>,
                position: &str,
                rotation: Option<&str>,
                point: Option<&Bound<'py, PyAny>>,
                out: Option<&Bound<'py, PyAny>>,
            ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
                let r = self.snap();
                let TaskArgs { frame: f, rep, point: pt } = TaskArgs::parse(&r, frame, position, rotation, point)?;
                let ($dim, $nv) = (rep.dim(), r.model.nv);
                let p = prepare(&[input("q", q, r.model.nq)])?;
                let body = $body;
                run(py, &r, &p, &$shape, out, |m, d, i, o| {
                    kinematics::forward_kinematics(m, d, i[0])?;
                    body(m, d, f, &pt, &rep, o)
                })
            }
        }
    };
}

task_rep_method!(
    /// Task coordinates x(q) = [x_p; x_r] of `frame` (or of `point` in it):
    /// `position` 'cartesian', 'cylindrical' or 'spherical'; `rotation` 'quaternion',
    /// 'direction_cosines', 'euler_zxz', 'euler_zyz', 'rpy' or None (position only).
    /// Batchable.
    task_coordinates,
    |dim, _nv| [dim],
    |m: &Model, d: &mut Data, f: usize, pt: &Vec3, rep: &TaskRepresentation, o: &mut [f64]| task_coordinates(m, d, f, pt, rep, o)
);

task_rep_method!(
    /// The task Jacobian J_x = E(x) J0 (m × nv) of `frame` (or `point`) for the
    /// representation (`position`, `rotation`; see `task_coordinates`); ω in world
    /// axes. SingularityError at the representation's singularities. Batchable.
    task_jacobian,
    |dim, nv| [dim, nv],
    |m: &Model, d: &mut Data, f: usize, pt: &Vec3, rep: &TaskRepresentation, o: &mut [f64]| {
        let mut ws = TaskJacobianWorkspace::new(m);
        let mut jx = DMatrix::zeros(dim, nv);
        task_jacobian_into(m, d, f, pt, rep, &mut ws, jx.as_view_mut())?;
        write_row_major(&jx, o);
        Ok(())
    }
);

#[pymethods]
impl PyRobot {
    /// Operational-space dynamics of a task at (q, v): Λ = (J A⁻¹ Jᵀ)⁻¹,
    /// μ = J̄ᵀb − ΛJ̇q̇, p = J̄ᵀg, J̄ = A⁻¹JᵀΛ, N = I − J̄J (from an LTDL factorization of A).
    ///
    /// `task`: a frame (name or index) for its 6-D world task (⁰J, rows [linear;
    /// angular], and its J̇q̇), or a Jacobian (m, nv) — or (N, m, nv) with a batch —
    /// with `jdot_v` (m,) (zero if omitted). `regularization`: None (exact; a singular
    /// Λ⁻¹ raises SingularityError), "blended" (the default of control tasks: a direction of
    /// Λ⁻¹ whose eigenvalue ratio μ/μ_max is below `threshold` keeps a smoothly vanishing
    /// part of its inertia, none at `lower`), "damped" (Λ = S(C + k_e I)⁻¹S below
    /// `threshold`) or "truncated" (directions below `threshold` dropped). Ratios are of
    /// Λ⁻¹ equilibrated per unit (a frame task's linear and angular rows apart; a Jacobian
    /// task's rows as one unit), so they do not depend on the robot's size or units.
    /// Batchable: q (N, nq), v (N, nv).
    #[pyo3(signature = (q, v, task, jdot_v=None, regularization=None, threshold=defaults::REGULARIZATION_THRESHOLD, k=defaults::REGULARIZATION_K, lower=defaults::REGULARIZATION_LOWER))]
    #[allow(clippy::too_many_arguments)]
    fn opspace_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        task: &Bound<'py, PyAny>,
        jdot_v: Option<&Bound<'py, PyAny>>,
        regularization: Option<&str>,
        threshold: f64,
        k: f64,
        lower: f64,
    ) -> PyResult<PyOpspaceDynamics> {
        let r = self.snap();
        let reg = self::regularization(regularization, threshold, lower, k)?;
        let (nq, nv) = (r.model.nq, r.model.nv);
        let is_frame = task.is_instance_of::<pyo3::types::PyString>() || task.is_instance_of::<pyo3::types::PyInt>();
        let frame = if is_frame { Some(r.frame(task)?) } else { None };
        if frame.is_some() && jdot_v.is_some() {
            return Err(invalid("jdot_v: only with a Jacobian task (a frame task computes its own J̇q̇)".into()));
        }
        // a Jacobian task: shared (m, nv), or per item (N, m, nv) passed as an input of width m·nv
        let mut shared_j: Option<nalgebra::DMatrix<f64>> = None;
        let mut batched_j: Option<Bound<'py, PyAny>> = None;
        let mut m = 6;
        if frame.is_none() {
            let a = crate::convert::as_f64_array("task", task)?;
            let shape = a.shape().to_vec();
            match shape.len() {
                2 => {
                    if shape[1] != nv || shape[0] == 0 {
                        return Err(error_of_class("ShapeError", format!("task Jacobian: expected shape (m, {nv}), got ({}, {})", shape[0], shape[1])));
                    }
                    m = shape[0];
                    shared_j = Some(matrix_arg("task", task, None, Some(nv))?);
                }
                3 => {
                    if shape[2] != nv || shape[1] == 0 {
                        return Err(error_of_class(
                            "ShapeError",
                            format!("task Jacobian: expected shape (N, m, {nv}), got ({}, {}, {})", shape[0], shape[1], shape[2]),
                        ));
                    }
                    m = shape[1];
                    batched_j = Some(a.reshape([shape[0], m * nv])?.into_any());
                }
                _ => {
                    return Err(error_of_class("ShapeError", format!("task: expected a frame name or a Jacobian (m, {nv}), got an array of {} dimensions", shape.len())))
                }
            }
        }
        // an omitted jdot_v is zero for every item (not an input: a batch of Jacobians takes no (m,) default)
        let zero_jd = vec![0.0; m];
        let has_jd = jdot_v.is_some();
        let mut inputs = vec![input("q", q, nq), input("v", v, nv)];
        if let (None, Some(jd)) = (frame, jdot_v) {
            inputs.push(input("jdot_v", jd, m));
        }
        let task_input = inputs.len();
        if let Some(bj) = &batched_j {
            inputs.push(input("task", bj, m * nv));
        }
        let p = prepare(&inputs)?;
        let shapes: [&[usize]; 8] = [&[m, m], &[m], &[m], &[nv, m], &[nv, nv], &[], &[], &[m, m]];
        let outs = run_multi(py, &r, &p, &shapes, None, |model, data, ins, outs| {
            let st = match frame {
                Some(f) => osd::model_task_dynamics(model, data, ins[0], ins[1], TaskSpec::Frame(f), reg)?,
                None => {
                    let jm = match &shared_j {
                        Some(j) => std::borrow::Cow::Borrowed(j),
                        None => std::borrow::Cow::Owned(nalgebra::DMatrix::from_row_slice(m, nv, ins[task_input])),
                    };
                    osd::model_task_dynamics(model, data, ins[0], ins[1], TaskSpec::Jacobian { j: &jm, jdot_v: if has_jd { ins[2] } else { &zero_jd } }, reg)?
                }
            };
            let t = &data.task.task;
            write_row_major(&t.lambda, outs[0]);
            outs[1].copy_from_slice(t.mu.as_slice());
            outs[2].copy_from_slice(t.p.as_slice());
            write_row_major(&t.jbar, outs[3]);
            write_row_major(&t.nullspace, outs[4]);
            outs[5][0] = if st.applied { 1.0 } else { 0.0 };
            outs[6][0] = st.singular as f64;
            // the directions as rows, by increasing ratio
            write_row_major(&t.treatment.directions.transpose(), outs[7]);
            Ok(())
        })?;
        let flag = &outs[5];
        let regularized = if p.batch.is_some() {
            flag.call_method1("astype", ("bool",))?.unbind()
        } else {
            let x: f64 = unsafe { flag.as_slice()? }[0];
            (x != 0.0).into_pyobject(py)?.to_owned().into_any().unbind()
        };
        let (singular, singular_directions) = singular_parts(py, &outs[6], &outs[7], p.batch.is_some())?;
        Ok(PyOpspaceDynamics {
            lambda: outs[0].clone().into_any().unbind(),
            mu: outs[1].clone().into_any().unbind(),
            p: outs[2].clone().into_any().unbind(),
            jbar: outs[3].clone().into_any().unbind(),
            nullspace: outs[4].clone().into_any().unbind(),
            regularized,
            singular,
            singular_directions,
        })
    }
}

/// The count of singular directions (an int, or an int array for a batch) and their rows
/// of the (m, m) direction matrix (an array, or a list of arrays for a batch).
fn singular_parts<'py>(py: Python<'py>, count: &Bound<'py, numpy::PyArrayDyn<f64>>, dirs: &Bound<'py, numpy::PyArrayDyn<f64>>, batch: bool) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
    let counts: Vec<usize> = unsafe { count.as_slice()? }.iter().map(|&x| x as usize).collect();
    if !batch {
        let rows = dirs.call_method1("__getitem__", (pyo3::types::PySlice::new(py, 0, counts[0] as isize, 1),))?;
        return Ok((counts[0].into_pyobject(py)?.into_any().unbind(), rows.unbind()));
    }
    let list = pyo3::types::PyList::empty(py);
    for (i, &c) in counts.iter().enumerate() {
        list.append(dirs.get_item(i)?.call_method1("__getitem__", (pyo3::types::PySlice::new(py, 0, c as isize, 1),))?)?;
    }
    Ok((numpy::PyArray1::from_vec(py, counts).into_any().unbind(), list.into_any().unbind()))
}


/// Registers the classes of this file.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyOpspaceDynamics>()
}
