//! The 6 × 6 and 3 × 3 symmetric eigen-decomposition of the task-space treatments:
//! Householder reduction to tridiagonal form and the implicit QL iteration (EISPACK's `tred2`
//! and `tql2`, after JAMA; Golub & Van Loan, *Matrix Computations*, §8.3), on stack arrays;
//! tested against [`super::jacobi_eigen`].

/// The eigen-decomposition of the symmetric N × N `a` (column-major, N = 3 or 6 in use; read,
/// not destroyed): `w` receives the eigenvalues (unordered) and the columns of `v` (N × N,
/// column-major) orthonormal eigenvectors, a = V diag(w) Vᵀ, by Householder reduction to a
/// tridiagonal matrix (the eigenvector basis accumulated) and the implicit QL iteration with
/// Wilkinson's shift on it (EISPACK's `tred2` and `tql2`, as in JAMA), on stack arrays.
/// Backward stable: every eigenvalue within a small multiple of ε‖a‖ of the exact one (as
/// Jacobi's; on the equilibrated C of the treatments, whose diagonal is about 1, Jacobi is no
/// more accurate in relative terms either), and VᵀV = I to round-off. `a` is first scaled
/// by a power of two (exact) so that its largest entry is in [1, 2); a rotation then meets
/// no overflow, and the rare operands too small to square go through `hypot`.
/// Allocates nothing.
#[allow(clippy::needless_range_loop)] // (EISPACK's indices)
pub fn tridiagonal_ql_eigen<const N: usize>(a_in: &[f64], v_out: &mut [f64], w: &mut [f64]) {
    let (a_in, v_out, w) = (&a_in[..N * N], &mut v_out[..N * N], &mut w[..N]);
    let big = a_in.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if big == 0.0 || !big.is_finite() {
        // the zero matrix (or a non-finite one: its NaNs, as Jacobi would give them)
        for (i, x) in w.iter_mut().enumerate() {
            *x = if big == 0.0 { 0.0 } else { a_in[i * N + i] * f64::NAN };
        }
        v_out.fill(0.0);
        for i in 0..N {
            v_out[i * N + i] = 1.0;
        }
        return;
    }
    // 2^(−e) with 2^e ≤ big < 2^(e+1): exact, and in range for every finite big
    let e = big.log2().floor() as i32;
    let (down, up) = (2f64.powi(-e), 2f64.powi(e));
    // v[j][i]: row i, column j
    let mut v = [[0.0f64; N]; N];
    for j in 0..N {
        for i in 0..N {
            v[j][i] = a_in[j * N + i] * down;
        }
    }
    let (mut d, mut e) = ([0.0f64; N], [0.0f64; N]);
    tred2(&mut v, &mut d, &mut e);
    tql2(&mut v, &mut d, &mut e);
    for k in 0..N {
        w[k] = d[k] * up;
        for i in 0..N {
            v_out[k * N + i] = v[k][i];
        }
    }
}

/// √(p² + q²) without overflow or a spurious zero: the plain root where p² + q² is a normal
/// number (the operands here are at most a few units), `hypot` otherwise.
#[inline(always)]
fn pythag(p: f64, q: f64) -> f64 {
    let r2 = p * p + q * q;
    if (1e-290..1e290).contains(&r2) { r2.sqrt() } else { p.hypot(q) }
}

/// Householder reduction of the symmetric `v` (its lower triangle) to tridiagonal form: the
/// diagonal in `d`, the subdiagonal in `e[1..]` (`e[0]` = 0), and `v` ← the orthogonal Q
/// with Qᵀ A Q tridiagonal (EISPACK `tred2`, after JAMA).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn tred2<const N: usize>(v: &mut [[f64; N]; N], d: &mut [f64; N], e: &mut [f64; N]) {
    let n = N;
    for j in 0..n {
        d[j] = v[j][n - 1];
    }
    // (for N = 6 and 3, each step with its index a constant: unrolled whole, the same operations)
    match N {
        6 => {
            tred2_reduce(v, d, e, 5);
            tred2_reduce(v, d, e, 4);
            tred2_reduce(v, d, e, 3);
            tred2_reduce(v, d, e, 2);
            tred2_reduce(v, d, e, 1);
            (0..5).for_each(|i| tred2_accumulate(v, d, i));
        }
        3 => {
            tred2_reduce(v, d, e, 2);
            tred2_reduce(v, d, e, 1);
            (0..2).for_each(|i| tred2_accumulate(v, d, i));
        }
        _ => {
            for i in (1..n).rev() {
                tred2_reduce(v, d, e, i);
            }
            for i in 0..n - 1 {
                tred2_accumulate(v, d, i);
            }
        }
    }
    for j in 0..n {
        d[j] = v[j][n - 1];
        v[j][n - 1] = 0.0;
    }
    v[n - 1][n - 1] = 1.0;
    e[0] = 0.0;
}

/// Step i (N − 1 down to 1) of [`tred2`]'s reduction: the Householder reflection that zeroes
/// row i left of its subdiagonal.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn tred2_reduce<const N: usize>(v: &mut [[f64; N]; N], d: &mut [f64; N], e: &mut [f64; N], i: usize) {
    // scale to avoid under/overflow
    let mut scale = 0.0;
    let mut h = 0.0;
    for k in 0..i {
        scale += d[k].abs();
    }
    if scale == 0.0 {
        e[i] = d[i - 1];
        for j in 0..i {
            d[j] = v[j][i - 1];
            v[j][i] = 0.0;
            v[i][j] = 0.0;
        }
    } else {
        // the Householder vector
        for k in 0..i {
            d[k] /= scale;
            h += d[k] * d[k];
        }
        let mut f = d[i - 1];
        let mut g = h.sqrt();
        if f > 0.0 {
            g = -g;
        }
        e[i] = scale * g;
        h -= f * g;
        d[i - 1] = f - g;
        for j in 0..i {
            e[j] = 0.0;
        }
        // apply the similarity transformation to the remaining columns
        for j in 0..i {
            f = d[j];
            v[i][j] = f;
            g = e[j] + v[j][j] * f;
            for k in j + 1..i {
                g += v[j][k] * d[k];
                e[k] += v[j][k] * f;
            }
            e[j] = g;
        }
        f = 0.0;
        for j in 0..i {
            e[j] /= h;
            f += e[j] * d[j];
        }
        let hh = f / (h + h);
        for j in 0..i {
            e[j] -= hh * d[j];
        }
        for j in 0..i {
            f = d[j];
            g = e[j];
            for k in j..i {
                v[j][k] -= f * e[k] + g * d[k];
            }
            d[j] = v[j][i - 1];
            v[j][i] = 0.0;
        }
    }
    d[i] = h;
}

/// Step i (0 to N − 2) of [`tred2`]'s accumulation of the reflections into Q.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn tred2_accumulate<const N: usize>(v: &mut [[f64; N]; N], d: &mut [f64; N], i: usize) {
    let n = N;
    v[i][n - 1] = v[i][i];
    v[i][i] = 1.0;
    let h = d[i + 1];
    if h != 0.0 {
        for k in 0..=i {
            d[k] = v[i + 1][k] / h;
        }
        for j in 0..=i {
            let mut g = 0.0;
            for k in 0..=i {
                g += v[i + 1][k] * v[j][k];
            }
            for k in 0..=i {
                v[j][k] -= g * d[k];
            }
        }
    }
    for k in 0..=i {
        v[i + 1][k] = 0.0;
    }
}

/// The implicit QL iteration on the tridiagonal (`d`, `e` from [`tred2`]): `d` ← the
/// eigenvalues, `v` ← v times the rotations (its columns the eigenvectors). An off-diagonal
/// entry is negligible at |e_m| ≤ ε max_{k≤l}(|d_k| + |e_k|) (EISPACK `tql2`, after JAMA,
/// without its sort); at most 30 N iterations in all (JAMA has no cap; a NaN stops at once).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn tql2<const N: usize>(v: &mut [[f64; N]; N], d: &mut [f64; N], e: &mut [f64; N]) {
    let n = N;
    for i in 1..n {
        e[i - 1] = e[i];
    }
    e[n - 1] = 0.0;
    let (mut f, mut tst1) = (0.0f64, 0.0f64);
    let eps = f64::EPSILON;
    let mut budget = 30 * N;
    for l in 0..n {
        // find a small subdiagonal element
        tst1 = tst1.max(d[l].abs() + e[l].abs());
        let mut m = l;
        while m < n - 1 && e[m].abs() > eps * tst1 {
            m += 1;
        }
        // (e[n − 1] = 0: m stops at n − 1 at the latest)
        if m > l {
            loop {
                // the implicit shift
                let mut g = d[l];
                let mut p = (d[l + 1] - g) / (2.0 * e[l]);
                let mut r = pythag(p, 1.0);
                if p < 0.0 {
                    r = -r;
                }
                d[l] = e[l] / (p + r);
                d[l + 1] = e[l] * (p + r);
                let dl1 = d[l + 1];
                let mut h = g - d[l];
                for i in l + 2..n {
                    d[i] -= h;
                }
                f += h;
                // the implicit QL transformation
                p = d[m];
                let (mut c, mut c2, mut c3) = (1.0, 1.0, 1.0);
                let el1 = e[l + 1];
                let (mut s, mut s2) = (0.0, 0.0);
                for i in (l..m).rev() {
                    c3 = c2;
                    c2 = c;
                    s2 = s;
                    g = c * e[i];
                    h = c * p;
                    r = pythag(p, e[i]);
                    e[i + 1] = s * r;
                    s = e[i] / r;
                    c = p / r;
                    p = c * d[i] - s * g;
                    d[i + 1] = h + s * (c * g + s * d[i]);
                    // accumulate the rotation
                    let (lo, hi) = v.split_at_mut(i + 1);
                    let (vi, vj) = (&mut lo[i], &mut hi[0]);
                    for (x, y) in vi.iter_mut().zip(vj.iter_mut()) {
                        let h = *y;
                        *y = s * *x + c * h;
                        *x = c * *x - s * h;
                    }
                }
                p = -s * s2 * c3 * el1 * e[l] / dl1;
                e[l] = s * p;
                d[l] = c * p;
                budget = budget.saturating_sub(1);
                // converged (or NaN, or out of budget)
                #[allow(clippy::neg_cmp_op_on_partial_ord)]
                if !(e[l].abs() > eps * tst1) || budget == 0 {
                    break;
                }
            }
        }
        d[l] += f;
        e[l] = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::eigen::jacobi_eigen;
    use crate::rng::Rng;
    use nalgebra::{DMatrix, DVector};

    /// Q diag(d) Qᵀ with a random orthogonal Q.
    fn with_spectrum(rng: &mut Rng, d: &[f64]) -> DMatrix<f64> {
        let m = d.len();
        let q = DMatrix::from_fn(m, m, |_, _| rng.normal()).qr().q();
        &q * DMatrix::from_diagonal(&DVector::from_column_slice(d)) * q.transpose()
    }

    fn ql(a: &DMatrix<f64>) -> (DMatrix<f64>, DVector<f64>) {
        let m = a.nrows();
        let (mut v, mut w) = (DMatrix::zeros(m, m), DVector::zeros(m));
        match m {
            6 => tridiagonal_ql_eigen::<6>(a.as_slice(), v.as_mut_slice(), w.as_mut_slice()),
            3 => tridiagonal_ql_eigen::<3>(a.as_slice(), v.as_mut_slice(), w.as_mut_slice()),
            _ => unreachable!(),
        }
        (v, w)
    }

    fn jacobi(a: &DMatrix<f64>) -> (DMatrix<f64>, DVector<f64>) {
        let m = a.nrows();
        let (mut c, mut v, mut w) = (a.clone(), DMatrix::zeros(m, m), DVector::zeros(m));
        jacobi_eigen(&mut c, &mut v, &mut w);
        (v, w)
    }

    fn sorted(w: &DVector<f64>) -> Vec<f64> {
        let mut x: Vec<f64> = w.iter().copied().collect();
        x.sort_by(|p, q| p.total_cmp(q));
        x
    }

    /// A = V W Vᵀ and VᵀV = I to round-off relative to ‖A‖, and the eigenvalues within a few ε‖A‖
    /// of Jacobi's (sorted); each eigenvector of an eigenvalue separated from the others by a
    /// gap agrees with Jacobi's up to sign, within ε‖A‖/gap.
    fn check_against_jacobi(a: &DMatrix<f64>, what: &str) {
        let (m, eps, norm) = (a.nrows(), f64::EPSILON, a.abs().max());
        let (v, w) = check_decomposition(a, what);
        let (vj, wj) = jacobi(a);
        let (x, y) = (sorted(&w), sorted(&wj));
        for (p, q) in x.iter().zip(&y) {
            assert!((p - q).abs() <= 40.0 * eps * norm, "{what}: eigenvalue {p:e} against Jacobi's {q:e}");
        }
        for k in 0..m {
            let gap = (0..m).filter(|&i| i != k).map(|i| (w[i] - w[k]).abs()).fold(f64::INFINITY, f64::min);
            if gap < 1e-6 * norm {
                continue; // (a repeated eigenvalue: its eigenvectors are not unique)
            }
            let kj = (0..m).min_by(|&i, &j| (wj[i] - w[k]).abs().total_cmp(&(wj[j] - w[k]).abs())).unwrap();
            let cos = v.column(k).dot(&vj.column(kj)).abs();
            assert!(1.0 - cos <= 1e3 * eps * norm / gap + 1e-15, "{what}: eigenvector {k} (gap {gap:e}): |cos| = {cos}");
        }
    }

    /// A = V W Vᵀ and VᵀV = I to round-off relative to ‖A‖.
    fn check_decomposition(a: &DMatrix<f64>, what: &str) -> (DMatrix<f64>, DVector<f64>) {
        let (m, eps, norm) = (a.nrows(), f64::EPSILON, a.abs().max());
        let (v, w) = ql(a);
        let rec = &v * DMatrix::from_diagonal(&w) * v.transpose();
        assert!((rec - a).abs().max() <= 40.0 * eps * norm, "{what}: reconstruction");
        assert!((v.transpose() * &v - DMatrix::identity(m, m)).abs().max() <= 40.0 * eps, "{what}: orthogonality");
        (v, w)
    }

    #[test]
    fn tridiagonal_ql_agrees_with_jacobi_on_random_and_indefinite_matrices() {
        let mut rng = Rng::new(21);
        for m in [3, 6] {
            for _ in 0..200 {
                let a = crate::linalg::cholesky::tests::random_spd(m, &mut rng);
                check_against_jacobi(&a, "random SPD");
                let g = DMatrix::from_fn(m, m, |_, _| rng.normal());
                check_against_jacobi(&(&g + g.transpose()), "symmetric indefinite");
            }
        }
    }

    #[test]
    fn tridiagonal_ql_is_accurate_on_near_singular_and_graded_matrices() {
        let mut rng = Rng::new(22);
        for m in [3, 6] {
            for e in 1..=14 {
                let smallest = 10f64.powi(-e);
                for _ in 0..20 {
                    // one tiny eigenvalue, the others spread down to it or clustered at 1
                    let spread: Vec<f64> = (0..m).map(|i| smallest.powf(i as f64 / (m - 1) as f64)).collect();
                    let one_small: Vec<f64> = (0..m).map(|i| if i == m - 1 { smallest } else { 1.0 + 0.5 * rng.uniform() }).collect();
                    for d in [spread, one_small] {
                        let a = with_spectrum(&mut rng, &d) * 10f64.powf(3.0 * rng.normal());
                        check_against_jacobi(&a, &format!("m {m}, ratio {smallest:e}"));
                        // the tiny eigenvalue to within round-off of ‖A‖ of the exact one
                        let norm = a.abs().max();
                        let scale = a.trace() / d.iter().sum::<f64>();
                        let x = sorted(&ql(&a).1);
                        assert!((x[0] - smallest * scale).abs() <= 40.0 * f64::EPSILON * norm, "m {m}, ratio {smallest:e}: {:e} for {:e}", x[0], smallest * scale);
                    }
                    // graded: D B D with D from 1 down to 1e-(e/2)
                    let b = crate::linalg::cholesky::tests::random_spd(m, &mut rng);
                    let dd = DMatrix::from_diagonal(&DVector::from_fn(m, |i, _| smallest.sqrt().powf(i as f64 / (m - 1) as f64)));
                    check_against_jacobi(&(&dd * b * &dd), &format!("graded m {m}, {smallest:e}"));
                }
            }
        }
    }

    #[test]
    fn tridiagonal_ql_handles_repeated_eigenvalues_and_special_matrices() {
        let mut rng = Rng::new(23);
        for m in [3, 6] {
            let spectra: Vec<Vec<f64>> = vec![
                vec![1.0; m],
                (0..m).map(|i| if i < m / 2 { 2.0 } else { 0.5 }).collect(),
                (0..m).map(|i| if i == 0 { 1.0 } else { 1e-9 }).collect(),
                (0..m).map(|i| if i + 1 == m { 0.0 } else { 1.0 }).collect(),
                (0..m).map(|i| if i % 2 == 0 { 3.0 } else { -3.0 }).collect(),
            ];
            for d in &spectra {
                for scale in [1.0, 1e-200, 1e200] {
                    let a = with_spectrum(&mut rng, d) * scale;
                    // (Jacobi's stopping test underflows at 1e-200: against the exact spectrum there)
                    if scale == 1.0 {
                        check_against_jacobi(&a, &format!("m {m} spectrum {d:?}"));
                    } else {
                        check_decomposition(&a, &format!("m {m} spectrum {d:?} × {scale:e}"));
                    }
                    let (x, mut y) = (sorted(&ql(&a).1), d.iter().map(|v| v * scale).collect::<Vec<f64>>());
                    y.sort_by(|p, q| p.total_cmp(q));
                    for (p, q) in x.iter().zip(&y) {
                        assert!((p - q).abs() <= 40.0 * f64::EPSILON * scale * 3.0, "{d:?} × {scale:e}: {p:e} for {q:e}");
                    }
                }
            }
            // diagonal (already tridiagonal), the identity, zero
            let diag = DMatrix::from_diagonal(&DVector::from_fn(m, |i, _| (i as f64) - 1.5));
            check_against_jacobi(&diag, "diagonal");
            let (v, w) = ql(&DMatrix::zeros(m, m));
            assert!(w.iter().all(|&x| x == 0.0) && v == DMatrix::identity(m, m));
            let (v, w) = ql(&DMatrix::identity(m, m));
            assert!(w.iter().all(|&x| x == 1.0) && (v.transpose() * &v - DMatrix::identity(m, m)).abs().max() < 1e-15);
            // a NaN gives NaN eigenvalues, not a hang
            let mut bad = DMatrix::identity(m, m);
            bad[(1, 0)] = f64::NAN;
            bad[(0, 1)] = f64::NAN;
            assert!(ql(&bad).1.iter().any(|x| x.is_nan()));
        }
    }
}
