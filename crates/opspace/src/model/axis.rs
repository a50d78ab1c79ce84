//! The axis classification of revolute and prismatic joints, the classification of the
//! joints' placement rotations, and the per-axis kernels that [`super::joint`] uses (cheap
//! forms for coordinate axes).

use super::JointKind;
use crate::spatial::{rotation_sin_cos, Col3, Mat3, Vec3};
use nalgebra::ArrayStorage;

/// Which coordinate axis a revolute or prismatic axis is, for cheap kernels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AxisKind {
    X,
    Y,
    Z,
    General,
}

/// Classifies an axis as ±X, ±Y, ±Z (exactly) or general. Negative axes stay general.
pub(crate) fn classify_axis(axis: &Vec3) -> AxisKind {
    if axis.y == 0.0 && axis.z == 0.0 && axis.x == 1.0 {
        AxisKind::X
    } else if axis.x == 0.0 && axis.z == 0.0 && axis.y == 1.0 {
        AxisKind::Y
    } else if axis.x == 0.0 && axis.y == 0.0 && axis.z == 1.0 {
        AxisKind::Z
    } else {
        AxisKind::General
    }
}

/// `R · Rot(axis, angle)` for a unit axis, cheap for coordinate axes (two columns mixed,
/// [`mix`]).
#[inline(always)]
pub(crate) fn rotate_about(r: &Mat3, kind: AxisKind, axis: &Vec3, s: f64, c: f64) -> Mat3 {
    let m = &r.data.0;
    match kind {
        AxisKind::X => mix::<1, 2, 0>(&m[1], &m[2], &m[0], [1.0; 3], s, c),
        AxisKind::Y => mix::<2, 0, 1>(&m[2], &m[0], &m[1], [1.0; 3], s, c),
        AxisKind::Z => mix::<0, 1, 2>(&m[0], &m[1], &m[2], [1.0; 3], s, c),
        AxisKind::General => r * rotation_sin_cos(axis, s, c),
    }
}

/// The matrix whose columns A and B are `g_A ra c + g_B rb s` and `g_B rb c − g_A ra s`
/// and whose column K is `g_K rk` (g: signs ±1, exact): `[ra rb rk] · Rot(e_K, θ)` with the
/// columns put back in their places, for (A, B, K) = (K + 1, K + 2, K) mod 3. 12 products
/// and 6 sums on scalars, one product-and-sum deep after the inputs.
#[inline(always)]
pub(crate) fn mix<const A: usize, const B: usize, const K: usize>(ra: &[f64; 3], rb: &[f64; 3], rk: &[f64; 3], g: [f64; 3], s: f64, c: f64) -> Mat3 {
    let m = mix_columns::<A, B, K>(ra, rb, rk, g, s, c);
    Mat3::from_array_storage(ArrayStorage([m[0].array(), m[1].array(), m[2].array()]))
}

/// [`mix`]'s columns, each as a [`Col3`] (loaded and computed in the pieces in which the
/// forward pass stores them).
#[inline(always)]
pub(crate) fn mix_columns<const A: usize, const B: usize, const K: usize>(ra: &[f64; 3], rb: &[f64; 3], rk: &[f64; 3], g: [f64; 3], s: f64, c: f64) -> [Col3; 3] {
    let (ca, sa, cb, sb) = (g[0] * c, g[0] * s, g[1] * c, g[1] * s);
    let (ra, rb, rk) = (Col3::load(ra), Col3::load(rb), Col3::load(rk));
    let k = rk.scale(g[2]);
    let mut out = [k; 3];
    out[A] = ra.scale(ca).add(rb.scale(sb));
    out[B] = rb.scale(cb).sub(ra.scale(sa));
    out
}

/// The world direction `R a` of a joint axis `a` (R: the body's world rotation), a column
/// of R for a coordinate axis (the same numbers as `R a`, without the products).
#[inline(always)]
pub(crate) fn world_axis(r: &Mat3, kind: AxisKind, axis: &Vec3) -> Vec3 {
    match kind {
        AxisKind::X => r.column(0).into_owned(),
        AxisKind::Y => r.column(1).into_owned(),
        AxisKind::Z => r.column(2).into_owned(),
        AxisKind::General => r * axis,
    }
}

/// A column of a 3 × 3 matrix (an index that is known to be below 3, so that reading
/// the column by it needs no bounds check).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Column {
    C0 = 0,
    C1 = 1,
    C2 = 2,
}

/// How a joint's placement rotation `R_tree` multiplies a world rotation (`R · R_tree`, the
/// first factor of every forward-kinematics step): the identity (every Talos joint), a signed
/// permutation (URDF origins whose roll, pitch and yaw are multiples of 90°, such as all of
/// Panda's: columns of R copied with their signs, 0 flops instead of 45), a rotation about a
/// coordinate axis (one nonzero roll, pitch or yaw: two column rotations, 12 flops) or general.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlacementRotation {
    Identity,
    /// Column k of `R · R_tree` is column `cols[k]` of R times `sign[k]` (±1): `R_tree`'s
    /// column k is `sign[k] e_cols[k]` (to the round-off of its entries: [`classify_rotation`]).
    Permutation { cols: [Column; 3], sign: [f64; 3] },
    /// About X, Y or Z (never `AxisKind::General`) by the angle whose sine and cosine are
    /// `s`, `c` (read from `R_tree` itself, so that the cheap product has its entries).
    About { axis: AxisKind, s: f64, c: f64 },
    General,
}

/// The largest magnitude of an entry that [`classify_rotation`] takes for a zero of a signed
/// permutation: 4 · 2⁻⁵². The nearest doubles to 90°, 180° and 270° have cosines or sines
/// of 6.1e-17, 1.2e-16 and 1.8e-16, not 0, so that a URDF's `rpy="1.5707963267948966 0 0"`
/// gives an entry 6.1e-17 where the rotation meant has 0, and roll-pitch-yaw products of
/// such angles (or fixed joints merged into one placement) sums of a few of them (up to
/// 3.7e-16 for the 216 combinations of multiples of 90°). Dropping them changes
/// `R · R_tree` by at most √2 · 4 · 2⁻⁵² = 1.3e-15 per column (R orthonormal), the size of
/// the round-off of composing a few such products. A rotation by an angle 2e-15 or more
/// away from every multiple of 90° has an entry above it: it is not a permutation.
pub(crate) const PERMUTATION_ZERO: f64 = 4.0 * f64::EPSILON;

/// Classifies `r`: the identity (exactly); a signed permutation (each column one entry
/// exactly ±1, the others at most [`PERMUTATION_ZERO`] in magnitude; for such a matrix the
/// column copy is `R · r` whatever the rows, so nothing else is asked); a rotation about a coordinate axis (exactly: the axis's
/// row and column are the unit vector and the 2 × 2 block is `[[c, −s], [s, c]]`, so that
/// the cheap product reproduces `R · r` with the same entries); else general.
pub(crate) fn classify_rotation(r: &Mat3) -> PlacementRotation {
    if *r == Mat3::identity() {
        return PlacementRotation::Identity;
    }
    if let Some((cols, sign)) = signed_permutation(r) {
        return PlacementRotation::Permutation { cols, sign };
    }
    for (k, axis) in [(0, AxisKind::X), (1, AxisKind::Y), (2, AxisKind::Z)] {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let unit = (0..3).all(|m| r[(k, m)] == f64::from(m == k) && r[(m, k)] == f64::from(m == k));
        if unit && r[(a, a)] == r[(b, b)] && r[(a, b)] == -r[(b, a)] {
            // Rot(e_k, α): (sin α, cos α) are the entries (b, a) and (a, a)
            return PlacementRotation::About { axis, s: r[(b, a)], c: r[(a, a)] };
        }
    }
    PlacementRotation::General
}

/// `r`'s columns as `sign[k] e_cols[k]` (see [`classify_rotation`]), if they are of that form.
fn signed_permutation(r: &Mat3) -> Option<([Column; 3], [f64; 3])> {
    let (mut cols, mut sign) = ([Column::C0; 3], [1.0; 3]);
    for k in 0..3 {
        let col = r.column(k);
        let m = (0..3).find(|&m| col[m].abs() == 1.0)?;
        if !(0..3).all(|n| n == m || col[n].abs() <= PERMUTATION_ZERO) {
            return None;
        }
        cols[k] = [Column::C0, Column::C1, Column::C2][m];
        sign[k] = col[m];
    }
    Some((cols, sign))
}

/// How [`super::Joint::transform_after`] composes a joint onto its parent, derived from the
/// joint's kind, axis class and placement class (by [`step`], when the joint is made).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Step {
    /// A revolute or continuous joint about e_K (K = 0, 1, 2 for X, Y, Z) whose placement
    /// rotation is the identity or a signed permutation: column j of `o_R_λ · R_tree` is
    /// column `cols[j]` of `o_R_λ` times `sign[j]`, and `R_J` mixes two of those columns
    /// ([`mix`]), so that `o_R_i` is one product-and-sum deep after `o_R_λ`.
    Revolute { axis: AxisKind, cols: [Column; 3], sign: [f64; 3] },
    /// The same with the identity placement rotation (`cols` = 0, 1, 2, `sign` = 1: nothing
    /// to read from the joint).
    RevoluteUnplaced { axis: AxisKind },
    /// Any other joint: the kind's own formulas.
    Other,
}

/// The placement's translation `t` by its zeros, for `R t` in the forward-kinematics step:
/// zero (no product), along one coordinate axis (`R t` = column k of R times t_k: 3
/// products instead of 9; the same numbers, the other products being exact zeros), or general.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Offset {
    Zero,
    Along(Column, f64),
    General,
}

/// The [`Offset`] class of `t`.
pub(crate) fn classify_offset(t: &Vec3) -> Offset {
    let mut nonzero = (0..3).filter(|&k| t[k] != 0.0);
    match (nonzero.next(), nonzero.next()) {
        (None, _) => Offset::Zero,
        (Some(k), None) => Offset::Along([Column::C0, Column::C1, Column::C2][k], t[k]),
        _ => Offset::General,
    }
}

impl Offset {
    /// `r t + o`, where `self` classifies `t`.
    #[inline(always)]
    pub(crate) fn apply(self, r: &Mat3, t: &Vec3, o: &Vec3) -> Col3 {
        match self {
            Offset::Zero => Col3::load(&o.data.0[0]),
            Offset::Along(k, tk) => Col3::load(&o.data.0[0]).add(Col3::load(&r.data.0[k as usize]).scale(tk)),
            Offset::General => Col3::load(&(r * t + o).data.0[0]),
        }
    }
}

/// The [`Step`] of a joint of kind `kind` (axis class `axis`) with placement class `placement`.
pub(crate) fn step(kind: &JointKind, axis: AxisKind, placement: PlacementRotation) -> Step {
    let revolute = matches!(kind, JointKind::Revolute { .. } | JointKind::Continuous { .. }) && axis != AxisKind::General;
    match placement {
        PlacementRotation::Identity if revolute => Step::RevoluteUnplaced { axis },
        PlacementRotation::Permutation { cols, sign } if revolute => Step::Revolute { axis, cols, sign },
        _ => Step::Other,
    }
}

impl PlacementRotation {
    /// `r · r_tree`, where `self` classifies `r_tree`.
    #[inline(always)]
    pub(crate) fn after(self, r: &Mat3, r_tree: &Mat3) -> Mat3 {
        match self {
            PlacementRotation::Identity => *r,
            PlacementRotation::Permutation { cols, sign } => {
                let m = &r.data.0;
                let col = |k: usize| {
                    let (c, g) = (&m[cols[k] as usize], sign[k]);
                    [c[0] * g, c[1] * g, c[2] * g]
                };
                Mat3::from_array_storage(ArrayStorage([col(0), col(1), col(2)]))
            }
            PlacementRotation::About { axis, s, c } => rotate_about(r, axis, &Vec3::zeros(), s, c),
            PlacementRotation::General => r * r_tree,
        }
    }
}
