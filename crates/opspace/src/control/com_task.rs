//! The centre-of-mass task: x = c (chosen world rows), J = J_c, J̇q̇ = J̇_c q̇
//! (kinematics::com), F* = ẍ_d − k_v (ẋ − ẋ_d) − k_p (x − x_d) (with a fixed goal,
//! ẋ_d = ẍ_d = 0: the notes' goal law).

use super::check_gain;
use super::trajectory::{Constant, Trajectory};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::kinematics;
use crate::model::Model;
use nalgebra::{DMatrix, DVector};

pub struct ComTask {
    rows: Vec<usize>,
    target: Box<dyn Trajectory>,
    kp: f64,
    kv: f64,
    /// Task dimension (number of rows).
    pub m: usize,
    /// J (m × nv), J̇q̇, ẋ, e = x − x_d, F* of the last update; the logged x and x_d.
    pub j: DMatrix<f64>,
    pub jdot_v: DVector<f64>,
    pub xdot: DVector<f64>,
    pub error: DVector<f64>,
    pub fstar: DVector<f64>,
    pub x_log: DVector<f64>,
    pub xd_log: DVector<f64>,
    jc: DMatrix<f64>,
    xd: [f64; 3],
    vd: [f64; 3],
    ad: [f64; 3],
}

impl ComTask {
    /// A task on the world rows `rows` (increasing, a subset of {0, 1, 2}); the goal
    /// defaults to the origin (set it); gains default to k_p = 100, k_v = 20.
    pub fn new(model: &Model, rows: &[usize]) -> Result<Self> {
        if rows.is_empty() || rows.iter().any(|&r| r > 2) || rows.windows(2).any(|w| w[0] >= w[1]) {
            return Err(Error::invalid("com task rows", format!("increasing distinct axes among 0, 1, 2, got {rows:?}")));
        }
        let (m, n) = (rows.len(), model.nv);
        Ok(ComTask {
            rows: rows.to_vec(),
            target: Box::new(Constant(vec![0.0; m])),
            kp: 100.0,
            kv: 20.0,
            m,
            j: DMatrix::zeros(m, n),
            jdot_v: DVector::zeros(m),
            xdot: DVector::zeros(m),
            error: DVector::zeros(m),
            fstar: DVector::zeros(m),
            x_log: DVector::zeros(m),
            xd_log: DVector::zeros(m),
            jc: DMatrix::zeros(3, n),
            xd: [0.0; 3],
            vd: [0.0; 3],
            ad: [0.0; 3],
        })
    }

    pub fn with_target(mut self, target: Box<dyn Trajectory>) -> Result<Self> {
        if target.dim() != self.m {
            return Err(Error::shape("com target", format!("dimension {}", self.m), format!("dimension {}", target.dim())));
        }
        self.target = target;
        Ok(self)
    }

    pub fn with_goal(self, goal: &[f64]) -> Result<Self> {
        crate::error::check_finite("com goal", goal)?;
        self.with_target(Box::new(Constant(goal.to_vec())))
    }

    pub fn with_gains(mut self, kp: f64, kv: f64) -> Result<Self> {
        check_gain("kp", kp)?;
        check_gain("kv", kv)?;
        self.kp = kp;
        self.kv = kv;
        Ok(self)
    }

    /// Evaluates the task at time t. Needs forward kinematics with velocity and
    /// [`kinematics::center_of_mass`] on `data` for the state whose velocity is `v`.
    pub fn update(&mut self, model: &Model, data: &Data, t: f64, v: &[f64]) -> Result<()> {
        kinematics::com_jacobian(model, data, &mut self.jc)?;
        let h = kinematics::com_jacobian_dot_times_v(model, data);
        let c = data.kinematics.com.com;
        let m = self.m;
        self.target.sample(t, &mut self.xd[..m], &mut self.vd[..m], &mut self.ad[..m]);
        for (r, &axis) in self.rows.iter().enumerate() {
            self.j.row_mut(r).copy_from(&self.jc.row(axis));
            self.jdot_v[r] = h[axis];
            let xdot: f64 = (0..model.nv).map(|k| self.jc[(axis, k)] * v[k]).sum();
            self.xdot[r] = xdot;
            self.error[r] = c[axis] - self.xd[r];
            self.fstar[r] = self.ad[r] - self.kv * (xdot - self.vd[r]) - self.kp * self.error[r];
            self.x_log[r] = c[axis];
            self.xd_log[r] = self.xd[r];
        }
        Ok(())
    }
}
