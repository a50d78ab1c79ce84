//! The one factorization of the joint-space inertia matrix: sparse LTDL,
//! `A = Lᵀ D L` with L unit lower triangular and D diagonal
//! (Featherstone 2008, RBDA §6.5, Tables 6.3 and 6.4; R. Featherstone,
//! "Efficient factorization of the joint-space inertia matrix for branched
//! kinematic trees", IJRR 24(6), 2005; "Exploiting sparsity in
//! operational-space dynamics", IJRR 29(10), 2010).
//!
//! Because the dofs are numbered so that λ(k) < k, the factors have exactly the
//! branch-induced sparsity pattern of A: `L_ki ≠ 0` only for i an ancestor dof
//! of k. Factorization and solves walk the λ chains only, so they cost
//! O(Σ_k depth(k)²) and O(Σ_k depth(k)) instead of O(n³) and O(n²), and no
//! fill-in appears. Nothing here allocates after set-up.
//!
//! * The model's own A: [`super::crba`] → [`factor_mass_matrix`] (in place in
//!   `dd.ltdl`) → [`mass_matrix_factor`], an [`AFactor`] borrowing it,
//!   or the `mass_matrix_*` solves. A solve before the factorization of the
//!   current A returns an error.
//! * Any other A with the sparsity of a model's tree (a user's matrix, a
//!   test's): an owned [`Ltdl`], factored by the same kernel.
//!
//! [`AFactor`] carries the operations the task space needs (Featherstone 2010):
//! solves with A, L and Lᵀ, and the products with L⁻¹ on the sparsity pattern
//! that give J A⁻¹ Jᵀ = Y D⁻¹ Yᵀ (Y = J L⁻¹) and A⁻¹ Jᵀ M = L⁻¹ D⁻¹ Yᵀ M.

use super::{DynamicsData, DynamicsWorkspace};
use crate::error::{Error, Result};
use crate::model::Model;
use nalgebra::{DMatrix, Dyn, Matrix, Storage, StorageMut};
use std::ops::IndexMut;

/// λ(k) = none.
const NONE: usize = usize::MAX;

/// The λ array the factor of `data` uses (the one place it is read from).
#[inline]
fn dof_parent<'a>(model: &'a Model, _dd: &'a DynamicsData) -> &'a [usize] {
    &model.dof_parent
}

/// Factors `h` (n × n, lower triangle read) in place as Lᵀ D L (RBDA Table 6.3):
/// D on the diagonal, L strictly below it. Fails at the first pivot that is not
/// positive, returning (dof, pivot).
fn factor_in_place(h: &mut DMatrix<f64>, lambda: &[usize]) -> std::result::Result<(), (usize, f64)> {
    let n = lambda.len();
    let h = h.as_mut_slice(); // column-major: (r, c) at r + c n
    assert_eq!(h.len(), n * n);
    for k in (0..n).rev() {
        let hkk = h[k + k * n];
        if !(hkk > 0.0) {
            return Err((k, hkk));
        }
        let mut i = lambda[k];
        while i != NONE {
            let a = h[k + i * n] / hkk;
            let mut j = i;
            // SAFETY: i, j, k < n, so every index is < n² = h.len(): the λ chain holds dof
            // indices with λ(j) < j (Model's invariant, checked by the builder) and ends at NONE.
            // (The hot loop of the factorization: bounds checks here cost a third of it.)
            unsafe {
                let p = h.as_mut_ptr();
                let (pi, pk) = (p.add(i), p.add(k));
                while j != NONE {
                    let o = j * n;
                    *pi.add(o) -= a * *pk.add(o);
                    j = *lambda.get_unchecked(j);
                }
            }
            h[k + i * n] = a;
            i = lambda[i];
        }
    }
    Ok(())
}

/// Factors `A = Lᵀ D L` (RBDA Table 6.3) from `data.dynamics.mass_matrix`.
///
/// Needs [`super::crba`]. Writes `dd.ltdl` (D on the diagonal, L
/// strictly below it) and sets `dd.factorized`.
///
/// Errors: [`Error::Singular`] if a pivot `D_k` is not positive (A is not
/// positive definite: a massless subtree on a joint).
pub fn factor_mass_matrix(model: &Model, data: &mut impl DynamicsWorkspace) -> Result<()> {
    super::check_data(model, data)?;
    let DynamicsData { ltdl, mass_matrix, factorized, .. } = data.parts_mut().1;
    ltdl.as_mut_slice().copy_from_slice(mass_matrix.as_slice());
    *factorized = false;
    factor_in_place(ltdl, &model.dof_parent).map_err(|(k, hkk)| {
        Error::Singular(format!("mass matrix pivot {k} is {hkk:e}: A is not positive definite (a massless subtree on a joint)"))
    })?;
    *factorized = true;
    Ok(())
}

/// The factor of the model's A from the last [`factor_mass_matrix`], borrowed
/// from `data`. Errors if A was not factored since the last [`super::crba`].
pub fn mass_matrix_factor<'a>(model: &'a Model, data: &'a impl DynamicsWorkspace) -> Result<AFactor<'a>> {
    super::check_data(model, data)?;
    AFactor::of(model, data.parts().1)
}

fn check_factorized(model: &Model, data: &impl DynamicsWorkspace) -> Result<()> {
    mass_matrix_factor(model, data).map(|_| ())
}

fn check_len(model: &Model, what: &str, n: usize) -> Result<()> {
    if n != model.nv {
        return Err(Error::shape(what, format!("({},)", model.nv), format!("({n},)")));
    }
    Ok(())
}

/// `x ← A⁻¹ x` in place (nv entries). Needs [`factor_mass_matrix`].
pub fn mass_matrix_solve_in_place(model: &Model, data: &impl DynamicsWorkspace, x: &mut [f64]) -> Result<()> {
    let f = mass_matrix_factor(model, data)?;
    check_len(model, "x", x.len())?;
    f.solve(x);
    Ok(())
}

/// `X ← A⁻¹ X` in place for an nv × m matrix (column by column).
/// Needs [`factor_mass_matrix`].
pub fn mass_matrix_solve_matrix_in_place<S: StorageMut<f64, Dyn, Dyn>>(
    model: &Model,
    data: &impl DynamicsWorkspace,
    x: &mut Matrix<f64, Dyn, Dyn, S>,
) -> Result<()> {
    let f = mass_matrix_factor(model, data)?;
    check_len(model, "rows of X", x.nrows())?;
    for mut col in x.column_iter_mut() {
        f.solve(&mut col);
    }
    Ok(())
}

/// `x ← L⁻ᵀ x` with the LTDL factor (nv entries): with `y = L⁻ᵀ x`,
/// `xᵀ A⁻¹ x = yᵀ D⁻¹ y`, the route to `J A⁻¹ Jᵀ` that keeps sparsity.
/// Needs [`factor_mass_matrix`].
pub fn mass_matrix_lt_solve_in_place(model: &Model, data: &impl DynamicsWorkspace, x: &mut [f64]) -> Result<()> {
    let f = mass_matrix_factor(model, data)?;
    check_len(model, "x", x.len())?;
    f.solve_lt(x);
    Ok(())
}

/// `x ← L⁻¹ x` with the LTDL factor (nv entries). Needs [`factor_mass_matrix`].
pub fn mass_matrix_l_solve_in_place(model: &Model, data: &impl DynamicsWorkspace, x: &mut [f64]) -> Result<()> {
    let f = mass_matrix_factor(model, data)?;
    check_len(model, "x", x.len())?;
    f.solve_l(x);
    Ok(())
}

/// `D_k`, the k-th pivot of the factorization. Needs [`factor_mass_matrix`].
pub fn mass_matrix_d(data: &impl DynamicsWorkspace, k: usize) -> Result<f64> {
    let dd = data.parts().1;
    if !dd.factorized {
        return Err(Error::invalid("mass matrix factorization", "not computed for the current A"));
    }
    if k >= dd.ltdl.nrows() {
        return Err(Error::invalid("k", format!("pivot index {k} out of range (nv = {})", dd.ltdl.nrows())));
    }
    Ok(dd.ltdl[(k, k)])
}

/// Writes `A⁻¹` (nv × nv, full and symmetric) into `out`. Needs [`factor_mass_matrix`].
pub fn mass_matrix_inverse<S: StorageMut<f64, Dyn, Dyn>>(model: &Model, data: &impl DynamicsWorkspace, out: &mut Matrix<f64, Dyn, Dyn, S>) -> Result<()> {
    check_factorized(model, data)?;
    if out.nrows() != model.nv || out.ncols() != model.nv {
        return Err(Error::shape("out", format!("({0}, {0})", model.nv), format!("({}, {})", out.nrows(), out.ncols())));
    }
    out.fill(0.0);
    for k in 0..model.nv {
        out[(k, k)] = 1.0;
    }
    mass_matrix_solve_matrix_in_place(model, data, out)
}

/// A borrowed LTDL factorization `A = Lᵀ D L`: D on the diagonal of `ltdl`,
/// the unit lower-triangular L strictly below it, with the sparsity of the
/// tree walked through λ. From [`mass_matrix_factor`] (the model's A) or
/// [`Ltdl::view`] (any other A).
#[derive(Clone, Copy, Debug)]
pub struct AFactor<'a> {
    ltdl: &'a DMatrix<f64>,
    dof_parent: &'a [usize],
}

impl<'a> AFactor<'a> {
    /// The factor of the model's A held in a dynamics workspace (built for
    /// `model`), as [`mass_matrix_factor`] gives it from the whole `Data`; for
    /// callers that hold other parts of `Data` mutably meanwhile.
    /// Errors if A was not factored since the last [`super::crba`].
    pub fn of(model: &'a Model, dd: &'a DynamicsData) -> Result<Self> {
        if !dd.factorized {
            return Err(Error::invalid(
                "mass matrix factorization",
                "not computed for the current A: call dynamics::crba then dynamics::factor_mass_matrix first",
            ));
        }
        let dof_parent = dof_parent(model, dd);
        if dd.ltdl.nrows() != dof_parent.len() || dof_parent.len() != model.nv {
            return Err(Error::invalid("data", format!("this workspace was not built for model '{}' (nv = {})", model.name, model.nv)));
        }
        Ok(AFactor { ltdl: &dd.ltdl, dof_parent })
    }

    /// Number of dofs n.
    #[inline]
    pub fn n(&self) -> usize {
        self.dof_parent.len()
    }

    /// The pivot `D_k`.
    #[inline]
    pub fn d(&self, k: usize) -> f64 {
        self.ltdl[(k, k)]
    }

    /// The stored factors (n × n: D on the diagonal, L strictly below) and λ.
    pub fn parts(&self) -> (&'a DMatrix<f64>, &'a [usize]) {
        (self.ltdl, self.dof_parent)
    }

    /// `y ← L⁻ᵀ y` in place (solves Lᵀ x = y over the tree, leaves first; RBDA Table 6.4).
    #[inline]
    pub fn solve_lt<V: IndexMut<usize, Output = f64> + ?Sized>(&self, y: &mut V) {
        let (l, p) = (self.ltdl, self.dof_parent);
        for k in (0..self.n()).rev() {
            let yk = y[k];
            if yk == 0.0 {
                continue;
            }
            let mut i = p[k];
            while i != NONE {
                y[i] -= l[(k, i)] * yk;
                i = p[i];
            }
        }
    }

    /// `y ← L⁻¹ y` in place (solves L x = y, root first; RBDA Table 6.4).
    #[inline]
    pub fn solve_l<V: IndexMut<usize, Output = f64> + ?Sized>(&self, y: &mut V) {
        let (l, p) = (self.ltdl, self.dof_parent);
        for k in 0..self.n() {
            let mut s = y[k];
            let mut j = p[k];
            while j != NONE {
                s -= l[(k, j)] * y[j];
                j = p[j];
            }
            y[k] = s;
        }
    }

    /// `y ← A⁻¹ y = L⁻¹ D⁻¹ L⁻ᵀ y` in place.
    #[inline]
    pub fn solve<V: IndexMut<usize, Output = f64> + ?Sized>(&self, y: &mut V) {
        self.solve_lt(y);
        for k in 0..self.n() {
            y[k] /= self.ltdl[(k, k)];
        }
        self.solve_l(y);
    }

    /// `J A⁻¹ Jᵀ = Y D⁻¹ Yᵀ` with `Y = J L⁻¹` (Featherstone 2010, §4).
    ///
    /// `y` holds J (m × n, column-major) on entry and Y on return; `out` (m × m,
    /// column-major) receives J A⁻¹ Jᵀ. Y L = J is solved column by column from
    /// the leaves up; a zero column (a dof that, with its subtree, does not move
    /// the task) costs one scan. 6-D and 3-D tasks take a fixed-size path.
    #[inline]
    pub fn j_ainv_jt(&self, y: &mut [f64], m: usize, out: &mut [f64]) {
        match m {
            6 => self.j_ainv_jt_fixed::<6>(y, out),
            3 => self.j_ainv_jt_fixed::<3>(y, out),
            12 => self.j_ainv_jt_fixed::<12>(y, out),
            _ => self.j_ainv_jt_dyn(y, m, out),
        }
    }

    fn j_ainv_jt_dyn(&self, ys: &mut [f64], m: usize, ls: &mut [f64]) {
        let (l, p) = (self.ltdl, self.dof_parent);
        ls.fill(0.0);
        for k in (0..self.n()).rev() {
            let (lo, hi) = ys.split_at_mut(k * m);
            let yk = &hi[..m];
            if yk.iter().all(|&v| v == 0.0) {
                continue;
            }
            let mut i = p[k];
            while i != NONE {
                let lki = l[(k, i)];
                for (a, b) in lo[i * m..i * m + m].iter_mut().zip(yk) {
                    *a -= lki * b;
                }
                i = p[i];
            }
            // Λ⁻¹ += y_k y_kᵀ / D_k
            let dinv = 1.0 / l[(k, k)];
            for (lcol, &ykb) in ls.chunks_exact_mut(m).zip(yk) {
                let w = ykb * dinv;
                for (x, ya) in lcol.iter_mut().zip(yk) {
                    *x += ya * w;
                }
            }
        }
    }

    /// `y ← J L⁻¹` in place from `y` = J (m × n, column-major): the walk of
    /// [`Self::j_ainv_jt`] without forming J A⁻¹ Jᵀ (for callers that form their own
    /// products, e.g. with J A⁻¹ from [`Self::y_to_j_ainv`] next).
    pub fn j_linv(&self, y: &mut [f64], m: usize) {
        match m {
            3 => self.j_linv_fixed::<3>(y),
            6 => self.j_linv_fixed::<6>(y),
            9 => self.j_linv_fixed::<9>(y),
            12 => self.j_linv_fixed::<12>(y),
            _ => {
                let (l, p) = (self.ltdl.as_slice(), self.dof_parent);
                let n = self.n();
                for k in (0..n).rev() {
                    let (lo, hi) = y.split_at_mut(k * m);
                    let yk = &hi[..m];
                    let mut i = p[k];
                    while i != NONE {
                        let lki = l[k + i * n];
                        lo[i * m..i * m + m].iter_mut().zip(yk).for_each(|(a, b)| *a -= lki * b);
                        i = p[i];
                    }
                }
            }
        }
    }

    fn j_linv_fixed<const M: usize>(&self, ys: &mut [f64]) {
        type V<const M: usize> = nalgebra::SVector<f64, M>;
        let n = self.n();
        let (l, p) = (self.ltdl.as_slice(), self.dof_parent);
        for k in (0..n).rev() {
            let yk = V::<M>::from_column_slice(&ys[k * M..k * M + M]);
            if yk.iter().all(|&v| v == 0.0) {
                continue;
            }
            let mut i = p[k];
            while i != NONE {
                let lki = l[k + i * n];
                let yi = &mut ys[i * M..i * M + M];
                let mut v = V::<M>::from_column_slice(yi);
                v.axpy(-lki, &yk, 1.0);
                yi.copy_from_slice(v.as_slice());
                i = p[i];
            }
        }
    }

    /// [`Self::j_ainv_jt`] for a task dimension known at compile time: the same
    /// recursion on fixed-size columns, which the compiler unrolls.
    #[inline]
    fn j_ainv_jt_fixed<const M: usize>(&self, ys: &mut [f64], out: &mut [f64]) {
        type V<const M: usize> = nalgebra::SVector<f64, M>;
        self.j_linv_fixed::<M>(ys);
        let (n, l) = (self.n(), self.ltdl.as_slice());
        let mut acc = nalgebra::SMatrix::<f64, M, M>::zeros();
        for k in 0..n {
            let yk = V::<M>::from_column_slice(&ys[k * M..k * M + M]);
            // (the columns of the dofs that do not move the task stay zero in Y)
            if yk.iter().all(|&v| v == 0.0) {
                continue;
            }
            acc.ger(1.0 / l[k + k * n], &yk, &yk, 1.0);
        }
        out.copy_from_slice(acc.as_slice());
    }

    /// `y ← Y D⁻¹ L⁻ᵀ = J A⁻¹` in place, from `y` = Y = J L⁻¹ (m × n, column-major, as
    /// left by [`Self::j_ainv_jt`]): the thin product J A⁻¹ (the transpose of A⁻¹ Jᵀ) by
    /// one walk of the λ chains for all m rows, root first (w_k = y_k / D_k − Σ_{j ∈ λ*(k)}
    /// L_kj w_j, with y_k the column of dof k).
    pub fn y_to_j_ainv(&self, y: &mut [f64], m: usize) {
        match m {
            6 => self.y_to_j_ainv_fixed::<6>(y),
            3 => self.y_to_j_ainv_fixed::<3>(y),
            9 => self.y_to_j_ainv_fixed::<9>(y),
            12 => self.y_to_j_ainv_fixed::<12>(y),
            _ => self.y_to_j_ainv_dyn(y, m),
        }
    }

    fn y_to_j_ainv_dyn(&self, y: &mut [f64], m: usize) {
        let (l, p) = (self.ltdl, self.dof_parent);
        assert_eq!(y.len(), m * self.n());
        for k in 0..self.n() {
            let (lo, hi) = y.split_at_mut(k * m);
            let yk = &mut hi[..m];
            let dinv = 1.0 / l[(k, k)];
            yk.iter_mut().for_each(|x| *x *= dinv);
            let mut j = p[k];
            while j != NONE {
                let lkj = l[(k, j)];
                for (a, b) in yk.iter_mut().zip(&lo[j * m..j * m + m]) {
                    *a -= lkj * b;
                }
                j = p[j];
            }
        }
    }

    fn y_to_j_ainv_fixed<const M: usize>(&self, y: &mut [f64]) {
        type V<const M: usize> = nalgebra::SVector<f64, M>;
        let n = self.n();
        let (l, p) = (self.ltdl.as_slice(), self.dof_parent);
        assert_eq!(y.len(), M * n);
        for k in 0..n {
            let mut w = V::<M>::from_column_slice(&y[k * M..k * M + M]) / l[k + k * n];
            let mut j = p[k];
            while j != NONE {
                w.axpy(-l[k + j * n], &V::<M>::from_column_slice(&y[j * M..j * M + M]), 1.0);
                j = p[j];
            }
            y[k * M..k * M + M].copy_from_slice(w.as_slice());
        }
    }

    /// `X = A⁻¹ Jᵀ M = L⁻¹ D⁻¹ (Yᵀ M)` from `y` = Y = J L⁻¹ (m × n, as left by
    /// [`Self::j_ainv_jt`]) and `mm` = M (m × m); `out` is X (n × m), all
    /// column-major. With M = Λ this is Khatib's J̄ (Featherstone 2010, §5).
    pub fn ainv_jt_times(&self, y: &[f64], mm: &[f64], m: usize, out: &mut [f64]) {
        let n = self.n();
        for (c, mc) in mm.chunks_exact(m).enumerate() {
            let col = &mut out[c * n..(c + 1) * n];
            for (k, (v, yk)) in col.iter_mut().zip(y.chunks_exact(m)).enumerate() {
                let d: f64 = yk.iter().zip(mc).map(|(a, b)| a * b).sum();
                *v = d / self.ltdl[(k, k)];
            }
            self.solve_l(col);
        }
    }
}

/// An owned LTDL factorization, for an A that does not come from
/// [`super::crba`] (a user's matrix, a test's) but has the sparsity of a
/// model's tree. With the model's own A, use [`factor_mass_matrix`] and
/// [`mass_matrix_factor`].
#[derive(Clone, Debug)]
pub struct Ltdl {
    ltdl: DMatrix<f64>,
    dof_parent: Vec<usize>,
}

impl Ltdl {
    /// An empty factor for matrices of `model`'s size and tree (allocates).
    pub fn new(model: &Model) -> Self {
        let n = model.nv;
        Ltdl { ltdl: DMatrix::zeros(n, n), dof_parent: model.dof_parent.clone() }
    }

    pub fn view(&self) -> AFactor<'_> {
        AFactor { ltdl: &self.ltdl, dof_parent: &self.dof_parent }
    }

    /// Factors `a` (nv × nv, symmetric positive definite with the sparsity of
    /// the tree; its lower triangle is read) as Lᵀ D L (RBDA Table 6.3).
    /// Errors: the shape, a non-finite entry, a non-positive pivot ([`Error::Singular`]).
    pub fn factorize<S: Storage<f64, Dyn, Dyn>>(&mut self, a: &Matrix<f64, Dyn, Dyn, S>) -> Result<()> {
        let n = self.dof_parent.len();
        if a.nrows() != n || a.ncols() != n {
            return Err(Error::shape("A", format!("({n}, {n})"), format!("({}, {})", a.nrows(), a.ncols())));
        }
        for c in 0..n {
            for r in c..n {
                let x = a[(r, c)];
                if !x.is_finite() {
                    return Err(Error::NonFinite { what: "A".into(), index: r + n * c, value: x });
                }
                self.ltdl[(r, c)] = x;
            }
        }
        factor_in_place(&mut self.ltdl, &self.dof_parent)
            .map_err(|(k, d)| Error::Singular(format!("A is not positive definite (pivot {d:e} at dof {k})")))
    }
}
