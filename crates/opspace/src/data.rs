//! The caller-owned workspace. One `Data` per thread; built once from a
//! [`Model`], after which no algorithm allocates. Each layer owns its part
//! (kinematics, dynamics, task) and writes only that part; `Data` composes them.
//!
//! This module sits above `task` in the layer order (docs/architecture.md): it names
//! the parts of the layers below it, and none of them imports it. The kinematics
//! functions take `impl AsRef/AsMut<KinematicsData>`, the dynamics functions
//! `impl DynamicsWorkspace` and the task conveniences `impl TaskWorkspace`, which
//! `Data` implements here by borrowing its fields split.

use crate::dynamics::{DynamicsData, DynamicsWorkspace};
use crate::kinematics::KinematicsData;
use crate::model::Model;
use crate::task::{TaskData, TaskWorkspace};

/// Workspace of every algorithm. Fields are public for reading; which function
/// writes which field is said in that function's doc comment.
#[derive(Clone, Debug)]
pub struct Data {
    /// Poses, velocities, bias accelerations, centre of mass (the kinematics layer's part).
    pub kinematics: KinematicsData,
    /// Workspace of the dynamics algorithms.
    pub dynamics: DynamicsData,
    /// Workspace of the operational-space algorithms.
    pub task: TaskData,
}

impl Data {
    pub fn new(model: &Model) -> Self {
        Data { kinematics: KinematicsData::new(model), dynamics: DynamicsData::new(model), task: TaskData::new(model) }
    }
}

impl AsRef<KinematicsData> for Data {
    #[inline(always)]
    fn as_ref(&self) -> &KinematicsData {
        &self.kinematics
    }
}

impl AsMut<KinematicsData> for Data {
    #[inline(always)]
    fn as_mut(&mut self) -> &mut KinematicsData {
        &mut self.kinematics
    }
}

impl DynamicsWorkspace for Data {
    #[inline(always)]
    fn parts(&self) -> (&KinematicsData, &DynamicsData) {
        (&self.kinematics, &self.dynamics)
    }
    #[inline(always)]
    fn parts_mut(&mut self) -> (&mut KinematicsData, &mut DynamicsData) {
        (&mut self.kinematics, &mut self.dynamics)
    }
}

impl TaskWorkspace for Data {
    #[inline(always)]
    fn task_parts_mut(&mut self) -> (&mut KinematicsData, &mut DynamicsData, &mut TaskData) {
        (&mut self.kinematics, &mut self.dynamics, &mut self.task)
    }
}
