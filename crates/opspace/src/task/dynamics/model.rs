//! The model-level conveniences: the task dynamics of a model at (q, q̇) from
//! its own joint-space quantities, and A⁻¹x through a factor.

use super::{task_dynamics, Regularization, Regularized};
use crate::dynamics::AFactor;
use crate::kinematics::KinematicsData;
use crate::task::{TaskData, TaskWorkspace};
use crate::error::{Error, Result};
use crate::model::Model;
use nalgebra::DMatrix;

/// The task of [`model_task_dynamics`]: a frame's 6-D world task (⁰J of its
/// origin and its J̇q̇), or a given Jacobian with its J̇q̇.
#[derive(Clone, Copy, Debug)]
pub enum TaskSpec<'a> {
    Frame(usize),
    Jacobian { j: &'a DMatrix<f64>, jdot_v: &'a [f64] },
}

/// Λ, μ, p, J̄, N of a task of the model at (q, q̇), all from the model's own
/// joint-space quantities: FK with velocity (J, J̇q̇ for a frame task), CRBA and
/// its LTDL factorization, and b, g by [`crate::dynamics::bias_forces`].
///
/// Reads `q` (nq), `v` (nv). Writes `data.task.task` (resized to the task's
/// dimension, which allocates only when it changes), for a frame task
/// `data.task.jacobian` and `jdot_v`, and what the kinematics and dynamics
/// functions write (b and g in `data.dynamics`). Needs nothing to have run.
pub fn model_task_dynamics(model: &Model, data: &mut impl TaskWorkspace, q: &[f64], v: &[f64], task: TaskSpec, reg: Regularization) -> Result<Regularized> {
    use crate::{dynamics as dy, kinematics as kin};
    let n = model.nv;
    kin::forward_kinematics_with_velocity(model, data, q, v)?;
    if let TaskSpec::Frame(f) = task {
        let (kd, _, td) = data.task_parts_mut();
        frame_task(model, kd, td, f)?;
    }
    dy::crba(model, data, q)?;
    dy::factor_mass_matrix(model, data)?;
    dy::bias_forces(model, data, q, v)?;
    let (_, dynamics, td) = data.task_parts_mut();
    let dynamics = &*dynamics;
    let (j, h): (&DMatrix<f64>, &[f64]) = match task {
        TaskSpec::Frame(_) => (&td.jacobian, td.jdot_v.as_slice()),
        TaskSpec::Jacobian { j, jdot_v } => (j, jdot_v),
    };
    if j.ncols() != n {
        return Err(Error::shape("task Jacobian", format!("(m, {n})"), format!("({}, {})", j.nrows(), j.ncols())));
    }
    td.task.resize(j.nrows());
    let f = dy::AFactor::of(model, dynamics)?;
    task_dynamics(&f, j, h, dynamics.b.as_slice(), dynamics.g.as_slice(), reg, &mut td.task)
}

/// The world Jacobian of frame `f`'s origin and its J̇q̇ into `td.jacobian` and
/// `td.jdot_v`. Needs forward kinematics with velocity.
fn frame_task(model: &Model, kd: &KinematicsData, td: &mut TaskData, f: usize) -> Result<()> {
    use crate::kinematics as kin;
    let origin = crate::spatial::Vec3::zeros();
    kin::frame_jacobian(model, kd, f, &origin, kin::Expressed::World, &mut td.jacobian)?;
    let h = kin::frame_jacobian_dot_times_v(model, kd, f, &origin, kin::Expressed::World)?;
    td.jdot_v.copy_from_slice(h.as_slice());
    Ok(())
}

/// `out = A⁻¹ x` for a vector x (nv) through the factor.
pub fn solve_a(factor: &AFactor, x: &[f64], out: &mut [f64]) -> Result<()> {
    let n = factor.n();
    crate::error::check_vector("x", x, n)?;
    if out.len() != n {
        return Err(Error::shape("out", format!("({n},)"), format!("({},)", out.len())));
    }
    out.copy_from_slice(x);
    factor.solve(out);
    Ok(())
}

