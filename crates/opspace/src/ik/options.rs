//! What the solver is asked ([`IkTarget`], [`IkOptions`], [`IkMethod`]) and what it
//! answers ([`IkStatus`], [`IkReport`], [`IkResult`]); the checks of the options.

use super::clock::BudgetClock;
use crate::error::{check_vector, Error, Result};
use crate::linalg::{check_spd_into, Damping, InverseWorkspace};
use crate::model::Model;
use crate::spatial::{Mat3, Transform, Vec3};
use crate::task::rotation::check_rotation;
use nalgebra::{DMatrix, Matrix4};

/// What the frame should reach. The task error is e = [p_target − p; log(R_target Rᵀ)]
/// (world axes, the rows of the basic Jacobian J0 = ⁰J); a target defines some of its six
/// rows, [`IkOptions::rows`] may select fewer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IkTarget {
    /// A world pose of the frame (position of its origin and orientation): rows 0..6.
    Pose(Transform),
    /// A world position of the frame's origin; the orientation is free: rows 0..3.
    Position(Vec3),
    /// A world orientation of the frame; the position is free: rows 3..6.
    Orientation(Mat3),
}

impl IkTarget {
    /// A pose target from a 4×4 homogeneous matrix (last row (0, 0, 0, 1), a rotation block).
    pub fn from_homogeneous(m: &Matrix4<f64>) -> Result<Self> {
        crate::error::check_finite("target", m.as_slice())?;
        let last = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)]];
        if last != [0.0, 0.0, 0.0, 1.0] {
            return Err(Error::invalid("target", format!("the last row of a homogeneous matrix must be (0, 0, 0, 1), got {last:?}")));
        }
        let rot: Mat3 = m.fixed_view::<3, 3>(0, 0).into_owned();
        check_rotation(&rot)?;
        Ok(IkTarget::Pose(Transform::new(rot, m.fixed_view::<3, 1>(0, 3).into_owned())))
    }

    /// The rows of e = [e_p; e_r] this target defines.
    pub fn defined_rows(&self) -> [bool; 6] {
        match self {
            IkTarget::Pose(_) => [true; 6],
            IkTarget::Position(_) => [true, true, true, false, false, false],
            IkTarget::Orientation(_) => [false, false, false, true, true, true],
        }
    }

    /// Number of rows the target defines: 6 for a pose, 3 for a position or an orientation.
    pub fn dim(&self) -> usize {
        self.defined_rows().iter().filter(|r| **r).count()
    }

    /// The target position, if it has one.
    pub fn position(&self) -> Option<Vec3> {
        match self {
            IkTarget::Pose(t) => Some(t.trans),
            IkTarget::Position(p) => Some(*p),
            IkTarget::Orientation(_) => None,
        }
    }

    pub(crate) fn validate(&self) -> Result<()> {
        match self {
            IkTarget::Pose(t) => {
                crate::error::check_finite("target position", t.trans.as_slice())?;
                check_rotation(&t.rot)
            }
            IkTarget::Position(p) => crate::error::check_finite("target position", p.as_slice()),
            IkTarget::Orientation(r) => check_rotation(r),
        }
    }
}

/// The generalized inverse used for the step.
#[derive(Clone, Debug, PartialEq)]
pub enum IkMethod {
    /// The Moore–Penrose pseudo-inverse (SVD) with a rank tolerance (default max(m,n)·ε·σ_max).
    Pseudo { tol: Option<f64> },
    /// The notes' weighted generalized inverse, optionally damped: with a joint-space
    /// weight W (n×n) W⁻¹Jᵀ(JW⁻¹Jᵀ + kI)⁻¹, with a task-space weight (m×m, m ≠ n)
    /// (JᵀW⁻¹J + kI)⁻¹JᵀW⁻¹ ([`crate::linalg::weighted_sr_inverse_into`]). With
    /// `Damping::Fixed(0.0)` it is the undamped inverse of the notes, which ends a run
    /// where JW⁻¹Jᵀ is singular.
    Weighted { w: DMatrix<f64>, damping: Damping },
    /// Damped least squares J* = Jᵀ(JJᵀ + kI)⁻¹ with k = the given damping + the
    /// Levenberg–Marquardt terms of [`IkOptions::error_damping`] and
    /// [`IkOptions::linear_damping`]. The default, `Damped(Fixed(1e-12))`, is the
    /// Levenberg–Marquardt method (the 1e-12 only keeps the Cholesky factor defined).
    Damped(Damping),
}

impl Default for IkMethod {
    fn default() -> Self {
        IkMethod::Damped(Damping::Fixed(1e-12))
    }
}

/// Options of the solver. `IkOptions::default()` solves ≥ 99.5 % of reachable 6-D
/// targets of common 6- and 7-dof arms within its 5 ms budget (docs/inverse_kinematics.md).
#[derive(Clone, Debug, PartialEq)]
pub struct IkOptions {
    pub method: IkMethod,
    /// Largest number of iterations of one run (each restart gets its own).
    pub max_iterations: usize,
    /// Convergence: ‖e_p‖ ≤ tol_position (m) and ‖e_r‖ ≤ tol_rotation (rad), over the
    /// selected rows.
    pub tol_position: f64,
    pub tol_rotation: f64,
    /// Largest |δq_i| per iteration (rad or m).
    pub max_step: f64,
    /// λ of Sugihara's (2011) error-dependent damping λ·E, E = ½ eᵀW_E e: large while
    /// the error is large (gradient-like, bounded steps), vanishing at the solution.
    pub error_damping: f64,
    /// β of the damping term β·√(2E) = β‖e‖_W (Fan & Yuan 2005: μ = ‖e‖^δ, δ = 1): it
    /// takes the place of Sugihara's constant bias w̄_N, bounds the step near a singular
    /// configuration like w̄_N does, but vanishes at the solution, so that convergence
    /// stays quadratic there (with a constant w̄_N it is linear, ratio w̄_N/(σ² + w̄_N)).
    pub linear_damping: f64,
    /// Rows of e = [e_p (world x, y, z); e_r (world x, y, z)] the solver drives to zero;
    /// `None`: all rows the target defines. Selected rows must be defined by the target.
    pub rows: Option<[bool; 6]>,
    /// W_E = diag(weights): the task weight (position rows in 1/m², rotation rows in
    /// 1/rad²). Only ratios matter to the step; a rotation weight of L² makes a rotation
    /// of 1 rad count as much as a displacement of L m.
    pub weights: [f64; 6],
    /// α: the fraction of the task error corrected per step, in (0, 1].
    pub gain: f64,
    /// Secondary objective: stay near `q_rest` (nq entries) with gain `posture_gain`.
    pub q_rest: Option<Vec<f64>>,
    pub posture_gain: f64,
    /// Secondary objective: joint-limit avoidance gain (0 = off).
    pub joint_limit_gain: f64,
    /// Keep q within the model's position limits.
    pub respect_limits: bool,
    /// A run ends (and the next restart begins) when the weighted error E has not
    /// decreased by a factor (1 − stall_decrease) over the last `stall_iterations`.
    pub stall_iterations: usize,
    pub stall_decrease: f64,
    /// Armijo's constant c of the line search: a step is accepted when E decreases by at
    /// least c times the decrease the Gauss–Newton model predicts (0: any decrease), in [0, 1).
    pub sufficient_decrease: f64,
    /// Largest number of random restarts (seeded by `seed`, uniform within the limits)
    /// after the first run.
    pub restarts: usize,
    /// Budget in seconds for all runs together, on the clock `budget_clock`; `None`: no
    /// time limit (then `restarts` bounds the work, and the result is deterministic).
    pub time_budget: Option<f64>,
    /// The clock of `time_budget`: the calling thread's CPU time (default; the budget is
    /// the solver's own work, independent of the machine's load) or the wall clock (a
    /// bound on latency). See [`super::clock`].
    pub budget_clock: BudgetClock,
    pub seed: u64,
    /// With a secondary objective: after the task converged, keep iterating (within
    /// `max_iterations`) until the step is below this (max |δq_i|); meanwhile the task
    /// error may grow to `secondary_slack` (m, rad) before the task term pulls it back.
    /// The configuration returned always meets the task tolerance.
    pub secondary_tol: f64,
    pub secondary_slack: f64,
    /// Checked between runs: once set, the solve returns the best configuration so far.
    pub cancel: crate::cancel::Cancel,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            method: IkMethod::default(),
            max_iterations: 100,
            tol_position: 1e-9,
            tol_rotation: 1e-9,
            max_step: 1.0,
            error_damping: 0.1,
            linear_damping: 1e-4,
            rows: None,
            weights: [1.0; 6],
            gain: 1.0,
            q_rest: None,
            posture_gain: 0.1,
            joint_limit_gain: 0.0,
            respect_limits: true,
            stall_iterations: 3,
            stall_decrease: 0.05,
            sufficient_decrease: 0.1,
            restarts: 100_000,
            time_budget: Some(5e-3),
            budget_clock: BudgetClock::ThreadCpu,
            seed: 0,
            secondary_tol: 1e-6,
            secondary_slack: 1e-3,
            cancel: crate::cancel::Cancel::default(),
        }
    }
}

impl IkOptions {
    /// The defaults with a fixed number of restarts and no time limit: deterministic.
    pub fn deterministic(restarts: usize) -> Self {
        IkOptions { restarts, time_budget: None, ..IkOptions::default() }
    }
}

/// How the solver ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IkStatus {
    /// The selected rows of the error are within the tolerances.
    Converged,
    /// The budget (time or restarts) ran out; the closest configuration found is returned.
    NotConverged,
    /// Established: the target position lies farther from the arm's base than the arm
    /// reaches (a bound from the link lengths and the prismatic strokes). The closest
    /// configuration of one run is returned.
    OutOfReach,
}

impl IkStatus {
    pub fn name(&self) -> &'static str {
        match self {
            IkStatus::Converged => "converged",
            IkStatus::NotConverged => "not_converged",
            IkStatus::OutOfReach => "out_of_reach",
        }
    }
}

/// The outcome of [`super::solve_into`] (q is written to the caller's buffer).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkReport {
    pub success: bool,
    pub reason: IkStatus,
    /// Iterations over all runs (restarts included).
    pub iterations: usize,
    /// Restarts used.
    pub restarts: usize,
    /// ‖e_p‖ (m) and ‖e_r‖ (rad) over the selected rows at the q returned.
    pub position_residual: f64,
    pub rotation_residual: f64,
    /// The damping k of the last step of the run returned (SR inverse), 0 otherwise.
    pub damping: f64,
    /// Whether the nullspace objective (if any) reached `secondary_tol`.
    pub secondary_converged: bool,
    /// Wall-clock time of the solve (s).
    pub time: f64,
    /// CPU time of the calling thread during the solve (s; the wall time where the
    /// platform has no thread CPU clock).
    pub cpu_time: f64,
    /// The bound on the distance from the base that the frame can reach (m; ∞ with a
    /// floating base or an unbounded prismatic joint).
    pub reach: f64,
}

/// The outcome of [`super::inverse_kinematics`].
#[derive(Clone, Debug, PartialEq)]
pub struct IkResult {
    pub q: Vec<f64>,
    pub report: IkReport,
}

impl std::ops::Deref for IkResult {
    type Target = IkReport;
    fn deref(&self) -> &IkReport {
        &self.report
    }
}

impl IkReport {
    /// A report of no solve (a placeholder for preallocated result buffers).
    pub fn empty() -> Self {
        IkReport {
            success: false,
            reason: IkStatus::NotConverged,
            iterations: 0,
            restarts: 0,
            position_residual: f64::NAN,
            rotation_residual: f64::NAN,
            damping: 0.0,
            secondary_converged: false,
            time: 0.0,
            cpu_time: 0.0,
            reach: f64::NAN,
        }
    }
}

impl std::fmt::Display for IkReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "IK {}: {} (residual {:.3e} m, {:.3e} rad; {} iterations, {} restarts, {:.3} ms, {:.3} ms CPU)",
            if self.success { "succeeded" } else { "failed" },
            self.reason.name(),
            self.position_residual,
            self.rotation_residual,
            self.iterations,
            self.restarts,
            self.time * 1e3,
            self.cpu_time * 1e3
        )
    }
}

fn positive(what: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(Error::invalid(what, format!("must be finite and positive, got {v}")));
    }
    Ok(())
}

fn non_negative(what: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v >= 0.0) {
        return Err(Error::invalid(what, format!("must be finite and non-negative, got {v}")));
    }
    Ok(())
}

/// The selected rows of the target: returns the row mask (validated against the target).
pub(crate) fn selected_rows(opts: &IkOptions, target: &IkTarget) -> Result<[bool; 6]> {
    let defined = target.defined_rows();
    let Some(rows) = opts.rows else { return Ok(defined) };
    const NAMES: [&str; 6] = ["vx", "vy", "vz", "wx", "wy", "wz"];
    for r in 0..6 {
        if rows[r] && !defined[r] {
            return Err(Error::invalid("rows", format!("row {} selected, but the target does not define it", NAMES[r])));
        }
    }
    if !rows.iter().any(|r| *r) {
        return Err(Error::invalid("rows", "no row selected"));
    }
    Ok(rows)
}

/// Checks every option (m: the number of selected rows, for a task weight W).
pub(crate) fn validate_options(model: &Model, opts: &IkOptions, m: usize, inv: &mut InverseWorkspace) -> Result<()> {
    positive("tol_position", opts.tol_position)?;
    positive("tol_rotation", opts.tol_rotation)?;
    positive("max_step", opts.max_step)?;
    non_negative("error_damping", opts.error_damping)?;
    non_negative("linear_damping", opts.linear_damping)?;
    for w in opts.weights {
        positive("weights", w)?;
    }
    positive("gain", opts.gain)?;
    if opts.gain > 1.0 {
        return Err(Error::invalid("gain", format!("must be in (0, 1], got {}", opts.gain)));
    }
    non_negative("posture_gain", opts.posture_gain)?;
    non_negative("joint_limit_gain", opts.joint_limit_gain)?;
    positive("secondary_tol", opts.secondary_tol)?;
    positive("secondary_slack", opts.secondary_slack)?;
    non_negative("stall_decrease", opts.stall_decrease)?;
    non_negative("sufficient_decrease", opts.sufficient_decrease)?;
    if opts.sufficient_decrease >= 1.0 {
        return Err(Error::invalid("sufficient_decrease", format!("must be in [0, 1), got {}", opts.sufficient_decrease)));
    }
    if opts.max_iterations == 0 {
        return Err(Error::invalid("max_iterations", "must be at least 1"));
    }
    if let Some(t) = opts.time_budget {
        positive("time_budget", t)?;
    }
    if let Some(qr) = &opts.q_rest {
        check_vector("q_rest", qr, model.nq)?;
    }
    match &opts.method {
        IkMethod::Pseudo { tol: Some(t) } => non_negative("tol", *t)?,
        IkMethod::Pseudo { tol: None } => {}
        IkMethod::Damped(d) => d.validate()?,
        IkMethod::Weighted { w, damping } => {
            let n = model.nv;
            let s = w.nrows();
            if !(s == n || s == m) || w.ncols() != s {
                return Err(Error::shape("W", format!("({n}, {n}) joint weight or ({m}, {m}) task weight"), format!("({}, {})", w.nrows(), w.ncols())));
            }
            damping.validate()?;
            check_spd_into(w.as_view(), inv)?;
        }
    }
    Ok(())
}
