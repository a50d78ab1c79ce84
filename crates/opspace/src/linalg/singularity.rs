//! Singularity analysis of any Jacobian (the notes, "Kinematic Singularity",
//! "Singular Value Decomposition"): J = U Σ Vᵀ, the rank with a tolerance,
//! Yoshikawa's manipulability w = √det(JJᵀ) (Yoshikawa 1985), the condition
//! number σ_max/σ_min, and a report that names the task directions that are lost:
//! the left singular vectors u_i with σ_i ≈ 0, split into "translation along (x,y,z)"
//! and "rotation about (x,y,z)" by the meaning of each row of J.
//!
//! A left singular vector u with σ = 0 satisfies uᵀJ = 0: no joint velocity
//! produces a task velocity with a component along u ("the effector loses the ability
//! to move in a direction or to rotate about a direction"). For a basic Jacobian at a
//! point, rows [v; ω], a lost u = (t, r) is a direction in twist coordinates at that
//! point; its split into t and r depends on the point (for a spherical wrist, analyse at
//! the wrist centre to see a wrist singularity as a pure rotation). When J has more
//! rows than columns (m > n), m − n directions are missing at every configuration; they
//! are reported too, flagged `structural`.
//!
//! The decomposition is nalgebra's (Golub–Kahan) SVD, completed to full orthogonal U
//! and V; it is independent of the Jacobi SVD used in [`super::inverse`]. Allocating.

use crate::error::{Error, Result};
use crate::spatial::Vec3;
use nalgebra::{DMatrix, DVector};
use std::fmt::Write;

/// What one row of a Jacobian measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowKind {
    /// Linear velocity along a world axis (0 = x, 1 = y, 2 = z).
    Linear(usize),
    /// Angular velocity about a world axis.
    Angular(usize),
    /// Anything else (a task coordinate of another representation, ...).
    Other,
}

impl RowKind {
    /// The rows of a basic Jacobian [v; ω] (6).
    pub const SPATIAL: [RowKind; 6] = [
        RowKind::Linear(0),
        RowKind::Linear(1),
        RowKind::Linear(2),
        RowKind::Angular(0),
        RowKind::Angular(1),
        RowKind::Angular(2),
    ];
    /// The rows of a position Jacobian J_v (3).
    pub const POSITION: [RowKind; 3] = [RowKind::Linear(0), RowKind::Linear(1), RowKind::Linear(2)];
    /// The rows of an orientation Jacobian J_ω (3).
    pub const ORIENTATION: [RowKind; 3] = [RowKind::Angular(0), RowKind::Angular(1), RowKind::Angular(2)];
}

/// A full singular value decomposition J = U Σ Vᵀ: U m×m, V n×n orthogonal,
/// σ (min(m,n)) in decreasing order.
#[derive(Clone, Debug)]
pub struct Svd {
    pub u: DMatrix<f64>,
    pub sigma: DVector<f64>,
    pub v: DMatrix<f64>,
}

/// Completes orthonormal columns Q (p×k) to an orthogonal p×p matrix, with the
/// eigenvectors of the projector I − QQᵀ of eigenvalue 1.
fn complete(q: DMatrix<f64>) -> DMatrix<f64> {
    let (p, k) = (q.nrows(), q.ncols());
    if k >= p {
        return q;
    }
    let proj = DMatrix::identity(p, p) - &q * q.transpose();
    let eig = proj.symmetric_eigen();
    let mut idx: Vec<usize> = (0..p).collect();
    idx.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let mut out = DMatrix::zeros(p, p);
    out.columns_mut(0, k).copy_from(&q);
    for (j, &i) in idx.iter().take(p - k).enumerate() {
        out.column_mut(k + j).copy_from(&eig.eigenvectors.column(i));
    }
    out
}

fn check_j(j: &DMatrix<f64>) -> Result<()> {
    crate::error::check_finite("J", j.as_slice())?;
    if j.nrows() == 0 || j.ncols() == 0 {
        return Err(Error::shape("J", "(m >= 1, n >= 1)", format!("({}, {})", j.nrows(), j.ncols())));
    }
    Ok(())
}

/// The full SVD of J. Errors: non-finite J, an empty J.
pub fn svd(j: &DMatrix<f64>) -> Result<Svd> {
    check_j(j)?;
    let (m, n) = (j.nrows(), j.ncols());
    let k = m.min(n);
    let d = j.clone().svd(true, true);
    let (Some(u), Some(vt)) = (d.u, d.v_t) else {
        return Err(Error::Singular("SVD did not produce singular vectors".into()));
    };
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| d.singular_values[b].total_cmp(&d.singular_values[a]));
    let mut us = DMatrix::zeros(m, k);
    let mut vs = DMatrix::zeros(n, k);
    let mut sigma = DVector::zeros(k);
    for (c, &i) in order.iter().enumerate() {
        us.column_mut(c).copy_from(&u.column(i));
        vs.column_mut(c).copy_from(&vt.row(i).transpose());
        sigma[c] = d.singular_values[i];
    }
    Ok(Svd { u: complete(us), sigma, v: complete(vs) })
}

fn tolerance(m: usize, n: usize, sigma: &DVector<f64>, tol: Option<f64>) -> Result<f64> {
    match tol {
        Some(t) if !t.is_finite() || t < 0.0 => Err(Error::invalid("tol", format!("must be finite and non-negative, got {t}"))),
        Some(t) => Ok(t),
        None => Ok(super::inverse::default_tolerance(m, n, sigma.iter().cloned().fold(0.0, f64::max))),
    }
}

/// The numerical rank: the number of σ_i > tol (default `max(m,n)·ε·σ_max`).
pub fn rank(j: &DMatrix<f64>, tol: Option<f64>) -> Result<usize> {
    let s = svd(j)?;
    let t = tolerance(j.nrows(), j.ncols(), &s.sigma, tol)?;
    Ok(s.sigma.iter().filter(|&&x| x > t).count())
}

/// Yoshikawa's manipulability √det(JJᵀ) = Π σ_i (0 when m > n).
pub fn manipulability(j: &DMatrix<f64>) -> Result<f64> {
    let s = svd(j)?;
    Ok(manipulability_from(j.nrows(), j.ncols(), s.sigma.as_slice()))
}

/// Π σ_i from the singular values of an m × n matrix (0 when m > n): what
/// [`manipulability`] returns, for callers that computed σ themselves.
pub fn manipulability_from(m: usize, n: usize, sigma: &[f64]) -> f64 {
    if m > n {
        0.0
    } else {
        sigma.iter().product()
    }
}

/// The condition number σ_max/σ_min over the min(m,n) singular values (∞ if σ_min = 0).
pub fn condition_number(j: &DMatrix<f64>) -> Result<f64> {
    let s = svd(j)?;
    Ok(condition_from(&s.sigma))
}

fn condition_from(sigma: &DVector<f64>) -> f64 {
    let smin = sigma[sigma.len() - 1];
    if smin > 0.0 {
        sigma[0] / smin
    } else {
        f64::INFINITY
    }
}

/// One lost task direction.
#[derive(Clone, Debug)]
pub struct LostDirection {
    /// Its singular value (0 for a structural direction).
    pub sigma: f64,
    /// The unit left singular vector u (m), sign chosen so that its largest entry is positive.
    pub direction: DVector<f64>,
    /// The components of u on the linear rows, as a world vector (not normalised).
    pub translation: Vec3,
    /// The components of u on the angular rows, as a world vector (not normalised).
    pub rotation: Vec3,
    /// ‖u‖² on rows of kind [`RowKind::Other`].
    pub other_weight: f64,
    /// True for the m − n directions missing because J has fewer columns than rows.
    pub structural: bool,
    /// A readable description, e.g. "translation along (+1.000, +0.000, +0.000)".
    pub description: String,
}

/// The result of [`analyze`].
#[derive(Clone, Debug)]
pub struct SingularityReport {
    pub svd: Svd,
    /// σ_i ≤ tolerance count as zero.
    pub tolerance: f64,
    pub rank: usize,
    /// min(m, n), the rank of a non-singular J of this shape.
    pub full_rank: usize,
    pub manipulability: f64,
    pub condition_number: f64,
    /// The lost directions: u_i for i ≥ rank (those with i ≥ n flagged structural).
    pub lost: Vec<LostDirection>,
    /// Joint motions that produce no task motion: the columns v_i, i ≥ rank (n × (n − rank)).
    pub null_motions: DMatrix<f64>,
}

impl SingularityReport {
    /// Rank below min(m, n).
    pub fn is_singular(&self) -> bool {
        self.rank < self.full_rank
    }
    /// The lost directions that are due to the configuration (not structural).
    pub fn singular_directions(&self) -> impl Iterator<Item = &LostDirection> {
        self.lost.iter().filter(|d| !d.structural)
    }
}

fn fmt_vec(v: &Vec3) -> String {
    let n = v.norm();
    let u = if n > 0.0 { v / n } else { *v };
    // round first so that −0.0004 prints as +0.000
    let r = |x: f64| {
        let y = (x * 1000.0).round() / 1000.0;
        if y == 0.0 {
            0.0
        } else {
            y
        }
    };
    format!("({:+.3}, {:+.3}, {:+.3})", r(u.x), r(u.y), r(u.z))
}

fn describe(t: &Vec3, r: &Vec3, other: f64) -> String {
    let (wt, wr) = (t.norm_squared(), r.norm_squared());
    let small = 1e-6;
    let mut parts = Vec::new();
    if wt > small {
        parts.push((wt, format!("translation along {}", fmt_vec(t))));
    }
    if wr > small {
        parts.push((wr, format!("rotation about {}", fmt_vec(r))));
    }
    if other > small {
        parts.push((other, "task coordinates without a direction meaning".to_string()));
    }
    parts.sort_by(|a, b| b.0.total_cmp(&a.0));
    if parts.len() == 1 {
        return parts.remove(0).1;
    }
    parts.iter().map(|(w, s)| format!("{s} [{:.0}%]", 100.0 * w)).collect::<Vec<_>>().join(" combined with ")
}

impl std::fmt::Display for SingularityReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut s = String::new();
        let _ = write!(
            s,
            "rank {} of {} (tolerance {:.2e}); singular values [{}]; manipulability {:.4e}; condition number {:.4e}",
            self.rank,
            self.full_rank,
            self.tolerance,
            self.svd.sigma.iter().map(|x| format!("{x:.4e}")).collect::<Vec<_>>().join(", "),
            self.manipulability,
            self.condition_number
        );
        if self.is_singular() {
            let _ = write!(s, "\nsingular: the task loses");
            for d in self.singular_directions() {
                let _ = write!(s, "\n  - {} (sigma = {:.2e})", d.description, d.sigma);
            }
        } else {
            let _ = write!(s, "\nnot singular");
        }
        let structural: Vec<_> = self.lost.iter().filter(|d| d.structural).collect();
        if !structural.is_empty() {
            let _ = write!(s, "\nmissing at every configuration (fewer joints than task rows):");
            for d in structural {
                let _ = write!(s, "\n  - {}", d.description);
            }
        }
        f.write_str(&s)
    }
}

/// The default relative rank tolerance of [`analyze`]: σ ≤ √ε·σ_max counts as zero. A
/// singular value below it has a square below ε·σ_max², so J Jᵀ and the task's
/// Λ⁻¹ = J A⁻¹ Jᵀ, which every operational-space quantity is built from, cannot tell it
/// from zero (the LAPACK rank tolerance `max(m,n)·ε·σ_max` of [`rank`] would call a
/// configuration 1e-8 away from a singularity full rank).
pub const ANALYSIS_RTOL: f64 = 1.490_116_119_384_765_6e-8;

/// Analyses J (m × n) whose rows mean `rows` (length m; e.g. [`RowKind::SPATIAL`]
/// for a basic Jacobian). `tol`: σ ≤ tol counts as zero (default [`ANALYSIS_RTOL`]·σ_max;
/// pass a larger value, e.g. 1e-3·σ_max, to also flag near-singular configurations).
/// Errors: non-finite or empty J, `rows` of the wrong length, a negative tolerance.
pub fn analyze(j: &DMatrix<f64>, rows: &[RowKind], tol: Option<f64>) -> Result<SingularityReport> {
    let (m, n) = (j.nrows(), j.ncols());
    if rows.len() != m {
        return Err(Error::shape("row kinds", format!("({m},)"), format!("({},)", rows.len())));
    }
    for r in rows {
        if let RowKind::Linear(a) | RowKind::Angular(a) = r {
            if *a > 2 {
                return Err(Error::invalid("row kinds", format!("axis index {a} is not 0, 1 or 2")));
            }
        }
    }
    let s = svd(j)?;
    let tolerance = match tol {
        None => ANALYSIS_RTOL * s.sigma.iter().cloned().fold(0.0, f64::max),
        given => tolerance(m, n, &s.sigma, given)?,
    };
    let k = m.min(n);
    let rank = s.sigma.iter().filter(|&&x| x > tolerance).count();
    let mut lost = Vec::new();
    for i in rank..m {
        let mut u = s.u.column(i).into_owned();
        let imax = u.iamax();
        if u[imax] < 0.0 {
            u = -u;
        }
        let (mut t, mut r, mut other) = (Vec3::zeros(), Vec3::zeros(), 0.0);
        for (row, kind) in rows.iter().enumerate() {
            match kind {
                RowKind::Linear(a) => t[*a] += u[row],
                RowKind::Angular(a) => r[*a] += u[row],
                RowKind::Other => other += u[row] * u[row],
            }
        }
        let description = describe(&t, &r, other);
        lost.push(LostDirection {
            sigma: if i < k { s.sigma[i] } else { 0.0 },
            direction: u,
            translation: t,
            rotation: r,
            other_weight: other,
            structural: i >= n,
            description,
        });
    }
    let null_motions = s.v.columns(rank.min(n), n - rank.min(n)).into_owned();
    Ok(SingularityReport {
        manipulability: manipulability_from(m, n, s.sigma.as_slice()),
        condition_number: condition_from(&s.sigma),
        svd: s,
        tolerance,
        rank,
        full_rank: k,
        lost,
        null_motions,
    })
}
