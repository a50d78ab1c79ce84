//! ∂A/∂q analytically, the Christoffel symbols of A, the notes' C(q) and B(q),
//! and a Coriolis matrix C(q, q̇) with `C q̇ = b` and `Ȧ − 2C` skew-symmetric.
//!
//! # ∂A/∂q
//! From the CRBA form `A_cd = S_dᵀ I^c_i S_c` (world coordinates, i the body of
//! c, d on the path from the root to c; see [`super::crba`]). Moving dof k by
//! ε moves the subtree of its body K rigidly by the world screw `S_k`: a motion
//! vector S fixed in that subtree changes by `S_k × S`, an inertia by
//! `S_k ×* I − I (S_k ×)`. Since `S_dᵀ I S_c` is invariant under a rigid motion
//! of all three, only these cases survive:
//!
//! ```text
//! body(c) in subtree(K), body(d) strictly above K:  ∂_k A_cd = −(S_k × S_d)ᵀ I^c_{body(c)} S_c
//! body(c), body(d) both strictly above K:          ∂_k A_cd = S_dᵀ (S_k ×* I^c_K S_c − I^c_K (S_k × S_c))
//! ```
//!
//! and every other entry is zero (O(n³) for the whole tensor).
//!
//! # Floating joints: derivatives along the velocity basis
//! A floating joint's velocity coordinates are not time derivatives of
//! coordinates: the base's `v = [linear, angular]` in body axes are components
//! along the left-invariant vector fields `X_k` of SE(3). Here `∂/∂q_k` of a
//! floating dof means the derivative along `X_k` (the curve `q ⊕ ε e_k` of
//! [`crate::Model::integrate`]). These fields do not commute,
//! `[X_a, X_b] = X_{e_a × e_b}`, so the Christoffel symbols of the metric A in
//! this frame get the Lie-bracket terms of Koszul's formula:
//!
//! ```text
//! Γ_{i,kj} = ½ (∂_k a_ji + ∂_j a_ki − ∂_i a_kj
//!               + ⟨[X_k, X_j], X_i⟩ − ⟨[X_k, X_i], X_j⟩ − ⟨[X_j, X_i], X_k⟩),   ⟨X_a, X_b⟩ = a_ab
//! ```
//!
//! (`Γ_{i,kj} = ⟨∇_{X_k} X_j, X_i⟩`). The Christoffel symbols returned,
//! `b_ijk = ½ (Γ_{i,jk} + Γ_{i,kj})`, are symmetric in j, k, give
//! `b = Σ_jk b_ijk q̇_j q̇_k`, and reduce to the notes'
//! `b_ijk = ½(∂a_ij/∂q_k + ∂a_ik/∂q_j − ∂a_jk/∂q_i)` when there is no floating
//! joint. The Coriolis matrix is `C_ij = Σ_k Γ_{i,kj} q̇_k` (for a fixed base,
//! `Σ_k b_ijk q̇_k`); metric compatibility makes `Ȧ − 2C` skew-symmetric.
//! (For a single free body this gives `b = v ×* I v`, Euler's gyroscopic term,
//! although A is constant.)
//!
//! These are reference functions: they allocate their results.

use super::crba;
use super::DynamicsWorkspace;
use crate::error::Result;
use crate::model::Model;
use crate::spatial::Force;
use nalgebra::{DMatrix, DVector};

/// A dense n × n × n array, row-major: `[(i, j, k)]` is at `data[(i n + j) n + k]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Tensor3 {
    pub n: usize,
    pub data: Vec<f64>,
}

impl Tensor3 {
    pub fn zeros(n: usize) -> Self {
        Tensor3 { n, data: vec![0.0; n * n * n] }
    }
    #[inline]
    fn at(&self, i: usize, j: usize, k: usize) -> usize {
        (i * self.n + j) * self.n + k
    }
    /// The n × n slice `[(i, ·, ·)]` as a matrix.
    pub fn matrix(&self, i: usize) -> DMatrix<f64> {
        DMatrix::from_fn(self.n, self.n, |j, k| self[(i, j, k)])
    }
}

impl std::ops::Index<(usize, usize, usize)> for Tensor3 {
    type Output = f64;
    #[inline]
    fn index(&self, (i, j, k): (usize, usize, usize)) -> &f64 {
        &self.data[self.at(i, j, k)]
    }
}

impl std::ops::IndexMut<(usize, usize, usize)> for Tensor3 {
    #[inline]
    fn index_mut(&mut self, (i, j, k): (usize, usize, usize)) -> &mut f64 {
        let a = self.at(i, j, k);
        &mut self.data[a]
    }
}

/// `∂A/∂q`: `[(k, i, j)] = ∂a_ij/∂q_k` (floating dofs: along the velocity basis).
///
/// Reads `q`; runs [`crba`] first (writes what it writes, `A` in
/// `data.dynamics.mass_matrix`).
pub fn mass_matrix_derivatives(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64]) -> Result<Tensor3> {
    crba(model, data, q)?;
    let nv = model.nv;
    let dd = data.parts().1;
    let (s, ic) = (&dd.s, &dd.ic);
    let mut out = Tensor3::zeros(nv);
    let mut above = Vec::with_capacity(nv);
    let mut below = Vec::with_capacity(nv);
    for k in 0..nv {
        let kb = model.dof_body[k];
        let jk = &model.joints[kb];
        above.clear();
        let mut d = model.dof_parent[jk.idx_v];
        while d != usize::MAX {
            above.push(d);
            d = model.dof_parent[d];
        }
        below.clear();
        for b in kb..model.nbodies() {
            if model.is_ancestor(kb, b) {
                let jb = &model.joints[b];
                below.extend(jb.idx_v..jb.idx_v + jb.nv);
            }
        }
        let sk = s[k];
        for &c in &below {
            let f = ic[model.dof_body[c]].apply(&s[c]);
            for &d in &above {
                let val = -sk.cross(&s[d]).dot(&f);
                out[(k, c, d)] = val;
                out[(k, d, c)] = val;
            }
        }
        let ick = &ic[kb];
        for &c in &above {
            let g = sk.cross_force(&ick.apply(&s[c])) - ick.apply(&sk.cross(&s[c]));
            for &d in &above {
                out[(k, d, c)] = s[d].dot(&g);
            }
        }
    }
    Ok(out)
}

/// `⟨[X_a, X_b], X_c⟩`: nonzero only for dofs a, b of one multi-dof joint. The bracket of
/// the body-fixed fields of two columns of S is the field of `S_a × S_b`, whose
/// coordinates in the joint's basis are `Sᵀ (S_a × S_b)` (orthonormal columns).
fn bracket_term(model: &Model, a_mat: &DMatrix<f64>, a: usize, b: usize, c: usize) -> f64 {
    let body = model.dof_body[a];
    let j = &model.joints[body];
    if model.dof_body[b] != body || j.nv < 2 {
        return 0.0;
    }
    let m = j.kind.local_column(a - j.idx_v).cross(&j.kind.local_column(b - j.idx_v));
    let mut coords = [0.0; 6];
    j.kind.project(&Force { ang: m.ang, lin: m.lin }, &mut coords);
    (0..j.nv).map(|l| coords[l] * a_mat[(j.idx_v + l, c)]).sum()
}

/// The connection coefficients `[(i, k, j)] = Γ_{i,kj} = ⟨∇_{X_k} X_j, X_i⟩`.
fn connection(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64]) -> Result<Tensor3> {
    let da = mass_matrix_derivatives(model, data, q)?;
    let n = model.nv;
    let a = &data.parts().1.mass_matrix;
    let has_multi_dof = model.joints.iter().any(|j| j.nv > 1);
    let mut g = Tensor3::zeros(n);
    for i in 0..n {
        for k in 0..n {
            for j in 0..n {
                let mut v = da[(k, j, i)] + da[(j, k, i)] - da[(i, k, j)];
                if has_multi_dof {
                    v += bracket_term(model, a, k, j, i) - bracket_term(model, a, k, i, j) - bracket_term(model, a, j, i, k);
                }
                g[(i, k, j)] = 0.5 * v;
            }
        }
    }
    Ok(g)
}

/// The Christoffel symbols `[(i, j, k)] = b_ijk` (symmetric in j, k), with
/// `b(q, q̇)_i = Σ_jk b_ijk q̇_j q̇_k`; see the module doc for floating joints.
///
/// Reads `q`; runs [`crba`] (writes what it writes).
pub fn christoffel_symbols(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64]) -> Result<Tensor3> {
    let g = connection(model, data, q)?;
    let n = model.nv;
    let mut b = Tensor3::zeros(n);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                b[(i, j, k)] = 0.5 * (g[(i, j, k)] + g[(i, k, j)]);
            }
        }
    }
    Ok(b)
}

/// The Coriolis matrix `C(q, q̇)_ij = Σ_k Γ_{i,kj} q̇_k` (= `Σ_k b_ijk q̇_k` for a
/// fixed base): `C q̇ = b(q, q̇)` and `Ȧ − 2C` is skew-symmetric.
///
/// Reads `q`, `v`; runs [`crba`] (writes what it writes).
pub fn coriolis_matrix(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64], v: &[f64]) -> Result<DMatrix<f64>> {
    model.check_v("v", v)?;
    let g = connection(model, data, q)?;
    let n = model.nv;
    Ok(DMatrix::from_fn(n, n, |i, j| (0..n).map(|k| g[(i, k, j)] * v[k]).sum()))
}

/// The notes' `C(q)` (n × n): `C_ij = b_i,jj`, the centrifugal coefficients,
/// so that `C(q)[q̇²]` with `[q̇²] = (q̇_1², …, q̇_n²)`.
pub fn christoffel_c(b: &Tensor3) -> DMatrix<f64> {
    DMatrix::from_fn(b.n, b.n, |i, j| b[(i, j, j)])
}

/// The notes' `B(q)` (n × n(n−1)/2): `B_i,(jk) = 2 b_i,jk` for j < k, columns
/// in the notes' order (1,2), (1,3), …, (1,n), (2,3), …, (n−1,n), so that
/// `b = C(q)[q̇²] + B(q)[q̇q̇]` with [`pair_products`].
pub fn christoffel_b(b: &Tensor3) -> DMatrix<f64> {
    let n = b.n;
    let m = n * n.saturating_sub(1) / 2;
    let mut out = DMatrix::zeros(n, m);
    let mut col = 0;
    for j in 0..n {
        for k in j + 1..n {
            for i in 0..n {
                out[(i, col)] = 2.0 * b[(i, j, k)];
            }
            col += 1;
        }
    }
    out
}

/// `[q̇q̇] = (q̇_1 q̇_2, q̇_1 q̇_3, …, q̇_{n−1} q̇_n)`, in the order of [`christoffel_b`].
pub fn pair_products(v: &[f64]) -> Result<DVector<f64>> {
    crate::error::check_finite("v", v)?;
    let n = v.len();
    let mut out = Vec::with_capacity(n * n.saturating_sub(1) / 2);
    for j in 0..n {
        for k in j + 1..n {
            out.push(v[j] * v[k]);
        }
    }
    Ok(DVector::from_vec(out))
}
