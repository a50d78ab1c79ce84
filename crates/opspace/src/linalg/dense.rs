//! Shared helpers of the dense kernels: the matrix view types, the output-shape
//! and finiteness checks, a small allocation-free matrix product, and the control
//! tick's matrix-vector products.

use crate::error::{Error, Result};
use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, Dyn, Matrix, Storage};

/// A view of an input matrix (column-major, any column stride): `m.as_view()`.
pub type MatRef<'a> = DMatrixView<'a, f64>;
/// A view of an output matrix: `m.as_view_mut()` or `m.view_mut(..)`.
pub type MatMut<'a> = DMatrixViewMut<'a, f64>;

/// An output view must be `rows × cols`; the error names `what` and both shapes.
pub(crate) fn check_out(what: &str, out: &MatMut, rows: usize, cols: usize) -> Result<()> {
    if out.nrows() != rows || out.ncols() != cols {
        return Err(Error::shape(what, format!("({rows}, {cols})"), format!("({}, {})", out.nrows(), out.ncols())));
    }
    Ok(())
}

/// Every entry of `a` must be finite; the error gives the column-major index of the first that is not.
pub(crate) fn check_matrix(what: &str, a: &MatRef) -> Result<()> {
    for c in 0..a.ncols() {
        for r in 0..a.nrows() {
            let v = a[(r, c)];
            if !v.is_finite() {
                return Err(Error::NonFinite { what: what.into(), index: c * a.nrows() + r, value: v });
            }
        }
    }
    Ok(())
}

/// `out ← aᵀ` (out is `a.ncols() × a.nrows()`).
pub(crate) fn write_transpose(a: &MatRef, out: &mut MatMut) {
    for r in 0..a.nrows() {
        for c in 0..a.ncols() {
            out[(c, r)] = a[(r, c)];
        }
    }
}

/// `c ← α a b + β c` for small dense matrices, with plain loops: nalgebra's
/// `gemm` hands dynamic matrices above 5 × 5 to `matrixmultiply`, which
/// allocates packing buffers (and is slower at these sizes).
pub fn gemm_small<S1: Storage<f64, Dyn, Dyn>, S2: Storage<f64, Dyn, Dyn>>(
    c: &mut DMatrix<f64>,
    alpha: f64,
    a: &Matrix<f64, Dyn, Dyn, S1>,
    b: &Matrix<f64, Dyn, Dyn, S2>,
    beta: f64,
) {
    let (m, n, k) = (c.nrows(), c.ncols(), a.ncols());
    assert!(a.nrows() == m && b.nrows() == k && b.ncols() == n, "gemm_small: dimensions mismatch");
    let cs = c.as_mut_slice();
    for j in 0..n {
        let col = &mut cs[j * m..(j + 1) * m];
        if beta == 0.0 {
            col.fill(0.0);
        } else if beta != 1.0 {
            col.iter_mut().for_each(|x| *x *= beta);
        }
        for l in 0..k {
            let blj = alpha * b[(l, j)];
            if blj == 0.0 {
                continue;
            }
            let acol = a.column(l);
            for i in 0..m {
                col[i] += acol[i] * blj;
            }
        }
    }
}

/// The sign of [`mat_vec_acc`]'s update.
#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Sign {
    Plus,
    Minus,
}

/// `y ← y ± A x` for small column-major A (the control tick's) (m × n; y: m, x: n), column by column:
/// the same products and sums in the same order as nalgebra's `gemv` with α = ±1, β = 1, so the
/// same bits, without its per-column views and asserts (~3× the arithmetic at 6 × 9, 9 × 9).
#[inline]
pub(crate) fn mat_vec_acc(y: &mut [f64], sign: Sign, a: &DMatrix<f64>, x: &[f64]) {
    let (m, n) = a.shape();
    let (y, x) = (&mut y[..m], &x[..n]);
    for (col, &xj) in a.as_slice().chunks_exact(m).zip(x) {
        for (yi, aij) in y.iter_mut().zip(col) {
            match sign {
                Sign::Plus => *yi += aij * xj,
                Sign::Minus => *yi -= aij * xj,
            }
        }
    }
}

/// `y ← y + Aᵀ x` (A m × n; y: n, x: m): one dot per column, summed from 0 in row order, as
/// nalgebra's `gemv_tr` with α = β = 1 does below 8 rows.
#[inline]
pub(crate) fn mat_tr_vec_acc(y: &mut [f64], a: &DMatrix<f64>, x: &[f64]) {
    let (m, n) = a.shape();
    let x = &x[..m];
    for (yj, col) in y[..n].iter_mut().zip(a.as_slice().chunks_exact(m)) {
        let mut d = 0.0;
        for (aij, xi) in col.iter().zip(x) {
            d += aij * xi;
        }
        *yj += d;
    }
}

/// `y ← A x` (A m × n; y: m, x: n): the first column's products, then [`mat_vec_acc`]'s sums;
/// nalgebra's `gemv` with α = 1, β = 0 bit for bit.
#[inline]
pub(crate) fn mat_vec(y: &mut [f64], a: &DMatrix<f64>, x: &[f64]) {
    let (m, n) = a.shape();
    let (y, x) = (&mut y[..m], &x[..n]);
    let mut cols = a.as_slice().chunks_exact(m).zip(x);
    match cols.next() {
        Some((col, &x0)) => y.iter_mut().zip(col).for_each(|(yi, ai0)| *yi = ai0 * x0),
        None => y.fill(0.0),
    }
    for (col, &xj) in cols {
        for (yi, aij) in y.iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use nalgebra::DVector;

    /// The small products are nalgebra's `gemv` (α = ±1, β = 1; α = 1, β = 0) and
    /// `gemv_tr` (α = β = 1) bit for bit, on the tick's shapes and others, with entries of mixed
    /// magnitudes.
    #[test]
    fn the_tick_products_are_gemv_bit_for_bit() {
        let mut rng = Rng::new(9);
        for (m, n) in [(6, 9), (9, 9), (3, 7), (1, 1), (8, 3), (12, 40)] {
            for _ in 0..20 {
                let mut draw = || rng.normal() * 10f64.powi(rng.below(13) as i32 - 6);
                let a = DMatrix::from_fn(m, n, |_, _| draw());
                let (x, y0, z, w0) = (DVector::from_fn(n, |_, _| draw()), DVector::from_fn(m, |_, _| draw()), DVector::from_fn(m, |_, _| draw()), DVector::from_fn(n, |_, _| draw()));
                for (sign, alpha) in [(Sign::Plus, 1.0), (Sign::Minus, -1.0)] {
                    let (mut y, mut r) = (y0.clone(), y0.clone());
                    mat_vec_acc(y.as_mut_slice(), sign, &a, x.as_slice());
                    r.gemv(alpha, &a, &x, 1.0);
                    assert!(y.iter().zip(r.iter()).all(|(p, q)| p.to_bits() == q.to_bits()), "{m} × {n}, α = {alpha}");
                }
                let (mut y, mut r) = (y0.clone(), y0.clone());
                mat_vec(y.as_mut_slice(), &a, x.as_slice());
                r.gemv(1.0, &a, &x, 0.0);
                assert!(y.iter().zip(r.iter()).all(|(p, q)| p.to_bits() == q.to_bits()), "{m} × {n}, β = 0");
                let (mut w, mut r) = (w0.clone(), w0.clone());
                mat_tr_vec_acc(w.as_mut_slice(), &a, z.as_slice());
                r.gemv_tr(1.0, &a, &z, 1.0);
                if m < 8 {
                    assert!(w.iter().zip(r.iter()).all(|(p, q)| p.to_bits() == q.to_bits()), "{m} × {n} transposed");
                } else {
                    // (nalgebra sums 8 rows at a time from 8 rows on: the same to round-off)
                    let scale = a.abs().transpose() * z.abs() + w0.abs();
                    assert!(w.iter().zip(r.iter()).zip(scale.iter()).all(|((p, q), s)| (p - q).abs() <= 1e-14 * s), "{m} × {n} transposed");
                }
            }
        }
    }
}
