//! Inverses of near-singular symmetric positive semi-definite matrices (in `task/`, a
//! task's Λ⁻¹ = J A⁻¹ Jᵀ): the damped, truncated and blended (SAI type-1) treatments,
//! with thresholds relative to the matrix's own scale after a per-unit-group
//! equilibration, and the report of the directions they changed. The analysis of a
//! Jacobian itself (rank, manipulability, lost directions) is [`super::singularity`].

use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};
use regular::{regular_factor, regular_factor_fixed};
#[cfg(test)]
use regular::{inverse_frobenius2, spectral_radius_bound, squared_spectral_bound};

/// The regular case: the proof that no treatment engages, and the factor of C.
#[path = "spd_regular.rs"]
mod regular;

/// How a near-singular symmetric positive semi-definite matrix M (m × m; in `task/`, the
/// task's Λ⁻¹ = J A⁻¹ Jᵀ) is inverted. Every threshold is **relative**: it is compared with the
/// ratios r_i = μ_i / max(μ_max, 1) of the eigenvalues of the unit-equilibrated C = S M S
/// (μ_i/μ_max when M is its own scale reference; see [`treated_spd_inverse`]), so a treatment
/// engages at the same configuration whatever the robot's size, mass or units. For M = J A⁻¹ Jᵀ, r_i = (σ_i/σ_max)² for the singular values of
/// the mass-weighted J A^{-1/2}: a ratio 10⁻⁴ is a condition number 100 of that Jacobian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpdTreatment {
    /// The singularity-robust inverse (Nakamura & Hanafusa 1986) on C: M⁻¹ ≈ S (C + k_e I)⁻¹ S,
    /// with the damping of [`super::inverse::Damping::Adaptive`] on the smallest ratio,
    /// k_e = k u (1 − (r_min/threshold)²) for r_min < threshold, else 0 (u = max(μ_max, 1)):
    /// continuous in the configuration, and the inverse of C bounded by 1/(k u) at r_min = 0.
    Damped { threshold: f64, k: f64 },
    /// The directions with r_i < threshold get no inverse at all (a hard cut).
    Truncated { threshold: f64 },
    /// SAI's type-1 treatment (Chong & Khatib, the SAI singularity handler): direction i keeps
    /// the fraction α_i = [`blend_weight`](r_i) of its inverse, 1 above `upper`, 0 at and below
    /// `lower`, smooth (C¹) between them; what is removed is left to the caller's nullspace.
    Blended { lower: f64, upper: f64 },
}

impl SpdTreatment {
    /// Checks the parameters: finite; thresholds ≥ 0; k > 0; 0 < lower < upper.
    /// (Inline: the accepted case is a few compares, which the treated inverses pay on every
    /// call; the error is made out of line.)
    #[inline]
    pub fn validate(&self) -> Result<()> {
        self.refusal().map_or(Ok(()), |r| Err(r.error()))
    }

    /// The first parameter that [`SpdTreatment::validate`] refuses.
    #[inline(always)]
    fn refusal(&self) -> Option<Refusal> {
        // (0 < x < ∞ rather than x > 0 && x.is_finite(): two compares, where LLVM turns
        // is_finite into a ~20-instruction classification of the bits)
        let positive = |x: f64| x > 0.0 && x < f64::INFINITY;
        let refuse = |what, value, must| Some(Refusal { what, value, must, bound: None });
        match *self {
            SpdTreatment::Damped { threshold, k } => {
                if !(0.0..f64::INFINITY).contains(&threshold) {
                    return refuse("damping threshold", threshold, "must be finite and non-negative (a ratio of eigenvalues)");
                }
                if !positive(k) {
                    return refuse("damping k", k, "must be finite and positive (relative to the largest eigenvalue)");
                }
            }
            SpdTreatment::Truncated { threshold } => {
                if !positive(threshold) {
                    return refuse("truncation threshold", threshold, "must be finite and positive (a ratio of eigenvalues)");
                }
            }
            SpdTreatment::Blended { lower, upper } => {
                if !positive(lower) {
                    return refuse("blend lower", lower, "must be finite and positive (a ratio of eigenvalues)");
                }
                if !(upper > lower && upper < f64::INFINITY) {
                    return Some(Refusal { what: "blend threshold (upper)", value: upper, must: "must be finite and above lower", bound: Some(lower) });
                }
            }
        }
        None
    }

    /// The ratio below which the treatment changes the inverse.
    pub fn engages_below(&self) -> f64 {
        match *self {
            SpdTreatment::Damped { threshold, .. } | SpdTreatment::Truncated { threshold } => threshold,
            SpdTreatment::Blended { upper, .. } => upper,
        }
    }
}

/// A parameter that [`SpdTreatment::validate`] refuses: its name, its value, what it must be
/// (and the bound it is compared with).
#[derive(Clone, Copy, Debug)]
struct Refusal {
    what: &'static str,
    value: f64,
    must: &'static str,
    bound: Option<f64>,
}

impl Refusal {
    #[cold]
    #[inline(never)]
    fn error(self) -> Error {
        let bound = self.bound.map_or(String::new(), |b| format!(" = {b}"));
        Error::invalid(self.what, format!("{}{bound}, got {}", self.must, self.value))
    }
}

/// The weight α(r) of [`SpdTreatment::Blended`]: 0 for r ≤ lower, 1 for r ≥ upper, and the
/// smoothstep 3t² − 2t³ of t = ln(r/lower) / ln(upper/lower) between (continuous with its
/// first derivative; logarithmic because ratios span decades).
pub fn blend_weight(r: f64, lower: f64, upper: f64) -> f64 {
    if r >= upper {
        1.0
    } else if r <= lower {
        0.0
    } else {
        let t = (r / lower).ln() / (upper / lower).ln();
        t * t * (3.0 - 2.0 * t)
    }
}

/// What [`treated_spd_inverse`] did.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SpdTreatmentReport {
    /// Whether the inverse differs from the plain one (a ratio below the engagement threshold).
    pub applied: bool,
    /// Number of directions with a ratio below the engagement threshold ("singular").
    pub singular: usize,
    /// Number of directions removed entirely (weight 0).
    pub dropped: usize,
    /// The smallest ratio μ_min/μ_max of the equilibrated matrix (1/condition number), when
    /// the eigen-decomposition was needed (None: every ratio is above the threshold).
    pub min_ratio: Option<f64>,
}

/// The workspace of [`treated_spd_inverse`] for m × m matrices, and the eigen-directions of
/// the last call by increasing ratio: unit vectors u_i (columns of `directions`, in M's
/// coordinates: uᵢᵀ M uᵢ is small for a singular direction, and M u = 0 at a singularity),
/// their ratios and the fraction of their inverse kept (`weights`: α_i, 1 or 0 when cut, or
/// μ_i/(μ_i + k_e) when damped). Allocates only in [`SpdTreatmentWork::new`].
#[derive(Clone, Debug)]
pub struct SpdTreatmentWork {
    /// S: the unit scale of each row (C = S M S).
    pub scale: DVector<f64>,
    c: DMatrix<f64>,
    vectors: DMatrix<f64>,
    values: DVector<f64>,
    order: Vec<usize>,
    pub directions: DMatrix<f64>,
    pub ratios: DVector<f64>,
    pub weights: DVector<f64>,
}

impl SpdTreatmentWork {
    pub fn new(m: usize) -> Self {
        SpdTreatmentWork {
            scale: DVector::zeros(m),
            c: DMatrix::zeros(m, m),
            vectors: DMatrix::zeros(m, m),
            values: DVector::zeros(m),
            order: (0..m).collect(),
            directions: DMatrix::identity(m, m),
            ratios: DVector::from_element(m, 1.0),
            weights: DVector::from_element(m, 1.0),
        }
    }
}

/// Relative size below which a diagonal entry of M counts as zero (a row of J that is zero).
const ZERO_DIAGONAL: f64 = 1e-30;

/// S: one scale per unit group (`groups[i]` is row i's group, e.g. 0 for linear and 1 for
/// angular rows; empty = one group), s_g = 1/√(mean of the reference diagonal `diag` over the
/// group), so that C = S M S is dimensionless and, inside a group, rotations of the axes
/// change nothing.
fn unit_scales(diag: &[f64], groups: &[u8], scale: &mut DVector<f64>) {
    let (m, scale) = (diag.len(), scale.as_mut_slice());
    let group = |i: usize| groups.get(i).copied().unwrap_or(0);
    let dmax = diag.iter().copied().fold(0.0f64, f64::max);
    let scale_of = |sum: f64, count: f64| {
        let mean = sum / count;
        if mean > ZERO_DIAGONAL * dmax && mean > 0.0 { 1.0 / mean.sqrt() } else { 0.0 }
    };
    // a frame task's layout, [0, 0, 0, 1, 1, 1] (linear rows, then angular): the two sums
    // of the general case below, in the same order
    if m == 6 && groups.len() >= 6 && groups[..6] == [0, 0, 0, 1, 1, 1] {
        let (a, b) = (scale_of(diag[0] + diag[1] + diag[2], 3.0), scale_of(diag[3] + diag[4] + diag[5], 3.0));
        scale[..3].fill(a);
        scale[3..6].fill(b);
        return;
    }
    // the usual layout, each group one run of rows in increasing order: one pass, the same
    // sums in the same order as below
    if (1..m).all(|i| group(i - 1) <= group(i)) {
        let mut start = 0;
        while start < m {
            let mut end = start + 1;
            while end < m && group(end) == group(start) {
                end += 1;
            }
            let sum: f64 = diag[start..end].iter().sum();
            let x = scale_of(sum, (end - start) as f64);
            scale[start..end].fill(x);
            start = end;
        }
        return;
    }
    for i in 0..m {
        let gi = group(i);
        // a group met before (the same as the row before in the usual layout) has its scale
        if let Some(k) = (0..i).rev().find(|&k| group(k) == gi) {
            scale[i] = scale[k];
            continue;
        }
        let (mut sum, mut count) = (0.0, 0.0);
        for (k, &d) in diag.iter().enumerate().skip(i) {
            if group(k) == gi {
                sum += d;
                count += 1.0;
            }
        }
        scale[i] = scale_of(sum, count);
    }
}

/// `out` = M⁻¹ under the treatment `t`, for M symmetric positive semi-definite (m × m, finite).
///
/// M is first equilibrated per unit group (`groups`, see [`SpdTreatmentWork`]): C = S M S with
/// S diagonal, and M⁻¹ = S C⁻¹ S. The scales come from the diagonal of a reference matrix
/// `reference` (m entries; None: M's own diagonal): the ratios are r_i = μ_i / max(μ_max, 1),
/// which is μ_i/μ_max when M is its own reference (its equilibrated diagonal has mean 1 per
/// group, so μ_max ≥ 1), and compares M with the reference otherwise — for a lower-priority
/// task, M is its Λ⁻¹ in the nullspace of the tasks above and the reference its own Λ⁻¹, so a
/// task the higher ones leave no room for is singular even when it has one row.
/// When one factorization of C shifted by its bounded spectrum proves that every ratio is at
/// or above `t.engages_below()` ([`no_ratio_below`](regular::no_ratio_below)), the result is the plain C⁻¹ (from the
/// Cholesky factor of C), unchanged. Otherwise C = Σ μ_i w_i w_iᵀ (tridiagonal QL for m = 6
/// and 3, Jacobi otherwise; see [`super::eigen`]) and
/// `out` = S (Σ f(μ_i) w_i w_iᵀ) S with f from the treatment; a zero group gets nothing.
/// Writes `out`, the workspace and its directions. Allocates nothing.
/// Errors: invalid parameters, shapes.
pub fn treated_spd_inverse(
    m_in: &DMatrix<f64>,
    reference: Option<&[f64]>,
    groups: &[u8],
    t: SpdTreatment,
    ws: &mut SpdTreatmentWork,
    out: &mut DMatrix<f64>,
) -> Result<SpdTreatmentReport> {
    t.validate()?;
    check_shapes(m_in, reference, ws, out, None)?;
    if equilibrate_and_factor(m_in, reference, groups, t.engages_below(), ws, out) {
        let m = m_in.nrows();
        let (l, o) = (ws.vectors.as_mut_slice(), out.as_mut_slice());
        match m {
            6 => super::cholesky::cholesky_inverse_kernel(&mut l[..36], 6, &mut o[..36]),
            3 => super::cholesky::cholesky_inverse_kernel(&mut l[..9], 3, &mut o[..9]),
            _ => super::cholesky::cholesky_inverse_kernel(l, m, o),
        }
        scale_both_sides(out, &ws.scale);
        return Ok(report_regular(ws));
    }
    treat_by_eigen(t, ws, out)
}

/// `x` ← M⁻¹ x with the treated inverse of [`treated_spd_inverse`] (the same M⁻¹, the same
/// report and workspace), without forming M⁻¹ in the regular case: there x ← S C⁻¹ S x by
/// the two triangular solves of the Cholesky factor of C that the proof of
/// [`no_ratio_below`](regular::no_ratio_below) leaves, and `inverse` is only scratch (its content is unspecified);
/// where a treatment may engage, `inverse` receives the treated M⁻¹ and x ← M⁻¹ x.
/// For a caller that needs M⁻¹ only applied to one vector (the one-task control tick's
/// Λ (F* − J̇q̇ − J q̈₀)). Allocates nothing. Errors: invalid parameters, shapes.
pub fn treated_spd_apply(
    m_in: &DMatrix<f64>,
    reference: Option<&[f64]>,
    groups: &[u8],
    t: SpdTreatment,
    ws: &mut SpdTreatmentWork,
    inverse: &mut DMatrix<f64>,
    x: &mut [f64],
) -> Result<SpdTreatmentReport> {
    t.validate()?;
    check_shapes(m_in, reference, ws, inverse, Some(x.len()))?;
    let m = m_in.nrows();
    if equilibrate_and_factor(m_in, reference, groups, t.engages_below(), ws, inverse) {
        let (s, l) = (ws.scale.as_slice(), ws.vectors.as_slice());
        for (xi, si) in x.iter_mut().zip(s) {
            *xi *= si;
        }
        match m {
            6 => super::cholesky::chol_solve_kernel(&l[..36], 6, &mut x[..6]),
            3 => super::cholesky::chol_solve_kernel(&l[..9], 3, &mut x[..3]),
            _ => super::cholesky::chol_solve_kernel(l, m, x),
        }
        for (xi, si) in x.iter_mut().zip(s) {
            *xi *= si;
        }
        return Ok(report_regular(ws));
    }
    let report = treat_by_eigen(t, ws, inverse)?;
    let tmp = ws.values.as_mut_slice(); // (the eigenvalues are not read after treat_by_eigen)
    tmp.copy_from_slice(x);
    let inv = inverse.as_slice();
    for (r, xr) in x.iter_mut().enumerate() {
        *xr = (0..m).map(|c| inv[c * m + r] * tmp[c]).sum();
    }
    Ok(report)
}

/// The shapes of the treated inverses: M, `out` and the workspace m × m, the reference and the
/// vector (if any) m. Inline: five compares on every call; the error out of line.
#[inline(always)]
fn check_shapes(m_in: &DMatrix<f64>, reference: Option<&[f64]>, ws: &SpdTreatmentWork, out: &DMatrix<f64>, x: Option<usize>) -> Result<()> {
    let m = m_in.nrows();
    if m_in.ncols() == m && out.shape() == (m, m) && ws.c.nrows() == m && reference.is_none_or(|r| r.len() == m) && x.is_none_or(|n| n == m) {
        return Ok(());
    }
    Err(shape_error(m_in, ws, out, x))
}

#[cold]
#[inline(never)]
fn shape_error(m_in: &DMatrix<f64>, ws: &SpdTreatmentWork, out: &DMatrix<f64>, x: Option<usize>) -> Error {
    let m = m_in.nrows();
    Error::shape(
        "treated inverse",
        format!("({m}, {m}) with a workspace, reference and vector for {m}"),
        format!("M {:?}, out {:?}, workspace {}, vector {x:?}", m_in.shape(), out.shape(), ws.c.nrows()),
    )
}

/// The common first steps of [`treated_spd_inverse`] and [`treated_spd_apply`]: S (from the
/// reference or M's own diagonal) and C = S M S into `ws.c`; then, when [`no_ratio_below`](regular::no_ratio_below)
/// proves that no treatment engages, the Cholesky factor of C into the lower triangle of
/// `ws.vectors` and true. `scratch` (m × m) is overwritten.
fn equilibrate_and_factor(m_in: &DMatrix<f64>, reference: Option<&[f64]>, groups: &[u8], tau: f64, ws: &mut SpdTreatmentWork, scratch: &mut DMatrix<f64>) -> bool {
    let m = m_in.nrows();
    match reference {
        Some(d) => unit_scales(d, groups, &mut ws.scale),
        None => {
            for i in 0..m {
                ws.values[i] = m_in[(i, i)];
            }
            let SpdTreatmentWork { values, scale, .. } = ws;
            unit_scales(values.as_slice(), groups, scale);
        }
    }
    let (s, a, c, l, sc) = (ws.scale.as_slice(), m_in.as_slice(), ws.c.as_mut_slice(), ws.vectors.as_mut_slice(), scratch.as_mut_slice());
    // 6-D and 3-D tasks: the kernels on buffers of a known size (unrolled, no bounds checks)
    match m {
        6 => regular_factor_fixed::<6>(s, a, c, l, tau),
        3 => regular_factor_fixed::<3>(s, a, c, l, tau),
        _ => regular_factor(s, a, c, l, sc, m, tau),
    }
}

fn scale_both_sides(out: &mut DMatrix<f64>, s: &DVector<f64>) {
    let m = out.nrows();
    let (o, s) = (out.as_mut_slice(), s.as_slice());
    for c in 0..m {
        for r in 0..m {
            o[c * m + r] *= s[r] * s[c];
        }
    }
}

/// The report of the fast path: no direction below the threshold (its eigen-directions are
/// not computed; `directions` become the axes with ratio and weight 1).
fn report_regular(ws: &mut SpdTreatmentWork) -> SpdTreatmentReport {
    let m = ws.ratios.len();
    let d = ws.directions.as_mut_slice();
    d.fill(0.0);
    for i in 0..m {
        d[i * m + i] = 1.0;
    }
    ws.ratios.as_mut_slice().fill(1.0);
    ws.weights.as_mut_slice().fill(1.0);
    SpdTreatmentReport { applied: false, singular: 0, dropped: 0, min_ratio: None }
}

/// The eigen path of [`treated_spd_inverse`] (reads `ws.c` and `ws.scale`).
fn treat_by_eigen(t: SpdTreatment, ws: &mut SpdTreatmentWork, out: &mut DMatrix<f64>) -> Result<SpdTreatmentReport> {
    let m = ws.c.nrows();
    let SpdTreatmentWork { scale, c, vectors, values, order, directions, ratios, weights } = ws;
    // 6-D and 3-D tasks: tridiagonal QL on stack arrays (a third of Jacobi's work, as accurate
    // relative to ‖C‖); other sizes: Jacobi (which destroys C, not needed afterwards)
    match m {
        6 => super::eigen::tridiagonal_ql_eigen::<6>(c.as_slice(), vectors.as_mut_slice(), values.as_mut_slice()),
        3 => super::eigen::tridiagonal_ql_eigen::<3>(c.as_slice(), vectors.as_mut_slice(), values.as_mut_slice()),
        _ => super::eigen::jacobi_eigen(c, vectors, values),
    }
    let (s, v, values) = (scale.as_slice(), vectors.as_slice(), values.as_slice());
    let (d, r, w) = (directions.as_mut_slice(), ratios.as_mut_slice(), weights.as_mut_slice());
    // (the same kernel with m known for the 6-D and 3-D tasks: unrolled, no bounds checks)
    Ok(match m {
        6 => assemble(t, 6, s, values, v, order, d, r, w, out.as_mut_slice()),
        3 => assemble(t, 3, s, values, v, order, d, r, w, out.as_mut_slice()),
        _ => assemble(t, m, s, values, v, order, d, r, w, out.as_mut_slice()),
    })
}

/// The rest of [`treat_by_eigen`] from the eigen-decomposition C = V diag(values) Vᵀ: the
/// treated inverse into `o` (m × m), the directions by increasing ratio, their ratios and
/// weights, and the report.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn assemble(
    t: SpdTreatment,
    m: usize,
    s: &[f64],
    values: &[f64],
    v: &[f64],
    order: &mut [usize],
    d: &mut [f64],
    ratios: &mut [f64],
    weights: &mut [f64],
    o: &mut [f64],
) -> SpdTreatmentReport {
    let (s, values, v, order, d, ratios, weights, o) = (&s[..m], &values[..m], &v[..m * m], &mut order[..m], &mut d[..m * m], &mut ratios[..m], &mut weights[..m], &mut o[..m * m]);
    let mu_max = values.iter().copied().fold(0.0f64, f64::max);
    let unit = mu_max.max(1.0);
    let ratio = |mu: f64| (mu / unit).max(0.0);
    let r_min = values.iter().map(|&mu| ratio(mu)).fold(1.0f64, f64::min);
    let k_e = match t {
        SpdTreatment::Damped { threshold, k } => super::inverse::Damping::Adaptive { k_max: k * unit, epsilon: threshold.max(f64::MIN_POSITIVE) }.k(r_min),
        _ => 0.0,
    };
    // f(μ): what the treated inverse of C has in place of 1/μ
    let inverse = |mu: f64| match t {
        SpdTreatment::Damped { .. } => if mu + k_e > 0.0 { 1.0 / (mu + k_e) } else { 0.0 },
        SpdTreatment::Truncated { threshold } => if ratio(mu) >= threshold && mu > 0.0 { 1.0 / mu } else { 0.0 },
        SpdTreatment::Blended { lower, upper } => if mu > 0.0 { blend_weight(ratio(mu), lower, upper) / mu } else { 0.0 },
    };
    // the kept fraction μ f(μ) of a direction's inverse
    let weight = |mu: f64| (mu.max(0.0) * inverse(mu)).min(1.0);
    let mut report = SpdTreatmentReport { applied: false, singular: 0, dropped: 0, min_ratio: Some(r_min) };
    // (on slices: column-major m × m, entry (r, c) at c·m + r)
    o.fill(0.0);
    for i in 0..m {
        let (mu, f) = (values[i], inverse(values[i]));
        if ratio(mu) < t.engages_below() {
            report.singular += 1;
        }
        if f == 0.0 {
            report.dropped += 1;
            continue;
        }
        let vi = &v[i * m..(i + 1) * m];
        for (b, ob) in o.chunks_exact_mut(m).enumerate() {
            let vb = vi[b] * f;
            for (oa, va) in ob.iter_mut().zip(vi) {
                *oa += va * vb;
            }
        }
    }
    // out = S (·) S
    for (c, oc) in o.chunks_exact_mut(m).enumerate() {
        for (r, x) in oc.iter_mut().enumerate() {
            *x *= s[r] * s[c];
        }
    }
    report.applied = report.singular > 0;
    // the directions by increasing ratio, in M's coordinates (u ∝ S w; a zero group's rows keep w)
    for (k, o) in order.iter_mut().enumerate() {
        *o = k;
    }
    order.sort_unstable_by(|&p, &q| values[p].total_cmp(&values[q]));
    for (col, &i) in order.iter().enumerate() {
        let (vi, dc) = (&v[i * m..(i + 1) * m], &mut d[col * m..(col + 1) * m]);
        let (mut norm, mut big) = (0.0, 0.0f64);
        for ((x, &w), &sr) in dc.iter_mut().zip(vi).zip(s) {
            *x = w * if sr > 0.0 { sr } else { 1.0 };
            norm += *x * *x;
            if x.abs() > big.abs() {
                big = *x;
            }
        }
        let f = (if big < 0.0 { -1.0 } else { 1.0 }) / norm.sqrt();
        for x in dc.iter_mut() {
            *x *= f;
        }
        ratios[col] = ratio(values[i]);
        weights[col] = weight(values[i]);
    }
    report
}

#[cfg(test)]
#[path = "spd_treatment_tests.rs"]
mod tests;
