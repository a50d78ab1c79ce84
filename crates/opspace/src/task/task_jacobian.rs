//! The task Jacobian J_x = E(x) J0 for any pairing of a position and a rotation
//! representation, the task coordinates x(q), and the reduction δx0 = E⁺δx
//! (the notes, "Reduction to the Basic Kinematic Model", "Task Jacobian and Basic Jacobian").
//!
//! J0 is the basic Jacobian ⁰J of a point of a frame, rows [v; ω] in world axes
//! ([`crate::kinematics::frame_jacobian`] with `Expressed::World`);
//! E(x) = diag(E_p(x_p), E_r(x_r)) (m × 6), E⁺(x) = diag(E_p⁻¹, E_r⁺) (6 × m) with
//! E⁺E = I₆. A position-only task (`rotation: None`) has m = 3 and uses the linear
//! rows of J0 only (m0 = 3).

use crate::linalg::dense::{check_out, MatMut};
use super::position::PositionRep;
use super::rotation::RotationRep;
use crate::error::{check_vector, Error, Result};
use crate::kinematics::{frame_jacobian, frame_pose, Expressed, KinematicsData};
use crate::model::Model;
use crate::spatial::{Transform, Vec3};
use nalgebra::DMatrix;

/// A task representation x = [x_p; x_r]: a position representation and, for a
/// pose task, a rotation representation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TaskRepresentation {
    pub position: PositionRep,
    pub rotation: Option<RotationRep>,
}

impl Default for TaskRepresentation {
    /// Cartesian position and quaternion orientation.
    fn default() -> Self {
        TaskRepresentation { position: PositionRep::Cartesian, rotation: Some(RotationRep::Quaternion) }
    }
}

impl TaskRepresentation {
    pub fn new(position: PositionRep, rotation: Option<RotationRep>) -> Self {
        TaskRepresentation { position, rotation }
    }

    /// m, the number of task coordinates (3 + m_r).
    pub fn dim(&self) -> usize {
        3 + self.rotation.map_or(0, |r| r.dim())
    }

    /// m0, the rows of the basic Jacobian used: 6 for a pose, 3 for a position task.
    pub fn basic_dim(&self) -> usize {
        if self.rotation.is_some() {
            6
        } else {
            3
        }
    }

    /// x of a pose (world), into `out` (m): x_p of the origin of `pose`, then x_r of its rotation.
    pub fn coordinates(&self, pose: &Transform, out: &mut [f64]) -> Result<()> {
        if out.len() != self.dim() {
            return Err(Error::shape("task coordinates output", format!("({},)", self.dim()), format!("({},)", out.len())));
        }
        let xp = self.position.coordinates(&pose.trans)?;
        out[..3].copy_from_slice(xp.as_slice());
        if let Some(r) = self.rotation {
            r.coordinates(&pose.rot, &mut out[3..])?;
        }
        Ok(())
    }

    /// The pose whose coordinates are x (m) (inverse of [`Self::coordinates`]);
    /// a position task gives the identity rotation.
    pub fn pose(&self, x: &[f64]) -> Result<Transform> {
        check_vector("task coordinates", x, self.dim())?;
        let p = self.position.point(&Vec3::new(x[0], x[1], x[2]))?;
        let rot = match self.rotation {
            Some(r) => r.rotation(&x[3..])?,
            None => crate::spatial::Mat3::identity(),
        };
        Ok(Transform::new(rot, p))
    }

    fn xp(x: &[f64]) -> Vec3 {
        Vec3::new(x[0], x[1], x[2])
    }

    fn check_x(&self, x: &[f64]) -> Result<()> {
        check_vector("task coordinates", x, self.dim())
    }

    /// E(x) (m × m0), block diagonal. Writes all of `out`. Errors at the
    /// representations' singularities and for invalid coordinates (see
    /// [`PositionRep::e`], [`RotationRep::e`]).
    pub fn e(&self, x: &[f64], mut out: MatMut) -> Result<()> {
        self.check_x(x)?;
        let (m, m0) = (self.dim(), self.basic_dim());
        check_out("E output", &out, m, m0)?;
        out.fill(0.0);
        let ep = self.position.e(&Self::xp(x))?;
        out.view_mut((0, 0), (3, 3)).copy_from(&ep);
        if let Some(r) = self.rotation {
            r.e(&x[3..], out.view_mut((3, 3), (r.dim(), 3)))?;
        }
        Ok(())
    }

    /// E⁺(x) = diag(E_p⁻¹, E_r⁺) (m0 × m): E⁺E = I. Writes all of `out`.
    pub fn e_plus(&self, x: &[f64], mut out: MatMut) -> Result<()> {
        self.check_x(x)?;
        let (m, m0) = (self.dim(), self.basic_dim());
        check_out("E+ output", &out, m0, m)?;
        out.fill(0.0);
        let epi = self.position.e_inv(&Self::xp(x))?;
        out.view_mut((0, 0), (3, 3)).copy_from(&epi);
        if let Some(r) = self.rotation {
            r.e_plus(&x[3..], out.view_mut((3, 3), (3, r.dim())))?;
        }
        Ok(())
    }

    /// Ė(x, ẋ) (m × m0). Writes all of `out`.
    pub fn e_dot(&self, x: &[f64], xdot: &[f64], mut out: MatMut) -> Result<()> {
        self.check_x(x)?;
        check_vector("task rates", xdot, self.dim())?;
        let (m, m0) = (self.dim(), self.basic_dim());
        check_out("E dot output", &out, m, m0)?;
        out.fill(0.0);
        let ed = self.position.e_dot(&Self::xp(x), &Self::xp(xdot))?;
        out.view_mut((0, 0), (3, 3)).copy_from(&ed);
        if let Some(r) = self.rotation {
            r.e_dot(&x[3..], &xdot[3..], out.view_mut((3, 3), (r.dim(), 3)))?;
        }
        Ok(())
    }

    /// The reduction δx0 = E⁺(x) δx (m → m0) of the notes, into `out` (m0).
    pub fn reduce(&self, x: &[f64], dx: &[f64], out: &mut [f64]) -> Result<()> {
        check_vector("dx", dx, self.dim())?;
        if out.len() != self.basic_dim() {
            return Err(Error::shape("dx0 output", format!("({},)", self.basic_dim()), format!("({},)", out.len())));
        }
        let mut buf = [0.0; 72];
        let (m, m0) = (self.dim(), self.basic_dim());
        let mut ep = MatMut::from_slice(&mut buf[..m0 * m], m0, m);
        self.e_plus(x, ep.as_view_mut())?;
        for r in 0..m0 {
            out[r] = (0..m).map(|c| ep[(r, c)] * dx[c]).sum();
        }
        Ok(())
    }

    /// The expansion δx = E(x) δx0 (m0 → m), into `out` (m).
    pub fn expand(&self, x: &[f64], dx0: &[f64], out: &mut [f64]) -> Result<()> {
        check_vector("dx0", dx0, self.basic_dim())?;
        if out.len() != self.dim() {
            return Err(Error::shape("dx output", format!("({},)", self.dim()), format!("({},)", out.len())));
        }
        let mut buf = [0.0; 72];
        let (m, m0) = (self.dim(), self.basic_dim());
        let mut e = MatMut::from_slice(&mut buf[..m * m0], m, m0);
        self.e(x, e.as_view_mut())?;
        for r in 0..m {
            out[r] = (0..m0).map(|c| e[(r, c)] * dx0[c]).sum();
        }
        Ok(())
    }
}


/// Buffers for [`task_jacobian_into`]: J0 (6 × nv) and E (up to 12 × 6).
#[derive(Clone, Debug)]
pub struct TaskJacobianWorkspace {
    pub j0: DMatrix<f64>,
    e: [f64; 72],
    x: [f64; 12],
}

impl TaskJacobianWorkspace {
    pub fn new(model: &Model) -> Self {
        TaskJacobianWorkspace { j0: DMatrix::zeros(6, model.nv), e: [0.0; 72], x: [0.0; 12] }
    }
    /// The task coordinates computed by the last [`task_jacobian_into`].
    pub fn x(&self, rep: &TaskRepresentation) -> &[f64] {
        &self.x[..rep.dim()]
    }
}

/// x(q): the task coordinates of the point `point` (frame coordinates) of `frame`,
/// into `out` (m). The rotation is the frame's. Needs [`crate::kinematics::forward_kinematics`].
pub fn task_coordinates(model: &Model, data: &impl AsRef<KinematicsData>, frame: usize, point: &Vec3, rep: &TaskRepresentation, out: &mut [f64]) -> Result<()> {
    let pose = frame_pose(model, data, frame)?;
    let p = Transform::new(pose.rot, pose.act_point(point));
    rep.coordinates(&p, out)
}

/// J_x = E(x) J0 (m × nv) of the point `point` of `frame`. Needs
/// [`crate::kinematics::forward_kinematics`]. Writes `out`, `ws.j0` (the basic
/// Jacobian, world axes) and the task coordinates (see [`TaskJacobianWorkspace::x`]).
/// Allocates nothing. Errors at the representation's singularities.
pub fn task_jacobian_into(
    model: &Model,
    data: &impl AsRef<KinematicsData>,
    frame: usize,
    point: &Vec3,
    rep: &TaskRepresentation,
    ws: &mut TaskJacobianWorkspace,
    mut out: MatMut,
) -> Result<()> {
    let (m, m0, nv) = (rep.dim(), rep.basic_dim(), model.nv);
    check_out("task Jacobian output", &out, m, nv)?;
    if ws.j0.ncols() != nv {
        return Err(Error::shape("task Jacobian workspace", format!("(6, {nv})"), format!("(6, {})", ws.j0.ncols())));
    }
    frame_jacobian(model, data, frame, point, Expressed::World, &mut ws.j0)?;
    task_coordinates(model, data, frame, point, rep, &mut ws.x[..m])?;
    let x = ws.x;
    let mut e = MatMut::from_slice(&mut ws.e[..m * m0], m, m0);
    rep.e(&x[..m], e.as_view_mut())?;
    // Block-diagonal product: top 3 rows from E_p J_v, the rest from E_r J_ω.
    for c in 0..nv {
        for r in 0..3 {
            out[(r, c)] = (0..3).map(|k| e[(r, k)] * ws.j0[(k, c)]).sum();
        }
        for r in 3..m {
            out[(r, c)] = (3..6).map(|k| e[(r, k)] * ws.j0[(k, c)]).sum();
        }
    }
    Ok(())
}

/// Allocating form of [`task_jacobian_into`] for the frame origin.
pub fn task_jacobian(model: &Model, data: &impl AsRef<KinematicsData>, frame: usize, rep: &TaskRepresentation) -> Result<DMatrix<f64>> {
    let mut ws = TaskJacobianWorkspace::new(model);
    let mut out = DMatrix::zeros(rep.dim(), model.nv);
    task_jacobian_into(model, data, frame, &Vec3::zeros(), rep, &mut ws, out.as_view_mut())?;
    Ok(out)
}
