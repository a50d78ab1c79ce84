//! Task-oriented control without decoupling (the notes' "End-effector
//! control"): Γ = JᵀF with F = −∇V_goal − k_v ẋ + p̂ = −k_p (x − x_g) − k_v ẋ + p̂.
//!
//! For a non-redundant task Jᵀp̂ = ĝ; for a redundant one the gravity of the
//! nullspace is compensated too: Γ = Jᵀ(F_PD + p̂) + Nᵀĝ = Jᵀ F_PD + ĝ (since
//! Jᵀ J̄ᵀ + Nᵀ = I). With ĝ = g the closed loop is passive (V_goal + T is a
//! Lyapunov function, d/dt = −k_v |ẋ|²) but, unlike dynamic decoupling, its
//! response is shaped by Λ(x): Λẍ + μ + k_v ẋ + k_p (x − x_g) = 0, coupled.

use super::task::{FrameTask, Law};
use super::{check_tau_out, Controller, Estimate, Needs};
use crate::error::{Error, Result};
use crate::model::Model;

/// Γ = Jᵀ(−k_p (x − x_g) − k_v ẋ) + ĝ, the task's gains in N/m and N s/m.
pub struct TaskPd {
    pub estimate: Estimate,
    pub task: FrameTask,
}

impl TaskPd {
    /// The task's law must be [`Law::Goal`] (F = −∇V − k_v ẋ).
    pub fn new(estimate: Model, task: FrameTask) -> Result<Self> {
        if task.law != Law::Goal {
            return Err(Error::invalid("task law", "Γ = JᵀF control uses the goal potential (Law::Goal)"));
        }
        if task.j.ncols() != estimate.nv {
            return Err(Error::shape("task Jacobian", format!("(m, {})", estimate.nv), format!("(m, {})", task.j.ncols())));
        }
        Ok(TaskPd { estimate: Estimate::new(estimate), task })
    }
}

impl Controller for TaskPd {
    fn torque(&mut self, t: f64, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
        check_tau_out(&self.estimate.model, out)?;
        self.estimate.update(q, v, Needs { kinematics: true, mass_matrix: false, bias: false })?;
        self.task.update(&self.estimate.model, &self.estimate.data, t, v)?;
        out.copy_from_slice(self.estimate.g().as_slice());
        let mut o = nalgebra::DVectorViewMut::from_slice(out, self.estimate.model.nv);
        o.gemv_tr(1.0, &self.task.j, &self.task.fstar, 1.0);
        Ok(())
    }
    fn task_dim(&self) -> usize {
        self.task.m
    }
    fn task_state(&self, x: &mut [f64], x_d: &mut [f64]) {
        self.task.task_state(x, x_d);
    }
}
