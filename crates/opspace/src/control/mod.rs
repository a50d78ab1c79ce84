//! Controllers of the notes: functions of (model, state, time) to torques.
//!
//! Every controller owns a model **estimate** ([`Estimate`]: its own
//! [`Model`] and [`Data`]) that is separate from the simulated robot, so that
//! model error can be studied (build the estimate from a perturbed model).
//! Each implements [`Controller`]; after construction a call to
//! [`Controller::torque`] allocates nothing.
//!
//! * [`joint`]: joint-space PD with gravity compensation, computed torque.
//! * [`task_pd`]: task-oriented control Γ = JᵀF, F = −∇V_goal − k_v ẋ + p̂ (no decoupling).
//! * [`opspace_controller`]: dynamic decoupling F = Λ̂F* + μ̂ + p̂ with goal,
//!   velocity-saturated and tracking laws, a strict hierarchy of tasks with a
//!   posture in the remaining nullspace, and unified motion/force control.
//! * [`task`]: the frame tasks (position rows, orientation errors, targets, laws).
//! * [`trajectory`], [`orientation`]: x_d, ẋ_d, ẍ_d and the notes' orientation errors.

pub mod com_task;
pub mod contact;
pub mod joint;
pub mod opspace_controller;
pub mod orientation;
pub mod task;
pub mod task_pd;
pub mod tension;
pub mod trajectory;
pub mod whole_body;

pub use joint::{ComputedTorque, JointPd};
pub use opspace_controller::{ForceControl, OpspaceController, Posture};
pub use task::{FrameTask, Law};
pub use task_pd::TaskPd;
pub use com_task::ComTask;
pub use contact::{support_jacobian, Contact, ContactKind, Distribution, Margins};
pub use tension::Tension;
pub use whole_body::{contact_dynamics, ContactDynamics, WholeBodyController, WholeBodyTask};

use crate::data::Data;
use crate::dynamics;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::spatial::Vec3;
use nalgebra::DVector;

/// A controller: Γ for the state (q, q̇) at time t.
pub trait Controller: Send {
    /// Writes the joint torques Γ (nv) for time `t` and state (`q`, `v`) into `out_tau`.
    fn torque(&mut self, t: f64, q: &[f64], v: &[f64], out_tau: &mut [f64]) -> Result<()>;
    /// Number of task coordinates logged by [`Controller::task_state`] (0: none).
    fn task_dim(&self) -> usize {
        0
    }
    /// The task coordinates x and their desired values x_d at the last `torque` call.
    fn task_state(&self, _x: &mut [f64], _x_d: &mut [f64]) {}
    /// The contact forces measured by the simulator (world axes, applied by the
    /// environment on the robot), one per contact point, before each `torque` call.
    fn sense_contacts(&mut self, _forces: &[Vec3]) {}
    /// The singularity treatment's report of each task at the last `torque` call (none for
    /// controllers without operational-space tasks). Allocates (a report, not a tick).
    fn singularity(&self) -> Vec<TaskSingularity> {
        Vec::new()
    }
}

/// What the singularity treatment of one task did at the last tick.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskSingularity {
    /// The task's index (decreasing priority) and its dimension m.
    pub task: usize,
    pub dim: usize,
    pub status: crate::task::dynamics::Regularized,
    /// The singular directions (unit vectors in the task's coordinates, by increasing
    /// ratio), their ratios μ/μ_max and the fraction of their inertia the task kept (the
    /// rest went to the nullspace: the posture, the lower tasks).
    pub directions: Vec<Vec<f64>>,
    pub ratios: Vec<f64>,
    pub weights: Vec<f64>,
}

impl TaskSingularity {
    /// The report of the task `task` from its treatment workspace.
    pub fn of(task: usize, status: crate::task::dynamics::Regularized, w: &crate::linalg::SpdTreatmentWork) -> Self {
        let k = status.singular;
        TaskSingularity {
            task,
            dim: w.ratios.len(),
            status,
            directions: (0..k).map(|c| w.directions.column(c).iter().copied().collect()).collect(),
            ratios: w.ratios.iter().take(k).copied().collect(),
            weights: w.weights.iter().take(k).copied().collect(),
        }
    }
}

/// A gain must be finite and non-negative.
pub fn check_gain(what: &str, value: f64) -> Result<()> {
    if !value.is_finite() {
        return Err(Error::NonFinite { what: what.into(), index: 0, value });
    }
    if value < 0.0 {
        return Err(Error::invalid(what, format!("a gain must be non-negative, got {value}")));
    }
    Ok(())
}

/// A controller's model of the robot, with its own workspace; the joint-space
/// quantities of the last [`Estimate::update`] are in `data.dynamics` (Â, its
/// factor, b̂ and ĝ, each stored once).
#[derive(Clone, Debug)]
pub struct Estimate {
    pub model: Model,
    pub data: Data,
}

/// What an [`Estimate::update`] computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Needs {
    pub kinematics: bool,
    pub mass_matrix: bool,
    pub bias: bool,
}

impl Estimate {
    pub fn new(model: Model) -> Self {
        let data = Data::new(&model);
        Estimate { model, data }
    }

    /// Forward kinematics with velocity (frame poses, J, J̇q̇), then as asked:
    /// Â (CRBA) and its LTDL factorization, b̂ and ĝ ([`dynamics::bias_forces`]).
    /// Reads `q`, `v`; writes `self.data`. Gravity alone is always computed.
    pub(crate) fn update(&mut self, q: &[f64], v: &[f64], needs: Needs) -> Result<()> {
        let (m, d) = (&self.model, &mut self.data);
        if needs.mass_matrix {
            dynamics::crba(m, d, q)?;
            dynamics::factor_mass_matrix(m, d)?;
        }
        if needs.kinematics {
            crate::kinematics::forward_kinematics_with_velocity(m, d, q, v)?;
        }
        if needs.bias {
            dynamics::bias_forces(m, d, q, v)?;
        } else {
            dynamics::gravity(m, d, q)?;
        }
        Ok(())
    }

    /// The operational-space tick's one pass: FK with velocity (poses, J, J̇q̇), Â from those
    /// poses and its factor, and b̂ + ĝ (in `data.dynamics.tau`) from the same joint
    /// transforms and velocities, so that every body is placed once. `b()` and `g()` are not
    /// updated by it.
    pub(crate) fn update_tick(&mut self, q: &[f64], v: &[f64]) -> Result<()> {
        let (m, d) = (&self.model, &mut self.data);
        crate::kinematics::forward_kinematics_with_velocity(m, d, q, v)?;
        dynamics::crba_at_poses(m, d);
        dynamics::factor_mass_matrix(m, d)?;
        dynamics::bias_at_poses(m, d, v);
        Ok(())
    }

    /// b̂ of the last update that computed the bias.
    pub fn b(&self) -> &DVector<f64> {
        &self.data.dynamics.b
    }

    /// ĝ of the last update.
    pub fn g(&self) -> &DVector<f64> {
        &self.data.dynamics.g
    }

    /// `out ← b̂ + ĝ` (nv).
    pub fn bias_and_gravity(&self, out: &mut DVector<f64>) {
        out.copy_from(self.b());
        *out += self.g();
    }

    /// The factor of Â from the last update (mass matrix requested).
    pub fn factor(&self) -> Result<dynamics::AFactor<'_>> {
        dynamics::mass_matrix_factor(&self.model, &self.data)
    }
}

pub(crate) fn check_tau_out(model: &Model, out: &[f64]) -> Result<()> {
    if out.len() != model.nv {
        return Err(Error::shape("out_tau", format!("({},)", model.nv), format!("({},)", out.len())));
    }
    Ok(())
}
