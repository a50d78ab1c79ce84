//! Frame tasks: the operational coordinates of a frame (a chosen subset of its
//! position rows, its orientation in one of the notes' representations), a
//! target, gains and a control law giving F* (decoupled) or F (for Γ = JᵀF).
//!
//! Rows: the chosen position axes of the point's world position first, then
//! the three world angular-velocity rows if the orientation is controlled, so
//! J is made of rows of the basic Jacobian J0 and ẋ = J q̇. The orientation error
//! is δφ ([`super::orientation`]), for which ẋ is ω.
//!
//! Laws (the notes, "Dynamic decoupling"), with e = x − x_d:
//! * [`Law::Goal`]: F* = −k_v ẋ − k_p (x − x_g) (the target's value is the goal, its
//!   derivatives are ignored).
//! * [`Law::VelocitySaturation`]: ẋ_d = (k_p/k_v)(x_g − x), ν = sat(V_max/|ẋ_d|),
//!   F* = −k_v (ẋ − ν ẋ_d), with sat(x) = min(1, |x|) sign x; V_max caps the
//!   linear speed and W_max the angular speed (each part saturated on its own).
//! * [`Law::Tracking`]: F* = ẍ_d − k_v (ẋ − ẋ_d) − k_p (x − x_d).

use super::check_gain;
use super::orientation::{orientation_error, OrientationError};
use super::trajectory::{ConstantOrientation, Constant, OrientationTrajectory, Trajectory};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::kinematics::{self, Expressed};
use crate::model::Model;
use crate::task::dynamics::{Regularization, TaskDynamics};
use crate::spatial::{Mat3, Vec3};
use nalgebra::{DMatrix, DVector};

/// The workspace of a frame task's dynamics: position rows one unit group, angular rows another.
fn frame_task_dynamics(n_linear: usize, m: usize, n: usize) -> TaskDynamics {
    let mut td = TaskDynamics::new(m, n);
    for g in td.unit_groups.iter_mut().skip(n_linear) {
        *g = 1;
    }
    td
}

/// The control law of a task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    Goal,
    VelocitySaturation { v_max: f64, w_max: f64 },
    Tracking,
}

/// A task on one frame (see the module doc).
pub struct FrameTask {
    pub frame: usize,
    pub point: Vec3,
    linear: Vec<usize>,
    angular: Option<OrientationError>,
    position_target: Box<dyn Trajectory>,
    orientation_target: Box<dyn OrientationTrajectory>,
    pub law: Law,
    kp: f64,
    kv: f64,
    kp_rot: f64,
    kv_rot: f64,
    /// The singularity treatment of this task's Λ (default: [`Regularization::default`],
    /// the blend; its linear and angular rows are separate unit groups).
    pub regularization: Regularization,
    /// Task dimension.
    pub m: usize,
    /// J (m × nv), J̇q̇ (m), ẋ = J q̇, e = x − x_d, ẋ_d, ẍ_d, F* (m) of the last update.
    pub j: DMatrix<f64>,
    pub jdot_v: DVector<f64>,
    pub xdot: DVector<f64>,
    pub error: DVector<f64>,
    pub xd_dot: DVector<f64>,
    pub xd_ddot: DVector<f64>,
    pub fstar: DVector<f64>,
    /// Logged coordinates (see [`FrameTask::task_state`]): the position rows of x (its
    /// orientation rows are not written: the rotation vector is taken from `rot` when asked),
    /// and x_d.
    x_log: DVector<f64>,
    xd_log: DVector<f64>,
    /// The frame's rotation at the last update.
    rot: Mat3,
    // workspaces used by the controllers
    pub(crate) j6: DMatrix<f64>,
    /// The rows are those of J0 in its order (x, y, z and the orientation): J is J0.
    full: bool,
    /// The last orientation target and its rotation vector (a constant target's logarithm
    /// is taken once).
    last_rd: Mat3,
    last_rvd: Vec3,
    pub(crate) pd: [f64; 3],
    pub(crate) pd_dot: [f64; 3],
    pub(crate) pd_ddot: [f64; 3],
    pub(crate) dynamics: TaskDynamics,
    pub(crate) j_prec: DMatrix<f64>,
    pub(crate) rhs: DVector<f64>,
    pub(crate) force: DVector<f64>,
}

impl FrameTask {
    /// A task on `frame` (point `point` in frame coordinates): position rows
    /// `linear` (a subset of {0, 1, 2} = world x, y, z, in increasing order) and,
    /// if `angular` is given, the orientation with that error representation.
    /// Targets default to the world origin and the identity orientation; set
    /// them with [`Self::with_goal`], [`Self::with_position_target`] and
    /// [`Self::with_orientation_target`]. Gains default to k_p = 100, k_v = 20.
    pub fn new(model: &Model, frame: &str, point: Vec3, linear: &[usize], angular: Option<OrientationError>) -> Result<Self> {
        let frame = model.frame_id(frame)?;
        if !point.iter().all(|x| x.is_finite()) {
            return Err(Error::invalid("task point", "must be finite"));
        }
        for w in linear.windows(2) {
            if w[0] >= w[1] {
                return Err(Error::invalid("task rows", format!("linear axes must be increasing and distinct, got {linear:?}")));
            }
        }
        if linear.iter().any(|&a| a > 2) {
            return Err(Error::invalid("task rows", format!("linear axes are 0, 1, 2 (x, y, z), got {linear:?}")));
        }
        let m = linear.len() + if angular.is_some() { 3 } else { 0 };
        if m == 0 {
            return Err(Error::invalid("task rows", "a task needs at least one row"));
        }
        let n = model.nv;
        let nl = linear.len();
        Ok(FrameTask {
            frame,
            point,
            linear: linear.to_vec(),
            angular,
            position_target: Box::new(Constant(vec![0.0; nl])),
            orientation_target: Box::new(ConstantOrientation(Mat3::identity())),
            law: Law::Goal,
            kp: 100.0,
            kv: 20.0,
            kp_rot: 100.0,
            kv_rot: 20.0,
            regularization: Regularization::default(),
            m,
            j: DMatrix::zeros(m, n),
            jdot_v: DVector::zeros(m),
            xdot: DVector::zeros(m),
            error: DVector::zeros(m),
            xd_dot: DVector::zeros(m),
            xd_ddot: DVector::zeros(m),
            fstar: DVector::zeros(m),
            x_log: DVector::zeros(m),
            xd_log: DVector::zeros(m),
            j6: DMatrix::zeros(6, n),
            full: linear == [0, 1, 2] && angular.is_some(),
            last_rd: Mat3::from_element(f64::NAN),
            last_rvd: Vec3::zeros(),
            rot: Mat3::identity(),
            pd: [0.0; 3],
            pd_dot: [0.0; 3],
            pd_ddot: [0.0; 3],
            dynamics: frame_task_dynamics(nl, m, n),
            j_prec: DMatrix::zeros(m, n),
            rhs: DVector::zeros(m),
            force: DVector::zeros(m),
        })
    }

    /// The singularity treatment's workspace of this task at the last tick: the unit scales,
    /// the directions (columns, by increasing ratio), their ratios and kept weights.
    pub fn treatment(&self) -> &crate::linalg::SpdTreatmentWork {
        &self.dynamics.treatment
    }

    /// A 3-D position task of the point `point` of `frame`.
    pub fn position(model: &Model, frame: &str, point: Vec3) -> Result<Self> {
        Self::new(model, frame, point, &[0, 1, 2], None)
    }

    /// A 6-D pose task (position of the frame origin, orientation).
    pub fn pose(model: &Model, frame: &str, error: OrientationError) -> Result<Self> {
        Self::new(model, frame, Vec3::zeros(), &[0, 1, 2], Some(error))
    }

    /// An orientation-only task.
    pub fn orientation(model: &Model, frame: &str, error: OrientationError) -> Result<Self> {
        Self::new(model, frame, Vec3::zeros(), &[], Some(error))
    }

    /// Number of position rows.
    pub fn n_linear(&self) -> usize {
        self.linear.len()
    }
    /// The world axes of the position rows.
    pub fn linear_axes(&self) -> &[usize] {
        &self.linear
    }
    pub fn has_orientation(&self) -> bool {
        self.angular.is_some()
    }

    /// The target of the position rows (dimension = number of position rows).
    pub fn with_position_target(mut self, target: Box<dyn Trajectory>) -> Result<Self> {
        if target.dim() != self.linear.len() {
            return Err(Error::shape("position target", format!("dimension {}", self.linear.len()), format!("dimension {}", target.dim())));
        }
        self.position_target = target;
        Ok(self)
    }
    /// A fixed goal for the position rows.
    pub fn with_goal(self, goal: &[f64]) -> Result<Self> {
        crate::error::check_finite("goal", goal)?;
        self.with_position_target(Box::new(Constant(goal.to_vec())))
    }
    pub fn with_orientation_target(mut self, target: Box<dyn OrientationTrajectory>) -> Self {
        self.orientation_target = target;
        self
    }
    /// Gains of the position rows (and of the orientation unless set apart).
    pub fn with_gains(mut self, kp: f64, kv: f64) -> Result<Self> {
        check_gain("kp", kp)?;
        check_gain("kv", kv)?;
        self.kp = kp;
        self.kv = kv;
        self.kp_rot = kp;
        self.kv_rot = kv;
        self.check_law()?;
        Ok(self)
    }
    pub fn with_rotation_gains(mut self, kp: f64, kv: f64) -> Result<Self> {
        check_gain("kp_rot", kp)?;
        check_gain("kv_rot", kv)?;
        self.kp_rot = kp;
        self.kv_rot = kv;
        self.check_law()?;
        Ok(self)
    }
    pub fn with_law(mut self, law: Law) -> Result<Self> {
        self.law = law;
        self.check_law()?;
        Ok(self)
    }
    pub fn with_regularization(mut self, reg: Regularization) -> Result<Self> {
        reg.validate()?;
        self.regularization = reg;
        Ok(self)
    }

    fn check_law(&self) -> Result<()> {
        if let Law::VelocitySaturation { v_max, w_max } = self.law {
            // +∞ is allowed and means "no cap" (the default of a part the user does not cap).
            for (what, cap) in [("v_max", v_max), ("w_max", w_max)] {
                if cap != f64::INFINITY {
                    check_gain(what, cap)?;
                }
            }
            if !(self.kv > 0.0) || (self.angular.is_some() && !(self.kv_rot > 0.0)) {
                return Err(Error::invalid("kv", "velocity saturation needs kv > 0 (ẋ_d = (kp/kv)(x_g − x))"));
            }
        }
        Ok(())
    }

    /// Evaluates the task at time t: J, J̇q̇, ẋ, the error, the targets' derivatives
    /// and F* by the task's law.
    ///
    /// Needs [`crate::kinematics::forward_kinematics_with_velocity`] on `data`
    /// for the state whose velocity is `v`. Writes every public state field.
    pub fn update(&mut self, model: &Model, data: &Data, t: f64, v: &[f64]) -> Result<()> {
        let x = kinematics::frame_pose(model, data, self.frame)?;
        let nl = self.linear.len();
        if self.full {
            kinematics::frame_jacobian(model, data, self.frame, &self.point, Expressed::World, &mut self.j)?;
        } else {
            kinematics::frame_jacobian(model, data, self.frame, &self.point, Expressed::World, &mut self.j6)?;
            for (r, &axis) in self.linear.iter().enumerate() {
                self.j.row_mut(r).copy_from(&self.j6.row(axis));
            }
            if self.angular.is_some() {
                for k in 0..3 {
                    self.j.row_mut(nl + k).copy_from(&self.j6.row(3 + k));
                }
            }
        }
        let h = kinematics::frame_jacobian_dot_times_v(model, data, self.frame, &self.point, Expressed::World)?;
        // (on slices: DVector indexing checked and converted every entry)
        let (jdot_v, error, xd_dot, xd_ddot) = (self.jdot_v.as_mut_slice(), self.error.as_mut_slice(), self.xd_dot.as_mut_slice(), self.xd_ddot.as_mut_slice());
        let (x_log, xd_log) = (self.x_log.as_mut_slice(), self.xd_log.as_mut_slice());
        for (r, &axis) in self.linear.iter().enumerate() {
            jdot_v[r] = h[axis];
        }
        if self.angular.is_some() {
            jdot_v[nl..nl + 3].copy_from_slice(&h.as_slice()[3..6]);
        }
        crate::linalg::dense::mat_vec(self.xdot.as_mut_slice(), &self.j, v);
        // position rows
        let p = x.act_point(&self.point);
        self.position_target.sample(t, &mut self.pd[..nl], &mut self.pd_dot[..nl], &mut self.pd_ddot[..nl]);
        for (r, &axis) in self.linear.iter().enumerate() {
            error[r] = p[axis] - self.pd[r];
            x_log[r] = p[axis];
        }
        xd_dot[..nl].copy_from_slice(&self.pd_dot[..nl]);
        xd_ddot[..nl].copy_from_slice(&self.pd_ddot[..nl]);
        xd_log[..nl].copy_from_slice(&self.pd[..nl]);
        if let Some(kind) = self.angular {
            let (rd, wd, ad) = self.orientation_target.sample(t);
            let e = orientation_error(kind, &x.rot, &rd);
            self.rot = x.rot;
            if rd != self.last_rd {
                self.last_rd = rd;
                self.last_rvd = crate::task::rotation::log_so3(&rd);
            }
            error[nl..nl + 3].copy_from_slice(e.as_slice());
            xd_dot[nl..nl + 3].copy_from_slice(wd.as_slice());
            xd_ddot[nl..nl + 3].copy_from_slice(ad.as_slice());
            xd_log[nl..nl + 3].copy_from_slice(self.last_rvd.as_slice());
        }
        self.compute_fstar(nl);
        Ok(())
    }

    /// The logged task coordinates of the last update: x (the position rows, then the
    /// orientation as a rotation vector, log(R); taken here, not in the tick, which does not
    /// need it) and x_d (m entries each).
    pub fn task_state(&self, x: &mut [f64], x_d: &mut [f64]) {
        let nl = self.linear.len();
        x[..nl].copy_from_slice(&self.x_log.as_slice()[..nl]);
        if self.angular.is_some() {
            x[nl..nl + 3].copy_from_slice(crate::task::rotation::log_so3(&self.rot).as_slice());
        }
        x_d.copy_from_slice(self.xd_log.as_slice());
    }

    fn compute_fstar(&mut self, nl: usize) {
        let m = self.m;
        let gains = |r: usize| if r < nl { (self.kp, self.kv) } else { (self.kp_rot, self.kv_rot) };
        match self.law {
            Law::Goal => {
                // (the position rows, then the orientation rows, each with its gains, on slices)
                let (fstar, xdot, error) = (&mut self.fstar.as_mut_slice()[..m], &self.xdot.as_slice()[..m], &self.error.as_slice()[..m]);
                for (lo, hi) in [(0, nl), (nl, m)] {
                    let (kp, kv) = gains(lo);
                    for ((f, xd), e) in fstar[lo..hi].iter_mut().zip(&xdot[lo..hi]).zip(&error[lo..hi]) {
                        *f = -kv * xd - kp * e;
                    }
                }
            }
            Law::Tracking => {
                for r in 0..m {
                    let (kp, kv) = gains(r);
                    self.fstar[r] = self.xd_ddot[r] - kv * (self.xdot[r] - self.xd_dot[r]) - kp * self.error[r];
                }
            }
            Law::VelocitySaturation { v_max, w_max } => {
                for (lo, hi, vmax) in [(0, nl, v_max), (nl, m, w_max)] {
                    if lo == hi {
                        continue;
                    }
                    let (kp, kv) = gains(lo);
                    // ẋ_d = (kp/kv)(x_g − x) = −(kp/kv) e
                    let mut norm2 = 0.0;
                    for r in lo..hi {
                        let xd = -kp / kv * self.error[r];
                        norm2 += xd * xd;
                    }
                    let norm = norm2.sqrt();
                    // ν = sat(V_max / |ẋ_d|) (V_max/|ẋ_d| ≥ 0, so sat = min(1, ·))
                    let nu = if norm > 0.0 { (vmax / norm).min(1.0) } else { 1.0 };
                    for r in lo..hi {
                        let xd = -kp / kv * self.error[r];
                        self.fstar[r] = -kv * (self.xdot[r] - nu * xd);
                    }
                }
            }
        }
    }

    /// Maps a world force (applied by the environment on the robot) to this
    /// task's rows: the force the robot applies on the environment, −f, on the
    /// position rows; zero on the orientation rows.
    pub(crate) fn sensed_task_force(&self, f_world: &Vec3, out: &mut DVector<f64>) {
        out.fill(0.0);
        for (r, &axis) in self.linear.iter().enumerate() {
            out[r] = -f_world[axis];
        }
    }
}
