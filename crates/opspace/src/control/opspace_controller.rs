//! The operational-space controller: dynamic decoupling, a strict task
//! hierarchy with a posture in the remaining nullspace, and unified
//! motion/force control (Khatib 1987; Sentis & Khatib 2005).
//!
//! **One task** (the notes' "Nonlinear dynamic decoupling"): with the
//! estimates Λ̂, μ̂, p̂ of the task,
//! `F = Λ̂ F* + μ̂ + p̂`, `Γ = Jᵀ F`; with perfect estimates the task obeys
//! `ẍ = F*` (decoupled unit masses), whatever the law that gives F*.
//!
//! **Redundancy**: `Γ = Jᵀ F + Nᵀ Γ₀` with N = I − J̄J; the posture torque
//! `Γ₀ = Â q̈₀ + b̂ + ĝ`, q̈₀ = −k_p(q ⊖ q_d) − k_v q̇ (or tracking a joint
//! trajectory), does not disturb the task since J A⁻¹ Nᵀ = 0.
//!
//! **Hierarchy**: tasks 1, 2, ... in decreasing priority. With N_{p(k)} the
//! dynamically consistent nullspace of the tasks above k (N_{p(1)} = I), task k
//! acts through J_{k|p} = J_k N_{p(k)} with Λ_{k|p} = (J_{k|p} A⁻¹ J_{k|p}ᵀ)⁻¹:
//!
//! ```text
//! F_k = Λ_{k|p} (F*_k − J̇_k q̇ + J_k A⁻¹ (b + g − Γ_{<k}))     Γ_{<k+1} = Γ_{<k} + J_{k|p}ᵀ F_k
//! N_{p(k+1)} = N_{p(k)} − J̄_{k|p} J_{k|p}
//! ```
//!
//! which gives ẍ_k = F*_k for every task whose J_{k|p} keeps full rank, and
//! leaves every higher task untouched (J_i A⁻¹ N_{p(k)}ᵀ = 0 for i < k). For the
//! first task F_1 is exactly Λ F* + μ + p. A final posture enters as
//! N_{p}ᵀ Γ₀ with the nullspace of all tasks. (Derivation: substitute Γ in
//! ẍ_k = J_k A⁻¹ (Γ − b − g) + J̇_k q̇ and use A⁻¹ N_pᵀ = N_p A⁻¹, N_p² = N_p.)
//!
//! **Motion and force** (Khatib 1987, §V) on the first task, with the
//! selection matrices Ω (motion directions) and Ω̃ = I − Ω (force directions):
//! `F = F_motion + F_contact`, F_motion = Λ̂ Ω F*_motion + μ̂ + p̂,
//! F_contact = Ω̃ (F_d + k_pf (F_d − F_s) + k_if ∫(F_d − F_s) dt) − Λ̂ Ω̃ k_vf ẋ, where
//! F_s is the sensed force the robot applies on the environment and F_d its
//! desired value. At rest against a stiff surface F_s → F_d.

use super::task::FrameTask;
use super::trajectory::Trajectory;
use super::{check_gain, check_tau_out, Controller, Estimate, Needs};
use crate::linalg::dense::{mat_tr_vec_acc, mat_vec_acc, Sign};
use crate::error::{check_vector, Error, Result};
use crate::model::Model;
use crate::linalg::gemm_small;
use crate::task::dynamics::{self as osd, Regularized};
use crate::spatial::Vec3;
use nalgebra::{DMatrix, DVector};

enum PostureTarget {
    Fixed(Vec<f64>),
    Trajectory(Box<dyn Trajectory>),
}

/// A joint-space posture task for the nullspace of the tasks.
pub struct Posture {
    target: PostureTarget,
    kp: f64,
    kv: f64,
}

impl Posture {
    /// Holds the configuration `q_d` (nq).
    pub fn new(q_d: &[f64], kp: f64, kv: f64) -> Result<Self> {
        check_gain("posture kp", kp)?;
        check_gain("posture kv", kv)?;
        crate::error::check_finite("posture q_d", q_d)?;
        Ok(Posture { target: PostureTarget::Fixed(q_d.to_vec()), kp, kv })
    }
    /// Tracks a joint trajectory (nq = nv robots).
    pub fn tracking(trajectory: Box<dyn Trajectory>, kp: f64, kv: f64) -> Result<Self> {
        check_gain("posture kp", kp)?;
        check_gain("posture kv", kv)?;
        Ok(Posture { target: PostureTarget::Trajectory(trajectory), kp, kv })
    }
}


/// Scratch of [`Posture::acceleration`] (allocated once by the controller).
#[derive(Clone, Debug)]
pub struct PostureWork {
    qd: Vec<f64>,
    vd: Vec<f64>,
    ad: Vec<f64>,
}

impl PostureWork {
    pub fn new(nv: usize, nq: usize) -> Self {
        PostureWork { qd: vec![0.0; nq.max(nv)], vd: vec![0.0; nv], ad: vec![0.0; nv] }
    }
}

impl Posture {
    /// Checks the posture against the model (a target of the model's nq; a trajectory
    /// needs nq = nv and its dimension).
    pub fn check(&self, m: &Model) -> Result<()> {
        match &self.target {
            PostureTarget::Fixed(q) => m.check_q(q),
            PostureTarget::Trajectory(t) => {
                if m.nq != m.nv {
                    return Err(Error::invalid("posture", "a posture trajectory needs nq = nv"));
                }
                if t.dim() != m.nv {
                    return Err(Error::shape("posture trajectory", format!("dimension {}", m.nv), format!("dimension {}", t.dim())));
                }
                Ok(())
            }
        }
    }

    /// q̈₀ = −k_p (q ⊖ q_d) − k_v q̇, or q̈_d − k_v (q̇ − q̇_d) − k_p (q ⊖ q_d) for a trajectory
    /// (`out`: nv; q ⊖ q_d by [`Model::difference`], whose errors a bad q gives).
    pub fn acceleration(&self, m: &Model, t: f64, q: &[f64], v: &[f64], ws: &mut PostureWork, out: &mut DVector<f64>) -> Result<()> {
        let n = m.nv;
        match &self.target {
            PostureTarget::Fixed(q_d) => {
                // q ⊖ q_d (plain q − q_d on a model without quaternions: `Model::difference`'s
                // fast path, which also refuses a q_d not of this model and a bad q)
                m.difference(q_d, q, out.as_mut_slice())?;
                for (o, vi) in out.as_mut_slice().iter_mut().zip(&v[..n]) {
                    *o = -self.kp * *o - self.kv * vi;
                }
            }
            PostureTarget::Trajectory(traj) => {
                // (nq = nv: `Posture::check`) q ⊖ q_d, then the rest in place
                traj.sample(t, &mut ws.qd[..n], &mut ws.vd, &mut ws.ad);
                m.difference(&ws.qd[..n], q, out.as_mut_slice())?;
                for (((o, vi), vd), ad) in out.as_mut_slice().iter_mut().zip(&v[..n]).zip(&ws.vd).zip(&ws.ad) {
                    *o = ad - self.kv * (vi - vd) - self.kp * *o;
                }
            }
        }
        Ok(())
    }
}

/// Force control on the first task's force directions.
pub struct ForceControl {
    omega_tilde: DMatrix<f64>,
    omega: DMatrix<f64>,
    f_d: DVector<f64>,
    kpf: f64,
    kif: f64,
    kvf: f64,
    /// Index of the simulator contact whose force is F_s.
    pub contact: usize,
    integral: DVector<f64>,
    /// F_s in task coordinates (the force the robot applies on the environment).
    pub sensed: DVector<f64>,
    sensed_valid: bool,
    t_prev: Option<f64>,
    a: DVector<f64>,
    c: DVector<f64>,
}

impl ForceControl {
    /// `directions`: the force-controlled directions, vectors of the task's
    /// coordinates (m entries each; orthonormalised here), spanning Ω̃;
    /// `f_d`: the desired force the robot applies on the environment (task
    /// coordinates; only its Ω̃ part acts); gains k_pf (dimensionless), k_if (1/s),
    /// k_vf (1/s); `contact`: which simulator contact measures F_s.
    pub fn new(m: usize, directions: &[Vec<f64>], f_d: &[f64], kpf: f64, kif: f64, kvf: f64, contact: usize) -> Result<Self> {
        check_gain("kpf", kpf)?;
        check_gain("kif", kif)?;
        check_gain("kvf", kvf)?;
        check_vector("f_d", f_d, m)?;
        if directions.is_empty() || directions.len() > m {
            return Err(Error::invalid("force directions", format!("need 1 to {m} directions, got {}", directions.len())));
        }
        let mut basis: Vec<DVector<f64>> = Vec::new();
        for d in directions {
            check_vector("force direction", d, m)?;
            let mut u = DVector::from_column_slice(d);
            for b in &basis {
                let c = b.dot(&u);
                u -= b * c;
            }
            let nrm = u.norm();
            if nrm < 1e-9 {
                return Err(Error::invalid("force directions", "directions must be linearly independent and non-zero"));
            }
            basis.push(u / nrm);
        }
        let mut omega_tilde = DMatrix::zeros(m, m);
        for b in &basis {
            omega_tilde += b * b.transpose();
        }
        let omega = DMatrix::identity(m, m) - &omega_tilde;
        Ok(ForceControl {
            omega_tilde,
            omega,
            f_d: DVector::from_column_slice(f_d),
            kpf,
            kif,
            kvf,
            contact,
            integral: DVector::zeros(m),
            sensed: DVector::zeros(m),
            sensed_valid: false,
            t_prev: None,
            a: DVector::zeros(m),
            c: DVector::zeros(m),
        })
    }
    /// Ω̃, the projector on the force directions.
    pub fn omega_tilde(&self) -> &DMatrix<f64> {
        &self.omega_tilde
    }

    /// The first task's force under unified motion/force control at time `t`:
    /// F = Λ (Ω F* − k_vf Ω̃ ẋ) + μ + p + Ω̃ (F_d + k_pf (F_d − F_s) + k_if ∫(F_d − F_s) dt),
    /// integrating the force error since the last call. Errors: no sensed force.
    fn task_force(&mut self, t: f64, fstar: &DVector<f64>, xdot: &DVector<f64>, td: &osd::TaskDynamics, force: &mut DVector<f64>) -> Result<()> {
        if !self.sensed_valid {
            return Err(Error::invalid(
                "force control",
                format!("no contact force sensed for contact {} (is the contact defined in the simulator?)", self.contact),
            ));
        }
        let dt = self.t_prev.map_or(0.0, |tp| (t - tp).max(0.0));
        self.t_prev = Some(t);
        // integral of the force error, on the force directions
        for r in 0..self.f_d.len() {
            self.integral[r] += (self.f_d[r] - self.sensed[r]) * dt;
        }
        // a = Ω F* − k_vf Ω̃ ẋ ;  c = F_d + k_pf (F_d − F_s) + k_if ∫
        self.a.gemv(1.0, &self.omega, fstar, 0.0);
        self.a.gemv(-self.kvf, &self.omega_tilde, xdot, 1.0);
        for r in 0..self.f_d.len() {
            self.c[r] = self.f_d[r] + self.kpf * (self.f_d[r] - self.sensed[r]) + self.kif * self.integral[r];
        }
        force.copy_from(&td.mu);
        *force += &td.p;
        force.gemv(1.0, &td.lambda, &self.a, 1.0);
        force.gemv(1.0, &self.omega_tilde, &self.c, 1.0);
        Ok(())
    }
}

/// The operational-space controller (see the module doc).
pub struct OpspaceController {
    pub estimate: Estimate,
    /// Tasks in decreasing priority.
    pub tasks: Vec<FrameTask>,
    posture: Option<Posture>,
    force: Option<ForceControl>,
    /// The singularity treatment's report per task at the last tick.
    pub status: Vec<Regularized>,
    /// Γ of the last tick.
    pub gamma: DVector<f64>,
    /// The nullspace projector of all tasks at the last tick.
    pub nullspace: DMatrix<f64>,
    w: DVector<f64>,
    qdd0: DVector<f64>,
    gamma0: DVector<f64>,
    posture_ws: PostureWork,
}

impl OpspaceController {
    pub fn new(estimate: Model) -> Self {
        let n = estimate.nv;
        let nq = estimate.nq;
        OpspaceController {
            estimate: Estimate::new(estimate),
            tasks: Vec::new(),
            posture: None,
            force: None,
            status: Vec::new(),
            gamma: DVector::zeros(n),
            nullspace: DMatrix::identity(n, n),
            w: DVector::zeros(n),
            qdd0: DVector::zeros(n),
            gamma0: DVector::zeros(n),
            posture_ws: PostureWork::new(n, nq),
        }
    }

    /// Adds a task below those already given.
    pub fn push_task(&mut self, task: FrameTask) -> Result<&mut Self> {
        if task.j.ncols() != self.estimate.model.nv {
            return Err(Error::shape("task Jacobian", format!("(m, {})", self.estimate.model.nv), format!("(m, {})", task.j.ncols())));
        }
        self.estimate.model.check_frame(task.frame)?;
        self.tasks.push(task);
        self.status.push(Regularized::default());
        Ok(self)
    }

    pub fn with_task(mut self, task: FrameTask) -> Result<Self> {
        self.push_task(task)?;
        Ok(self)
    }

    pub fn with_posture(mut self, posture: Posture) -> Result<Self> {
        posture.check(&self.estimate.model)?;
        self.posture = Some(posture);
        Ok(self)
    }

    /// Unified motion/force control on the first task (push it first).
    pub fn with_force_control(mut self, force: ForceControl) -> Result<Self> {
        let Some(t0) = self.tasks.first() else {
            return Err(Error::invalid("force control", "add the motion/force task first"));
        };
        if force.f_d.len() != t0.m {
            return Err(Error::shape("force control", format!("task dimension {}", t0.m), format!("{}", force.f_d.len())));
        }
        self.force = Some(force);
        Ok(self)
    }

    pub fn force_control(&self) -> Option<&ForceControl> {
        self.force.as_ref()
    }
}

impl Controller for OpspaceController {
    fn torque(&mut self, t: f64, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
        let OpspaceController { estimate, tasks, posture, force, status, gamma, nullspace, w, qdd0, gamma0, posture_ws } = self;
        check_tau_out(&estimate.model, out)?;
        if tasks.len() == 1 && force.is_none() {
            return one_task_torque(estimate, &mut tasks[0], posture.as_mut(), status, gamma, qdd0, w, posture_ws, t, q, v, out);
        }
        estimate.update(q, v, Needs { kinematics: true, mass_matrix: true, bias: true })?;
        for task in tasks.iter_mut() {
            task.update(&estimate.model, &estimate.data, t, v)?;
        }
        let factor = estimate.factor()?;
        gamma.fill(0.0);
        nullspace.fill_with_identity();
        for (k, task) in tasks.iter_mut().enumerate() {
            if k == 0 {
                // F = Λ (Ω F*) + μ + p (+ F_contact)
                status[0] = osd::task_dynamics(
                    &factor,
                    &task.j,
                    task.jdot_v.as_slice(),
                    estimate.b().as_slice(),
                    estimate.g().as_slice(),
                    task.regularization,
                    &mut task.dynamics,
                )?;
                let td = &task.dynamics;
                match force.as_mut() {
                    None => {
                        task.force.copy_from(&td.mu);
                        task.force += &td.p;
                        task.force.gemv(1.0, &td.lambda, &task.fstar, 1.0);
                    }
                    Some(fc) => fc.task_force(t, &task.fstar, &task.xdot, td, &mut task.force)?,
                }
                gamma.gemv_tr(1.0, &task.j, &task.force, 1.0);
                nullspace.copy_from(&td.nullspace);
            } else {
                // J_{k|p} = J_k N_p
                gemm_small(&mut task.j_prec, 1.0, &task.j, nullspace, 0.0);
                // the singularity treatment compares J_{k|p} A⁻¹ J_{k|p}ᵀ with J_k A⁻¹ J_kᵀ
                osd::scale_reference(&factor, &task.j, &mut task.dynamics)?;
                osd::lambda_inverse(&factor, &task.j_prec, &mut task.dynamics)?;
                status[k] = osd::invert_lambda(task.regularization, &mut task.dynamics)?;
                osd::dynamically_consistent_inverse(&factor, &task.j_prec, &mut task.dynamics)?;
                // w = A⁻¹ (b + g − Γ_{<k})
                estimate.bias_and_gravity(w);
                *w -= &*gamma;
                factor.solve(w.as_mut_slice());
                // rhs = F* − J̇q̇ + J_k w
                task.rhs.copy_from(&task.fstar);
                task.rhs -= &task.jdot_v;
                task.rhs.gemv(1.0, &task.j, w, 1.0);
                task.force.gemv(1.0, &task.dynamics.lambda, &task.rhs, 0.0);
                gamma.gemv_tr(1.0, &task.j_prec, &task.force, 1.0);
                gemm_small(nullspace, -1.0, &task.dynamics.jbar, &task.j_prec, 1.0);
            }
        }
        if let Some(p) = posture.as_mut() {
            p.acceleration(&estimate.model, t, q, v, posture_ws, qdd0)?;
            // Γ₀ = Â q̈₀ + b̂ + ĝ, through N_pᵀ
            estimate.bias_and_gravity(gamma0);
            gamma0.gemv(1.0, &estimate.data.dynamics.mass_matrix, qdd0, 1.0);
            gamma.gemv_tr(1.0, nullspace, gamma0, 1.0);
        } else if tasks.is_empty() {
            gamma.copy_from(estimate.g());
        }
        out.copy_from_slice(gamma.as_slice());
        Ok(())
    }

    fn task_dim(&self) -> usize {
        self.tasks.iter().map(|t| t.m).sum()
    }

    fn task_state(&self, x: &mut [f64], x_d: &mut [f64]) {
        let mut o = 0;
        for t in &self.tasks {
            t.task_state(&mut x[o..o + t.m], &mut x_d[o..o + t.m]);
            o += t.m;
        }
    }

    fn singularity(&self) -> Vec<super::TaskSingularity> {
        self.tasks.iter().zip(&self.status).enumerate().map(|(k, (t, st))| super::TaskSingularity::of(k, *st, &t.dynamics.treatment)).collect()
    }

    fn sense_contacts(&mut self, forces: &[Vec3]) {
        if let (Some(fc), Some(t0)) = (self.force.as_mut(), self.tasks.first()) {
            match forces.get(fc.contact) {
                Some(f) => {
                    t0.sensed_task_force(f, &mut fc.sensed);
                    fc.sensed_valid = true;
                }
                None => fc.sensed_valid = false,
            }
        }
    }
}

/// The tick of one task without force control, in closed form. With J̄ = A⁻¹ Jᵀ Λ and
/// N = I − J̄ J (for whichever Λ the regularization gives), Γ = Jᵀ(Λ F* + μ + p) + Nᵀ Γ₀ and
/// Γ₀ = A q̈₀ + b + g reduce to Γ = Jᵀ Λ (F* − J̇q̇ − J q̈₀) + Γ₀, because
/// μ + p = Λ J A⁻¹(b + g) − Λ J̇q̇ and Nᵀ Γ₀ = Γ₀ − Jᵀ Λ J (q̈₀ + A⁻¹(b + g)): the A⁻¹(b + g)
/// terms cancel. Without a posture, Γ = Jᵀ Λ (F* − J̇q̇ + J A⁻¹(b + g)). So neither J̄ nor N
/// is formed, b and g are needed only as their sum, and every body is placed once
/// ([`Estimate::update_tick`]). `OpspaceController::nullspace` is left as it was.
#[allow(clippy::too_many_arguments)]
fn one_task_torque(
    estimate: &mut Estimate,
    task: &mut FrameTask,
    posture: Option<&mut Posture>,
    status: &mut [Regularized],
    gamma: &mut DVector<f64>,
    qdd0: &mut DVector<f64>,
    w: &mut DVector<f64>,
    work: &mut PostureWork,
    t: f64,
    q: &[f64],
    v: &[f64],
    out: &mut [f64],
) -> Result<()> {
    estimate.update_tick(q, v)?;
    task.update(&estimate.model, &estimate.data, t, v)?;
    let factor = estimate.factor()?;
    osd::lambda_inverse(&factor, &task.j, &mut task.dynamics)?;
    let bg = &estimate.data.dynamics.tau; // b̂ + ĝ
    task.rhs.copy_from(&task.fstar);
    task.rhs -= &task.jdot_v;
    match posture {
        Some(p) => {
            p.acceleration(&estimate.model, t, q, v, work, qdd0)?;
            mat_vec_acc(task.rhs.as_mut_slice(), Sign::Minus, &task.j, qdd0.as_slice());
            gamma.copy_from(bg);
            mat_vec_acc(gamma.as_mut_slice(), Sign::Plus, &estimate.data.dynamics.mass_matrix, qdd0.as_slice());
        }
        None => {
            w.copy_from(bg);
            factor.solve(w.as_mut_slice());
            mat_vec_acc(task.rhs.as_mut_slice(), Sign::Plus, &task.j, w.as_slice());
            gamma.fill(0.0);
        }
    }
    // F = Λ rhs: with a singularity treatment, Λ is formed only where the treatment may
    // engage (`treated_spd_apply`: two triangular solves otherwise); `task.dynamics.lambda`
    // is then scratch (nothing reads the controller's Λ after the tick)
    task.force.copy_from(&task.rhs);
    status[0] = match task.regularization.treatment() {
        Some(tr) => {
            let td = &mut task.dynamics;
            td.has_reference = false;
            let r = crate::linalg::treated_spd_apply(&td.lambda_inv, None, &td.unit_groups, tr, &mut td.treatment, &mut td.lambda, task.force.as_mut_slice())?;
            td.status = r.into();
            td.status
        }
        None => {
            let s = osd::invert_lambda(task.regularization, &mut task.dynamics)?;
            task.force.gemv(1.0, &task.dynamics.lambda, &task.rhs, 0.0);
            s
        }
    };
    mat_tr_vec_acc(gamma.as_mut_slice(), &task.j, task.force.as_slice());
    out.copy_from_slice(gamma.as_slice());
    Ok(())
}
