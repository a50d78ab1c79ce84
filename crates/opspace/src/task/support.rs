//! Support-consistent (whole-body) operational-space quantities: a floating-base robot
//! held by supports (docs/whole_body.md §1–3; Park & Khatib, ICRA 2006; Sentis, Park &
//! Khatib, T-RO 2010).
//!
//! ```text
//! A q̈ + b + g + J_sᵀ f_s = Uᵀ Γ,   J_s q̈ + J̇_s q̇ = 0
//! Λ_s = (J_s A⁻¹ J_sᵀ)⁻¹,  J̄_s = (J_s A⁻¹)ᵀ Λ_s,  N_s = I − J̄_s J_s
//! f_s = J̄_sᵀ (τ − b − g) + Λ_s J̇_s q̇         (reaction forces of a generalized force τ = UᵀΓ)
//! Ā⁻¹ := N_s A⁻¹ = A⁻¹ N_sᵀ = A⁻¹ − J̄_s (J_s A⁻¹)   (symmetric, rank n − m_s)
//! q̈ = Ā⁻¹ (τ − b − g) − J̄_s J̇_s q̇
//! Λ*⁻¹ = J Ā⁻¹ Jᵀ,  J̄* = Ā⁻¹ Jᵀ Λ*,  μ* = J̄*ᵀ b − Λ* (J̇q̇ − J J̄_s J̇_s q̇),  p* = J̄*ᵀ g
//! ```
//!
//! f_s is the wrench the robot applies on its supports; the ground's on the robot is −f_s.
//! Λ_s comes from [`super::dynamics`] applied to the stacked support Jacobian (no second
//! implementation). No n × n matrix is formed on the path of a control tick
//! ([`support_quantities`], [`constrained_inertia`]): Ā⁻¹ is applied to thin matrices as
//! Ā⁻¹ Jᵀ = Z − J̄_s (J G_s)ᵀ, with Z = A⁻¹ Jᵀ = ((J L⁻¹) D⁻¹ L⁻ᵀ)ᵀ by the LTDL factor
//! (one walk of the tree for the m rows, [`AFactor::y_to_j_ainv`]) and G_s = A⁻¹ J_sᵀ kept
//! from the supports. [`support_dynamics`] adds the explicit N_s and Ā⁻¹ for analysis.

use super::dynamics::{coriolis_and_gravity, invert_lambda, lambda_inverse, Regularization, Regularized, TaskDynamics};
use crate::dynamics::AFactor;
use crate::linalg::gemm_small;
use crate::error::{check_vector, Error, Result};
use nalgebra::{DMatrix, DVector, Dyn, Matrix, Storage};

/// The supports' quantities, with their workspace.
#[derive(Clone, Debug)]
pub struct SupportDynamics {
    /// Number of support rows m_s and of dofs n.
    pub ms: usize,
    pub n: usize,
    /// Λ_s, J̄_s (and μ_s, p_s, N_s from [`support_dynamics`] only) of the stacked supports.
    pub support: TaskDynamics,
    /// G_s = A⁻¹ J_sᵀ (n × m_s).
    pub ainv_jst: DMatrix<f64>,
    /// Ā⁻¹ = N_s A⁻¹ (n × n): written by [`support_dynamics`] only (analysis).
    pub a_bar_inv: DMatrix<f64>,
    /// −J̄_s J̇_s q̇ (n): the acceleration the supports' J̇q̇ causes.
    pub qdd_support: DVector<f64>,
    /// Λ_s J̇_s q̇ (m_s).
    pub lambda_h: DVector<f64>,
}

impl SupportDynamics {
    pub fn new(ms: usize, n: usize) -> Self {
        SupportDynamics {
            ms,
            n,
            support: TaskDynamics::new(ms, n),
            ainv_jst: DMatrix::zeros(n, ms),
            a_bar_inv: DMatrix::zeros(n, n),
            qdd_support: DVector::zeros(n),
            lambda_h: DVector::zeros(ms),
        }
    }
}

/// Λ_s, G_s = A⁻¹ J_sᵀ, J̄_s, −J̄_s J̇_s q̇ and Λ_s J̇_s q̇ of the supports `js` (m_s × n), `hs` = J̇_s q̇:
/// what a control tick needs (no n × n product).
///
/// Reads the factor of A. Writes `out.support.{y, lambda_inv, lambda, jbar, status}`,
/// `ainv_jst`, `qdd_support`, `lambda_h`. Errors: shapes, non-finite input, supports whose
/// Λ_s⁻¹ is singular (redundant supports: [`Error::Singular`]).
pub fn support_quantities<S: Storage<f64, Dyn, Dyn>>(factor: &AFactor, js: &Matrix<f64, Dyn, Dyn, S>, hs: &[f64], out: &mut SupportDynamics) -> Result<()> {
    let (ms, n) = (out.ms, out.n);
    if js.nrows() != ms || js.ncols() != n {
        return Err(Error::shape("support Jacobian", format!("({ms}, {n})"), format!("({}, {})", js.nrows(), js.ncols())));
    }
    check_vector("J̇_s q̇", hs, ms)?;
    let sd = &mut out.support;
    lambda_inverse(factor, js, sd)?;
    invert_lambda(Regularization::None, sd).map_err(|e| match e {
        Error::Singular(_) => Error::Singular("the supports' J_s A⁻¹ J_sᵀ is singular: two supports hold the same directions".into()),
        e => e,
    })?;
    // G_s = (Y_s D⁻¹ L⁻ᵀ)ᵀ (with out.support.nullspace as scratch: it is not formed here)
    let ws = &mut sd.nullspace.as_mut_slice()[..ms * n];
    ws.copy_from_slice(sd.y.as_slice());
    factor.y_to_j_ainv(ws, ms);
    transpose_into(ws, ms, out.ainv_jst.as_mut_slice());
    // J̄_s = G_s Λ_s, column by column
    for c in 0..ms {
        let col = &mut sd.jbar.as_mut_slice()[c * n..(c + 1) * n];
        col.fill(0.0);
        for r in 0..ms {
            axpy(col, sd.lambda[(r, c)], &out.ainv_jst.as_slice()[r * n..(r + 1) * n]);
        }
    }
    let hsv = nalgebra::DVectorView::from_slice(hs, ms);
    out.lambda_h.gemv(1.0, &sd.lambda, &hsv, 0.0);
    out.qdd_support.gemv(-1.0, &sd.jbar, &hsv, 0.0);
    Ok(())
}

/// Everything of [`support_quantities`], and μ_s, p_s (from b, g (n)), N_s =
/// I − J̄_s J_s and Ā⁻¹ = A⁻¹ − J̄_s J_s A⁻¹ formed explicitly ([`explicit_projections`]):
/// for analysis. Writes every field of `out`.
pub fn support_dynamics<S: Storage<f64, Dyn, Dyn>>(
    factor: &AFactor,
    js: &Matrix<f64, Dyn, Dyn, S>,
    hs: &[f64],
    b: &[f64],
    g: &[f64],
    out: &mut SupportDynamics,
) -> Result<()> {
    support_quantities(factor, js, hs, out)?;
    coriolis_and_gravity(hs, b, g, &mut out.support)?;
    explicit_projections(factor, js, out);
    Ok(())
}

/// N_s = I − J̄_s J_s into `out.support.nullspace` and Ā⁻¹ = A⁻¹ − J̄_s (J_s A⁻¹) (n solves,
/// symmetrized) into `out.a_bar_inv`, from what [`support_quantities`] wrote for the same
/// `js` and factor. O(n² m_s): for analysis.
pub fn explicit_projections<S: Storage<f64, Dyn, Dyn>>(factor: &AFactor, js: &Matrix<f64, Dyn, Dyn, S>, out: &mut SupportDynamics) {
    let n = out.n;
    out.support.nullspace.fill_with_identity();
    gemm_small(&mut out.support.nullspace, -1.0, &out.support.jbar, js, 1.0);
    out.a_bar_inv.fill_with_identity();
    for c in 0..n {
        factor.solve(&mut out.a_bar_inv.as_mut_slice()[c * n..(c + 1) * n]);
    }
    gemm_small(&mut out.a_bar_inv, -1.0, &out.support.jbar, &out.ainv_jst.transpose(), 1.0);
    for i in 0..n {
        for j in 0..i {
            let s = 0.5 * (out.a_bar_inv[(i, j)] + out.a_bar_inv[(j, i)]);
            out.a_bar_inv[(i, j)] = s;
            out.a_bar_inv[(j, i)] = s;
        }
    }
}

/// The reaction forces f_s = J̄_sᵀ (τ − b − g) + Λ_s J̇_s q̇ (m_s; the robot on its
/// supports) of the generalized force `tau` (n), `bg` = b + g (n). Reads what
/// [`support_quantities`] wrote.
pub fn reaction_forces(sd: &SupportDynamics, tau: &[f64], bg: &[f64], out: &mut DVector<f64>) -> Result<()> {
    let n = sd.n;
    check_vector("tau", tau, n)?;
    check_vector("b + g", bg, n)?;
    for (r, o) in out.iter_mut().enumerate() {
        let col = &sd.support.jbar.as_slice()[r * n..(r + 1) * n];
        *o = sd.lambda_h[r] + col.iter().zip(tau.iter().zip(bg)).map(|(j, (t, x))| j * (t - x)).sum::<f64>();
    }
    Ok(())
}

/// The support-consistent Λ*⁻¹ = J Ā⁻¹ Jᵀ, Λ* (with the regularization), J̄* = Ā⁻¹ Jᵀ Λ*,
/// μ* and p* of a task `j` (m × n, J̇q̇ `jdot_v`). Reads the factor and what
/// [`support_quantities`] wrote. Writes `out.lambda_inv`, `lambda`, `jbar`, `mu`, `p`,
/// `status`; `out.y` holds J Ā⁻¹ (m × n) afterwards. For a task of a hierarchy pass
/// J_{k|p} = J_k N*_{p(k)} as `j` and compute its force from (F*, q̈_free) as the
/// whole-body controller does.
#[allow(clippy::too_many_arguments)]
pub fn contact_consistent_task(
    factor: &AFactor,
    sd: &SupportDynamics,
    j: &DMatrix<f64>,
    jdot_v: &[f64],
    b: &[f64],
    g: &[f64],
    reg: Regularization,
    out: &mut TaskDynamics,
) -> Result<Regularized> {
    let st = constrained_inertia(factor, sd, j, reg, out)?;
    let (m, n) = (out.m, out.n);
    check_vector("J̇q̇", jdot_v, m)?;
    check_vector("b", b, n)?;
    check_vector("g", g, n)?;
    // μ* = J̄*ᵀ b − Λ* (J̇q̇ + J q̈_s), q̈_s = −J̄_s J̇_s q̇;  p* = J̄*ᵀ g
    for r in 0..m {
        let mut acc = jdot_v[r];
        for k in 0..n {
            acc += j[(r, k)] * sd.qdd_support[k];
        }
        out.p[r] = acc; // (temporarily: J̇q̇ + J q̈_s)
    }
    for r in 0..m {
        let (mut sb, mut lh) = (0.0, 0.0);
        for k in 0..n {
            sb += out.jbar[(k, r)] * b[k];
        }
        for c in 0..m {
            lh += out.lambda[(r, c)] * out.p[c];
        }
        out.mu[r] = sb - lh;
    }
    for r in 0..m {
        out.p[r] = (0..n).map(|k| out.jbar[(k, r)] * g[k]).sum();
    }
    Ok(st)
}

/// Λ*⁻¹ = J Ā⁻¹ Jᵀ, Λ*, J̄* = Ā⁻¹ Jᵀ Λ* of the task `j` (m × n); `out.y` = J Ā⁻¹.
///
/// Thin (no n × n product): Y = J L⁻¹ and Z = A⁻¹ Jᵀ = (Y D⁻¹ L⁻ᵀ)ᵀ through the factor,
/// X = Ā⁻¹ Jᵀ = Z − J̄_s Pᵀ with P = J G_s (m × m_s), Λ*⁻¹ = J X (symmetrized),
/// J̄* = X Λ*. Cost O(m (Σ depth + n m_s + n m)). Reads the factor and what
/// [`support_quantities`] wrote.
pub fn constrained_inertia(factor: &AFactor, sd: &SupportDynamics, j: &DMatrix<f64>, reg: Regularization, out: &mut TaskDynamics) -> Result<Regularized> {
    let (m, n, ms) = (out.m, out.n, sd.ms);
    if j.nrows() != m || j.ncols() != n || n != sd.n || factor.n() != n {
        return Err(Error::shape("task Jacobian", format!("({m}, {})", sd.n), format!("({}, {})", j.nrows(), j.ncols())));
    }
    if ms > n {
        return Err(Error::invalid("supports", format!("{ms} support rows on {n} dofs")));
    }
    // out.y: J → Y = J L⁻¹ (J A⁻¹ Jᵀ in out.lambda_inv, unused) → J A⁻¹; out.jbar = Z
    out.y.copy_from(j);
    factor.j_ainv_jt(out.y.as_mut_slice(), m, out.lambda_inv.as_mut_slice());
    factor.y_to_j_ainv(out.y.as_mut_slice(), m);
    let (jv, y, x) = (j.as_slice(), out.y.as_mut_slice(), out.jbar.as_mut_slice());
    transpose_into(y, m, x);
    // X = Z − J̄_s Pᵀ, P[c, r] = J[c, :] G_s[:, r] (J row c: stride m)
    for r in 0..ms {
        let g = &sd.ainv_jst.as_slice()[r * n..(r + 1) * n];
        let jbs = &sd.support.jbar.as_slice()[r * n..(r + 1) * n];
        for c in 0..m {
            let pcr: f64 = jv[c..].iter().step_by(m).zip(g).map(|(a, b)| a * b).sum();
            x[c * n..(c + 1) * n].iter_mut().zip(jbs).for_each(|(xk, sk)| *xk -= pcr * sk);
        }
    }
    // Λ*⁻¹ = J X, symmetric up to round-off: its two triangles averaged; out.y = Xᵀ
    let dot = |r: usize, c: usize| -> f64 { jv[r..].iter().step_by(m).zip(&x[c * n..(c + 1) * n]).map(|(a, b)| a * b).sum() };
    for r in 0..m {
        for c in 0..=r {
            let s = 0.5 * (dot(r, c) + dot(c, r));
            out.lambda_inv[(r, c)] = s;
            out.lambda_inv[(c, r)] = s;
        }
    }
    transpose_into(x, n, y);
    let st = invert_lambda(reg, out)?;
    // J̄* = X Λ* = (J Ā⁻¹)ᵀ Λ*
    let xt = out.y.as_slice();
    for c in 0..m {
        let lc = &out.lambda.as_slice()[c * m..(c + 1) * m];
        for (k, o) in out.jbar.as_mut_slice()[c * n..(c + 1) * n].iter_mut().enumerate() {
            *o = xt[k * m..(k + 1) * m].iter().zip(lc).map(|(a, b)| a * b).sum();
        }
    }
    Ok(st)
}

/// X = Ā⁻¹ Jᵀ (n × m) and the Gram matrix G = J Ā⁻¹ Jᵀ (m × m, symmetric) of a stack of
/// task rows `j` (m × n; `jt` its transpose), with what [`support_quantities`] wrote: the
/// products a whole strict-priority hierarchy needs, in one walk of the tree for all its
/// rows. J A⁻¹ = (J L⁻¹) D⁻¹ L⁻ᵀ through the factor, X₀ = (J A⁻¹)ᵀ, Pᵀ = G_sᵀ Jᵀ (m_s × m),
/// X = X₀ − J̄_s Pᵀ, G = J X; every product on contiguous columns. `y` (m × n) is scratch,
/// `pt` holds Pᵀ afterwards. O(m (Σ depth + n m_s + n m)); allocates nothing.
#[allow(clippy::too_many_arguments)]
pub fn constrained_products(
    factor: &AFactor,
    sd: &SupportDynamics,
    j: &DMatrix<f64>,
    jt: &DMatrix<f64>,
    y: &mut DMatrix<f64>,
    pt: &mut DMatrix<f64>,
    x: &mut DMatrix<f64>,
    g: &mut DMatrix<f64>,
) -> Result<()> {
    let (m, n, ms) = (j.nrows(), sd.n, sd.ms);
    if j.ncols() != n || factor.n() != n || jt.shape() != (n, m) {
        return Err(Error::shape("task Jacobian", format!("(m, {n})"), format!("({}, {})", j.nrows(), j.ncols())));
    }
    if y.shape() != (m, n) || pt.shape() != (ms, m) || x.shape() != (n, m) || g.shape() != (m, m) {
        return Err(Error::shape("constrained products workspace", format!("m = {m}, n = {n}, m_s = {ms}"), "other sizes".to_string()));
    }
    if m == 0 {
        return Ok(());
    }
    y.copy_from(j);
    factor.j_linv(y.as_mut_slice(), m);
    factor.y_to_j_ainv(y.as_mut_slice(), m);
    transpose_into(y.as_slice(), m, x.as_mut_slice());
    let (gs, jbs) = (sd.ainv_jst.as_slice(), sd.support.jbar.as_slice());
    for c in 0..m {
        let jc = &jt.as_slice()[c * n..(c + 1) * n];
        let xc = &mut x.as_mut_slice()[c * n..(c + 1) * n];
        for r in 0..ms {
            let p = dot(&gs[r * n..(r + 1) * n], jc);
            pt[(r, c)] = p;
            axpy(xc, -p, &jbs[r * n..(r + 1) * n]);
        }
    }
    // G = J X is symmetric (J Ā⁻¹ Jᵀ): its lower triangle, mirrored
    for b in 0..m {
        let xb = &x.as_slice()[b * n..(b + 1) * n];
        for a in b..m {
            let s = dot(&jt.as_slice()[a * n..(a + 1) * n], xb);
            g[(a, b)] = s;
            g[(b, a)] = s;
        }
    }
    Ok(())
}

/// a · b (four partial sums: vectorized).
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    let mut acc = [0.0; 4];
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

/// y += alpha x.
pub(crate) fn axpy(y: &mut [f64], alpha: f64, x: &[f64]) {
    y.iter_mut().zip(x).for_each(|(a, b)| *a += alpha * b);
}

/// `out` ← the transpose of `a` (column-major with `rows` rows; `out` as long as `a`).
fn transpose_into(a: &[f64], rows: usize, out: &mut [f64]) {
    let cols = a.len() / rows;
    for (c, col) in a.chunks_exact(rows).enumerate() {
        for (r, &v) in col.iter().enumerate() {
            out[c + r * cols] = v;
        }
    }
}

/// J* = J \overline{U N_s} = J Ā⁻¹ Uᵀ Φ*⁺ (m × (n − 6)), Φ* = U Ā⁻¹ Uᵀ (U: the joints after
/// the six base dofs), the support-consistent task Jacobian of Park & Khatib (2006) and
/// Sentis (2007): Γ = J*ᵀ F is the actuator torque that acts as Jᵀ F on the supported
/// robot. Φ*⁺ by a symmetric eigendecomposition keeping its n − m_s largest eigenvalues
/// (its rank when the supports hold the base). Reads Ā⁻¹ as [`support_dynamics`] wrote it.
/// Allocates: for analysis, not for a tick.
pub fn support_consistent_jacobian<S: Storage<f64, Dyn, Dyn>>(sd: &SupportDynamics, j: &Matrix<f64, Dyn, Dyn, S>) -> Result<DMatrix<f64>> {
    let n = sd.n;
    if n <= 6 || j.ncols() != n {
        return Err(Error::shape("task Jacobian", format!("(m, {n}) on a floating base"), format!("({}, {})", j.nrows(), j.ncols())));
    }
    let na = n - 6;
    let mut phi = sd.a_bar_inv.view((6, 6), (na, na)).into_owned();
    let mut v = DMatrix::zeros(na, na);
    let mut w = DVector::zeros(na);
    crate::linalg::jacobi_eigen(&mut phi, &mut v, &mut w);
    let rank = n - sd.ms;
    let mut order: Vec<usize> = (0..na).collect();
    order.sort_by(|&a, &b| w[b].partial_cmp(&w[a]).unwrap_or(std::cmp::Ordering::Equal));
    let mut pinv = DMatrix::zeros(na, na);
    for &i in order.iter().take(rank) {
        if w[i] <= 0.0 {
            return Err(Error::Singular("Φ* = U N_s A⁻¹ Uᵀ has fewer than n − m_s positive eigenvalues: the supports do not hold the base".into()));
        }
        let col = v.column(i);
        pinv += col * col.transpose() / w[i];
    }
    // J Ā⁻¹ Uᵀ = the last n − 6 columns of J Ā⁻¹
    let jab = j * &sd.a_bar_inv;
    Ok(jab.columns(6, na) * pinv)
}
