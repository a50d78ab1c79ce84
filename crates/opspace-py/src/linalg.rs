//! `opspace.linalg`: generalized inverses, SVD and singularity analysis of a
//! matrix, and the `Robot` methods that analyse a frame's basic Jacobian
//! (`singular_values`, `manipulability`, `singularity_analysis`). No algorithm lives here.
//!
//! Matrix names follow the notes (A, J, W), hence `non_snake_case`.
#![allow(non_snake_case)]

use crate::convert::*;
use crate::batch::InView;
use crate::robot::PyRobot;
use nalgebra::{DMatrix, DVector};
use opspace::kinematics::{self, Expressed};
use opspace::linalg::inverse::{self as inv, Damping, WeightSide};
use opspace::linalg::singularity::{self as sing, RowKind, SingularityReport};
use opspace::spatial::Vec3;
use opspace::{Data, Model};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

pub(crate) fn damping_arg(k: Option<f64>, k_max: Option<f64>, epsilon: Option<f64>) -> PyResult<Damping> {
    let d = match (k, k_max, epsilon) {
        (Some(k), None, None) => Damping::Fixed(k),
        (None, Some(k_max), Some(epsilon)) => Damping::Adaptive { k_max, epsilon },
        _ => {
            return Err(error_of_class(
                "InvalidArgumentError",
                "damping: give either k (fixed damping) or both k_max and epsilon (adaptive damping)".into(),
            ))
        }
    };
    d.validate().py()?;
    Ok(d)
}

fn rows_arg(rows: &Bound<'_, PyAny>, m: usize) -> PyResult<Vec<RowKind>> {
    if let Ok(s) = rows.extract::<String>() {
        return Ok(match s.as_str() {
            "spatial" | "pose" => RowKind::SPATIAL.to_vec(),
            "position" => RowKind::POSITION.to_vec(),
            "orientation" => RowKind::ORIENTATION.to_vec(),
            "other" => vec![RowKind::Other; m],
            _ => {
                return Err(error_of_class(
                    "InvalidArgumentError",
                    format!("rows: '{s}' is not one of 'spatial', 'position', 'orientation', 'other' (or a list of 'vx', 'vy', 'vz', 'wx', 'wy', 'wz', 'other')"),
                ))
            }
        });
    }
    let names: Vec<String> = rows
        .extract()
        .map_err(|_| error_of_class("InvalidArgumentError", "rows: expected a string or a list of strings".into()))?;
    names
        .iter()
        .map(|n| match n.as_str() {
            "vx" => Ok(RowKind::Linear(0)),
            "vy" => Ok(RowKind::Linear(1)),
            "vz" => Ok(RowKind::Linear(2)),
            "wx" => Ok(RowKind::Angular(0)),
            "wy" => Ok(RowKind::Angular(1)),
            "wz" => Ok(RowKind::Angular(2)),
            "other" => Ok(RowKind::Other),
            _ => Err(error_of_class("InvalidArgumentError", format!("rows: unknown row kind '{n}'"))),
        })
        .collect()
}

fn report_dict<'py>(py: Python<'py>, r: &SingularityReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("rank", r.rank)?;
    // full_rank: whether J has the rank of its shape (a question a Python user asks of the
    // dict); max_rank: that rank, min(m, n)
    d.set_item("full_rank", r.rank == r.full_rank)?;
    d.set_item("max_rank", r.full_rank)?;
    d.set_item("singular", r.is_singular())?;
    d.set_item("singular_values", vec_out(py, r.svd.sigma.as_slice()))?;
    d.set_item("tolerance", r.tolerance)?;
    d.set_item("manipulability", r.manipulability)?;
    d.set_item("condition_number", r.condition_number)?;
    d.set_item("U", mat_out(py, &r.svd.u)?)?;
    d.set_item("V", mat_out(py, &r.svd.v)?)?;
    d.set_item("null_motions", mat_out(py, &r.null_motions)?)?;
    let lost = PyList::empty(py);
    for l in &r.lost {
        let e = PyDict::new(py);
        e.set_item("sigma", l.sigma)?;
        e.set_item("direction", vec_out(py, l.direction.as_slice()))?;
        e.set_item("translation", vec_out(py, l.translation.as_slice()))?;
        e.set_item("rotation", vec_out(py, l.rotation.as_slice()))?;
        e.set_item("other_weight", l.other_weight)?;
        e.set_item("structural", l.structural)?;
        e.set_item("description", l.description.clone())?;
        lost.append(e)?;
    }
    d.set_item("lost", lost)?;
    d.set_item("text", r.to_string())?;
    Ok(d)
}

/// Moore–Penrose pseudo-inverse A⁺ by SVD; singular values ≤ tol (default
/// max(m, n)·ε·σ_max) count as zero.
#[pyfunction]
#[pyo3(signature = (A, tol=None))]
fn pinv<'py>(py: Python<'py>, A: &Bound<'py, PyAny>, tol: Option<f64>) -> PyResult<Bound<'py, PyAny>> {
    let a = matrix_arg("A", A, None, None)?;
    mat_out(py, &inv::pinv_tol(&a, tol).py()?.0)
}

/// The numerical rank (singular values above tol, default max(m, n)·ε·σ_max).
#[pyfunction]
#[pyo3(signature = (A, tol=None))]
fn rank(A: &Bound<'_, PyAny>, tol: Option<f64>) -> PyResult<usize> {
    let a = matrix_arg("A", A, None, None)?;
    sing::rank(&a, tol).py()
}

/// Left inverse (AᵀA)⁻¹Aᵀ (m ≥ n, rank n): A⁺A = I. SingularityError if rank < n.
#[pyfunction]
fn left_inverse<'py>(py: Python<'py>, A: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    mat_out(py, &inv::left_inverse(&matrix_arg("A", A, None, None)?).py()?)
}

/// Right inverse Aᵀ(AAᵀ)⁻¹ (m ≤ n, rank m): AA⁺ = I. SingularityError if rank < m.
#[pyfunction]
fn right_inverse<'py>(py: Python<'py>, A: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    mat_out(py, &inv::right_inverse(&matrix_arg("A", A, None, None)?).py()?)
}

/// The notes' weighted generalized inverse: for m < n (W n×n) W⁻¹Aᵀ(AW⁻¹Aᵀ)⁻¹,
/// for m > n (W m×m) (AᵀW⁻¹A)⁻¹AᵀW⁻¹, for a square A the inverse. W must be symmetric
/// positive definite (InvalidArgumentError otherwise).
#[pyfunction]
fn weighted_inverse<'py>(py: Python<'py>, A: &Bound<'py, PyAny>, W: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let (a, w) = (matrix_arg("A", A, None, None)?, matrix_arg("W", W, None, None)?);
    mat_out(py, &inv::weighted_inverse(&a, &w).py()?)
}

/// Left weighted inverse (AᵀW⁻¹A)⁻¹AᵀW⁻¹ (m ≥ n, W m×m): A#A = I.
#[pyfunction]
fn weighted_left_inverse<'py>(py: Python<'py>, A: &Bound<'py, PyAny>, W: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let (a, w) = (matrix_arg("A", A, None, None)?, matrix_arg("W", W, None, None)?);
    mat_out(py, &inv::weighted_left_inverse(&a, &w).py()?)
}

/// Right weighted inverse W⁻¹Aᵀ(AW⁻¹Aᵀ)⁻¹ (m ≤ n, W n×n): AA# = I.
#[pyfunction]
fn weighted_right_inverse<'py>(py: Python<'py>, A: &Bound<'py, PyAny>, W: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let (a, w) = (matrix_arg("A", A, None, None)?, matrix_arg("W", W, None, None)?);
    mat_out(py, &inv::weighted_right_inverse(&a, &w).py()?)
}

/// Singularity-robust inverse J* = Jᵀ(JJᵀ + kI)⁻¹ (Nakamura & Hanafusa 1986).
/// Fixed damping `k`, or adaptive damping k = k_max (1 − (σ_min/ε)²) for σ_min < ε
/// (`k_max`, `epsilon`). With `W` the weighted form (W n×n: W⁻¹Jᵀ(JW⁻¹Jᵀ + kI)⁻¹;
/// W m×m, m ≠ n: (JᵀW⁻¹J + kI)⁻¹JᵀW⁻¹). `return_damping=True` returns (J*, k applied).
#[pyfunction]
#[pyo3(signature = (J, k=None, k_max=None, epsilon=None, W=None, return_damping=false))]
#[allow(clippy::too_many_arguments)]
fn sr_inverse<'py>(
    py: Python<'py>,
    J: &Bound<'py, PyAny>,
    k: Option<f64>,
    k_max: Option<f64>,
    epsilon: Option<f64>,
    W: Option<&Bound<'py, PyAny>>,
    return_damping: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let j = matrix_arg("J", J, None, None)?;
    let d = damping_arg(k, k_max, epsilon)?;
    let (x, applied) = match W {
        None => inv::sr_inverse(&j, d).py()?,
        Some(w) => {
            let w = matrix_arg("W", w, None, None)?;
            let side = if w.nrows() == j.ncols() { WeightSide::Joint } else { WeightSide::Task };
            inv::weighted_sr_inverse(&j, &w, side, d).py()?
        }
    };
    let out = mat_out(py, &x)?;
    if return_damping {
        Ok((out, applied).into_pyobject(py)?.into_any())
    } else {
        Ok(out)
    }
}

/// The nullspace projector I − J#J (J# defaults to the pseudo-inverse).
#[pyfunction]
#[pyo3(signature = (J, J_sharp=None))]
fn nullspace_projector<'py>(py: Python<'py>, J: &Bound<'py, PyAny>, J_sharp: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
    let j = matrix_arg("J", J, None, None)?;
    let js = match J_sharp {
        Some(x) => matrix_arg("J_sharp", x, Some(j.ncols()), Some(j.nrows()))?,
        None => inv::pinv(&j).py()?,
    };
    mat_out(py, &inv::nullspace_projector(&j, &js).py()?)
}

/// The general solution δq = J#δx + (I − J#J)δq0 (J# defaults to the pseudo-inverse,
/// δq0 to zero).
#[pyfunction]
#[pyo3(signature = (J, dx, dq0=None, J_sharp=None))]
fn general_solution<'py>(
    py: Python<'py>,
    J: &Bound<'py, PyAny>,
    dx: &Bound<'py, PyAny>,
    dq0: Option<&Bound<'py, PyAny>>,
    J_sharp: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let j = matrix_arg("J", J, None, None)?;
    let js = match J_sharp {
        Some(x) => matrix_arg("J_sharp", x, Some(j.ncols()), Some(j.nrows()))?,
        None => inv::pinv(&j).py()?,
    };
    let dx = DVector::from_vec(dyn_vec_arg("dx", dx)?);
    let dq0 = match dq0 {
        Some(v) => DVector::from_vec(dyn_vec_arg("dq0", v)?),
        None => DVector::zeros(j.ncols()),
    };
    Ok(vec_out(py, inv::general_solution(&j, &js, &dx, &dq0).py()?.as_slice()))
}

/// Residuals of the four Penrose conditions for X as the pseudo-inverse of A
/// (relative Frobenius norms of AXA − A, XAX − X, (AX)ᵀ − AX, (XA)ᵀ − XA).
#[pyfunction]
fn penrose_residuals<'py>(py: Python<'py>, A: &Bound<'py, PyAny>, X: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let (a, x) = (matrix_arg("A", A, None, None)?, matrix_arg("X", X, None, None)?);
    Ok(vec_out(py, &inv::penrose_conditions_checked(&a, &x).py()?))
}

/// Full SVD J = U diag(s) Vᵀ: returns (U (m, m), s (min(m, n),) decreasing, V (n, n)).
#[pyfunction]
fn svd<'py>(py: Python<'py>, J: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let s = sing::svd(&matrix_arg("J", J, None, None)?).py()?;
    Ok((mat_out(py, &s.u)?, vec_out(py, s.sigma.as_slice()), mat_out(py, &s.v)?).into_pyobject(py)?.into_any())
}

/// Yoshikawa's manipulability √det(JJᵀ) (0 when m > n).
#[pyfunction]
fn manipulability(J: &Bound<'_, PyAny>) -> PyResult<f64> {
    sing::manipulability(&matrix_arg("J", J, None, None)?).py()
}

/// σ_max/σ_min (inf when rank-deficient).
#[pyfunction]
fn condition_number(J: &Bound<'_, PyAny>) -> PyResult<f64> {
    sing::condition_number(&matrix_arg("J", J, None, None)?).py()
}

/// Singularity analysis of any Jacobian. `rows` says what each row measures:
/// 'spatial' ([v; ω], 6 rows; the default), 'position', 'orientation', 'other', or a list of
/// 'vx', 'vy', 'vz', 'wx', 'wy', 'wz', 'other'. Returns a dict: rank, full_rank (a bool),
/// max_rank (min(m, n)),
/// singular, singular_values, tolerance, manipulability, condition_number, U, V,
/// null_motions, lost (list of dicts: sigma, direction, translation, rotation,
/// other_weight, structural, description) and text. `tol`: σ ≤ tol counts as zero
/// (default √ε·σ_max: below it σ² is lost in J Jᵀ and in Λ⁻¹).
#[pyfunction]
#[pyo3(signature = (J, rows=None, tol=None))]
fn analyze<'py>(py: Python<'py>, J: &Bound<'py, PyAny>, rows: Option<&Bound<'py, PyAny>>, tol: Option<f64>) -> PyResult<Bound<'py, PyDict>> {
    let j = matrix_arg("J", J, None, None)?;
    let kinds = match rows {
        Some(r) => rows_arg(r, j.nrows())?,
        None => RowKind::SPATIAL.to_vec(),
    };
    report_dict(py, &sing::analyze(&j, &kinds, tol).py()?)
}

/// Registers the submodule `linalg` of `_core`.
pub fn register(parent: &Bound<'_, PyModule>) -> PyResult<()> {
    let linalg = PyModule::new(parent.py(), "linalg")?;
    for f in [
        wrap_pyfunction!(pinv, &linalg)?,
        wrap_pyfunction!(rank, &linalg)?,
        wrap_pyfunction!(left_inverse, &linalg)?,
        wrap_pyfunction!(right_inverse, &linalg)?,
        wrap_pyfunction!(weighted_inverse, &linalg)?,
        wrap_pyfunction!(weighted_left_inverse, &linalg)?,
        wrap_pyfunction!(weighted_right_inverse, &linalg)?,
        wrap_pyfunction!(sr_inverse, &linalg)?,
        wrap_pyfunction!(nullspace_projector, &linalg)?,
        wrap_pyfunction!(general_solution, &linalg)?,
        wrap_pyfunction!(penrose_residuals, &linalg)?,
        wrap_pyfunction!(svd, &linalg)?,
        wrap_pyfunction!(manipulability, &linalg)?,
        wrap_pyfunction!(condition_number, &linalg)?,
        wrap_pyfunction!(analyze, &linalg)?,
    ] {
        linalg.add_function(f)?;
    }
    parent.add_submodule(&linalg)
}

/// The shared arguments (frame, task, point) of the basic-Jacobian methods
/// `singular_values`, `manipulability` and `singularity_analysis`.
struct BasicTask {
    frame: usize,
    /// The first row and the number of rows of J0 the task takes, and their kinds.
    r0: usize,
    nr: usize,
    kinds: Vec<RowKind>,
    point: Vec3,
}

impl BasicTask {
    fn parse(robot: &crate::robot::Snap<'_>, frame: &Bound<'_, PyAny>, task: &str, point: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let (r0, nr, kinds) = task_rows(task)?;
        Ok(BasicTask { frame: robot.frame(frame)?, r0, nr, kinds, point: crate::robot::point_arg(point)? })
    }
}

fn task_rows(task: &str) -> PyResult<(usize, usize, Vec<RowKind>)> {
    Ok(match task {
        "pose" | "spatial" => (0, 6, RowKind::SPATIAL.to_vec()),
        "position" => (0, 3, RowKind::POSITION.to_vec()),
        "orientation" => (3, 3, RowKind::ORIENTATION.to_vec()),
        _ => {
            return Err(error_of_class(
                "InvalidArgumentError",
                format!("task: '{task}' is not one of 'pose', 'position', 'orientation'"),
            ))
        }
    })
}

/// J0 rows [r0, r0 + nr) of the point of a frame at the FK in `d`.
fn basic_rows(m: &Model, d: &Data, frame: usize, point: &Vec3, r0: usize, nr: usize) -> opspace::Result<DMatrix<f64>> {
    let mut j = DMatrix::zeros(6, m.nv);
    kinematics::frame_jacobian(m, d, frame, point, Expressed::World, &mut j)?;
    Ok(j.rows(r0, nr).into_owned())
}

/// The scratch of `singular_values` and `manipulability`: the frame Jacobian and the
/// SVD workspace, made once per call (per batch chunk), not per item.
struct SigmaWork {
    j: DMatrix<f64>,
    ws: inv::InverseWorkspace,
}

impl SigmaWork {
    fn new(t: &BasicTask, nv: usize) -> Self {
        SigmaWork { j: DMatrix::zeros(6, nv), ws: inv::InverseWorkspace::new(t.nr, nv) }
    }

    /// σ (decreasing, min(nr, nv) values) of the task's rows of J0 at `q`, into `out`.
    fn sigma(&mut self, m: &Model, d: &mut Data, t: &BasicTask, q: &[f64], out: &mut [f64]) -> opspace::Result<()> {
        kinematics::forward_kinematics(m, d, q)?;
        kinematics::frame_jacobian(m, d, t.frame, &t.point, Expressed::World, &mut self.j)?;
        inv::singular_values_into(self.j.rows(t.r0, t.nr), &mut self.ws, out)
    }
}

#[pymethods]
impl PyRobot {
    /// Singular values (decreasing) of the basic Jacobian of `frame`: `task` 'pose'
    /// (6 rows), 'position' or 'orientation' (3 rows). Batchable.
    #[pyo3(signature = (q, frame, task="pose", point=None, *, out=None))]
    fn singular_values<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        task: &str,
        point: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let r = self.snap();
        let t = BasicTask::parse(&r, frame, task, point)?;
        let k = t.nr.min(r.model.nv);
        let p = prepare(&[input("q", q, r.model.nq)])?;
        let nv = r.model.nv;
        run_with(py, &r, &p, &[k], out, || SigmaWork::new(&t, nv), |m, d, w, i, o| w.sigma(m, d, &t, i[0], o))
    }

    /// Yoshikawa's manipulability √det(JJᵀ) of the basic Jacobian of `frame`
    /// (`task` as in `singular_values`). A float, or an (N,) array for a batch.
    #[pyo3(signature = (q, frame, task="pose", point=None, *, out=None))]
    fn manipulability<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        task: &str,
        point: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = self.snap();
        let t = BasicTask::parse(&r, frame, task, point)?;
        let p = prepare(&[input("q", q, r.model.nq)])?;
        let nv = r.model.nv;
        run_scalar_with(py, &r, &p, out, || SigmaWork::new(&t, nv), |m, d, w, i| {
            let mut s = [0.0; 6];
            let k = t.nr.min(m.nv);
            w.sigma(m, d, &t, i[0], &mut s[..k])?;
            Ok(sing::manipulability_from(t.nr, m.nv, &s[..k]))
        })
    }

    /// Singularity analysis of the basic Jacobian (world axes) of `frame` (or
    /// `point`): rank, singular values and directions, manipulability, condition
    /// number and the lost task directions named in translation/rotation terms (see
    /// `opspace.linalg.analyze` for the fields). `tol`: σ ≤ tol counts as zero
    /// (default √ε·σ_max: below it σ² is lost in J Jᵀ and in the task's Λ⁻¹). A dict,
    /// or a list of dicts for a batch.
    #[pyo3(signature = (q, frame, task="pose", tol=None, point=None))]
    fn singularity_analysis<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        task: &str,
        tol: Option<f64>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = self.snap();
        let BasicTask { frame: f, r0, nr, kinds, point: pt } = BasicTask::parse(&r, frame, task, point)?;
        let p = prepare(&[input("q", q, r.model.nq)])?;
        let qs = InView::of(&p, 0);
        let model = r.model.clone();
        let reports = map_items(py, &r, p.batch, Vec::new, |d, buf, k| {
            // SAFETY: `p` holds the input until the call returns
            kinematics::forward_kinematics(&model, d, unsafe { qs.item(k, buf) })?;
            let j = basic_rows(&model, d, f, &pt, r0, nr)?;
            sing::analyze(&j, &kinds, tol)
        })?;
        let mut dicts = reports.iter().map(|r| report_dict(py, r)).collect::<PyResult<Vec<_>>>()?;
        if p.batch.is_some() {
            Ok(PyList::new(py, dicts)?.into_any())
        } else {
            Ok(dicts.pop().expect("one report").into_any())
        }
    }
}
