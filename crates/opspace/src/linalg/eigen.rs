//! Symmetric eigen-decompositions: Jacobi rotations, the one rotation kernel of the cyclic
//! Jacobi method here and of the one-sided Jacobi SVD in [`super::svd`] (Golub & Van Loan,
//! *Matrix Computations*, §8.5 and §8.6.3); and, for the 6 × 6 and 3 × 3 matrices of the
//! task-space treatments, Householder tridiagonalization with implicit QL
//! ([`tridiagonal_ql_eigen`]; Golub & Van Loan §8.3), about a third of Jacobi's work.

use nalgebra::{DMatrix, DVector};

/// The Jacobi rotation (c, s, t) that annihilates the off-diagonal entry of the
/// symmetric 2 × 2 matrix [[α, γ], [γ, β]], given θ = (β − α) / (2γ):
/// t = sign(θ) / (|θ| + √(1 + θ²)) (the smaller root of t² + 2θt − 1 = 0),
/// c = 1/√(1 + t²), s = c t. For |θ| > 1e150 (θ² would overflow) t = 1/(2θ).
#[inline]
pub(crate) fn jacobi_rotation(theta: f64) -> (f64, f64, f64) {
    let t = if theta.abs() > 1e150 { 0.5 / theta } else { theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt()) };
    let c = 1.0 / (t * t + 1.0).sqrt();
    (c, t * c, t)
}

/// Applies the rotation to a pair of vectors: `x ← c x − s y`, `y ← s x + c y`.
#[inline]
pub(crate) fn rotate(x: &mut [f64], y: &mut [f64], c: f64, s: f64) {
    for (a, b) in x.iter_mut().zip(y.iter_mut()) {
        let (av, bv) = (*a, *b);
        *a = c * av - s * bv;
        *b = s * av + c * bv;
    }
}

/// Cyclic Jacobi eigen-decomposition of the symmetric matrix `a` (destroyed):
/// `w` receives the eigenvalues and the columns of `v` the eigenvectors,
/// `a₀ = V diag(w) Vᵀ`. No allocation; accurate to round-off for small m.
pub fn jacobi_eigen(a: &mut DMatrix<f64>, v: &mut DMatrix<f64>, w: &mut DVector<f64>) {
    let m = a.nrows();
    v.fill_with_identity();
    let (a, v, w) = (a.as_mut_slice(), v.as_mut_slice(), w.as_mut_slice());
    // 6-D and 3-D tasks: the same kernel on buffers of a known size, unrolled without
    // bounds checks (as `cholesky::spd_inverse` does)
    match m {
        6 => jacobi_fixed::<6>(a, v, w),
        3 => jacobi_fixed::<3>(a, v, w),
        _ => jacobi_kernel(a, v, w, m),
    }
}

/// [`jacobi_kernel`] for N × N, on stack arrays (`x[col][row]`) that the compiler unrolls:
/// the same operations in the same order, so the same results to the bit.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // (indices as in the kernel it mirrors)
fn jacobi_fixed<const N: usize>(a_in: &mut [f64], v_out: &mut [f64], w: &mut [f64]) {
    let mut a = [[0.0f64; N]; N];
    for (c, col) in a.iter_mut().enumerate() {
        col.copy_from_slice(&a_in[c * N..(c + 1) * N]);
    }
    let mut v = [[0.0f64; N]; N];
    for (i, col) in v.iter_mut().enumerate() {
        col[i] = 1.0;
    }
    let norm2: f64 = a_in[..N * N].iter().map(|x| x * x).sum();
    for sweep in 0..64 {
        let mut off = 0.0;
        for q in 0..N {
            for p in 0..q {
                off += a[q][p] * a[q][p];
            }
        }
        if off <= 1e-34 * norm2 || off == 0.0 {
            break;
        }
        for p in 0..N {
            for q in p + 1..N {
                let apq = a[q][p];
                let g = 100.0 * apq.abs();
                if sweep > 3 && a[p][p].abs() + g == a[p][p].abs() && a[q][q].abs() + g == a[q][q].abs() {
                    a[q][p] = 0.0;
                    a[p][q] = 0.0;
                    continue;
                }
                if apq == 0.0 {
                    continue;
                }
                let (c, s, t) = jacobi_rotation((a[q][q] - a[p][p]) / (2.0 * apq));
                for k in 0..N {
                    if k == p || k == q {
                        continue;
                    }
                    let (akp, akq) = (a[p][k], a[q][k]);
                    let (np, nq) = (c * akp - s * akq, s * akp + c * akq);
                    a[p][k] = np;
                    a[k][p] = np;
                    a[q][k] = nq;
                    a[k][q] = nq;
                }
                a[p][p] -= t * apq;
                a[q][q] += t * apq;
                a[q][p] = 0.0;
                a[p][q] = 0.0;
                for r in 0..N {
                    let (x, y) = (v[p][r], v[q][r]);
                    v[p][r] = c * x - s * y;
                    v[q][r] = s * x + c * y;
                }
            }
        }
    }
    for i in 0..N {
        w[i] = a[i][i];
    }
    for (c, col) in a.iter().enumerate() {
        a_in[c * N..(c + 1) * N].copy_from_slice(col);
    }
    for (c, col) in v.iter().enumerate() {
        v_out[c * N..(c + 1) * N].copy_from_slice(col);
    }
}

/// The body of [`jacobi_eigen`] on column-major m × m slices (`v` starts as the identity).
#[inline(always)]
fn jacobi_kernel(a: &mut [f64], v: &mut [f64], w: &mut [f64], m: usize) {
    let norm2: f64 = a.iter().map(|x| x * x).sum();
    for sweep in 0..64 {
        let mut off = 0.0;
        for q in 0..m {
            for p in 0..q {
                off += a[p + q * m] * a[p + q * m];
            }
        }
        if off <= 1e-34 * norm2 || off == 0.0 {
            break;
        }
        for p in 0..m {
            for q in p + 1..m {
                let apq = a[p + q * m];
                // after three sweeps, an entry below the rounding of both diagonal entries
                // changes neither eigenvalue: set it to zero instead of rotating (Numerical
                // Recipes §11.1, `jacobi`), which saves the last sweeps' rotations
                let g = 100.0 * apq.abs();
                if sweep > 3 && a[p + p * m].abs() + g == a[p + p * m].abs() && a[q + q * m].abs() + g == a[q + q * m].abs() {
                    a[p + q * m] = 0.0;
                    a[q + p * m] = 0.0;
                    continue;
                }
                if apq == 0.0 {
                    continue;
                }
                let (c, s, t) = jacobi_rotation((a[q + q * m] - a[p + p * m]) / (2.0 * apq));
                // A ← Jᵀ A J touches rows and columns p and q only: the 2 × 2 block becomes
                // diag(a_pp − t a_pq, a_qq + t a_pq) (t chosen for that), and for k ∉ {p, q}
                // the pair (a_kp, a_kq) rotates as a column pair does, written to both
                // triangles (A stays exactly symmetric; Golub & Van Loan, Alg. 8.5.2)
                for k in 0..m {
                    if k == p || k == q {
                        continue;
                    }
                    let (akp, akq) = (a[k + p * m], a[k + q * m]);
                    let (np, nq) = (c * akp - s * akq, s * akp + c * akq);
                    a[k + p * m] = np;
                    a[p + k * m] = np;
                    a[k + q * m] = nq;
                    a[q + k * m] = nq;
                }
                a[p + p * m] -= t * apq;
                a[q + q * m] += t * apq;
                a[p + q * m] = 0.0;
                a[q + p * m] = 0.0;
                rotate_columns(v, m, p, q, c, s);
            }
        }
    }
    for i in 0..m {
        w[i] = a[i + i * m];
    }
}

/// [`rotate`] on columns p < q of a column-major matrix with `rows` rows.
#[inline]
pub(crate) fn rotate_columns(data: &mut [f64], rows: usize, p: usize, q: usize, c: f64, s: f64) {
    let (lo, hi) = data.split_at_mut(q * rows);
    rotate(&mut lo[p * rows..(p + 1) * rows], &mut hi[..rows], c, s);
}

mod ql;
pub use ql::tridiagonal_ql_eigen;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn jacobi_reconstructs_and_is_orthogonal() {
        let mut rng = Rng::new(5);
        for m in 1..8 {
            let a = super::super::cholesky::tests::random_spd(m, &mut rng);
            let mut w0 = a.clone();
            let mut v = DMatrix::zeros(m, m);
            let mut w = DVector::zeros(m);
            jacobi_eigen(&mut w0, &mut v, &mut w);
            let rec = &v * DMatrix::from_diagonal(&w) * v.transpose();
            assert!((rec - &a).abs().max() < 1e-12 * a.abs().max().max(1.0));
            assert!((v.transpose() * &v - DMatrix::identity(m, m)).abs().max() < 1e-13);
            let reference = a.clone().symmetric_eigen();
            let mut x: Vec<f64> = w.iter().copied().collect();
            let mut y: Vec<f64> = reference.eigenvalues.iter().copied().collect();
            x.sort_by(|p, q| p.partial_cmp(q).unwrap());
            y.sort_by(|p, q| p.partial_cmp(q).unwrap());
            for (p, q) in x.iter().zip(&y) {
                assert!((p - q).abs() < 1e-11 * q.abs().max(1.0));
            }
        }
    }
}
