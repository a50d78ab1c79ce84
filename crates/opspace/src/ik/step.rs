//! One Levenberg–Marquardt step with the joint limits inside it, and the line search
//! along it.
//!
//! With the selected, weighted rows ẽ = W_E^{1/2} e and J̃ = W_E^{1/2} J0 (the joints
//! whose step was clamped at a limit removed), the step is
//! δq = J̃ᵀ(J̃J̃ᵀ + μI)⁻¹ ẽ = (J̃ᵀJ̃ + μI)⁻¹J̃ᵀẽ, the minimiser of ½‖ẽ − J̃δq‖² + ½μ‖δq‖²,
//! with μ = k + λE + β√(2E), E = ½ẽᵀẽ. λE is Sugihara's error-dependent damping
//! (IEEE T-RO 27(5), 2011: W_N = E + w̄_N); his constant w̄_N is replaced by β‖ẽ‖
//! (Fan & Yuan, Computing 74, 2005), which vanishes at the solution: the step becomes
//! the Gauss–Newton step there and convergence is quadratic at a regular solution.
//!
//! Joint limits: a joint whose step would cross a limit is clamped to reach the limit
//! exactly, its column removed, and the rest of the step re-computed for the remaining
//! task error ẽ − J̃_c δq_c (re-projection), until no free joint crosses a limit.

use super::options::{IkMethod, IkOptions, IkTarget};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::kinematics::{forward_kinematics_support, frame_pose};
use crate::linalg::{pinv_into, sr_inverse_offset_into, weighted_sr_inverse_offset_into, InverseWorkspace, WeightSide};
use crate::model::Model;
use crate::task::rotation::rotation_vector_error;
use nalgebra::DMatrix;

/// Preallocated buffers of the solver for one model.
#[derive(Clone, Debug)]
pub struct IkWorkspace {
    pub(crate) nq: usize,
    pub(crate) nv: usize,
    /// The full 6 × nv basic Jacobian.
    pub(crate) j6: DMatrix<f64>,
    /// Selected, weighted rows (first m rows used) and the same with clamped columns zeroed.
    pub(crate) j: DMatrix<f64>,
    pub(crate) ja: DMatrix<f64>,
    pub(crate) jinv: DMatrix<f64>,
    pub(crate) jp: DMatrix<f64>,
    pub(crate) inv: InverseWorkspace,
    pub(crate) q: Vec<f64>,
    pub(crate) q_trial: Vec<f64>,
    pub(crate) q_best: Vec<f64>,
    pub(crate) q_conv: Vec<f64>,
    pub(crate) dq: Vec<f64>,
    pub(crate) dq0: Vec<f64>,
    pub(crate) frozen: Vec<bool>,
    /// The selected, weighted error ẽ (first m entries) and a scratch vector.
    pub(crate) e: [f64; 6],
    pub(crate) r: [f64; 6],
    pub(crate) tmp: [f64; 6],
}

impl IkWorkspace {
    pub fn new(model: &Model) -> Self {
        let (nq, nv) = (model.nq, model.nv);
        IkWorkspace {
            nq,
            nv,
            j6: DMatrix::zeros(6, nv),
            j: DMatrix::zeros(6, nv),
            ja: DMatrix::zeros(6, nv),
            jinv: DMatrix::zeros(nv, 6),
            jp: DMatrix::zeros(nv, 6),
            inv: InverseWorkspace::new(6, nv),
            q: vec![0.0; nq],
            q_trial: vec![0.0; nq],
            q_best: vec![0.0; nq],
            q_conv: vec![0.0; nq],
            dq: vec![0.0; nv],
            dq0: vec![0.0; nv],
            frozen: vec![false; nv],
            e: [0.0; 6],
            r: [0.0; 6],
            tmp: [0.0; 6],
        }
    }
}

/// The task of one solve: the frame, the target, which rows of e = [e_p; e_r] and their
/// weights. `rows[..m]` are the indices (0..6) of the selected rows.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Task<'a> {
    pub frame: usize,
    pub target: &'a IkTarget,
    pub rows: [usize; 6],
    pub m: usize,
    pub sqrt_w: [f64; 6],
}

/// The residual of a configuration: ‖e_p‖, ‖e_r‖ over the selected rows (unweighted) and
/// the merit E = ½ẽᵀẽ.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Residual {
    pub ep: f64,
    pub er: f64,
    pub f: f64,
}

impl<'a> Task<'a> {
    pub fn new(frame: usize, target: &'a IkTarget, mask: [bool; 6], weights: [f64; 6]) -> Self {
        let mut rows = [0usize; 6];
        let mut sqrt_w = [0.0; 6];
        let mut m = 0;
        for r in 0..6 {
            if mask[r] {
                rows[m] = r;
                sqrt_w[m] = weights[r].sqrt();
                m += 1;
            }
        }
        Task { frame, target, rows, m, sqrt_w }
    }

    /// FK of the frame's support at q, then ẽ into `e`; returns the residual.
    pub fn evaluate(&self, model: &Model, data: &mut Data, q: &[f64], e: &mut [f64; 6]) -> Result<Residual> {
        forward_kinematics_support(model, data, q, self.frame)?;
        let x = frame_pose(model, data, self.frame)?;
        let mut full = [0.0; 6];
        match self.target {
            IkTarget::Pose(t) => {
                full[..3].copy_from_slice((t.trans - x.trans).as_slice());
                full[3..].copy_from_slice(rotation_vector_error(&t.rot, &x.rot).as_slice());
            }
            IkTarget::Position(p) => full[..3].copy_from_slice((p - x.trans).as_slice()),
            IkTarget::Orientation(r) => full[3..].copy_from_slice(rotation_vector_error(r, &x.rot).as_slice()),
        }
        let (mut ep, mut er, mut f) = (0.0, 0.0, 0.0);
        for k in 0..self.m {
            let v = full[self.rows[k]];
            if self.rows[k] < 3 {
                ep += v * v;
            } else {
                er += v * v;
            }
            e[k] = self.sqrt_w[k] * v;
            f += 0.5 * e[k] * e[k];
        }
        Ok(Residual { ep: ep.sqrt(), er: er.sqrt(), f })
    }

    /// The selected, weighted rows of the basic Jacobian (needs the FK of `evaluate`).
    pub fn jacobian(&self, model: &Model, data: &Data, ws: &mut IkWorkspace) -> Result<()> {
        crate::kinematics::frame_jacobian(model, data, self.frame, &crate::spatial::Vec3::zeros(), crate::kinematics::Expressed::World, &mut ws.j6)?;
        for k in 0..self.m {
            let (r, s) = (self.rows[k], self.sqrt_w[k]);
            for c in 0..ws.nv {
                ws.j[(k, c)] = s * ws.j6[(r, c)];
            }
        }
        Ok(())
    }
}

/// Clamps the 1-dof coordinates of q into the model's limits.
pub(crate) fn clamp_limits(model: &Model, q: &mut [f64]) {
    for j in &model.joints {
        if j.nq == 1 {
            let i = j.idx_q;
            q[i] = q[i].clamp(model.lower[i], model.upper[i]);
        }
    }
}

/// δq0: the secondary objective (posture and joint-limit avoidance), zero on frozen joints.
fn secondary(model: &Model, opts: &IkOptions, q: &[f64], frozen: &[bool], dq0: &mut [f64]) -> bool {
    dq0.fill(0.0);
    let mut any = false;
    for j in &model.joints {
        if j.nq != 1 || j.nv != 1 || frozen[j.idx_v] {
            continue;
        }
        let (iq, iv) = (j.idx_q, j.idx_v);
        if let Some(qr) = &opts.q_rest {
            if opts.posture_gain > 0.0 {
                dq0[iv] -= opts.posture_gain * (q[iq] - qr[iq]);
                any = true;
            }
        }
        if opts.joint_limit_gain > 0.0 {
            let (lo, hi) = (model.lower[iq], model.upper[iq]);
            if lo.is_finite() && hi.is_finite() && hi > lo {
                // −∂H/∂q of Zghal et al.'s H = (hi − lo)² / (4 (hi − q)(q − lo)), kept finite
                // at the limits, scaled by (hi − lo)²/8 so that near mid-range it is −k (q − q_mid)
                let a = (hi - q[iq]).max(1e-9 * (hi - lo));
                let b = (q[iq] - lo).max(1e-9 * (hi - lo));
                let g = (hi - lo).powi(2) * (2.0 * q[iq] - hi - lo) / (4.0 * a * a * b * b);
                dq0[iv] -= opts.joint_limit_gain * g * (hi - lo).powi(2) / 8.0;
                any = true;
            }
        }
    }
    any
}

/// ws.jinv (nv × m) for the masked Jacobian ws.ja; `extra` is added to the damping of the
/// damped methods. Returns the damping applied.
fn compute_inverse(opts: &IkOptions, m: usize, extra: f64, ws: &mut IkWorkspace) -> Result<f64> {
    let nv = ws.nv;
    let ja = ws.ja.rows(0, m);
    let out = ws.jinv.view_mut((0, 0), (nv, m));
    match &opts.method {
        IkMethod::Pseudo { tol } => {
            pinv_into(ja, *tol, &mut ws.inv, out)?;
            Ok(0.0)
        }
        IkMethod::Damped(d) => sr_inverse_offset_into(ja, *d, extra, &mut ws.inv, out),
        IkMethod::Weighted { w, damping } => {
            let side = if w.nrows() == nv { WeightSide::Joint } else { WeightSide::Task };
            weighted_sr_inverse_offset_into(ja, w.as_view(), side, *damping, extra, &mut ws.inv, out)
        }
    }
}

/// For the 1-dof joint owning velocity index `iv`: (lower, upper) of q and its index.
fn limits_of(model: &Model, iv: usize) -> Option<(f64, f64, usize)> {
    model.joints.iter().find(|j| j.nv == 1 && j.nq == 1 && j.idx_v == iv).map(|j| (model.lower[j.idx_q], model.upper[j.idx_q], j.idx_q))
}

/// The outcome of [`compute_step`].
pub(crate) enum Step {
    /// A step in ws.dq; the damping applied and max |δq_i|.
    Ready { damping: f64, size: f64 },
    /// An undamped inverse met a singular Jacobian.
    Singular,
}

/// The step ws.dq at ws.q (needs ws.j, ws.e of the task at ws.q):
/// δq = δq_c + J̃#(αẽ − J̃δq_c) + (I − J̃⁺J̃)δq0 with δq_c the clamped joints' steps (see
/// the module docs); without
/// `use_secondary`, δq0 = 0. The step is scaled so that max |δq_i| ≤ max_step before the
/// limits are checked, so the line search starts at a step that stays within them.
pub(crate) fn compute_step(model: &Model, opts: &IkOptions, ws: &mut IkWorkspace, m: usize, use_secondary: bool) -> Result<Step> {
    let nv = ws.nv;
    ws.frozen.fill(false);
    ws.dq0.fill(0.0);
    let f: f64 = 0.5 * ws.e[..m].iter().map(|x| x * x).sum::<f64>();
    let mu = opts.error_damping * f + opts.linear_damping * (2.0 * f).sqrt();
    let mut damping = 0.0;
    let mut size = 0.0;
    // the clamped joints' steps live in ws.dq (entries of frozen joints), the free ones are recomputed
    ws.dq.fill(0.0);
    for _pass in 0..=nv {
        ws.ja.copy_from(&ws.j);
        for c in 0..nv {
            if ws.frozen[c] {
                ws.ja.column_mut(c).fill(0.0);
            }
        }
        // remaining task: α ẽ − J̃ δq_c
        for r in 0..m {
            ws.r[r] = opts.gain * ws.e[r] - (0..nv).filter(|c| ws.frozen[*c]).map(|c| ws.j[(r, c)] * ws.dq[c]).sum::<f64>();
        }
        damping = match compute_inverse(opts, m, mu, ws) {
            Ok(k) => k,
            Err(Error::Singular(_)) => return Ok(Step::Singular),
            Err(e) => return Err(e),
        };
        let sec = use_secondary && secondary(model, opts, &ws.q, &ws.frozen, &mut ws.dq0);
        if sec {
            nullspace_motion(opts, ws, m);
        }
        for c in 0..nv {
            if !ws.frozen[c] {
                ws.dq[c] = (0..m).map(|k| ws.jinv[(c, k)] * ws.r[k]).sum::<f64>() + if sec { ws.dq0[c] } else { 0.0 };
            }
        }
        size = ws.dq.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        if !opts.respect_limits {
            break;
        }
        let scale = if size > opts.max_step { opts.max_step / size } else { 1.0 };
        let mut changed = false;
        for c in 0..nv {
            if ws.frozen[c] {
                continue;
            }
            if let Some((lo, hi, iq)) = limits_of(model, c) {
                let (qc, next) = (ws.q[iq], ws.q[iq] + scale * ws.dq[c]);
                if next > hi || next < lo {
                    // clamp: reach the limit exactly (in the scaled step), then re-project
                    ws.dq[c] = ((if next > hi { hi } else { lo }) - qc) / scale;
                    ws.frozen[c] = true;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    Ok(Step::Ready { damping, size })
}

/// ws.dq0 ← (I − J̃⁺J̃) δq0 (clipped to max_step per joint first). The nullspace term uses
/// the exact orthogonal projector of the pseudo-inverse whatever inverse serves the task:
/// with a damped J#, the notes' I − J#J is not a projector and would leak δq0 into the
/// task at first order.
fn nullspace_motion(opts: &IkOptions, ws: &mut IkWorkspace, m: usize) {
    let nv = ws.nv;
    for v in ws.dq0.iter_mut() {
        *v = v.clamp(-opts.max_step, opts.max_step);
    }
    let pinv_ok = pinv_into(ws.ja.rows(0, m), None, &mut ws.inv, ws.jp.view_mut((0, 0), (nv, m))).is_ok();
    if !pinv_ok {
        ws.dq0.fill(0.0);
        return;
    }
    for r in 0..m {
        ws.tmp[r] = (0..nv).map(|c| ws.ja[(r, c)] * ws.dq0[c]).sum();
    }
    for c in 0..nv {
        ws.dq0[c] -= (0..m).map(|k| ws.jp[(c, k)] * ws.tmp[k]).sum::<f64>();
    }
}

/// Backtracking along ws.dq from ws.q (the step scaled to max |δq_i| ≤ max_step, then
/// halved up to 10 times). A trial α is accepted when E decreases by at least
/// `sufficient_decrease` times the decrease the linear model predicts (Armijo's rule on
/// the Gauss–Newton model: E − E(α) ≥ c (α ẽᵀJ̃δq − ½α²‖J̃δq‖²)), or (`slack`) when both
/// residuals stay within the secondary slack. Plain decrease (c = 0) accepts steps that
/// overshoot a curved valley by nearly 2×, and the run then zig-zags (linear convergence
/// towards the stretched, singular closest pose of a target beyond the reach). On success
/// ws.q_trial holds the new configuration, `data` its FK and ws.e its error. On failure
/// `data` and ws.e are left at the last trial.
#[allow(clippy::too_many_arguments)]
pub(crate) fn line_search(model: &Model, data: &mut Data, ws: &mut IkWorkspace, task: &Task, opts: &IkOptions, f: f64, slack: bool, size: f64) -> Result<Option<Residual>> {
    let nv = ws.nv;
    // the model's slope g = ẽᵀJ̃δq and curvature h = ‖J̃δq‖² along the step (ws.e is at ws.q)
    let (mut g, mut h) = (0.0, 0.0);
    for r in 0..task.m {
        let jd: f64 = (0..nv).map(|c| ws.j[(r, c)] * ws.dq[c]).sum();
        g += ws.e[r] * jd;
        h += jd * jd;
    }
    let mut alpha = if size > opts.max_step { opts.max_step / size } else { 1.0 };
    for _ in 0..10 {
        for c in 0..nv {
            ws.dq0[c] = alpha * ws.dq[c];
        }
        model.integrate(&ws.q, &ws.dq0, 1.0, &mut ws.q_trial)?;
        model.normalize(&mut ws.q_trial);
        if opts.respect_limits {
            clamp_limits(model, &mut ws.q_trial);
        }
        let res = task.evaluate(model, data, &ws.q_trial, &mut ws.e)?;
        let predicted = (alpha * g - 0.5 * alpha * alpha * h).max(0.0);
        if (res.f < f && f - res.f >= opts.sufficient_decrease * predicted) || (slack && res.ep <= opts.secondary_slack && res.er <= opts.secondary_slack) {
            return Ok(Some(res));
        }
        alpha *= 0.5;
    }
    Ok(None)
}
