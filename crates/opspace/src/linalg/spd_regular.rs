//! The regular case of [`super::treated_spd_inverse`] and [`super::treated_spd_apply`]: the
//! unit-equilibrated C = S M S, the proof by one Cholesky factorization that no treatment
//! engages ([`no_ratio_below`]), and the factor of C that then serves the plain inverse or
//! solve; fixed-size kernels for the 6-D and 3-D tasks.

/// [`regular_factor`] for N × N on stack arrays (`cm[col][row]`), which the compiler keeps in
/// registers and unrolls; the same arithmetic, except that the factorization multiplies by
/// the reciprocal of each pivot's root, and that a cheaper sufficient test from C's factor
/// (below) comes before the proof's shifted factorization.
#[inline(always)]
pub(super) fn regular_factor_fixed<const N: usize>(s: &[f64], a: &[f64], c: &mut [f64], l: &mut [f64], tau: f64) -> bool {
    let (s, a, c, l) = (&s[..N], &a[..N * N], &mut c[..N * N], &mut l[..N * N]);
    let mut cm = [[0.0f64; N]; N];
    // (‖C‖_F² by rows, N independent sums, as the row sums)
    let (mut frobenius2, mut row_sum) = ([0.0f64; N], [0.0f64; N]);
    for col in 0..N {
        for r in 0..N {
            let x = s[r] * a[col * N + r] * s[col];
            cm[col][r] = x;
            c[col * N + r] = x;
            frobenius2[r] += x * x;
            row_sum[r] += x.abs();
        }
    }
    // β = min(‖C‖_F, ‖C‖_∞) (see `spectral_radius_bound`), then the proof of `no_ratio_below`
    let beta = frobenius2.iter().sum::<f64>().sqrt().min(row_sum.iter().copied().fold(0.0f64, f64::max));
    let c: &[f64] = c;
    let shifted_factors = |beta: f64| {
        let shift = tau * beta.max(1.0);
        let mut shifted = [[0.0f64; N]; N];
        for (i, col) in shifted.iter_mut().enumerate() {
            col.copy_from_slice(&c[i * N..(i + 1) * N]);
            col[i] -= shift;
        }
        cholesky_fixed(&mut shifted)
    };
    // C's own factor first (every regular state needs it; a C that is not positive definite
    // goes to the eigen path), then the cheapest sufficient test from it: μ_min ≥ 1/trace(C⁻¹)
    // = 1/‖L⁻¹‖_F², so trace(C⁻¹) · τ max(β, 1) < 1 proves what `no_ratio_below` proves (it is
    // looser by the other terms Σ 1/μ_i of the trace, a few % for a state near the threshold
    // with one small eigenvalue); a state it does not clear gets `no_ratio_below`'s shifted
    // factorization with β, then with the tighter bound (see there)
    if !cholesky_fixed(&mut cm) {
        return false;
    }
    // (a NaN trace proves nothing)
    let by_trace = inverse_frobenius2(&cm) * (tau * beta.max(1.0)) < 1.0;
    if !by_trace && !shifted_factors(beta) && !shifted_factors(beta.min(squared_spectral_bound(c, N))) {
        return false;
    }
    for col in 0..N {
        l[col * N..(col + 1) * N].copy_from_slice(&cm[col]);
    }
    true
}

/// ‖L⁻¹‖_F² = trace(C⁻¹) for the Cholesky factor L of C (`g[col][row]`, lower triangle, as
/// [`cholesky_fixed`] leaves it): the columns of L⁻¹ by forward substitution, each column of
/// L used whole (entries above its diagonal are not read).
#[inline(always)]
pub(super) fn inverse_frobenius2<const N: usize>(g: &[[f64; N]; N]) -> f64 {
    let mut inv = [0.0f64; N];
    for (k, x) in inv.iter_mut().enumerate() {
        *x = 1.0 / g[k][k];
    }
    let mut total = 0.0;
    for j in 0..N {
        // y = L⁻¹ e_j: zero above j
        let mut y = [0.0f64; N];
        y[j] = 1.0;
        for k in j..N {
            let yk = y[k] * inv[k];
            y[k] = yk;
            total += yk * yk;
            for i in k + 1..N {
                y[i] -= g[k][i] * yk;
            }
        }
    }
    total
}

/// A tighter upper bound of the spectral radius of the symmetric X (m × m, column-major) than
/// [`spectral_radius_bound`]: ‖XᵀX‖_F^{1/2} = (Σ λ_i⁴)^{1/4} ≥ max |λ_i| (the Frobenius norm of
/// XᵀX = X² bounds its spectral radius, max λ_i²; for any square X it bounds σ_max(X)² ≥
/// ρ(X)²), at most m^{1/4} max |λ_i| (against √m for ‖X‖_F). For a task's C (trace m, one or
/// two dominant eigenvalues) it is within 15 % of the spectral radius where ‖X‖_F is 30 to
/// 45 % above it. Costs m²(m + 1)/2 products (the entries of XᵀX are dot products of
/// columns): it is the second chance of [`no_ratio_below`], not its first test.
#[inline(always)]
pub(super) fn squared_spectral_bound(x: &[f64], m: usize) -> f64 {
    let mut sum2 = 0.0;
    for c in 0..m {
        let xc = &x[c * m..(c + 1) * m];
        for r in c..m {
            let y: f64 = x[r * m..(r + 1) * m].iter().zip(xc).map(|(a, b)| a * b).sum();
            sum2 += if r == c { y * y } else { 2.0 * y * y };
        }
    }
    sum2.sqrt().sqrt()
}

/// G = L Lᵀ in place on `g[col][row]` (lower triangle), pivots > 0 and finite. For N = 6 and
/// 3 the columns are separate steps with their index a constant ([`cholesky_column`]), which
/// the compiler unrolls whole; the same operations in the same order.
#[inline(always)]
fn cholesky_fixed<const N: usize>(g: &mut [[f64; N]; N]) -> bool {
    match N {
        6 => {
            cholesky_column::<N, 0>(g)
                && cholesky_column::<N, 1>(g)
                && cholesky_column::<N, 2>(g)
                && cholesky_column::<N, 3>(g)
                && cholesky_column::<N, 4>(g)
                && cholesky_column::<N, 5>(g)
        }
        3 => cholesky_column::<N, 0>(g) && cholesky_column::<N, 1>(g) && cholesky_column::<N, 2>(g),
        _ => (0..N).all(|j| cholesky_column_at(g, j)),
    }
}

/// Column J of [`cholesky_fixed`] (columns before J done).
#[inline(always)]
fn cholesky_column<const N: usize, const J: usize>(g: &mut [[f64; N]; N]) -> bool {
    J >= N || cholesky_column_at(g, J)
}

/// Column j of the left-looking Cholesky factorization (as `cholesky::cholesky_kernel`).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // (indices as in `cholesky::cholesky_kernel`)
fn cholesky_column_at<const N: usize>(g: &mut [[f64; N]; N], j: usize) -> bool {
    let mut d = g[j][j];
    for k in 0..j {
        d -= g[k][j] * g[k][j];
    }
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(d > 0.0) || !d.is_finite() {
        return false;
    }
    let root = d.sqrt();
    g[j][j] = root;
    let inv = 1.0 / root;
    for i in j + 1..N {
        let mut x = g[j][i];
        for k in 0..j {
            x -= g[k][i] * g[k][j];
        }
        g[j][i] = x * inv;
    }
    true
}

/// C = S M S, then [`no_ratio_below`] and the factor of C (see `equilibrate_and_factor` in the parent module).
#[inline(always)]
pub(super) fn regular_factor(s: &[f64], a: &[f64], c: &mut [f64], l: &mut [f64], shifted: &mut [f64], m: usize, tau: f64) -> bool {
    for col in 0..m {
        for r in 0..m {
            c[col * m + r] = s[r] * a[col * m + r] * s[col];
        }
    }
    // the proof first: a state it does not clear goes to the eigen path without a second factorization
    if !no_ratio_below(tau, c, shifted, m) {
        return false;
    }
    l.copy_from_slice(c);
    crate::linalg::cholesky::cholesky_kernel(l, m, 0.0).is_ok()
}

/// An upper bound of the spectral radius of the symmetric X (m × m, column-major):
/// min(‖X‖_F, ‖X‖_∞), the Frobenius norm (√Σλ_i² ≥ max |λ_i|) and the largest absolute row
/// sum (an induced norm, so ≥ every |λ_i|; Gershgorin), each at most √m max |λ_i| (the
/// trace, Σ μ_i for X positive semi-definite, can be m μ_max).
#[inline(always)]
pub(super) fn spectral_radius_bound(x: &[f64], m: usize) -> f64 {
    let (mut frobenius2, mut row_sum_max) = (0.0f64, 0.0f64);
    for r in 0..m {
        let mut row_sum = 0.0;
        for c in 0..m {
            let v = x[c * m + r];
            frobenius2 += v * v;
            row_sum += v.abs();
        }
        row_sum_max = row_sum_max.max(row_sum);
    }
    frobenius2.sqrt().min(row_sum_max)
}

/// Whether every ratio r_i = μ_i / max(μ_max, 1) of the eigenvalues μ_i of the symmetric C
/// (m × m, column-major) is ≥ `tau`, proved by one Cholesky factorization, without the
/// eigen-decomposition (`shifted`, m × m, is overwritten).
///
/// Proof. With β := [`spectral_radius_bound`](C) ≥ μ_max and s := τ · max(β, 1), a Cholesky
/// factorization of C − s I with positive pivots proves C − s I positive definite, i.e.
/// μ_min > s. Hence, for every i, r_i ≥ μ_min / max(μ_max, 1) > τ · max(β, 1) / max(μ_max, 1)
/// ≥ τ. No treatment then engages: the blended weight is 1 for r ≥ upper = τ, the adaptive
/// damping k(r_min) = 0 for r_min ≥ threshold = τ, and the truncation keeps every direction
/// with r ≥ threshold; the treated inverse of C is Σ w_i w_iᵀ / μ_i = C⁻¹. The condition is
/// sufficient only: a false "no" (β up to √m times μ_max) costs the eigen path, never a
/// skipped treatment. In floating point the factorization is that of C − s I + E with
/// ‖E‖ of order m ε ‖C‖, so a state within that of the threshold may be classified either
/// way, as it may by the eigen path's own rounding.
///
/// β is first min(‖C‖_F, ‖C‖_∞) (cheap, but up to √m μ_max: 1.3 to 1.45 μ_max for a 6-D
/// task's C, whose trace is 6); a state it does not clear is tried again with the tighter
/// β = min(that, [`squared_spectral_bound`](C)), the same proof with a smaller shift, before
/// the eigen path (on a Panda's 6-D pose task, 3 of the 10 in 64 random states that failed
/// the first test have every ratio at 1.2 to 1.4 τ, which the second proves).
#[inline(always)]
fn no_ratio_below(tau: f64, c: &[f64], shifted: &mut [f64], m: usize) -> bool {
    let shifted_factors = |beta: f64, shifted: &mut [f64]| {
        let shift = tau * beta.max(1.0);
        shifted.copy_from_slice(c);
        for i in 0..m {
            shifted[i * m + i] -= shift;
        }
        crate::linalg::cholesky::cholesky_kernel(shifted, m, 0.0).is_ok()
    };
    let beta = spectral_radius_bound(c, m);
    shifted_factors(beta, shifted) || shifted_factors(beta.min(squared_spectral_bound(c, m)), shifted)
}
