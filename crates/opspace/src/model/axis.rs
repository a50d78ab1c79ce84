//! The axis classification of revolute and prismatic joints, the classification of the
//! joints' placement rotations, and the per-axis kernels that [`super::joint`] uses (cheap
//! forms for coordinate axes).

use crate::spatial::{rotation_sin_cos, Mat3, Vec3};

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

/// `R · Rot(axis, angle)` for a unit axis, cheap for coordinate axes.
#[inline(always)]
pub(crate) fn rotate_about(r: &Mat3, kind: AxisKind, axis: &Vec3, s: f64, c: f64) -> Mat3 {
    match kind {
        AxisKind::Z => {
            let (c0, c1) = (r.column(0), r.column(1));
            Mat3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, r.column(2).into_owned()])
        }
        AxisKind::Y => {
            let (c0, c2) = (r.column(0), r.column(2));
            Mat3::from_columns(&[c0 * c - c2 * s, r.column(1).into_owned(), c2 * c + c0 * s])
        }
        AxisKind::X => {
            let (c1, c2) = (r.column(1), r.column(2));
            Mat3::from_columns(&[r.column(0).into_owned(), c1 * c + c2 * s, c2 * c - c1 * s])
        }
        AxisKind::General => r * rotation_sin_cos(axis, s, c),
    }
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

/// How a joint's placement rotation `R_tree` multiplies a world rotation (`R · R_tree`, the
/// first factor of every forward-kinematics step): the identity (every Talos joint), a
/// rotation about a coordinate axis (URDF origins with one nonzero roll, pitch or yaw, such
/// as Panda's ±90° rolls: two column rotations, 12 flops instead of 45) or general.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlacementRotation {
    Identity,
    /// About X, Y or Z (never `AxisKind::General`), by the angle whose (sin, cos) are read
    /// from `R_tree` itself.
    About(AxisKind),
    General,
}

/// Classifies `r` exactly: the identity, or a rotation about a coordinate axis (the axis's
/// row and column are the unit vector and the 2 × 2 block is `[[c, −s], [s, c]]`, so that
/// the cheap product reproduces `R · r` with the same entries), else general.
pub(crate) fn classify_rotation(r: &Mat3) -> PlacementRotation {
    if *r == Mat3::identity() {
        return PlacementRotation::Identity;
    }
    for (k, kind) in [(0, AxisKind::X), (1, AxisKind::Y), (2, AxisKind::Z)] {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let unit = (0..3).all(|m| r[(k, m)] == f64::from(m == k) && r[(m, k)] == f64::from(m == k));
        if unit && r[(a, a)] == r[(b, b)] && r[(a, b)] == -r[(b, a)] {
            return PlacementRotation::About(kind);
        }
    }
    PlacementRotation::General
}

impl PlacementRotation {
    /// `r · r_tree`, where `self` classifies `r_tree`.
    #[inline(always)]
    pub(crate) fn after(self, r: &Mat3, r_tree: &Mat3) -> Mat3 {
        match self {
            PlacementRotation::Identity => *r,
            // Rot(e_k, α): (sin α, cos α) from the entries (b, a) and (a, a), a = k+1, b = k+2 (mod 3)
            PlacementRotation::About(k) => {
                let a = match k {
                    AxisKind::X => 1,
                    AxisKind::Y => 2,
                    _ => 0,
                };
                let b = (a + 1) % 3;
                rotate_about(r, k, &Vec3::zeros(), r_tree[(b, a)], r_tree[(a, a)])
            }
            PlacementRotation::General => r * r_tree,
        }
    }
}
