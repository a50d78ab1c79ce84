//! Operational-space dynamics of a task: Λ, μ, p, J̄ and N (Khatib 1987, 1995).
//!
//! For a task Jacobian J (m × nv: a frame's 6-D J0, a subset of its rows, a
//! stack of several tasks, a representation's J_x = E J0), the joint-space
//! model `A q̈ + b + g = Γ` seen at the task is `Λ ẍ + μ + p = F` with
//!
//! ```text
//! Λ⁻¹ = J A⁻¹ Jᵀ            J̄ = A⁻¹ Jᵀ Λ           (dynamically consistent inverse)
//! μ   = J̄ᵀ b − Λ J̇q̇        p = J̄ᵀ g               N = I − J̄ J
//! ```
//!
//! valid for non-redundant (m = nv, then Λ = J⁻ᵀ A J⁻¹, μ = J⁻ᵀ b − Λ h,
//! p = J⁻ᵀ g as in the notes) and redundant robots (m < nv).
//!
//! ## The route to Λ⁻¹
//!
//! No inverse of A is formed. A is factored as `A = Lᵀ D L` with Featherstone's
//! LTDL factorization ([`crate::dynamics::AFactor`], the one factorization of A) (Featherstone, "Efficient factorization of the joint-space
//! inertia matrix for branched kinematic trees", IJRR 24(6), 2005; RBDA §6.5),
//! which visits only the ancestors of each dof: L has exactly the sparsity of A
//! (L_kj ≠ 0 only if j is an ancestor of k), no fill-in, cost O(Σ dᵢ²) for depths dᵢ.
//! Then (Featherstone, "Exploiting sparsity in operational-space dynamics",
//! IJRR 29(10), 2010):
//!
//! ```text
//! Y = J L⁻¹   (solved backwards over the tree, Y L = J)      Λ⁻¹ = Y D⁻¹ Yᵀ
//! J̄ = L⁻¹ D⁻¹ (Yᵀ Λ)   (solved forwards over the tree)
//! ```
//!
//! A column of Y is zero when its dof and all its descendants do not move the
//! task (the usual case for a frame on one branch of a tree), and such columns
//! cost nothing. Why this and not a recursive O(n) algorithm (Chang–Khatib 2000,
//! Wensing–Featherstone–Orin 2012): their constant factors only pay off for
//! many dofs and many task points; for arms of 6–7 dofs with one 6-D task and
//! for trees whose tasks sit on separate branches, the factorization route is
//! cheaper (Wensing et al. 2012 report the crossover well above the sizes of
//! manipulators) and it serves any task Jacobian, including stacks and J_x,
//! which the recursive algorithms do not. The same factor also gives J̄, A⁻¹b
//! and the forward dynamics of a controller's model with no further work.
//!
//! ## Near singularities
//!
//! Λ⁻¹ loses rank where J does. [`Regularization`] chooses between refusing
//! ([`Error::Singular`]), damping, truncation and the smooth blend of SAI's type-1
//! handling (the default of control tasks), all judged by thresholds **relative to the
//! task's scale**: the ratios μ_i/μ_max of the eigenvalues of Λ⁻¹ equilibrated per unit
//! group (linear rows, angular rows; [`TaskDynamics::set_unit_groups`]), computed once in
//! [`crate::linalg::treated_spd_inverse`]. A ratio r is (σ/σ_max)² of the mass-weighted
//! Jacobian J A^{-1/2}, so it does not change with the robot's size, mass or units.
//! [`Regularized`] says what the treatment did and `TaskDynamics::treatment` holds the
//! singular directions. What a treatment removes from Λ is removed from J̄ = A⁻¹JᵀΛ too,
//! so N = I − J̄J hands it to the posture / the lower-priority tasks.
//!
//! ## Files
//!
//! * [`lambda`]: Λ⁻¹ and Λ (with the singularity treatment and, for a projected task, the
//!   scale of its own Λ⁻¹);
//! * [`consistent`]: J̄, N, μ, p and all of them in one call;
//! * [`model`]: the conveniences that compute everything from (q, q̇).

pub mod consistent;
pub mod lambda;
pub mod model;

pub use consistent::{coriolis_and_gravity, dynamically_consistent_inverse, task_dynamics};
pub use lambda::{invert_lambda, lambda_inverse, scale_reference};
pub use model::{model_task_dynamics, solve_a, TaskSpec};

use crate::dynamics::AFactor;
use crate::error::{Error, Result};
use crate::linalg::{SpdTreatment, SpdTreatmentWork};
use nalgebra::{DMatrix, DVector, Dyn, Matrix, Storage};

/// The treatment of a (near-)singular Λ⁻¹. Thresholds are ratios of eigenvalues of the
/// equilibrated Λ⁻¹ (see the module doc and [`SpdTreatment`], which computes them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Regularization {
    /// Λ from a Cholesky factorization of Λ⁻¹; a Λ⁻¹ that is not numerically
    /// positive definite is [`Error::Singular`] (near a singularity Λ, and the torques,
    /// grow without bound).
    None,
    /// Below the ratio `threshold`, Λ = S (C + k_e I)⁻¹ S, the singularity-robust inverse
    /// (Nakamura–Hanafusa 1986) of the equilibrated C = S Λ⁻¹ S, with a damping
    /// k_e = k μ_max (1 − (r_min/threshold)²) that grows continuously from 0.
    Damped { threshold: f64, k: f64 },
    /// The eigen-directions of the equilibrated Λ⁻¹ with ratios below `threshold` get no
    /// inertia and no force (a hard cut).
    Truncated { threshold: f64 },
    /// SAI's type-1 handling: direction i of the equilibrated Λ⁻¹ keeps the fraction α(r_i)
    /// of its inertia, 1 above `upper`, 0 at and below `lower`, C¹-smooth between them
    /// ([`crate::linalg::blend_weight`]); the rest goes to the nullspace. The default.
    Blended { lower: f64, upper: f64 },
}

/// The default blend of control tasks: a direction of Λ⁻¹ whose ratio μ/μ_max falls below
/// 10⁻³ (a condition number 32 of the mass-weighted task Jacobian) starts to leave the task;
/// at 10⁻⁴ (condition number 100) it is gone. Why these values: in a direction with ratio r,
/// the force of a unit task acceleration and its torque grow as 1/r and 1/√r, so the torque
/// at the lower end stays within 100× (at the upper end 32×) of that of a perfectly
/// conditioned task; below 10⁻⁴ lie about 2 % of random configurations of a Panda
/// (6-D task), which the blend must leave alone to keep the decoupling.
pub const BLEND_LOWER: f64 = 1e-4;
/// See [`BLEND_LOWER`]; also the default `threshold` of `Damped` and `Truncated`.
pub const BLEND_UPPER: f64 = 1e-3;
/// The default damping k of `Damped` (relative to μ_max): with k = threshold, the damped
/// inverse is bounded by what it is at the threshold.
pub const DAMPING_K: f64 = 1e-3;

/// The first words of the error of a singular Λ⁻¹ under `Regularization::None` (the Python
/// bindings recognise them to name the Python argument).
pub const SINGULAR_TASK: &str = "the task's Λ⁻¹ = J A⁻¹ Jᵀ is not positive definite (J loses rank)";

impl Default for Regularization {
    fn default() -> Self {
        Regularization::Blended { lower: BLEND_LOWER, upper: BLEND_UPPER }
    }
}

impl Regularization {
    /// The linear-algebra treatment behind this regularization (None for `None`).
    pub fn treatment(&self) -> Option<SpdTreatment> {
        match *self {
            Regularization::None => None,
            Regularization::Damped { threshold, k } => Some(SpdTreatment::Damped { threshold, k }),
            Regularization::Truncated { threshold } => Some(SpdTreatment::Truncated { threshold }),
            Regularization::Blended { lower, upper } => Some(SpdTreatment::Blended { lower, upper }),
        }
    }

    /// Checks the parameters (see [`SpdTreatment::validate`]).
    pub fn validate(&self) -> Result<()> {
        self.treatment().map_or(Ok(()), |t| t.validate())
    }
}

/// What the singularity treatment did.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Regularized {
    /// Whether the treatment changed Λ (some direction's ratio is below its threshold).
    pub applied: bool,
    /// Number of directions removed entirely (weight 0).
    pub dropped: usize,
    /// Number of singular directions (ratio below the threshold); the directions, their
    /// ratios and kept weights are in `TaskDynamics::treatment`.
    pub singular: usize,
    /// The smallest ratio μ_min/μ_max of the equilibrated Λ⁻¹ when it was computed (None:
    /// above the threshold, or `Regularization::None`).
    pub min_ratio: Option<f64>,
}

impl From<crate::linalg::SpdTreatmentReport> for Regularized {
    fn from(r: crate::linalg::SpdTreatmentReport) -> Self {
        Regularized { applied: r.applied, dropped: r.dropped, singular: r.singular, min_ratio: r.min_ratio }
    }
}

/// The operational-space quantities of one task, with their workspace.
///
/// Built by [`TaskDynamics::new`] for a task dimension m (allocates); the
/// functions of this module then write into it without allocating.
#[derive(Clone, Debug)]
pub struct TaskDynamics {
    pub m: usize,
    pub n: usize,
    /// Λ⁻¹ = J A⁻¹ Jᵀ (m × m).
    pub lambda_inv: DMatrix<f64>,
    /// Λ (m × m).
    pub lambda: DMatrix<f64>,
    /// J̄ = A⁻¹ Jᵀ Λ (n × m).
    pub jbar: DMatrix<f64>,
    /// μ = J̄ᵀ b − Λ J̇q̇ (m).
    pub mu: DVector<f64>,
    /// p = J̄ᵀ g (m).
    pub p: DVector<f64>,
    /// N = I − J̄ J (n × n).
    pub nullspace: DMatrix<f64>,
    /// What the singularity treatment did at the last call.
    pub status: Regularized,
    /// Y = J L⁻¹ (m × n).
    pub y: DMatrix<f64>,
    /// The singular directions of the last treatment (by increasing ratio, with their
    /// ratios and the fraction of their inertia kept; `status.singular` of them count).
    pub treatment: SpdTreatmentWork,
    /// The unit group of each row (0 for one group; a frame task: 0 linear, 1 angular).
    pub unit_groups: Vec<u8>,
    /// The diagonal of the task's own Λ⁻¹ when Λ⁻¹ is that of a projected task (set by
    /// [`lambda::scale_reference`], used once by the next [`invert_lambda`]).
    pub(crate) reference: DVector<f64>,
    pub(crate) has_reference: bool,
    pub(crate) chol: DMatrix<f64>,
}

impl TaskDynamics {
    pub fn new(m: usize, n: usize) -> Self {
        TaskDynamics {
            m,
            n,
            lambda_inv: DMatrix::zeros(m, m),
            lambda: DMatrix::zeros(m, m),
            jbar: DMatrix::zeros(n, m),
            mu: DVector::zeros(m),
            p: DVector::zeros(m),
            nullspace: DMatrix::identity(n, n),
            status: Regularized::default(),
            y: DMatrix::zeros(m, n),
            treatment: SpdTreatmentWork::new(m),
            unit_groups: vec![0; m],
            reference: DVector::zeros(m),
            has_reference: false,
            chol: DMatrix::zeros(m, m),
        }
    }

    /// Sets the unit group of each row (`groups` of length m; e.g. 0 for the linear and 1
    /// for the angular rows of a frame task), so that the singularity treatment compares
    /// quantities of one unit only. Errors: a length other than m.
    pub fn set_unit_groups(&mut self, groups: &[u8]) -> Result<()> {
        if groups.len() != self.m {
            return Err(Error::shape("unit groups", format!("({},)", self.m), format!("({},)", groups.len())));
        }
        self.unit_groups.copy_from_slice(groups);
        Ok(())
    }

    /// Makes the workspace fit a task of dimension m (allocates only if m changes).
    pub fn resize(&mut self, m: usize) {
        if m != self.m {
            *self = TaskDynamics::new(m, self.n);
        }
    }
}

pub(crate) fn check_task<S: Storage<f64, Dyn, Dyn>>(factor: &AFactor, j: &Matrix<f64, Dyn, Dyn, S>, out: &TaskDynamics) -> Result<()> {
    let n = factor.n();
    if j.ncols() != n || j.nrows() == 0 {
        return Err(Error::shape("task Jacobian", format!("(m, {n}) with m ≥ 1"), format!("({}, {})", j.nrows(), j.ncols())));
    }
    if out.m != j.nrows() || out.n != n {
        return Err(Error::shape(
            "task workspace",
            format!("({}, {n})", j.nrows()),
            format!("({}, {}) (TaskDynamics::new/resize)", out.m, out.n),
        ));
    }
    // (one pass without branches, on the slice when the storage is contiguous, the usual case:
    // one chain of 6 nv dependent additions would take longer than the Λ⁻¹ it guards)
    let finite = if j.data.is_contiguous() {
        // SAFETY: a contiguous storage holds exactly nrows · ncols entries
        crate::error::all_finite(unsafe { j.data.as_slice_unchecked() })
    } else {
        j.iter().all(|x| x.is_finite())
    };
    if !finite {
        if let Some((index, &value)) = j.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(Error::NonFinite { what: "task Jacobian".into(), index, value });
        }
    }
    Ok(())
}
