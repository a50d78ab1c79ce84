//! The one Cholesky factorization of the crate, `G = L Lᵀ`, on column-major
//! buffers, with its solves and the inverse of a symmetric positive definite
//! matrix. Nothing here allocates.
//!
//! Every buffer is an n × n column-major slice (entry (r, c) at `c·n + r`); the
//! factor L is written into the lower triangle, the strict upper triangle is
//! neither read nor written by [`cholesky`].

use super::dense::MatMut;
use nalgebra::DMatrix;

/// In-place Cholesky G = L Lᵀ of a column-major n×n buffer (lower triangle
/// written; the strict upper triangle is not read). Fails at the first pivot
/// that is not finite or not above `threshold` (before its square root),
/// returning (index, pivot).
pub fn cholesky(g: &mut [f64], n: usize, threshold: f64) -> std::result::Result<(), (usize, f64)> {
    cholesky_kernel(g, n, threshold)
}

/// The body of [`cholesky`], inlined where n is a constant (see [`spd_inverse`]).
#[inline(always)]
pub(crate) fn cholesky_kernel(g: &mut [f64], n: usize, threshold: f64) -> std::result::Result<(), (usize, f64)> {
    for j in 0..n {
        let mut d = g[j * n + j];
        for k in 0..j {
            d -= g[k * n + j] * g[k * n + j];
        }
        // written so that a NaN pivot fails too
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(d > threshold) || !d.is_finite() {
            return Err((j, d));
        }
        let l = d.sqrt();
        g[j * n + j] = l;
        for i in j + 1..n {
            let mut s = g[j * n + i];
            for k in 0..j {
                s -= g[k * n + i] * g[k * n + j];
            }
            g[j * n + i] = s / l;
        }
    }
    Ok(())
}

/// Solves (L Lᵀ) x = x in place (L from [`cholesky`]).
pub fn chol_solve(l: &[f64], n: usize, x: &mut [f64]) {
    chol_solve_kernel(l, n, x)
}

/// The body of [`chol_solve`], inlined where n is a constant.
#[inline(always)]
pub(crate) fn chol_solve_kernel(l: &[f64], n: usize, x: &mut [f64]) {
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[k * n + i] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l[i * n + k] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
}

/// out ← G⁻¹ out, column by column (G = L Lᵀ of size out.nrows()); `rhs` ≥ n entries of scratch.
pub(crate) fn solve_cols(l: &[f64], rhs: &mut [f64], out: &mut MatMut) {
    let n = out.nrows();
    for c in 0..out.ncols() {
        for r in 0..n {
            rhs[r] = out[(r, c)];
        }
        chol_solve(l, n, &mut rhs[..n]);
        for r in 0..n {
            out[(r, c)] = rhs[r];
        }
    }
}

/// out ← out G⁻¹, row by row (G symmetric, = L Lᵀ of size out.ncols()).
pub(crate) fn solve_rows(l: &[f64], rhs: &mut [f64], out: &mut MatMut) {
    let n = out.ncols();
    for r in 0..out.nrows() {
        for c in 0..n {
            rhs[c] = out[(r, c)];
        }
        chol_solve(l, n, &mut rhs[..n]);
        for c in 0..n {
            out[(r, c)] = rhs[c];
        }
    }
}

/// `out = (L Lᵀ)⁻¹` (n × n, full and symmetric) from the factor L in the lower
/// triangle of `c` (no allocation; the upper triangle of `c` is used as
/// scratch): W = L⁻¹ into `out`'s lower triangle, then WᵀW into `c`'s upper
/// triangle, then symmetrised into `out`.
pub fn cholesky_inverse(c: &mut [f64], n: usize, out: &mut [f64]) {
    cholesky_inverse_kernel(c, n, out)
}

/// The body of [`cholesky_inverse`], inlined where n is a constant (see [`spd_inverse`]).
#[inline(always)]
pub(crate) fn cholesky_inverse_kernel(c: &mut [f64], n: usize, out: &mut [f64]) {
    for j in 0..n {
        out[j * n + j] = 1.0 / c[j * n + j];
        for i in j + 1..n {
            // W[i][j] = −(Σ_{k=j}^{i−1} L[i][k] W[k][j]) / L[i][i]
            let mut s = 0.0;
            for k in j..i {
                s += c[k * n + i] * out[j * n + k];
            }
            out[j * n + i] = -s / c[i * n + i];
        }
    }
    // (WᵀW)[a][b] = Σ_{i ≥ b} W[i][a] W[i][b] for a ≤ b
    for b in 0..n {
        for a in 0..=b {
            let mut s = 0.0;
            for i in b..n {
                s += out[a * n + i] * out[b * n + i];
            }
            c[b * n + a] = s;
        }
    }
    for b in 0..n {
        for a in 0..=b {
            let x = c[b * n + a];
            out[b * n + a] = x;
            out[a * n + b] = x;
        }
    }
}

/// `out = a⁻¹` for a symmetric positive definite `a` (m × m, its lower
/// triangle is read) by [`cholesky`] and [`cholesky_inverse`], no allocation;
/// `scratch` is m × m. Returns false if `a` is not numerically positive
/// definite: a squared pivot at or below `rel_tol` times the largest diagonal
/// entry counts as singular.
pub fn spd_inverse(a: &DMatrix<f64>, rel_tol: f64, scratch: &mut DMatrix<f64>, out: &mut DMatrix<f64>) -> bool {
    let m = a.nrows();
    let tol = rel_tol * (0..m).map(|i| a[(i, i)]).fold(0.0f64, f64::max);
    scratch.copy_from(a);
    let (s, o) = (scratch.as_mut_slice(), out.as_mut_slice());
    // 6-D and 3-D tasks (the common ones): the same kernels on buffers of a known size,
    // which the compiler unrolls without bounds checks (a third of the dynamic-size cost).
    match m {
        6 => spd_inverse_in(&mut s[..36], 6, tol, &mut o[..36]),
        3 => spd_inverse_in(&mut s[..9], 3, tol, &mut o[..9]),
        _ => spd_inverse_in(s, m, tol, o),
    }
}

#[inline(always)]
fn spd_inverse_in(s: &mut [f64], m: usize, tol: f64, out: &mut [f64]) -> bool {
    if cholesky_kernel(s, m, tol).is_err() {
        return false;
    }
    cholesky_inverse_kernel(s, m, out);
    true
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::rng::Rng;

    pub(crate) fn random_spd(n: usize, rng: &mut Rng) -> DMatrix<f64> {
        let b = DMatrix::from_fn(n, n, |_, _| rng.normal());
        &b * b.transpose() + DMatrix::identity(n, n) * 0.5
    }

    #[test]
    fn cholesky_inverse_is_the_inverse() {
        let mut rng = Rng::new(3);
        for m in 1..8 {
            let a = random_spd(m, &mut rng);
            let mut c = a.clone();
            assert!(cholesky(c.as_mut_slice(), m, 0.0).is_ok());
            let mut inv = DMatrix::zeros(m, m);
            cholesky_inverse(c.as_mut_slice(), m, inv.as_mut_slice());
            let e = (&a * &inv - DMatrix::identity(m, m)).abs().max();
            assert!(e < 1e-10, "m = {m}: {e}");
        }
    }
}
