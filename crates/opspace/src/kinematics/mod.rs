//! Forward kinematics, frame poses, Jacobians and J̇q̇.
//!
//! Order: [`forward_kinematics`] (or [`forward_kinematics_with_velocity`]) first;
//! then any of the frame functions, which read only what FK wrote.

mod com;
mod fk;
mod jacobian;

pub use com::{center_of_mass, centroidal_momentum, centroidal_momentum_matrix, com_jacobian, com_jacobian_dot_times_v, ComData};
pub use fk::{forward_kinematics, forward_kinematics_support, forward_kinematics_with_velocity, frame_pose, update_frames};
pub(crate) use fk::{body_pose, body_velocity, each_joint_sin_cos};
pub use jacobian::{frame_jacobian, frame_jacobian_dot, frame_jacobian_dot_times_v, frame_velocity, Expressed};

use crate::model::Model;
use crate::spatial::{Motion, Transform, Vec3};

/// Workspace of the kinematics functions: the body and frame poses, body velocities and
/// bias accelerations, and the centre-of-mass quantities. Each quantity is stored once;
/// which function writes which field is said in that function's doc comment.
///
/// The kinematics functions take any `impl AsRef<KinematicsData>` (reading) or
/// `impl AsMut<KinematicsData>` (writing): this part alone, or a composite workspace that
/// holds it (the crate's `Data`), so that `&mut data` call sites need no change.
#[derive(Clone, Debug)]
pub struct KinematicsData {
    /// Pose of each body in its parent body (X_tree · X_J(q)); written by FK.
    pub li_m_i: Vec<Transform>,
    /// World position of the origin of frame B, the frame of the world-axes spatial
    /// algebra: world axes, origin at body 0's origin (a floating base's position; a fixed
    /// base's root placement). Written by FK.
    pub base: Vec3,
    /// Pose of each body in B (world axes, origin at `base`), computed along the tree from
    /// B without forming world coordinates, so that it keeps full precision however far the
    /// robot stands from the world origin (issue 14); written by FK. The world pose is
    /// [`KinematicsData::o_m_i`] = `(R, b_m_i.trans + base)`.
    pub b_m_i: Vec<Transform>,
    /// Pose of each frame in the world; written by [`update_frames`].
    pub o_m_f: Vec<Transform>,
    /// Spatial velocity of each body, world axes, at the origin of B; written by FK with velocity.
    pub ov: Vec<Motion>,
    /// Spatial acceleration of each body at q̈ = 0 (the bias), world axes at the origin of B;
    /// written by FK with velocity.
    pub oa: Vec<Motion>,
    /// Composite inertias and centre of mass; written by [`center_of_mass`].
    pub com: ComData,
}

impl KinematicsData {
    pub fn new(model: &Model) -> Self {
        let nb = model.nbodies();
        KinematicsData {
            li_m_i: vec![Transform::identity(); nb],
            base: Vec3::zeros(),
            b_m_i: vec![Transform::identity(); nb],
            o_m_f: vec![Transform::identity(); model.frames.len()],
            ov: vec![Motion::zero(); nb],
            oa: vec![Motion::zero(); nb],
            com: ComData::new(model),
        }
    }
}

impl KinematicsData {
    /// World pose of body i: its pose in B translated by `base` (needs FK).
    #[inline(always)]
    pub fn o_m_i(&self, i: usize) -> Transform {
        let b = &self.b_m_i[i];
        Transform { rot: b.rot, trans: b.trans + self.base }
    }
}

impl AsRef<KinematicsData> for KinematicsData {
    #[inline(always)]
    fn as_ref(&self) -> &KinematicsData {
        self
    }
}

impl AsMut<KinematicsData> for KinematicsData {
    #[inline(always)]
    fn as_mut(&mut self) -> &mut KinematicsData {
        self
    }
}
