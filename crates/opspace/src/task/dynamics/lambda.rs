//! Λ⁻¹ = J A⁻¹ Jᵀ through the factor of A, and Λ from it with the chosen
//! treatment of (near-)singular tasks.

use super::{check_task, Regularization, Regularized, TaskDynamics, SINGULAR_TASK};
use crate::dynamics::AFactor;
use crate::error::{Error, Result};
use crate::linalg::{spd_inverse, treated_spd_inverse};
use nalgebra::{Dyn, Matrix, Storage};

/// Λ⁻¹ = J A⁻¹ Jᵀ = Y D⁻¹ Yᵀ with Y = J L⁻¹, the inverse operational-space
/// inertia (Featherstone 2010, §4).
///
/// Reads the factor of A (see [`AFactor`]) and `j` (m × nv, finite). Writes
/// `out.y` and `out.lambda_inv`.
pub fn lambda_inverse<S: Storage<f64, Dyn, Dyn>>(factor: &AFactor, j: &Matrix<f64, Dyn, Dyn, S>, out: &mut TaskDynamics) -> Result<()> {
    check_task(factor, j, out)?;
    copy_jacobian(j, out.y.as_mut_slice());
    factor.j_ainv_jt(out.y.as_mut_slice(), out.m, out.lambda_inv.as_mut_slice());
    Ok(())
}

/// `out` (column-major, the shape of `j`) ← `j`: one slice copy when `j` is stored
/// contiguously (a `DMatrix`, a full view), element by element otherwise.
#[inline]
fn copy_jacobian<S: Storage<f64, Dyn, Dyn>>(j: &Matrix<f64, Dyn, Dyn, S>, out: &mut [f64]) {
    let (m, n) = j.shape();
    assert_eq!(out.len(), m * n);
    if m * n == 0 {
        return;
    }
    if j.strides() == (1, m) {
        // SAFETY: unit row stride and a column stride of m rows: the m n entries are one
        // contiguous run in column-major order, which is what `as_slice_unchecked` needs.
        out.copy_from_slice(unsafe { j.data.as_slice_unchecked() });
    } else {
        for (c, col) in out.chunks_exact_mut(m).enumerate() {
            for (r, x) in col.iter_mut().enumerate() {
                *x = j[(r, c)];
            }
        }
    }
}

/// Remembers the diagonal of J A⁻¹ Jᵀ of the unprojected task `j` as the scale of the next
/// [`invert_lambda`] on `out`: call it before [`lambda_inverse`] of the projected task
/// J N_p, so that the singularity treatment compares the projected Λ⁻¹ with the task's own
/// (a task the higher-priority ones leave no room for is then singular, even with one row).
/// Reads the factor and `j`; writes `out.y`, `out.lambda_inv` (overwritten by the
/// projected task next) and the reference.
pub fn scale_reference<S: Storage<f64, Dyn, Dyn>>(factor: &AFactor, j: &Matrix<f64, Dyn, Dyn, S>, out: &mut TaskDynamics) -> Result<()> {
    lambda_inverse(factor, j, out)?;
    for i in 0..out.m {
        out.reference[i] = out.lambda_inv[(i, i)];
    }
    out.has_reference = true;
    Ok(())
}

/// Relative pivot tolerance of the Cholesky factorization of Λ⁻¹: a squared pivot
/// at or below 1e-13 times the largest diagonal entry (a condition number beyond
/// ~1e13, where the inverse has no correct digit left) counts as singular.
const SPD_REL_TOL: f64 = 1e-13;

/// Λ from Λ⁻¹ with the chosen singularity treatment.
///
/// Reads `out.lambda_inv` (from [`lambda_inverse`]) and `out.unit_groups`; writes
/// `out.lambda`, `out.status` and `out.treatment`. Errors: invalid parameters; with
/// `Regularization::None`, a Λ⁻¹ that is not numerically positive definite ([`Error::Singular`]).
pub fn invert_lambda(reg: Regularization, out: &mut TaskDynamics) -> Result<Regularized> {
    reg.validate()?;
    out.status = Regularized::default();
    // the reference (a lower task's own Λ⁻¹) is set for this call only
    let had_reference = out.has_reference;
    out.has_reference = false;
    match reg.treatment() {
        None => {
            if !spd_inverse(&out.lambda_inv, SPD_REL_TOL, &mut out.chol, &mut out.lambda) {
                return Err(Error::Singular(format!(
                    "{SINGULAR_TASK}; use a singularity treatment (damped, truncated or blended regularization)"
                )));
            }
        }
        Some(t) => {
            let TaskDynamics { lambda_inv, unit_groups, treatment, lambda, reference, .. } = out;
            let reference = if had_reference { Some(reference.as_slice()) } else { None };
            let r = treated_spd_inverse(lambda_inv, reference, unit_groups, t, treatment, lambda)?;
            out.status = Regularized { applied: r.applied, dropped: r.dropped, singular: r.singular, min_ratio: r.min_ratio };
        }
    }
    Ok(out.status)
}
