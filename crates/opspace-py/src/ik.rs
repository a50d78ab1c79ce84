//! `Robot.inverse_kinematics` and its `IkResult`. No algorithm lives here: single
//! targets go to `opspace::ik::solve_into`, batches to `opspace::ik::IkBatch`.
#![allow(non_snake_case)]

use crate::convert::*;
use crate::defaults;
use crate::robot::PyRobot;
use nalgebra::{Matrix3, Matrix4};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use opspace::ik::{middle_configuration, solve_into, BudgetClock, IkBatch, IkMethod, IkOptions, IkReport, IkTarget, IkWorkspace};
use opspace::linalg::inverse::Damping;
use opspace::spatial::Vec3;
use pyo3::prelude::*;
use pyo3::types::PyList;

/// Single solves with a time budget up to this (s, on its clock) run in the calling
/// thread; longer or unbounded ones (`time_budget=None`) go through `interruptible`, so
/// that Ctrl-C stops them between restarts.
const INLINE_BUDGET: f64 = 0.02;

/// The result of `Robot.inverse_kinematics`. For a batch every field is an array
/// (reason a list) with one entry per target.
#[pyclass(name = "IkResult", module = "opspace._core", get_all, frozen)]
pub struct PyIkResult {
    /// The solution (nq,) — or (N, nq) — within the joint limits (the closest configuration found when not converged).
    q: Py<PyAny>,
    /// Whether the tolerances were met (checked by the solver's FK at q).
    success: Py<PyAny>,
    /// 'converged', 'not_converged' (the budget ran out) or 'out_of_reach' (established: the target lies beyond the arm's reach).
    reason: Py<PyAny>,
    /// ‖e_p‖ (m) and ‖e_r‖ (rad) over the selected rows at q.
    position_residual: Py<PyAny>,
    rotation_residual: Py<PyAny>,
    /// Iterations over all runs.
    iterations: Py<PyAny>,
    /// Random restarts used.
    restarts: Py<PyAny>,
    /// Wall-clock time of the solve (s).
    time: Py<PyAny>,
    /// CPU time of the solving thread (s): what the default `budget_clock='cpu'` counts.
    cpu_time: Py<PyAny>,
    /// The bound on the distance from the base that the frame reaches (m).
    reach: Py<PyAny>,
    /// Damping μ of the last step.
    damping: Py<PyAny>,
    /// Whether the nullspace objective (if any) converged.
    secondary_converged: Py<PyAny>,
}

#[pymethods]
impl PyIkResult {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let f = |o: &Py<PyAny>| o.bind(py).repr().map(|s| s.to_string());
        let single = self.reason.bind(py).extract::<String>().is_ok();
        if single {
            return Ok(format!(
                "IkResult(success={}, reason={}, position_residual={:.3e}, rotation_residual={:.3e}, iterations={}, restarts={}, time={:.3e}, cpu_time={:.3e})",
                f(&self.success)?,
                f(&self.reason)?,
                self.position_residual.bind(py).extract::<f64>()?,
                self.rotation_residual.bind(py).extract::<f64>()?,
                f(&self.iterations)?,
                f(&self.restarts)?,
                self.time.bind(py).extract::<f64>()?,
                self.cpu_time.bind(py).extract::<f64>()?
            ));
        }
        // a batch: counts and medians
        let reasons: Vec<String> = self.reason.bind(py).extract()?;
        let n = reasons.len();
        let count = |r: &str| reasons.iter().filter(|x| x.as_str() == r).count();
        let med = |o: &Py<PyAny>| -> PyResult<f64> {
            let mut v: Vec<f64> = o.bind(py).extract()?;
            v.sort_by(|a, b| a.total_cmp(b));
            Ok(if v.is_empty() { f64::NAN } else { v[v.len() / 2] })
        };
        Ok(format!(
            "IkResult(batch of {n}: converged {}, not_converged {}, out_of_reach {}; median iterations {}, median time {:.3e})",
            count("converged"),
            count("not_converged"),
            count("out_of_reach"),
            med(&self.iterations)?,
            med(&self.time)?
        ))
    }
}

/// Targets of `inverse_kinematics`: (batch size or None, targets).
fn targets_arg(obj: &Bound<'_, PyAny>) -> PyResult<(Option<usize>, Vec<IkTarget>)> {
    let a = as_f64_array("target", obj)?;
    let shape = a.shape().to_vec();
    let s = unsafe { a.as_slice()? };
    opspace::error::check_finite("target", s).py()?;
    let pose = |k: usize| -> PyResult<IkTarget> {
        let m = Matrix4::from_row_slice(&s[16 * k..16 * (k + 1)]);
        IkTarget::from_homogeneous(&m).map_err(|e| to_pyerr(&e, None))
    };
    let position = |k: usize| -> PyResult<IkTarget> { Ok(IkTarget::Position(Vec3::new(s[3 * k], s[3 * k + 1], s[3 * k + 2]))) };
    let orientation = |k: usize| -> PyResult<IkTarget> {
        let r = Matrix3::from_row_slice(&s[9 * k..9 * (k + 1)]);
        opspace::task::rotation::check_rotation(&r).py()?;
        Ok(IkTarget::Orientation(r))
    };
    let many = |n: usize, f: &dyn Fn(usize) -> PyResult<IkTarget>| -> PyResult<(Option<usize>, Vec<IkTarget>)> { Ok((Some(n), (0..n).map(f).collect::<PyResult<Vec<_>>>()?)) };
    match shape.as_slice() {
        [4, 4] => Ok((None, vec![pose(0)?])),
        [3] => Ok((None, vec![position(0)?])),
        [3, 3] => Ok((None, vec![orientation(0)?])),
        [n, 4, 4] => many(*n, &pose),
        [n, 3] => many(*n, &position),
        [n, 3, 3] => many(*n, &orientation),
        _ => Err(error_of_class(
            "ShapeError",
            format!("target: expected a pose (4, 4), a position (3,), an orientation (3, 3), or batches (N, 4, 4), (N, 3), (N, 3, 3); got {shape:?}"),
        )),
    }
}

/// `rows`: None, 'pose' / 'position' / 'orientation', or a list of row names ('vx', 'vy',
/// 'vz', 'wx', 'wy', 'wz') or indices 0..6 of e = [e_p; e_r].
fn ik_rows_arg(rows: Option<&Bound<'_, PyAny>>) -> PyResult<Option<[bool; 6]>> {
    let Some(rows) = rows else { return Ok(None) };
    const NAMES: [&str; 6] = ["vx", "vy", "vz", "wx", "wy", "wz"];
    let bad = |m: String| error_of_class("InvalidArgumentError", format!("rows: {m}"));
    let mut mask = [false; 6];
    if let Ok(s) = rows.extract::<String>() {
        let r = match s.as_str() {
            "pose" | "spatial" => 0..6,
            "position" => 0..3,
            "orientation" => 3..6,
            _ => return Err(bad(format!("'{s}' is not one of 'pose', 'position', 'orientation' (or a list of {NAMES:?} or indices 0..6)"))),
        };
        r.for_each(|i| mask[i] = true);
        return Ok(Some(mask));
    }
    let items: Vec<Bound<'_, PyAny>> = rows.extract().map_err(|_| bad("expected a string or a list of row names or indices".into()))?;
    for it in items {
        let i = if let Ok(i) = it.extract::<i64>() {
            if !(0..6).contains(&i) {
                return Err(bad(format!("index {i} is not in 0..6")));
            }
            i as usize
        } else {
            let n: String = it.extract().map_err(|_| bad("expected row names or indices".into()))?;
            NAMES.iter().position(|x| *x == n).ok_or_else(|| bad(format!("unknown row '{n}' (one of {NAMES:?})")))?
        };
        mask[i] = true;
    }
    Ok(Some(mask))
}

/// `weights`: None, (w_position, w_rotation) or 6 per-row weights.
fn ik_weights_arg(w: Option<&Bound<'_, PyAny>>) -> PyResult<[f64; 6]> {
    let Some(w) = w else { return Ok(defaults::ik().weights) };
    let v = dyn_vec_arg("weights", w)?;
    match v.as_slice() {
        [p, r] => Ok([*p, *p, *p, *r, *r, *r]),
        [a, b, c, d, e, f] => Ok([*a, *b, *c, *d, *e, *f]),
        _ => Err(error_of_class("ShapeError", format!("weights: expected (position, rotation) or 6 per-row weights, got {} values", v.len()))),
    }
}

#[pymethods]
impl PyRobot {
    /// Inverse kinematics (see docs/inverse_kinematics.md and the Rust docs of
    /// `opspace::ik`): Levenberg–Marquardt with Sugihara's error-dependent damping, the
    /// joint limits inside the step, random restarts within `time_budget` (s; None: no
    /// limit, then `restarts` bounds the work and the result is deterministic), counted
    /// on `budget_clock`: 'cpu' (default: the solving thread's CPU time, so that another
    /// process's load does not shorten the solver's work) or 'wall' (a latency bound).
    /// `target`: a 4×4 pose, a position (3,), an orientation (3, 3), or batches
    /// (N, 4, 4) / (N, 3) / (N, 3, 3), solved in parallel. `q0` (nq,) or (N, nq); default
    /// the middle of the joint ranges. `rows`: the rows of e = [e_p; e_r] (world axes) to
    /// meet ('vx'..'wz' or 0..6); `weights`: (position, rotation) or 6 per-row weights.
    /// `method`: 'lm' (default; `k` replaces its 1e-12 floor), 'damped' (SR inverse,
    /// adaptive damping `k_max`, `epsilon` unless `k` is given), 'pseudo' (rank tolerance
    /// `tol`) or 'weighted' (W, joint n×n or task m×m, damped if `k` or `k_max` is given).
    /// Secondary objectives in the nullspace: `q_rest` with `posture_gain`,
    /// `joint_limit_gain`. Returns an `IkResult`. The options' defaults are the core's
    /// `IkOptions::default()` (see `opspace._core.defaults()`).
    #[pyo3(signature = (
        target, frame, *, q0=None, rows=None, weights=None, time_budget=defaults::ik().time_budget,
        budget_clock=defaults::ik().budget_clock.name(), restarts=UInt::new(defaults::ik().restarts as u64),
        seed=UInt::new(defaults::ik().seed), tol_position=defaults::ik().tol_position, tol_rotation=defaults::ik().tol_rotation,
        max_iterations=UInt::new(defaults::ik().max_iterations as u64), max_step=defaults::ik().max_step, gain=defaults::ik().gain,
        error_damping=defaults::ik().error_damping, linear_damping=defaults::ik().linear_damping,
        method="lm", k=None, k_max=None, epsilon=None, W=None, tol=None, q_rest=None,
        posture_gain=defaults::ik().posture_gain, joint_limit_gain=defaults::ik().joint_limit_gain,
        respect_limits=defaults::ik().respect_limits
    ))]
    #[allow(clippy::too_many_arguments)]
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        q0: Option<&Bound<'py, PyAny>>,
        rows: Option<&Bound<'py, PyAny>>,
        weights: Option<&Bound<'py, PyAny>>,
        time_budget: Option<f64>,
        budget_clock: &str,
        restarts: UInt<Restarts>,
        seed: UInt<Seed>,
        tol_position: f64,
        tol_rotation: f64,
        max_iterations: UInt<MaxIterations>,
        max_step: f64,
        gain: f64,
        error_damping: f64,
        linear_damping: f64,
        method: &str,
        k: Option<f64>,
        k_max: Option<f64>,
        epsilon: Option<f64>,
        W: Option<&Bound<'py, PyAny>>,
        tol: Option<f64>,
        q_rest: Option<&Bound<'py, PyAny>>,
        posture_gain: f64,
        joint_limit_gain: f64,
        respect_limits: bool,
    ) -> PyResult<PyIkResult> {
        let r = self.snap();
        let fid = r.frame(frame)?;
        let nq = r.model.nq;
        let (batch, targets) = targets_arg(target)?;
        let n = targets.len();
        // the damping of 'damped' and 'weighted'
        let damping = || -> PyResult<Damping> {
            match (k, k_max, epsilon) {
                (None, None, None) => Ok(Damping::Adaptive { k_max: defaults::IK_SR_K_MAX, epsilon: defaults::IK_SR_EPSILON }),
                _ => crate::linalg::damping_arg(k, k_max, epsilon),
            }
        };
        let method = match method {
            "lm" => match (k, k_max, epsilon) {
                (None, None, None) => defaults::ik().method,
                _ => IkMethod::Damped(crate::linalg::damping_arg(k, k_max, epsilon)?),
            },
            "damped" => IkMethod::Damped(damping()?),
            "pseudo" => IkMethod::Pseudo { tol },
            "weighted" => {
                let w = W.ok_or_else(|| error_of_class("InvalidArgumentError", "method 'weighted' needs W".into()))?;
                let w = matrix_arg("W", w, None, None)?;
                let d = if k.is_none() && k_max.is_none() { Damping::Fixed(0.0) } else { damping()? };
                IkMethod::Weighted { w, damping: d }
            }
            other => {
                return Err(error_of_class("InvalidArgumentError", format!("method: '{other}' is not one of 'lm', 'damped', 'pseudo', 'weighted'")))
            }
        };
        let q_rest = q_rest.map(|r| dyn_vec_arg("q_rest", r)).transpose()?;
        let opts = IkOptions {
            method,
            max_iterations: max_iterations.get(),
            tol_position,
            tol_rotation,
            max_step,
            error_damping,
            linear_damping,
            rows: ik_rows_arg(rows)?,
            weights: ik_weights_arg(weights)?,
            gain,
            q_rest,
            posture_gain,
            joint_limit_gain,
            respect_limits,
            restarts: restarts.get(),
            time_budget,
            budget_clock: match budget_clock {
                "cpu" => BudgetClock::ThreadCpu,
                "wall" => BudgetClock::Wall,
                other => return Err(error_of_class("InvalidArgumentError", format!("budget_clock: '{other}' is not one of 'cpu', 'wall'"))),
            },
            seed: seed.0,
            ..IkOptions::default()
        };
        // starts: (nq,) for all, or (N, nq)
        let starts: Vec<f64> = match q0 {
            None => middle_configuration(&r.model),
            Some(obj) => {
                let a = as_f64_array("q0", obj)?;
                let s = unsafe { a.as_slice()? };
                match a.shape() {
                    [w] if *w == nq => s.to_vec(),
                    [m, w] if *w == nq && batch == Some(*m) => s.to_vec(),
                    sh => {
                        return Err(error_of_class(
                            "ShapeError",
                            format!("q0: expected shape ({nq},){}, got {sh:?}", batch.map_or(String::new(), |b| format!(" or ({b}, {nq})"))),
                        ))
                    }
                }
            }
        };
        let mut qs = vec![0.0; n * nq];
        let mut rs = vec![IkReport::empty(); n];
        let model = &r.model;
        // the solve runs without the GIL; Ctrl-C stops it between restarts (`interruptible`)
        let mut opts = opts;
        if batch.is_none() && opts.time_budget.is_some_and(|t| t <= INLINE_BUDGET) {
            // a short budget bounds the solve: it runs in the calling thread (the GIL
            // released), without `interruptible`'s hand-off to a pool thread, which cost
            // 11 µs per call beside a 6 µs solve (position target, Panda), the caller
            // spinning meanwhile, and 3–6 ms at the 99th percentile on the loaded machine
            // (the woken worker waits for a core); a Ctrl-C during the solve is raised
            // right after it
            let mut ws = IkWorkspace::new(model);
            let target = &targets[0];
            rs[0] = r.with_data(|d| py.detach(|| guarded(|| solve_into(model, d, &mut ws, fid, target, &starts, &opts, &mut qs)))).py()?;
            py.check_signals()?;
        } else if batch.is_none() {
            let mut ws = IkWorkspace::new(model);
            rs[0] = r.with_data(|d| {
                interruptible(py, |cancel| {
                    opts.cancel = cancel.clone();
                    solve_into(model, d, &mut ws, fid, &targets[0], &starts, &opts, &mut qs)
                })
            })?;
        } else {
            let mut b = IkBatch::for_threads(model);
            let res = interruptible(py, |cancel| {
                opts.cancel = cancel.clone();
                Ok(b.solve_into(model, fid, &targets, &starts, &opts, &mut qs, &mut rs))
            })?;
            if let Err((k, e)) = res {
                return Err(to_pyerr(&e, Some(format!("batch item {k}"))));
            }
        }
        let any = |v: Bound<'py, PyAny>| v.unbind();
        if batch.is_none() {
            let r = rs[0];
            return Ok(PyIkResult {
                q: any(vec_out(py, &qs)),
                success: any(r.success.into_pyobject(py)?.to_owned().into_any()),
                reason: any(r.reason.name().into_pyobject(py)?.into_any()),
                position_residual: any(r.position_residual.into_pyobject(py)?.into_any()),
                rotation_residual: any(r.rotation_residual.into_pyobject(py)?.into_any()),
                iterations: any(r.iterations.into_pyobject(py)?.into_any()),
                restarts: any(r.restarts.into_pyobject(py)?.into_any()),
                time: any(r.time.into_pyobject(py)?.into_any()),
                cpu_time: any(r.cpu_time.into_pyobject(py)?.into_any()),
                reach: any(r.reach.into_pyobject(py)?.into_any()),
                damping: any(r.damping.into_pyobject(py)?.into_any()),
                secondary_converged: any(r.secondary_converged.into_pyobject(py)?.to_owned().into_any()),
            });
        }
        let col = |f: &dyn Fn(&IkReport) -> f64| -> Bound<'py, PyAny> { vec_out(py, &rs.iter().map(f).collect::<Vec<_>>()) };
        let bools = |f: &dyn Fn(&IkReport) -> bool| -> Bound<'py, PyAny> { PyArray1::from_vec(py, rs.iter().map(f).collect::<Vec<bool>>()).into_any() };
        let ints = |f: &dyn Fn(&IkReport) -> usize| -> Bound<'py, PyAny> { PyArray1::from_vec(py, rs.iter().map(|r| f(r) as i64).collect::<Vec<i64>>()).into_any() };
        let names: Vec<&str> = rs.iter().map(|r| r.reason.name()).collect();
        Ok(PyIkResult {
            q: any(PyArray1::from_vec(py, qs).reshape([n, nq])?.into_any()),
            success: any(bools(&|r| r.success)),
            reason: any(PyList::new(py, names)?.into_any()),
            position_residual: any(col(&|r| r.position_residual)),
            rotation_residual: any(col(&|r| r.rotation_residual)),
            iterations: any(ints(&|r| r.iterations)),
            restarts: any(ints(&|r| r.restarts)),
            time: any(col(&|r| r.time)),
            cpu_time: any(col(&|r| r.cpu_time)),
            reach: any(col(&|r| r.reach)),
            damping: any(col(&|r| r.damping)),
            secondary_converged: any(bools(&|r| r.secondary_converged)),
        })
    }
}
