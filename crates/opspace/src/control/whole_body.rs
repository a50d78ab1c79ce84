//! Whole-body operational-space control of a floating-base robot on its supports
//! (docs/whole_body.md; Khatib, Sentis, Park & Warren 2004; Sentis & Khatib 2005; Park &
//! Khatib 2006; Sentis, Park & Khatib 2010).
//!
//! Per tick, with the model estimate's A (LTDL factor), b, g and the supports J_s, J̇_s q̇:
//!
//! 1. the support quantities Λ_s, J̄_s, G_s = A⁻¹J_sᵀ ([`crate::task::support`]), which
//!    represent N_s = I − J̄_s J_s and Ā⁻¹ = N_s A⁻¹ without forming them;
//! 2. the tasks in decreasing priority, each through J_{k|p} = J_k N*_{p(k)}:
//!    `F_k = Λ*_{k|p} (F*_k − J̇_k q̇ − J_k q̈_free(τ_{<k}))`, `τ += J_{k|p}ᵀ F_k`,
//!    `N* −= J̄*_{k|p} J_{k|p}`, with q̈_free(τ) = Ā⁻¹(τ − b − g) − J̄_s J̇_s q̇ — so that
//!    ẍ_k = F*_k for every task that keeps full rank, untouched by those below;
//! 3. the posture `τ += N*ᵀ (Â q̈₀ + b̂ + ĝ)`.
//!
//! Steps 2–3 run on thin matrices only (Talos: n = 36, four tasks of 3 rows, M = 12 rows in
//! all): with the stack J of every task's rows, X = Ā⁻¹ Jᵀ (n × M) and G = J Ā⁻¹ Jᵀ (M × M)
//! come from [`constrained_products`] (one walk of the tree for all rows); every J_{k|p} is a
//! combination C_k J of those rows, so Λ*_{k|p}⁻¹ = C_k G C_kᵀ, J_k J̄*_i = (G C_iᵀ)_{rows k} Λ*_i,
//! the forces, τ = Jᵀ Σ_k C_kᵀ F_k and N*ᵀ γ = γ − Jᵀ Σ_k C_kᵀ Λ*_k C_k Xᵀ γ are M × M algebra
//! ([`WholeBodyController::hierarchy`]). Nothing n × n is formed per tick.
//! 4. the actuator torques Γ = τ_j + J_{s,j}ᵀ λ, J_{s,b}ᵀ λ = −τ_b, with the contact wrenches
//!    chosen by [`super::contact::Distribution`] (internal forces: friction cones, centres of
//!    pressure); the base's six entries of the output are zero.
//!
//! With perfect estimates and rigid supports every task obeys its F* (for the tracking law
//! ε̈ + k_v ε̇ + k_p ε = 0) and the predicted contact wrenches are the ones the ground applies.

use super::com_task::ComTask;
use super::contact::{Contact, Distribution};
use super::opspace_controller::Posture;
use super::task::FrameTask;
use super::{check_tau_out, Controller, Estimate};
use crate::error::{Error, Result};
use crate::kinematics;
use crate::model::Model;
use crate::spatial::Transform;
use crate::task::support::{axpy, constrained_products, dot, reaction_forces, support_quantities, SupportDynamics};
use crate::task::{Regularization, Regularized, TaskDynamics};
use nalgebra::{DMatrix, DVector};

/// A task of the whole-body hierarchy.
pub enum WholeBodyTask {
    Frame(FrameTask),
    Com(ComTask),
}

impl WholeBodyTask {
    pub fn dim(&self) -> usize {
        match self {
            WholeBodyTask::Frame(t) => t.m,
            WholeBodyTask::Com(t) => t.m,
        }
    }
    fn update(&mut self, model: &Model, data: &crate::Data, t: f64, v: &[f64]) -> Result<()> {
        match self {
            WholeBodyTask::Frame(k) => k.update(model, data, t, v),
            WholeBodyTask::Com(k) => k.update(model, data, t, v),
        }
    }
    /// (J, J̇q̇, F*, regularization) of the last update.
    fn parts(&self) -> (&DMatrix<f64>, &DVector<f64>, &DVector<f64>, Regularization) {
        match self {
            WholeBodyTask::Frame(k) => (&k.j, &k.jdot_v, &k.fstar, k.regularization),
            WholeBodyTask::Com(k) => (&k.j, &k.jdot_v, &k.fstar, Regularization::None),
        }
    }
    /// Logged coordinates x and x_d (`dim()` entries each).
    pub fn task_state(&self, x: &mut [f64], x_d: &mut [f64]) {
        match self {
            WholeBodyTask::Frame(k) => k.task_state(x, x_d),
            WholeBodyTask::Com(k) => {
                x.copy_from_slice(k.x_log.as_slice());
                x_d.copy_from_slice(k.xd_log.as_slice());
            }
        }
    }
}

/// One level of the hierarchy: J_{k|p}, Λ*_{k|p}, J̄*_{k|p} (a TaskDynamics; its
/// `nullspace` is not used), F_k.
pub struct Level {
    pub jp: DMatrix<f64>,
    pub dynamics: TaskDynamics,
    pub force: DVector<f64>,
    pub status: Regularized,
    rhs: DVector<f64>,
    /// The first row of this task in the stack J of all tasks.
    off: usize,
    /// C_k (m × M): J_{k|p} = C_k J.
    c: DMatrix<f64>,
    /// H_k = G C_kᵀ (M × m), G = J Ā⁻¹ Jᵀ.
    h: DMatrix<f64>,
    /// C_kᵀ Λ*_k (M × m).
    w: DMatrix<f64>,
    cu: DVector<f64>,
}

impl Level {
    fn new(m: usize, n: usize, off: usize, rows: usize) -> Self {
        Level {
            jp: DMatrix::zeros(m, n),
            dynamics: TaskDynamics::new(m, n),
            force: DVector::zeros(m),
            status: Regularized::default(),
            rhs: DVector::zeros(m),
            off,
            c: DMatrix::zeros(m, rows),
            h: DMatrix::zeros(rows, m),
            w: DMatrix::zeros(rows, m),
            cu: DVector::zeros(m),
        }
    }
}

impl Level {
    /// For analysis: J_{k|p} = C_k J and J̄*_k = X W_k (W_k = C_kᵀ Λ*_k) in `jp` and
    /// `dynamics.jbar`, from the stack's J and X ([`WholeBodyController::hierarchy`]; C_k has
    /// zeros past this task's last row, so the sums stop there). `st.y` is the scratch row:
    /// it is free after [`constrained_products`].
    fn write_projections(&mut self, st: &mut Stack) {
        let (mk, n) = (self.jp.nrows(), st.jt.nrows());
        let end = self.off + mk;
        let (x, jt) = (st.x.as_slice(), st.jt.as_slice());
        for r in 0..mk {
            let col = &mut self.dynamics.jbar.as_mut_slice()[r * n..(r + 1) * n];
            col.fill(0.0);
            for p in 0..end {
                axpy(col, self.w[(p, r)], &x[p * n..(p + 1) * n]);
            }
            // row r of J_{k|p} = Σ_p C_k[r, p] J[p, :]
            let row = &mut st.y.as_mut_slice()[..n];
            row.fill(0.0);
            for p in 0..end {
                axpy(row, self.c[(r, p)], &jt[p * n..(p + 1) * n]);
            }
            for (i, v) in row.iter().enumerate() {
                self.jp[(r, i)] = *v;
            }
        }
    }
}

/// The stacked tasks' workspace (M = Σ m_k rows): J (M × n), X = Ā⁻¹ Jᵀ (n × M), G = J X
/// (M × M) and scratch ([`constrained_products`]).
struct Stack {
    j: DMatrix<f64>,
    jt: DMatrix<f64>,
    y: DMatrix<f64>,
    pt: DMatrix<f64>,
    x: DMatrix<f64>,
    g: DMatrix<f64>,
    /// J q̈_free(0) (M), then scratch; φ, u (M).
    a: DVector<f64>,
    phi: DVector<f64>,
    u: DVector<f64>,
}

impl Stack {
    fn new(rows: usize, n: usize, ms: usize) -> Self {
        Stack {
            j: DMatrix::zeros(rows, n),
            jt: DMatrix::zeros(n, rows),
            y: DMatrix::zeros(rows, n),
            pt: DMatrix::zeros(ms, rows),
            x: DMatrix::zeros(n, rows),
            g: DMatrix::zeros(rows, rows),
            a: DVector::zeros(rows),
            phi: DVector::zeros(rows),
            u: DVector::zeros(rows),
        }
    }
}

/// The whole-body controller (see the module doc).
pub struct WholeBodyController {
    pub estimate: Estimate,
    pub contacts: Vec<Contact>,
    pub tasks: Vec<WholeBodyTask>,
    pub levels: Vec<Level>,
    posture: Option<Posture>,
    /// The supports' quantities of the last tick (thin: [`support_quantities`]; the explicit
    /// N_s and Ā⁻¹ from [`Self::support_analysis`]).
    pub support: SupportDynamics,
    pub distribution: Distribution,
    /// J_s (m_s × nv), J̇_s q̇ (+ stabilization) of the last tick.
    pub js: DMatrix<f64>,
    pub hs: DVector<f64>,
    /// The motion torque τ (nv) and the output Γ (nv, zero on the base) of the last tick.
    pub tau: DVector<f64>,
    pub gamma: DVector<f64>,
    /// The wrenches the ground applies on the robot at each support (m_s: per contact its
    /// force, world axes, then for a surface its moment about the frame origin).
    pub contact_wrenches: DVector<f64>,
    refs: Vec<Option<Transform>>,
    poses: Vec<Transform>,
    j6: DMatrix<f64>,
    jsb: DMatrix<f64>,
    f0: DVector<f64>,
    w: DVector<f64>,
    ps: DVector<f64>,
    qdd_free: DVector<f64>,
    bg: DVector<f64>,
    gamma0: DVector<f64>,
    qdd0: DVector<f64>,
    posture_ws: super::opspace_controller::PostureWork,
    stack: Stack,
}

impl WholeBodyController {
    /// A controller on the model estimate `estimate` (a floating-base model) with the
    /// supports `contacts`; add tasks with [`Self::with_task`] (decreasing priority).
    pub fn new(estimate: Model, contacts: Vec<Contact>) -> Result<Self> {
        if !estimate.floating_base {
            return Err(Error::invalid("whole body", "the robot needs a floating base (load it with floating_base=True)"));
        }
        if contacts.is_empty() {
            return Err(Error::invalid("contacts", "a whole-body controller needs at least one support"));
        }
        for c in &contacts {
            estimate.check_frame(c.frame)?;
        }
        let n = estimate.nv;
        let ms: usize = contacts.iter().map(|c| c.dim()).sum();
        if ms < 6 {
            return Err(Error::invalid("contacts", format!("the supports have {ms} rows; at least 6 are needed to hold the base")));
        }
        if ms >= n {
            return Err(Error::invalid("contacts", format!("the supports have {ms} rows, as many as the robot's {n} dofs: nothing is left to move")));
        }
        let nc = contacts.len();
        Ok(WholeBodyController {
            distribution: Distribution::new(&contacts),
            estimate: Estimate::new(estimate),
            contacts,
            tasks: Vec::new(),
            levels: Vec::new(),
            posture: None,
            support: SupportDynamics::new(ms, n),
            js: DMatrix::zeros(ms, n),
            hs: DVector::zeros(ms),
            tau: DVector::zeros(n),
            gamma: DVector::zeros(n),
            contact_wrenches: DVector::zeros(ms),
            refs: vec![None; nc],
            poses: vec![Transform::identity(); nc],
            j6: DMatrix::zeros(6, n),
            jsb: DMatrix::zeros(ms, 6),
            f0: DVector::zeros(ms),
            w: DVector::zeros(ms),
            ps: DVector::zeros(ms),
            qdd_free: DVector::zeros(n),
            bg: DVector::zeros(n),
            gamma0: DVector::zeros(n),
            qdd0: DVector::zeros(n),
            posture_ws: super::opspace_controller::PostureWork::new(n, 0),
            stack: Stack::new(0, n, ms),
        })
    }

    pub fn with_task(mut self, task: WholeBodyTask) -> Result<Self> {
        let (m, n) = (task.dim(), self.estimate.model.nv);
        if let WholeBodyTask::Frame(t) = &task {
            self.estimate.model.check_frame(t.frame)?;
            if t.j.ncols() != n {
                return Err(Error::shape("task Jacobian", format!("(m, {n})"), format!("(m, {})", t.j.ncols())));
            }
        }
        let free = n - self.support.ms - self.levels.iter().map(|l| l.jp.nrows()).sum::<usize>();
        if m > free {
            return Err(Error::invalid("tasks", format!("a task of {m} rows does not fit in the {free} dofs the supports and the tasks above leave")));
        }
        self.tasks.push(task);
        // every level's C_k, H_k and the stack have M = Σ m_k rows: sized again (set-up)
        let rows: usize = self.tasks.iter().map(|t| t.dim()).sum();
        let mut off = 0;
        self.levels = self.tasks.iter().map(|t| {
            let l = Level::new(t.dim(), n, off, rows);
            off += t.dim();
            l
        }).collect();
        self.stack = Stack::new(rows, n, self.support.ms);
        Ok(self)
    }

    pub fn with_posture(mut self, posture: Posture) -> Result<Self> {
        posture.check(&self.estimate.model)?;
        self.posture_ws = super::opspace_controller::PostureWork::new(self.estimate.model.nv, self.estimate.model.nq);
        self.posture = Some(posture);
        Ok(self)
    }

    /// J_s and J̇_s q̇ of the supports (with their stabilization terms), each contact's rotation.
    fn supports(&mut self, v: &[f64]) -> Result<()> {
        let (m, d) = (&self.estimate.model, &self.estimate.data);
        super::contact::support_jacobian(m, d, &self.contacts, &mut self.j6, &mut self.js, &mut self.hs, &mut self.poses)?;
        let mut o = 0;
        for (k, c) in self.contacts.iter().enumerate() {
            let dim = c.dim();
            if c.kp != 0.0 || c.kv != 0.0 {
                let x = kinematics::frame_pose(m, d, c.frame)?;
                let x0 = *self.refs[k].get_or_insert(x);
                let ep = x.act_point(&c.point) - x0.act_point(&c.point);
                let er = crate::task::rotation::log_so3(&(x.rot * x0.rot.transpose()));
                for r in 0..dim {
                    let jv: f64 = (0..m.nv).map(|i| self.js[(o + r, i)] * v[i]).sum();
                    let e = if r < 3 { ep[r] } else { er[r - 3] };
                    self.hs[o + r] += c.kv * jv + c.kp * e;
                }
            }
            o += dim;
        }
        Ok(())
    }

    /// Forgets the contacts' reference poses (stabilization) and the distribution's warm start.
    pub fn reset(&mut self) {
        self.refs.iter_mut().for_each(|r| *r = None);
        self.distribution.normal.iter_mut().for_each(|x| *x = 0.0);
    }
}

impl WholeBodyController {
    /// Step 2 of the module doc for every task, on the stack J of all the tasks' rows:
    /// with X = Ā⁻¹ Jᵀ and G = J X ([`constrained_products`], one walk of the tree for all
    /// rows), every J_{k|p} = C_k J is a combination of the rows of J, and
    ///
    /// ```text
    /// C_k = E_k − Σ_{i<k} (J_k J̄*_i) C_i,   J_k J̄*_i = (H_i)_{rows k} Λ*_i,   H_i = G C_iᵀ
    /// Λ*_k⁻¹ = C_k H_k,   r_k = F*_k − J̇_k q̇ − (J q̈_free(0))_k − Σ_{i<k} (H_i)_{rows k} F_i
    /// F_k = Λ*_k r_k,   τ = Jᵀ Σ_k C_kᵀ F_k,   J̄*_k = X C_kᵀ Λ*_k
    /// ```
    ///
    /// (E_k selects task k's rows; J_k q̈_free(τ_{<k}) = J_k q̈_free(0) + Σ_{i<k} J_k J̄*_i r_i).
    /// Everything past G is M × M algebra (Talos: M = 12). J_{k|p} and J̄*_k are written to
    /// the levels for analysis ([`Level::write_projections`]). Needs the supports'
    /// quantities, the tasks' update, and q̈_free(0) in `qdd_free`; adds τ to `self.tau`.
    fn hierarchy(&mut self) -> Result<()> {
        if self.levels.is_empty() {
            return Ok(());
        }
        let factor = self.estimate.factor()?;
        let st = &mut self.stack;
        let rows = st.j.nrows();
        let n = st.jt.nrows();
        for (lv, task) in self.levels.iter().zip(&self.tasks) {
            let (j, _, _, _) = task.parts();
            st.j.rows_mut(lv.off, j.nrows()).copy_from(j);
            st.jt.columns_mut(lv.off, j.nrows()).tr_copy_from(j);
        }
        constrained_products(&factor, &self.support, &st.j, &st.jt, &mut st.y, &mut st.pt, &mut st.x, &mut st.g)?;
        for c in 0..rows {
            st.a[c] = dot(&st.jt.as_slice()[c * n..(c + 1) * n], self.qdd_free.as_slice());
        }
        st.phi.fill(0.0);
        for k in 0..self.levels.len() {
            let (done, rest) = self.levels.split_at_mut(k);
            let lv = &mut rest[0];
            let (_, h, fstar, reg) = self.tasks[k].parts();
            let (mk, off) = (lv.jp.nrows(), lv.off);
            // C_k = E_k − Σ_i T_i C_i with T_i = (H_i)_{rows k} Λ*_i, and r_k
            lv.c.fill(0.0);
            for r in 0..mk {
                lv.c[(r, off + r)] = 1.0;
                lv.rhs[r] = fstar[r] - h[r] - st.a[off + r];
            }
            for up in done.iter() {
                let mi = up.jp.nrows();
                for r in 0..mk {
                    for s in 0..mi {
                        let t: f64 = (0..mi).map(|q| up.h[(off + r, q)] * up.dynamics.lambda[(q, s)]).sum();
                        for p in 0..up.off + mi {
                            lv.c[(r, p)] -= t * up.c[(s, p)];
                        }
                        lv.rhs[r] -= up.h[(off + r, s)] * up.force[s];
                    }
                }
            }
            // H_k = G C_kᵀ, Λ*_k⁻¹ = C_k H_k (symmetrized), Λ*_k
            lv.h.fill(0.0);
            for r in 0..mk {
                for p in 0..rows {
                    let c = lv.c[(r, p)];
                    if c != 0.0 {
                        lv.h.column_mut(r).axpy(c, &st.g.column(p), 1.0);
                    }
                }
            }
            let li = &mut lv.dynamics.lambda_inv;
            li.gemm(1.0, &lv.c, &lv.h, 0.0);
            for r in 0..mk {
                for c in 0..r {
                    let s = 0.5 * (li[(r, c)] + li[(c, r)]);
                    li[(r, c)] = s;
                    li[(c, r)] = s;
                }
            }
            lv.status = crate::task::invert_lambda(reg, &mut lv.dynamics)?;
            lv.force.gemv(1.0, &lv.dynamics.lambda, &lv.rhs, 0.0);
            st.phi.gemv_tr(1.0, &lv.c, &lv.force, 1.0);
            // W_k = C_kᵀ Λ*_k (the posture's projection needs it), then J_{k|p}, J̄*_k
            lv.w.gemm_tr(1.0, &lv.c, &lv.dynamics.lambda, 0.0);
            lv.write_projections(st);
        }
        for c in 0..rows {
            axpy(self.tau.as_mut_slice(), st.phi[c], &st.jt.as_slice()[c * n..(c + 1) * n]);
        }
        Ok(())
    }

    /// `v ← N*ᵀ v = v − Jᵀ Σ_k C_kᵀ Λ*_k C_k (Xᵀ v)`, N* after the last task (the stack's
    /// J and X of the last [`Self::hierarchy`]).
    fn project_nullspace_transpose(levels: &mut [Level], st: &mut Stack, v: &mut DVector<f64>) {
        if levels.is_empty() {
            return;
        }
        let n = v.len();
        for c in 0..st.u.len() {
            st.u[c] = dot(&st.x.as_slice()[c * n..(c + 1) * n], v.as_slice());
        }
        st.phi.fill(0.0);
        for lv in levels.iter_mut() {
            // C_k u, then W_k (C_k u) = C_kᵀ Λ*_k C_k u
            lv.cu.gemv(1.0, &lv.c, &st.u, 0.0);
            st.phi.gemv(1.0, &lv.w, &lv.cu, 1.0);
        }
        for c in 0..st.phi.len() {
            axpy(v.as_mut_slice(), -st.phi[c], &st.jt.as_slice()[c * n..(c + 1) * n]);
        }
    }

    /// N* = I − Σ_k J̄*_k J_{k|p} after the last task of the last tick (nv × nv; allocates:
    /// for analysis, the tick does not form it).
    pub fn task_nullspace(&self) -> DMatrix<f64> {
        let n = self.estimate.model.nv;
        let mut ns = DMatrix::identity(n, n);
        for lv in &self.levels {
            ns -= &lv.dynamics.jbar * &lv.jp;
        }
        ns
    }

    /// The supports' quantities of the last tick with the explicit N_s and Ā⁻¹
    /// ([`crate::task::support::explicit_projections`]; allocates: for analysis).
    pub fn support_analysis(&self) -> Result<SupportDynamics> {
        let mut sd = self.support.clone();
        crate::task::support::explicit_projections(&self.estimate.factor()?, &self.js, &mut sd);
        Ok(sd)
    }
}

impl Controller for WholeBodyController {
    fn torque(&mut self, t: f64, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
        check_tau_out(&self.estimate.model, out)?;
        // FK with velocity, Â and its factor, b̂ + ĝ in one pass over the bodies
        self.estimate.update_tick(q, v)?;
        self.bg.copy_from(&self.estimate.data.dynamics.tau);
        if self.tasks.iter().any(|k| matches!(k, WholeBodyTask::Com(_))) {
            let (m, d) = (&self.estimate.model, &mut self.estimate.data);
            kinematics::center_of_mass(m, d)?;
        }
        self.supports(v)?;
        for task in self.tasks.iter_mut() {
            task.update(&self.estimate.model, &self.estimate.data, t, v)?;
        }
        {
            let factor = self.estimate.factor()?;
            support_quantities(&factor, &self.js, self.hs.as_slice(), &mut self.support)?;
            // q̈_free(0) = Ā⁻¹(−b − g) − J̄_s J̇_s q̇ = u − J̄_s (J_s u + J̇_s q̇), u = −A⁻¹(b + g)
            self.qdd_free.copy_from(&self.bg);
            self.qdd_free.neg_mut();
            factor.solve(self.qdd_free.as_mut_slice());
        }
        self.ps.copy_from(&self.hs);
        self.ps.gemv(1.0, &self.js, &self.qdd_free, 1.0);
        self.qdd_free.gemv(-1.0, &self.support.support.jbar, &self.ps, 1.0);
        self.tau.fill(0.0);
        self.hierarchy()?;
        if let Some(p) = self.posture.as_mut() {
            p.acceleration(&self.estimate.model, t, q, v, &mut self.posture_ws, &mut self.qdd0)?;
            self.gamma0.copy_from(&self.bg);
            self.gamma0.gemv(1.0, &self.estimate.data.dynamics.mass_matrix, &self.qdd0, 1.0);
            Self::project_nullspace_transpose(&mut self.levels, &mut self.stack, &mut self.gamma0);
            self.tau += &self.gamma0;
        } else if self.tasks.is_empty() {
            let (m, d) = (&self.estimate.model, &mut self.estimate.data);
            crate::dynamics::gravity(m, d, q)?;
            self.tau.copy_from(self.estimate.g());
        }
        // contact wrenches and actuator torques
        reaction_forces(&self.support, self.tau.as_slice(), self.bg.as_slice(), &mut self.f0)?;
        for i in 0..self.support.ms {
            for c in 0..6 {
                self.jsb[(i, c)] = self.js[(i, c)];
            }
        }
        let weight = self.estimate.model.total_mass * self.estimate.model.gravity.norm();
        self.distribution.solve(&self.contacts, &self.poses, weight, &self.jsb, &self.f0, &self.tau.as_slice()[..6], &mut self.w)?;
        // Γ = τ + J_sᵀ (w − f0) on the joints, zero on the base
        for i in 0..self.support.ms {
            self.f0[i] = self.w[i] - self.f0[i];
        }
        self.gamma.copy_from(&self.tau);
        self.gamma.gemv_tr(1.0, &self.js, &self.f0, 1.0);
        for i in 0..6 {
            self.gamma[i] = 0.0;
        }
        for i in 0..self.support.ms {
            self.contact_wrenches[i] = -self.w[i];
        }
        out.copy_from_slice(self.gamma.as_slice());
        Ok(())
    }

    fn task_dim(&self) -> usize {
        self.tasks.iter().map(|t| t.dim()).sum()
    }

    fn task_state(&self, x: &mut [f64], x_d: &mut [f64]) {
        let mut o = 0;
        for t in &self.tasks {
            let n = t.dim();
            t.task_state(&mut x[o..o + n], &mut x_d[o..o + n]);
            o += n;
        }
    }
}


/// A task's support-consistent quantities, for analysis outside a controller.
#[derive(Clone, Debug)]
pub struct ContactDynamics {
    /// Λ* (m × m), μ*, p* (m).
    pub lambda: DMatrix<f64>,
    pub mu: DVector<f64>,
    pub p: DVector<f64>,
    /// J* = J \overline{U N_s} (m × (nv − 6)).
    pub jstar: DMatrix<f64>,
    /// N_s (nv × nv).
    pub ns: DMatrix<f64>,
    /// The wrenches the ground applies at the supports (m_s, as
    /// [`WholeBodyController::contact_wrenches`]) for Γ = J*ᵀ (μ* + p*), the torque that holds
    /// the task at zero acceleration.
    pub forces: DVector<f64>,
}

/// Λ*, μ*, p*, J*, N_s of the task (`j` m × nv, `jdot_v` = J̇q̇) of the robot held by
/// `contacts` at (q, v), and the predicted ground wrenches. Runs FK with velocity, the CRBA
/// and its factor, the RNEA on `data`. Allocates.
pub fn contact_dynamics(model: &Model, data: &mut crate::Data, q: &[f64], v: &[f64], contacts: &[Contact], j: &DMatrix<f64>, jdot_v: &[f64]) -> Result<ContactDynamics> {
    use crate::dynamics;
    use crate::task::support::{contact_consistent_task, reaction_forces, support_consistent_jacobian, support_dynamics, SupportDynamics};
    let n = model.nv;
    if !model.floating_base {
        return Err(Error::invalid("contact dynamics", "the robot needs a floating base"));
    }
    if j.ncols() != n || j.nrows() == 0 {
        return Err(Error::shape("task Jacobian", format!("(m, {n})"), format!("({}, {})", j.nrows(), j.ncols())));
    }
    crate::error::check_vector("J̇q̇", jdot_v, j.nrows())?;
    kinematics::forward_kinematics_with_velocity(model, data, q, v)?;
    dynamics::crba(model, data, q)?;
    dynamics::factor_mass_matrix(model, data)?;
    dynamics::gravity(model, data, q)?;
    let g = data.dynamics.g.clone();
    dynamics::rnea(model, data, q, v, &vec![0.0; n], None)?;
    let b = &data.dynamics.tau - &g;
    let ms: usize = contacts.iter().map(|c| c.dim()).sum();
    let (mut js, mut hs, mut j6) = (DMatrix::zeros(ms, n), DVector::zeros(ms), DMatrix::zeros(6, n));
    let mut poses = vec![Transform::identity(); contacts.len()];
    super::contact::support_jacobian(model, data, contacts, &mut j6, &mut js, &mut hs, &mut poses)?;
    let mut sd = SupportDynamics::new(ms, n);
    let factor = crate::dynamics::mass_matrix_factor(model, data)?;
    support_dynamics(&factor, &js, hs.as_slice(), b.as_slice(), g.as_slice(), &mut sd)?;
    let mut td = TaskDynamics::new(j.nrows(), n);
    contact_consistent_task(&factor, &sd, j, jdot_v, b.as_slice(), g.as_slice(), Regularization::None, &mut td)?;
    let jstar = support_consistent_jacobian(&sd, j)?;
    let f = &td.mu + &td.p;
    let gamma = jstar.transpose() * &f;
    let mut tau = DVector::zeros(n);
    tau.rows_mut(6, n - 6).copy_from(&gamma);
    let mut fs = DVector::zeros(ms);
    reaction_forces(&sd, tau.as_slice(), (&b + &g).as_slice(), &mut fs)?;
    Ok(ContactDynamics { lambda: td.lambda, mu: td.mu, p: td.p, jstar, ns: sd.support.nullspace, forces: -fs })
}
