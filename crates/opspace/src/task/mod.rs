//! The task (operational) space: task representations E(x) of position and
//! rotation, task Jacobians, and the operational-space dynamics Λ, μ, p, J̄, N.

pub mod dynamics;
pub mod position;
pub mod rotation;
pub mod support;
pub mod task_jacobian;

pub use dynamics::*;
pub use position::*;
pub use rotation::*;
pub use task_jacobian::*;

use crate::dynamics::{DynamicsData, DynamicsWorkspace};
use crate::kinematics::KinematicsData;
use crate::model::Model;

/// The parts of a workspace the task-level conveniences use, borrowed split by field
/// (kinematics, dynamics, task). The composite workspace `Data` (above this layer)
/// implements it.
pub trait TaskWorkspace: DynamicsWorkspace {
    fn task_parts_mut(&mut self) -> (&mut KinematicsData, &mut DynamicsData, &mut TaskData);
}

/// Workspace of the operational-space algorithms (preallocated with the composite `Data`).
#[derive(Clone, Debug)]
pub struct TaskData {
    /// Λ, μ, p, J̄, N of a frame's 6-D task (resized for other task dimensions).
    pub task: dynamics::TaskDynamics,
    /// A frame Jacobian (6 × nv) and its J̇q̇, scratch of the frame-task conveniences.
    pub jacobian: nalgebra::DMatrix<f64>,
    pub jdot_v: nalgebra::DVector<f64>,
}

impl TaskData {
    pub fn new(model: &Model) -> Self {
        TaskData {
            task: dynamics::TaskDynamics::new(6, model.nv),
            jacobian: nalgebra::DMatrix::zeros(6, model.nv),
            jdot_v: nalgebra::DVector::zeros(6),
        }
    }
}
