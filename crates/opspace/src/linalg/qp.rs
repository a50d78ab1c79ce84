//! A small dense quadratic program with inequality constraints, by Hildreth's method
//! (C. Hildreth, "A quadratic programming procedure", Naval Res. Logist. Q. 4, 1957):
//! coordinate ascent on the dual.
//!
//! ```text
//! minimize ½ ‖x − x₀‖²   subject to   C x ≤ d          (x ∈ ℝᵏ, C: r × k)
//! dual:    minimize ½ λᵀ P λ − λᵀ e,  λ ≥ 0,   P = C Cᵀ,  e = C x₀ − d
//! x = x₀ − Cᵀ λ
//! ```
//!
//! The identity Hessian is what the whole-body controller needs (its variables are
//! orthonormal internal-force coordinates), and it makes every sweep O(r²) with no
//! factorization. Each coordinate step is exact; the sweeps stop when no multiplier moves
//! by more than `tol` (relative) or after `max_sweeps`. An infeasible set of constraints
//! makes λ grow without bound: [`QpStatus::converged`] is then false and x is the last
//! iterate (the caller decides). No allocation after [`Hildreth::new`].

use nalgebra::{DMatrix, DVector};

/// What the solver did.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct QpStatus {
    pub sweeps: usize,
    pub converged: bool,
    /// Number of active constraints (λ > 0) at the end.
    pub active: usize,
    /// Largest violation max(C x − d) at the end (≤ 0 when every constraint holds).
    pub max_violation: f64,
}

/// Workspace for problems with k variables and up to r constraints.
#[derive(Clone, Debug)]
pub struct Hildreth {
    pub k: usize,
    pub r: usize,
    p: DMatrix<f64>,
    e: DVector<f64>,
    /// The multipliers of the last solve (warm start of the next).
    pub lambda: DVector<f64>,
    pub max_sweeps: usize,
    pub tol: f64,
}

impl Hildreth {
    pub fn new(k: usize, r: usize) -> Self {
        Hildreth { k, r, p: DMatrix::zeros(r, r), e: DVector::zeros(r), lambda: DVector::zeros(r), max_sweeps: 500, tol: 1e-10 }
    }

    /// Solves the problem for the first `rows` rows of `c` (rows × k) and `d`; `x` holds
    /// x₀ on entry and the solution on exit. Warm-starts from the last multipliers.
    pub fn solve(&mut self, c: &DMatrix<f64>, d: &DVector<f64>, rows: usize, x: &mut DVector<f64>) -> QpStatus {
        let k = self.k;
        assert!(rows <= self.r && c.ncols() == k && x.len() == k && c.nrows() >= rows && d.len() >= rows, "Hildreth: dimensions");
        for i in 0..rows {
            let mut s = -d[i];
            for j in 0..k {
                s += c[(i, j)] * x[j];
            }
            self.e[i] = s;
            for l in 0..=i {
                let mut pij = 0.0;
                for j in 0..k {
                    pij += c[(i, j)] * c[(l, j)];
                }
                self.p[(i, l)] = pij;
                self.p[(l, i)] = pij;
            }
        }
        let mut st = QpStatus::default();
        let scale = (0..rows).map(|i| self.e[i].abs()).fold(1e-12, f64::max);
        for sweep in 0..self.max_sweeps {
            let mut change: f64 = 0.0;
            for i in 0..rows {
                let pii = self.p[(i, i)];
                if pii <= 0.0 {
                    continue;
                }
                let mut g = -self.e[i];
                for l in 0..rows {
                    g += self.p[(i, l)] * self.lambda[l];
                }
                let new = (self.lambda[i] - g / pii).max(0.0);
                change = change.max((new - self.lambda[i]).abs() * pii);
                self.lambda[i] = new;
            }
            st.sweeps = sweep + 1;
            if change <= self.tol * scale {
                st.converged = true;
                break;
            }
        }
        for i in 0..rows {
            let l = self.lambda[i];
            if l > 0.0 {
                st.active += 1;
                for j in 0..k {
                    x[j] -= c[(i, j)] * l;
                }
            }
        }
        st.max_violation = f64::NEG_INFINITY;
        for i in 0..rows {
            let mut s = -d[i];
            for j in 0..k {
                s += c[(i, j)] * x[j];
            }
            st.max_violation = st.max_violation.max(s);
        }
        st
    }

    /// Forgets the warm start.
    pub fn reset(&mut self) {
        self.lambda.fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// KKT conditions: stationarity x − x₀ + Cᵀλ = 0, primal and dual feasibility,
    /// complementary slackness — an independent check of optimality.
    #[test]
    fn hildreth_solution_satisfies_kkt() {
        let mut rng = Rng::new(7);
        for _ in 0..50 {
            let (k, r) = (4, 9);
            let c = DMatrix::from_fn(r, k, |_, _| rng.range(-1.0, 1.0));
            let d = DVector::from_fn(r, |_, _| rng.range(0.1, 1.0)); // x = 0 is feasible
            let x0 = DVector::from_fn(k, |_, _| rng.range(-3.0, 3.0));
            let mut x = x0.clone();
            let mut h = Hildreth::new(k, r);
            let st = h.solve(&c, &d, r, &mut x);
            assert!(st.converged);
            let stat = &x - &x0 + c.transpose() * &h.lambda;
            assert!(stat.norm() < 1e-8, "stationarity {}", stat.norm());
            let slack = &d - &c * &x;
            for i in 0..r {
                assert!(slack[i] > -1e-8 && h.lambda[i] >= 0.0);
                assert!((slack[i] * h.lambda[i]).abs() < 1e-7);
            }
        }
    }
}

/// An orthonormal basis of the orthogonal complement of range(B) in ℝⁿ, B (n × c): Gram–Schmidt
/// over the columns of P = I − B (BᵀB)⁻¹ Bᵀ, with `gram_chol` the Cholesky factor of BᵀB (c × c,
/// as [`super::cholesky`] leaves it). It fills the first columns of `z` (n × at most n − c) and
/// returns how many it found (z.ncols() when B has full column rank). The QPs of the
/// whole-body controller use it twice: Z, the internal forces (the complement of the
/// resultant's directions), and the null space of equality rows E (B = Eᵀ), which turns
/// `min ½‖x‖² s.t. E x = e, C x ≤ d` into an identity-Hessian problem in the complement.
/// `p` (n) and `r` (c) are scratch; no allocation.
pub fn orthonormal_complement(b: &DMatrix<f64>, gram_chol: &[f64], p: &mut [f64], r: &mut [f64], z: &mut DMatrix<f64>) -> usize {
    let (n, c, k) = (b.nrows(), b.ncols(), z.ncols());
    assert!(p.len() == n && r.len() == c && z.nrows() == n && gram_chol.len() == c * c, "orthonormal_complement: dimensions");
    let mut found = 0;
    for col in 0..n {
        if found == k {
            break;
        }
        // P e_col = e_col − B (BᵀB)⁻¹ B[col, :]ᵀ
        for j in 0..c {
            r[j] = b[(col, j)];
        }
        super::chol_solve(gram_chol, c, r);
        for i in 0..n {
            let mut s = if i == col { 1.0 } else { 0.0 };
            for j in 0..c {
                s -= b[(i, j)] * r[j];
            }
            p[i] = s;
        }
        for prev in 0..found {
            let dot: f64 = (0..n).map(|i| z[(i, prev)] * p[i]).sum();
            for i in 0..n {
                p[i] -= dot * z[(i, prev)];
            }
        }
        let nrm = p.iter().map(|x| x * x).sum::<f64>().sqrt();
        if nrm > 1e-6 {
            for i in 0..n {
                z[(i, found)] = p[i] / nrm;
            }
            found += 1;
        }
    }
    found
}
