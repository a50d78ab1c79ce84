//! Simulation: fixed-step integration of the forward dynamics (ABA) in closed
//! loop with a [`Controller`], optional joint position and torque limits, a
//! compliant plane contact, and a [`Log`].
//!
//! One step from t to t + dt:
//! 1. the contact forces at (q, q̇) are computed and given to the controller
//!    ([`Controller::sense_contacts`]);
//! 2. Γ = controller(t, q, q̇), clipped to the effort limits if asked, zero on a
//!    floating base's (unactuated) dofs; held constant over the step;
//! 3. the row (t, q, q̇, Γ, x, x_d, contact forces) is logged;
//! 4. the state is advanced by [`Integrator::SemiImplicitEuler`]
//!    (q̇ ← q̇ + dt q̈(q, q̇), q ← q ⊕ dt q̇ with [`Model::integrate`]) or
//!    [`Integrator::Rk4`] (classical Runge–Kutta on (q, q̇); the contact force
//!    is re-evaluated at every stage);
//! 5. joint limits (if on): a coordinate past its limit is put back on it and
//!    its velocity into the limit is removed (an inelastic stop);
//! 6. divergence: a NaN or infinite entry, |q̇ᵢ| above `max_speed` or |qᵢ| above
//!    `max_position` stops the run with [`Error::Diverged`] (time, step, which
//!    quantity); the log keeps every row up to that step.
//!
//! RK4 of a fixed-base robot moves the configuration with
//! [`Model::integrate`] (q ⊕ h q̇ = q + h q̇). With a floating base, adding the
//! stage velocities of different tangent spaces in one `integrate` would
//! lose the order (the base's body-axes velocities at different stages are not
//! in the same axes), so RK4 integrates the embedded coordinates instead:
//! q̇ = G(q) v with ṗ = R(λ) v_lin, λ̇ = ½ λ ⊗ (0, ω), the quaternion normalised
//! after the step. Both are fourth order.

pub mod contact;
pub mod log;

pub use contact::{ContactPoint, Plane};
pub use log::Log;

use crate::control::Controller;
use crate::data::Data;
use crate::dynamics;
use crate::error::{Error, Result};
use crate::kinematics;
use crate::model::Model;
use crate::spatial::{Force, Vec3};
use std::sync::Arc;

/// q̇ = G(q) v in the embedded coordinates: v for 1-dof joints; for a floating
/// base ṗ = R(λ) v_lin and λ̇ = ½ λ ⊗ (0, ω) (body-axes ω, scalar-first λ).
/// (Kept here for its path; it is [`Model::configuration_rate`].)
pub fn configuration_rate(model: &Model, q: &[f64], v: &[f64], out: &mut [f64]) {
    model.configuration_rate(q, v, out);
}

/// The integration scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    SemiImplicitEuler,
    Rk4,
}

impl std::str::FromStr for Integrator {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "euler" | "semi_implicit_euler" => Ok(Integrator::SemiImplicitEuler),
            "rk4" => Ok(Integrator::Rk4),
            _ => Err(Error::invalid("integrator", format!("'{s}' is neither 'euler' nor 'rk4'"))),
        }
    }
}

/// Settings of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Time step (s), > 0.
    pub dt: f64,
    pub integrator: Integrator,
    /// Enforce the model's position limits.
    pub joint_limits: bool,
    /// Clip Γ to the model's effort limits.
    pub torque_limits: bool,
    /// Runaway bounds of the divergence check.
    pub max_speed: f64,
    pub max_position: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig { dt: 1e-3, integrator: Integrator::Rk4, joint_limits: false, torque_limits: false, max_speed: 1e3, max_position: 1e4 }
    }
}

impl SimConfig {
    pub fn validate(&self) -> Result<()> {
        if !(self.dt > 0.0) || !self.dt.is_finite() {
            return Err(Error::invalid("dt", format!("the time step must be positive and finite, got {}", self.dt)));
        }
        if !(self.max_speed > 0.0) || !(self.max_position > 0.0) {
            return Err(Error::invalid("runaway bounds", "max_speed and max_position must be positive"));
        }
        Ok(())
    }
}

/// A simulated robot (its own true [`Model`]) and its state.
pub struct Simulator {
    /// The true model, shared (a simulation of a caller's model copies nothing).
    pub model: Arc<Model>,
    pub data: Data,
    pub config: SimConfig,
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    /// Time and the number of steps taken since [`Simulator::set_state`].
    pub t: f64,
    pub steps: usize,
    t0: f64,
    pub plane: Option<Plane>,
    pub contacts: Vec<ContactPoint>,
    /// Contact forces on the robot (world) at the start of the last step.
    pub contact_forces: Vec<Vec3>,
    /// Γ applied during the last step.
    pub tau: Vec<f64>,
    pub log: Log,
    /// Checked between steps: once set, `run` returns early (the log holds the steps made).
    pub cancel: crate::cancel::Cancel,
    fext: Vec<Force>,
    task_x: Vec<f64>,
    task_xd: Vec<f64>,
    /// The integrator's scratch: a stage state (qs, vs; qs is also the spare buffer that the
    /// new q is written into), the embedded configuration rate of the last stage, and RK4's
    /// weighted sums of the stage rates.
    qs: Vec<f64>,
    vs: Vec<f64>,
    rate_q: Vec<f64>,
    sum_q: Vec<f64>,
    sum_v: Vec<f64>,
    sum_a: Vec<f64>,
    floating_dofs: usize,
}

impl Simulator {
    /// A simulator at the neutral configuration, at rest, t = 0.
    pub fn new(model: impl Into<Arc<Model>>, config: SimConfig) -> Result<Self> {
        config.validate()?;
        let model = model.into();
        let (nq, nv, nb) = (model.nq, model.nv, model.nbodies());
        let data = Data::new(&model);
        let q = model.neutral();
        // the floating base's joint is the first (the builder puts it there)
        let floating_dofs = if model.floating_base { model.joints[0].nv } else { 0 };
        let mk = || vec![0.0; nv];
        Ok(Simulator {
            log: Log::new(nq, nv, 0, 0),
            cancel: crate::cancel::Cancel::default(),
            data,
            config,
            q,
            v: vec![0.0; nv],
            t: 0.0,
            steps: 0,
            t0: 0.0,
            plane: None,
            contacts: Vec::new(),
            contact_forces: Vec::new(),
            tau: vec![0.0; nv],
            fext: vec![Force::zero(); nb],
            task_x: Vec::new(),
            task_xd: Vec::new(),
            qs: vec![0.0; nq],
            vs: vec![0.0; nv],
            rate_q: vec![0.0; nq],
            sum_q: vec![0.0; nq],
            sum_v: mk(),
            sum_a: mk(),
            floating_dofs,
            model,
        })
    }

    /// Makes this simulator what [`Simulator::new`] of its model with `config` makes (no
    /// plane or contacts, the neutral configuration at rest, t = 0, an empty log, every
    /// scratch buffer zero), keeping its buffers: a caller that runs many short
    /// simulations of one model reuses one simulator instead of allocating a `Data`.
    pub fn reset(&mut self, config: SimConfig) -> Result<()> {
        config.validate()?;
        self.config = config;
        let (model, q) = (&self.model, &mut self.q);
        q.iter_mut().for_each(|x| *x = 0.0);
        for j in &model.joints {
            j.neutral(&model.lower, &model.upper, q);
        }
        let zero = |x: &mut Vec<f64>| x.iter_mut().for_each(|x| *x = 0.0);
        for x in [&mut self.v, &mut self.tau, &mut self.task_x, &mut self.task_xd, &mut self.qs, &mut self.vs, &mut self.rate_q, &mut self.sum_q, &mut self.sum_v, &mut self.sum_a] {
            zero(x);
        }
        self.t = 0.0;
        self.steps = 0;
        self.t0 = 0.0;
        self.plane = None;
        self.contacts.clear();
        self.contact_forces.clear();
        self.fext.iter_mut().for_each(|f| *f = Force::zero());
        self.log = Log::new(self.model.nq, self.model.nv, 0, 0);
        self.cancel = crate::cancel::Cancel::default();
        Ok(())
    }

    /// Sets the state and the time, and clears the log.
    pub fn set_state(&mut self, q: &[f64], v: &[f64], t: f64) -> Result<()> {
        self.model.check_q(q)?;
        self.model.check_v("v", v)?;
        crate::error::check_finite("t", &[t])?;
        self.q.copy_from_slice(q);
        self.model.normalize(&mut self.q);
        self.v.copy_from_slice(v);
        self.t = t;
        self.t0 = t;
        self.steps = 0;
        self.log.clear();
        Ok(())
    }

    /// Sets the plane of contact.
    pub fn set_plane(&mut self, plane: Plane) {
        self.plane = Some(plane);
    }

    /// Adds a contact point (a point of `frame`, frame coordinates); returns its index.
    pub fn add_contact(&mut self, frame: &str, point: Vec3) -> Result<usize> {
        let f = self.model.frame_id(frame)?;
        if !point.iter().all(|x| x.is_finite()) {
            return Err(Error::invalid("contact point", "must be finite"));
        }
        self.contacts.push(ContactPoint { frame: f, point });
        self.contact_forces.push(Vec3::zeros());
        self.log = Log::new(self.model.nq, self.model.nv, self.log.ntask, self.contacts.len());
        Ok(self.contacts.len() - 1)
    }

    /// Contact forces at (q, v) into `self.contact_forces`, and the per-body
    /// external forces into `self.fext`. Runs FK with velocity on `self.data`.
    fn contact_forces_at(&mut self, q_is_stage: bool) -> Result<()> {
        for f in self.fext.iter_mut() {
            *f = Force::zero();
        }
        let Some(plane) = self.plane else {
            self.contact_forces.iter_mut().for_each(|f| *f = Vec3::zeros());
            return Ok(());
        };
        if self.contacts.is_empty() {
            return Ok(());
        }
        let (q, v) = if q_is_stage { (&self.qs, &self.vs) } else { (&self.q, &self.v) };
        kinematics::forward_kinematics_with_velocity(&self.model, &mut self.data, q, v)?;
        for (c, cp) in self.contacts.iter().enumerate() {
            let Some(body) = self.model.frames[cp.frame].body else {
                self.contact_forces[c] = Vec3::zeros();
                continue;
            };
            let x = kinematics::frame_pose(&self.model, &self.data, cp.frame)?;
            let p = x.act_point(&cp.point);
            let vel = kinematics::frame_velocity(&self.model, &self.data, cp.frame, &cp.point, kinematics::Expressed::World)?;
            let pdot = Vec3::new(vel[0], vel[1], vel[2]);
            let f = plane.force(&p, &pdot);
            self.contact_forces[c] = f;
            if f != Vec3::zeros() {
                let bf = dynamics::body_force_from_world(&self.model, &self.data, body, &p, &f, &Vec3::zeros())?;
                self.fext[body] += bf;
            }
        }
        Ok(())
    }

    /// q̈ with Γ = `self.tau` into `data.dynamics.ddq`: at the step's own state (q, v)
    /// (`stage` false), with the contact forces `sense_and_control` computed there (no second
    /// FK pass at the same state), or at the stage state (qs, vs), its contact forces first.
    fn accel(&mut self, stage: bool) -> Result<()> {
        if stage {
            self.contact_forces_at(true)?;
        }
        let fext = if self.plane.is_some() && !self.contacts.is_empty() { Some(self.fext.as_slice()) } else { None };
        let (q, v) = if stage { (&self.qs, &self.vs) } else { (&self.q, &self.v) };
        dynamics::aba(&self.model, &mut self.data, q, v, &self.tau, fext)
    }

    fn diverged(&self, message: String) -> Error {
        Error::Diverged { time: self.t, step: self.steps, message }
    }

    /// One step of the closed loop (see the module doc).
    pub fn step(&mut self, controller: &mut dyn Controller) -> Result<()> {
        self.prepare_log(controller)?;
        self.sense_and_control(controller)?;
        // 3. log
        self.log.push(self.t, &self.q, &self.v, &self.tau, &self.task_x, &self.task_xd, &self.contact_forces);
        // 4. integrate; a non-finite value inside the step (an RK4 stage) is a divergence of the next state
        let dt = self.config.dt;
        let integrated = match self.config.integrator {
            Integrator::SemiImplicitEuler => self.semi_implicit_euler(dt),
            // with a floating base, RK4 in the embedded coordinates (module doc)
            Integrator::Rk4 => self.rk4(dt, self.floating_dofs != 0),
        };
        if let Err(e) = integrated {
            return Err(match e {
                Error::NonFinite { .. } => {
                    Error::Diverged { time: self.t + dt, step: self.steps + 1, message: format!("inside the integration step: {e}") }
                }
                other => other,
            });
        }
        self.steps += 1;
        self.t = self.t0 + self.steps as f64 * dt;
        // 5. joint limits
        if self.config.joint_limits {
            self.stop_at_joint_limits();
        }
        // 6. divergence
        self.check_divergence()
    }

    /// Makes the log (and the task buffers) fit the controller's task dimension; an error
    /// if it changed in the middle of a log.
    fn prepare_log(&mut self, controller: &dyn Controller) -> Result<()> {
        let nt = controller.task_dim();
        if nt != self.log.ntask {
            if !self.log.is_empty() {
                return Err(Error::invalid(
                    "controller",
                    format!("its task dimension {nt} differs from the log's {} (call set_state to start a new log)", self.log.ntask),
                ));
            }
            self.log = Log::new(self.model.nq, self.model.nv, nt, self.contacts.len());
        }
        if self.task_x.len() != nt {
            self.task_x = vec![0.0; nt];
            self.task_xd = vec![0.0; nt];
        }
        Ok(())
    }

    /// Steps 1 and 2: the contact forces to the controller, Γ from it (checked, zero on
    /// the floating base, clipped if asked) into `self.tau`, its task state.
    fn sense_and_control(&mut self, controller: &mut dyn Controller) -> Result<()> {
        self.contact_forces_at(false)?;
        controller.sense_contacts(&self.contact_forces);
        controller.torque(self.t, &self.q, &self.v, &mut self.tau)?;
        if let Some((i, &x)) = self.tau.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(self.diverged(format!("the controller returned Γ[{i}] = {x}")));
        }
        for i in 0..self.floating_dofs {
            self.tau[i] = 0.0;
        }
        if self.config.torque_limits {
            for (i, tau) in self.tau.iter_mut().enumerate() {
                let lim = self.model.effort_limit[i];
                if lim.is_finite() {
                    *tau = tau.clamp(-lim, lim);
                }
            }
        }
        controller.task_state(&mut self.task_x, &mut self.task_xd);
        Ok(())
    }

    /// q̇ ← q̇ + dt q̈(q, q̇), then q ← q ⊕ dt q̇ (the new q̇): ABA at the state itself, q̈
    /// read where ABA wrote it, the new q into the spare buffer and the two swapped (no copy).
    fn semi_implicit_euler(&mut self, dt: f64) -> Result<()> {
        self.accel(false)?;
        for (v, a) in self.v.iter_mut().zip(self.data.dynamics.ddq.iter()) {
            *v += dt * a;
        }
        self.model.integrate(&self.q, &self.v, dt, &mut self.qs)?;
        std::mem::swap(&mut self.q, &mut self.qs);
        Ok(())
    }

    /// Classical Runge–Kutta on (q, q̇): the configuration moves on the tangent space by
    /// [`Model::integrate`], or (`embedded`) in the embedded coordinates with q̇ = G(q) v
    /// and the quaternion normalised after the step. Stage 0 is the state itself (its
    /// contact forces are the step's); each stage's derivative is used as it is produced:
    /// added to the weighted sums (`sum_v` or `sum_q`, `sum_a`) and to the next stage's
    /// state, so that no stage result is copied or kept.
    fn rk4(&mut self, dt: f64, embedded: bool) -> Result<()> {
        const STAGES: [(f64, f64); 3] = [(0.5, 2.0), (0.5, 2.0), (1.0, 1.0)]; // (h / dt, weight) of stages 1–3
        self.accel(false)?;
        self.sum_a.copy_from_slice(self.data.dynamics.ddq.as_slice());
        if embedded {
            self.model.configuration_rate(&self.q, &self.v, &mut self.rate_q);
            self.sum_q.copy_from_slice(&self.rate_q);
        } else {
            self.sum_v.copy_from_slice(&self.v);
        }
        for (k, &(hk, w)) in STAGES.iter().enumerate() {
            let h = hk * dt;
            // stage k + 1 at q ⊕ h·q̇ₖ, v + h·q̈ₖ (stage k's rates: rate_q or vs, and ddq)
            if embedded {
                for i in 0..self.q.len() {
                    self.qs[i] = self.q[i] + h * self.rate_q[i];
                }
                // a stage's quaternion is off the unit sphere by O(h² ω²); the algorithms
                // refuse non-unit quaternions, and G(λ)'s direction rate does not change
                self.model.normalize(&mut self.qs);
            } else {
                let vk = if k == 0 { &self.v } else { &self.vs };
                self.model.integrate(&self.q, vk, h, &mut self.qs)?;
            }
            for ((vs, v), a) in self.vs.iter_mut().zip(&self.v).zip(self.data.dynamics.ddq.iter()) {
                *vs = v + h * a;
            }
            self.accel(true)?;
            for (s, a) in self.sum_a.iter_mut().zip(self.data.dynamics.ddq.iter()) {
                *s += w * a;
            }
            if embedded {
                self.model.configuration_rate(&self.qs, &self.vs, &mut self.rate_q);
                for (s, r) in self.sum_q.iter_mut().zip(&self.rate_q) {
                    *s += w * r;
                }
            } else {
                for (s, v) in self.sum_v.iter_mut().zip(&self.vs) {
                    *s += w * v;
                }
            }
        }
        if embedded {
            for (q, s) in self.q.iter_mut().zip(&self.sum_q) {
                *q += dt * s / 6.0;
            }
            self.model.normalize(&mut self.q);
        } else {
            self.sum_v.iter_mut().for_each(|s| *s /= 6.0);
            self.model.integrate(&self.q, &self.sum_v, dt, &mut self.qs)?;
            std::mem::swap(&mut self.q, &mut self.qs);
        }
        for (v, s) in self.v.iter_mut().zip(&self.sum_a) {
            *v += dt * s / 6.0;
        }
        Ok(())
    }

    /// A 1-dof coordinate past its limit is put back on it and its velocity into the
    /// limit removed (an inelastic stop).
    fn stop_at_joint_limits(&mut self) {
        for j in &self.model.joints {
            if j.nq != 1 {
                continue;
            }
            let (iq, iv) = (j.idx_q, j.idx_v);
            let (lo, hi) = (self.model.lower[iq], self.model.upper[iq]);
            if self.q[iq] < lo {
                self.q[iq] = lo;
                self.v[iv] = self.v[iv].max(0.0);
            } else if self.q[iq] > hi {
                self.q[iq] = hi;
                self.v[iv] = self.v[iv].min(0.0);
            }
        }
    }

    /// [`Error::Diverged`] at a non-finite or runaway entry of q or q̇.
    fn check_divergence(&self) -> Result<()> {
        for (i, &x) in self.q.iter().enumerate() {
            if !x.is_finite() || x.abs() > self.config.max_position {
                return Err(self.diverged(format!("q[{i}] = {x:e} (bound {:e})", self.config.max_position)));
            }
        }
        for (i, &x) in self.v.iter().enumerate() {
            if !x.is_finite() || x.abs() > self.config.max_speed {
                return Err(self.diverged(format!("v[{i}] = {x:e} (bound {:e})", self.config.max_speed)));
            }
        }
        Ok(())
    }

    /// Runs for `duration` seconds (a whole number of steps, rounded), the log
    /// reserved beforehand. On divergence the error says when and where, and the
    /// log holds every row up to it.
    pub fn run(&mut self, controller: &mut dyn Controller, duration: f64) -> Result<()> {
        self.run_polled(controller, duration, || true)
    }

    /// [`Simulator::run`] that calls `poll()` between steps (after the [`Simulator::cancel`]
    /// check, before each step): `false` stops the run there, like the flag (the log holds
    /// the steps made). The bindings poll for Ctrl-C this way while running in the caller's
    /// thread.
    pub fn run_polled(&mut self, controller: &mut dyn Controller, duration: f64, mut poll: impl FnMut() -> bool) -> Result<()> {
        if !(duration >= 0.0) || !duration.is_finite() {
            return Err(Error::invalid("duration", format!("must be finite and non-negative, got {duration}")));
        }
        let dt = self.config.dt;
        let steps = (duration / dt).round();
        if duration > 0.0 && steps < 1.0 {
            return Err(Error::invalid("dt", format!("the step dt = {dt} s is longer than the duration = {duration} s: no step would run")));
        }
        let nt = controller.task_dim();
        if self.log.is_empty() && self.log.ntask != nt {
            self.log = Log::new(self.model.nq, self.model.nv, nt, self.contacts.len());
        }
        // the whole log is reserved up front: a run that cannot hold it is refused before it starts
        let n = if steps < usize::MAX as f64 { steps as usize } else { usize::MAX };
        self.log.try_reserve(n)?;
        for _ in 0..n {
            if self.cancel.is_set() || !poll() {
                break;
            }
            self.step(controller)?;
        }
        Ok(())
    }
}
