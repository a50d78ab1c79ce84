//! The driver: runs of the step from a seed, random restarts within a time budget (or
//! a restart count), the best configuration kept, and the out-of-reach rule.

use super::options::{selected_rows, validate_options, IkOptions, IkReport, IkResult, IkStatus, IkTarget};
use super::step::{clamp_limits, compute_step, line_search, IkWorkspace, Residual, Step, Task};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::kinematics::forward_kinematics;
use crate::model::{JointKind, Model};
use crate::rng::Rng;
use super::clock::Stopwatch;

/// How one run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
struct RunResult {
    converged: bool,
    iterations: usize,
    res: Residual,
    damping: f64,
    secondary_converged: bool,
}

/// The seed used when none is given: the middle of each bounded 1-dof joint's range, 0
/// (clamped into the limits) for an unbounded one, the identity pose for a floating or ball
/// joint ([`crate::model::Joint::middle`]; writes q, nq entries).
pub fn middle_configuration_into(model: &Model, q: &mut [f64]) {
    model.middle_configuration_into(q);
}

/// Allocating form of [`middle_configuration_into`].
pub fn middle_configuration(model: &Model) -> Vec<f64> {
    let mut q = vec![0.0; model.nq];
    middle_configuration_into(model, &mut q);
    q
}


/// The reach of `frame`: a fixed world point c (the origin of the first moving joint
/// that supports the frame) and a bound R with ‖p_frame(q) − c‖ ≤ R for every q within
/// the limits. The origin of a joint frame lies on its axis, so a revolute or continuous
/// joint keeps the distance from its origin to every point of its subtree; a prismatic
/// joint adds at most max |q| (the largest |limit|). R = ∞ with a floating base or an
/// unbounded prismatic joint. Returns (c, R); for a frame fixed to the world, R = 0.
pub fn reach(model: &Model, frame: usize) -> Result<(crate::spatial::Vec3, f64)> {
    model.check_frame(frame)?;
    let f = &model.frames[frame];
    let Some(mut b) = f.body else { return Ok((f.placement.trans, 0.0)) };
    // distance from the origin of body b to the frame
    let mut r = f.placement.trans.norm();
    loop {
        let j = &model.joints[b];
        let stroke = match j.kind {
            JointKind::Floating => return Ok((crate::spatial::Vec3::zeros(), f64::INFINITY)),
            JointKind::Prismatic { .. } => model.lower[j.idx_q].abs().max(model.upper[j.idx_q].abs()),
            _ => 0.0,
        };
        r += stroke;
        match model.parent[b] {
            Some(p) => {
                r += j.placement.trans.norm();
                b = p;
            }
            None => {
                // c: the joint's origin in the world (for a prismatic root joint its
                // origin at q = 0, the stroke being counted above)
                return Ok((j.placement.trans, r));
            }
        }
    }
}

/// Whether the target is established to be out of reach: the distance of the selected
/// position rows of the target from those of c exceeds R (the projection of the reach
/// ball) by more than the position tolerance.
fn beyond_reach(target: &IkTarget, mask: &[bool; 6], c: &crate::spatial::Vec3, r: f64, tol: f64) -> bool {
    let Some(p) = target.position() else { return false };
    let d2: f64 = (0..3).filter(|k| mask[*k]).map(|k| (p[k] - c[k]).powi(2)).sum();
    d2.sqrt() > r + tol
}

/// One run from ws.q: steps until converged (then the nullspace phase, if any), the
/// line search fails, E stagnates (when `stall`) or `max_iterations`. Leaves its final
/// configuration in ws.q. Without `stall` (the one run at a target beyond the reach: no
/// restart follows) the run goes on while E decreases, towards the closest pose.
fn run(model: &Model, data: &mut Data, ws: &mut IkWorkspace, task: &Task, opts: &IkOptions, stall: bool) -> Result<RunResult> {
    let m = task.m;
    let has_secondary = (opts.q_rest.is_some() && opts.posture_gain > 0.0) || opts.joint_limit_gain > 0.0;
    let within = |r: &Residual| r.ep <= opts.tol_position && r.er <= opts.tol_rotation;
    let mut res = task.evaluate(model, data, &ws.q, &mut ws.e)?;
    let mut damping = 0.0;
    // once the task converged with a secondary objective: the nullspace phase, and the
    // last configuration that met the tolerance
    let mut secondary_phase = false;
    let mut conv = res;
    // E at the last `stall_iterations` iterations (a ring), for the stagnation test
    let mut history = [0.0f64; 64];
    let window = opts.stall_iterations.clamp(1, 63);
    let out = |it: usize, converged: bool, res: Residual, damping: f64, sec: bool| RunResult { converged, iterations: it, res, damping, secondary_converged: sec };
    // steps computed so far (a run that ends early reports these, not max_iterations)
    let mut steps = 0;
    for it in 0..opts.max_iterations {
        let task_done = within(&res);
        if task_done {
            if !has_secondary {
                return Ok(out(it, true, res, damping, true));
            }
            secondary_phase = true;
            ws.q_conv.copy_from_slice(&ws.q);
            conv = res;
        }
        task.jacobian(model, data, ws)?;
        steps = it + 1;
        let size = match compute_step(model, opts, ws, m, has_secondary)? {
            Step::Ready { damping: k, size } => {
                damping = k;
                size
            }
            Step::Singular => break,
        };
        if task_done && size <= opts.secondary_tol {
            return Ok(out(it, true, res, damping, true));
        }
        let mut found = line_search(model, data, ws, task, opts, res.f, secondary_phase, size)?;
        if found.is_none() && has_secondary {
            // the secondary objective may be what blocks the descent: retry with the task
            // alone (the failed trials left ws.e and data at a trial: back to ws.q first)
            task.evaluate(model, data, &ws.q, &mut ws.e)?;
            if let Step::Ready { damping: k, size } = compute_step(model, opts, ws, m, false)? {
                damping = k;
                found = line_search(model, data, ws, task, opts, res.f, false, size)?;
            }
        }
        let Some(new) = found else { break };
        ws.q.copy_from_slice(&ws.q_trial);
        res = new;
        history[it % 64] = res.f;
        if stall && !secondary_phase && it >= window && res.f > (1.0 - opts.stall_decrease) * history[(it - window) % 64] {
            break;
        }
    }
    if secondary_phase {
        if !within(&res) {
            ws.q.copy_from_slice(&ws.q_conv);
            return Ok(out(steps, true, conv, damping, false));
        }
        return Ok(out(steps, true, res, damping, false));
    }
    // the last evaluation may have been a rejected trial: re-evaluate at ws.q
    let res = task.evaluate(model, data, &ws.q, &mut ws.e)?;
    Ok(out(steps, within(&res), res, damping, false))
}

/// Solves the IK of `frame` for `target`, writing the solution to `q_out` (nq). Starts
/// from `q0` (the allocating [`inverse_kinematics`] defaults it to the middle of the joint
/// ranges, [`middle_configuration_into`]); after a run that does not converge, restarts from random configurations
/// within the limits until one converges, `opts.restarts` restarts were made or
/// `opts.time_budget` is spent. Returns the best configuration found (least E).
///
/// Reads the model; writes `data` (FK of the returned q) and `ws`. Allocates nothing. q0
/// outside the limits is clamped into them first (when `respect_limits`).
///
/// Errors (before any iteration): a bad frame, q0 or q_out of the wrong length or
/// non-finite, a non-finite target or a target rotation that is not a rotation, rows the
/// target does not define, invalid options (non-positive tolerances, step, weights or
/// budget, gain outside (0, 1], negative damping or gains, a W of the wrong shape or not
/// symmetric positive definite, a bad q_rest).
#[allow(clippy::too_many_arguments)]
pub fn solve_into(model: &Model, data: &mut Data, ws: &mut IkWorkspace, frame: usize, target: &IkTarget, q0: &[f64], opts: &IkOptions, q_out: &mut [f64]) -> Result<IkReport> {
    let clock = Stopwatch::start(opts.budget_clock);
    model.check_frame(frame)?;
    model.check_q(q0)?;
    if q_out.len() != model.nq {
        return Err(Error::shape("q_out", format!("({},)", model.nq), format!("({},)", q_out.len())));
    }
    if ws.nq != model.nq || ws.nv != model.nv {
        return Err(Error::shape("IK workspace", format!("nq {}, nv {}", model.nq, model.nv), format!("nq {}, nv {}", ws.nq, ws.nv)));
    }
    target.validate()?;
    let mask = selected_rows(opts, target)?;
    let task = Task::new(frame, target, mask, opts.weights);
    validate_options(model, opts, task.m, &mut ws.inv)?;
    let (c, r) = reach(model, frame)?;
    let out_of_reach = beyond_reach(target, &mask, &c, r, opts.tol_position);

    let mut rng = Rng::new(opts.seed);
    ws.q.copy_from_slice(q0);
    let (mut total, mut restarts) = (0usize, 0usize);
    let mut best: Option<RunResult> = None;
    loop {
        if opts.respect_limits {
            clamp_limits(model, &mut ws.q);
        }
        let run = run(model, data, ws, &task, opts, !out_of_reach)?;
        total += run.iterations;
        if best.is_none_or(|b| run.converged || run.res.f < b.res.f) {
            ws.q_best.copy_from_slice(&ws.q);
            best = Some(run);
        }
        // (the clock is read only when a restart would follow)
        if run.converged || out_of_reach || restarts >= opts.restarts || opts.cancel.is_set() || opts.time_budget.is_some_and(|t| clock.spent(t)) {
            break;
        }
        model.random_configuration_into(&mut rng, &mut ws.q);
        restarts += 1;
    }
    let b = best.expect("at least one run");
    q_out.copy_from_slice(&ws.q_best);
    forward_kinematics(model, data, q_out)?;
    let reason = if b.converged {
        IkStatus::Converged
    } else if out_of_reach {
        IkStatus::OutOfReach
    } else {
        IkStatus::NotConverged
    };
    Ok(IkReport {
        success: b.converged,
        reason,
        iterations: total,
        restarts,
        position_residual: b.res.ep,
        rotation_residual: b.res.er,
        damping: b.damping,
        secondary_converged: b.secondary_converged,
        time: clock.wall(),
        cpu_time: clock.cpu(),
        reach: r,
    })
}

/// Allocating form of [`solve_into`]; `q0 = None` starts from the middle of the joint
/// ranges.
pub fn inverse_kinematics(model: &Model, data: &mut Data, frame: usize, target: &IkTarget, q0: Option<&[f64]>, opts: &IkOptions) -> Result<IkResult> {
    let mut ws = IkWorkspace::new(model);
    let mut q = vec![0.0; model.nq];
    let seed = match q0 {
        Some(q0) => q0.to_vec(),
        None => middle_configuration(model),
    };
    let report = solve_into(model, data, &mut ws, frame, target, &seed, opts, &mut q)?;
    Ok(IkResult { q, report })
}
