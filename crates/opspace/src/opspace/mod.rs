//! Operational space: generalized inverses, task representations E(x), task
//! Jacobians, singularity analysis, inverse kinematics, and Λ, μ, p, J̄, N.

use crate::model::Model;

pub mod ik;
pub mod inverse;
pub mod position;
pub mod rotation;
pub mod singularity;
pub mod task_jacobian;

/// Workspace of the operational-space algorithms (preallocated by [`crate::Data::new`]).
#[derive(Clone, Debug, Default)]
pub struct OpspaceData {}

impl OpspaceData {
    pub fn new(_model: &Model) -> Self {
        OpspaceData {}
    }
}
