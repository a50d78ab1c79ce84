//! Joint kinds and **the one joint calculation** that every algorithm calls.
//!
//! A joint `i` places its body in the parent body by `X_tree · X_J(q_i)` and moves it
//! with the velocity `S_i q̇_i` (Featherstone, RBDA §4.4). Everything that depends on
//! the kind of a joint is written here, once: the joint transform, the motion subspace
//! S and its products (`S x` in body or world axes, `Sᵀ f`, the columns of S for the
//! Jacobians), and, in `joint_config.rs`, the configuration-space operations (neutral,
//! random, integrate, difference, normalize, `q̇ = G(q) v`). The recursive algorithms loop
//! over the tree and call these; none of them matches on [`JointKind`].
//!
//! Adding a joint kind means: a variant of [`JointKind`], its `nq`/`nv`/name, and one
//! arm in each `match` of this file and of `joint_config.rs` (the compiler lists them). For example a ball joint
//! (`q = λ`, four scalar-first Euler parameters, `v = ω` in the child's axes, nq = 4,
//! nv = 3) has `X_J = (R(λ), 0)`, the body-axes columns `S = [e_k; 0]` (angular),
//! integrates by `λ ← λ ⊗ exp(ω dt)` and differences by `log(R0ᵀ R1)`, exactly the
//! angular half of [`JointKind::Floating`].
//!
//! Revolute and prismatic joints about a coordinate axis use cheap kernels
//! ([`AxisKind`]); every function here is `#[inline(always)]` or `#[inline]` so that the
//! algorithms' loops stay monomorphic.

pub use super::axis::{AxisKind, Column, PlacementRotation};
pub(crate) use super::axis::{classify_axis, classify_rotation};
use super::axis::{classify_offset, mix_columns, step, Offset, Step};
use super::axis::{rotate_about, world_axis};
use crate::error::{Error, Result};
use crate::spatial::{quat_to_rot, Col3, Force, Motion, Transform, Vec3};

/// The columns of the identity permutation.
const IDENTITY_COLS: [Column; 3] = [Column::C0, Column::C1, Column::C2];

/// The kind of a joint (one closed enum).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// Rotation about a unit axis (joint frame); nq = nv = 1, with limits.
    Revolute { axis: Vec3 },
    /// Rotation about a unit axis without limits; nq = nv = 1 (an angle).
    Continuous { axis: Vec3 },
    /// Translation along a unit axis; nq = nv = 1.
    Prismatic { axis: Vec3 },
    /// Rigid attachment; no coordinates.
    Fixed,
    /// Free motion of a floating base: `q = [p (3), λ (4, scalar-first)]`,
    /// `v = [linear, angular]` in the base frame; nq = 7, nv = 6.
    Floating,
    /// Spherical joint: `q = λ` (4, scalar-first Euler parameters), `v = ω` in the
    /// child's axes; nq = 4, nv = 3. The rotational half of [`JointKind::Floating`].
    Ball,
}

impl JointKind {
    pub fn nq(&self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Floating => 7,
            JointKind::Ball => 4,
            _ => 1,
        }
    }
    pub fn nv(&self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Floating => 6,
            JointKind::Ball => 3,
            _ => 1,
        }
    }
    /// The kind's name (URDF's joint type names).
    pub fn name(&self) -> &'static str {
        match self {
            JointKind::Revolute { .. } => "revolute",
            JointKind::Continuous { .. } => "continuous",
            JointKind::Prismatic { .. } => "prismatic",
            JointKind::Fixed => "fixed",
            JointKind::Floating => "floating",
            JointKind::Ball => "ball",
        }
    }
    /// The kind named `name` (the inverse of [`JointKind::name`]), with `axis` for the
    /// kinds that have one; `None` for an unknown name.
    pub fn from_name(name: &str, axis: Vec3) -> Option<JointKind> {
        Some(match name {
            "revolute" => JointKind::Revolute { axis },
            "continuous" => JointKind::Continuous { axis },
            "prismatic" => JointKind::Prismatic { axis },
            "fixed" => JointKind::Fixed,
            "floating" => JointKind::Floating,
            "ball" => JointKind::Ball,
            _ => return None,
        })
    }
    /// The axis of a revolute, continuous or prismatic joint.
    #[inline]
    pub fn axis(&self) -> Option<Vec3> {
        match *self {
            JointKind::Revolute { axis } | JointKind::Continuous { axis } | JointKind::Prismatic { axis } => Some(axis),
            JointKind::Fixed | JointKind::Floating | JointKind::Ball => None,
        }
    }
    /// Whether the joint turns by one angle (revolute or continuous): the joints whose
    /// transform takes `(sin q_i, cos q_i)`.
    #[inline(always)]
    pub fn is_rotation(&self) -> bool {
        matches!(self, JointKind::Revolute { .. } | JointKind::Continuous { .. })
    }
    /// Whether the kind has finite position limits to read from a description
    /// (revolute and prismatic joints).
    pub fn has_position_limits(&self) -> bool {
        matches!(self, JointKind::Revolute { .. } | JointKind::Prismatic { .. })
    }
    /// The same kind with its axis made unit; an error naming the joint if the axis is
    /// zero or not finite.
    pub fn with_unit_axis(&self, joint: &str) -> Result<JointKind> {
        let unit = |axis: Vec3| {
            let n = axis.norm();
            if !n.is_finite() || n < 1e-12 {
                return Err(Error::InvalidModel(format!("joint '{joint}': axis {:?} is zero or not finite", axis.as_slice())));
            }
            Ok(axis / n)
        };
        Ok(match *self {
            JointKind::Revolute { axis } => JointKind::Revolute { axis: unit(axis)? },
            JointKind::Continuous { axis } => JointKind::Continuous { axis: unit(axis)? },
            JointKind::Prismatic { axis } => JointKind::Prismatic { axis: unit(axis)? },
            k @ (JointKind::Fixed | JointKind::Floating | JointKind::Ball) => k,
        })
    }
    /// Which coordinate axis the kind's axis is (General for kinds without an axis).
    pub fn axis_kind(&self) -> AxisKind {
        self.axis().map_or(AxisKind::General, |a| classify_axis(&a))
    }

    /// Column `k` of the motion subspace S in body axes. A floating joint's dof order is
    /// `[linear (3), angular (3)]`. The columns are orthonormal for every kind, so the
    /// coordinates of a motion `m` in the span of S are `Sᵀ m` ([`JointKind::project`]).
    #[inline(always)]
    pub fn local_column(&self, k: usize) -> Motion {
        match *self {
            JointKind::Revolute { axis } | JointKind::Continuous { axis } => Motion { ang: axis, lin: Vec3::zeros() },
            JointKind::Prismatic { axis } => Motion { ang: Vec3::zeros(), lin: axis },
            JointKind::Floating => {
                let mut e = Vec3::zeros();
                e[k % 3] = 1.0;
                if k < 3 {
                    Motion { ang: Vec3::zeros(), lin: e }
                } else {
                    Motion { ang: e, lin: Vec3::zeros() }
                }
            }
            JointKind::Ball => {
                let mut e = Vec3::zeros();
                e[k] = 1.0;
                Motion { ang: e, lin: Vec3::zeros() }
            }
            JointKind::Fixed => Motion::zero(),
        }
    }
}

impl JointKind {
    /// `Sᵀ f` (body axes) into `out[..nv]`. Also the coordinates of a motion in the span
    /// of S (pass it as a force with the same components: the columns are orthonormal).
    #[inline(always)]
    pub fn project(&self, f: &Force, out: &mut [f64]) {
        match *self {
            JointKind::Revolute { axis } | JointKind::Continuous { axis } => out[0] = axis.dot(&f.ang),
            JointKind::Prismatic { axis } => out[0] = axis.dot(&f.lin),
            JointKind::Floating => {
                out[..3].copy_from_slice(f.lin.as_slice());
                out[3..6].copy_from_slice(f.ang.as_slice());
            }
            JointKind::Ball => out[..3].copy_from_slice(f.ang.as_slice()),
            JointKind::Fixed => {}
        }
    }
}

/// A moving joint and the body it carries.
#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Axis classification of `kind`'s axis (General for floating joints).
    pub axis_kind: AxisKind,
    /// Placement of the joint frame in the parent body frame (Featherstone's X_tree).
    pub placement: Transform,
    /// Classification of `placement.rot` (set with it, as `axis_kind` with `kind`).
    pub placement_rotation: PlacementRotation,
    /// How `transform_after` composes the joint (from `kind`, `axis_kind` and
    /// `placement_rotation`: [`Joint::new`], [`Joint::set_placement`]).
    pub(crate) step: Step,
    /// The class of `placement.trans` (set with it).
    pub(crate) offset: Offset,
    /// First index of this joint's coordinates in q and in v.
    pub idx_q: usize,
    pub idx_v: usize,
    pub nq: usize,
    pub nv: usize,
}

impl Joint {
    /// A joint of kind `kind` (unit axis) placed by `placement` in its parent, whose
    /// coordinates start at `idx_q` in q and `idx_v` in v; the classifications of its axis
    /// and placement are made here, once.
    pub(crate) fn new(name: &str, kind: JointKind, placement: Transform, idx_q: usize, idx_v: usize) -> Joint {
        let (axis_kind, placement_rotation) = (kind.axis_kind(), classify_rotation(&placement.rot));
        let step = step(&kind, axis_kind, placement_rotation);
        let offset = classify_offset(&placement.trans);
        Joint { name: name.to_string(), kind, axis_kind, placement, placement_rotation, step, offset, idx_q, idx_v, nq: kind.nq(), nv: kind.nv() }
    }

    /// Replaces the placement, with its classifications.
    #[cfg(test)]
    pub(crate) fn set_placement(&mut self, placement: Transform) {
        *self = Joint::new(&self.name, self.kind, placement, self.idx_q, self.idx_v);
    }

    /// The joint axis (unit) for revolute, continuous and prismatic joints, zero otherwise.
    #[inline]
    pub fn axis(&self) -> Vec3 {
        self.kind.axis().unwrap_or_else(Vec3::zeros)
    }

    /// `(X_tree · X_J(q), oM_λ · X_tree · X_J(q))`: the body's pose in its parent and in the
    /// world, given the parent's world pose. The world rotation is composed as
    /// `(o_R_λ · R_tree) · R_J`: a revolute joint about a coordinate axis whose `R_tree` is
    /// the identity (every Talos joint) or a signed permutation (every Panda joint: URDF
    /// origins in multiples of 90°) reads two columns of `o_R_λ` (with their signs) and
    /// mixes them by (sin q, cos q) ([`Step::Revolute`]: 12 products, one product-and-sum
    /// deep after the parent), instead of `o_R_λ · (R_tree · R_J)` (two general 3 × 3
    /// products); other placements are applied by their class ([`PlacementRotation`]).
    /// Same result to round-off.
    #[inline(always)]
    pub fn transform_after(&self, parent: &Transform, q: &[f64]) -> (Transform, Transform) {
        let (s, c) = self.angle(q).sin_cos();
        self.transform_after_sin_cos(parent, q, s, c)
    }

    /// The joint's angle in `q` for a revolute or continuous joint, 0 for other kinds
    /// (whose transforms ignore its sine and cosine, (0, 1)).
    #[inline(always)]
    pub(crate) fn angle(&self, q: &[f64]) -> f64 {
        if self.kind.is_rotation() { q[self.idx_q] } else { 0.0 }
    }

    /// [`Joint::transform_after`] given `(s, c) = (sin q_i, cos q_i)` of a revolute or
    /// continuous joint's angle (ignored for other kinds).
    #[inline(always)]
    pub(crate) fn transform_after_sin_cos(&self, parent: &Transform, q: &[f64], s: f64, c: f64) -> (Transform, Transform) {
        let (mut li, mut o) = (Transform::identity(), Transform::identity());
        self.place_after_sin_cos(parent, q, s, c, &mut li, &mut o);
        (li, o)
    }

    /// [`Joint::transform_after_sin_cos`] written into `li` and `o`, column by column
    /// ([`Transform::store_columns`]: the pieces in which the next joint reads `o`).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn place_after_sin_cos(&self, parent: &Transform, q: &[f64], s: f64, c: f64, li: &mut Transform, o: &mut Transform) {
        let p = &self.placement;
        // (cols and signs by reference: read where they are used, with the range of
        // `Column` known, so not bounds-checked)
        match &self.step {
            Step::Revolute { axis: AxisKind::X, cols, sign } => return self.revolute_step::<1, 2, 0>(parent, cols, sign, s, c, li, o),
            Step::Revolute { axis: AxisKind::Y, cols, sign } => return self.revolute_step::<2, 0, 1>(parent, cols, sign, s, c, li, o),
            Step::Revolute { cols, sign, .. } => return self.revolute_step::<0, 1, 2>(parent, cols, sign, s, c, li, o),
            Step::RevoluteUnplaced { axis: AxisKind::X } => return self.revolute_step::<1, 2, 0>(parent, &IDENTITY_COLS, &[1.0; 3], s, c, li, o),
            Step::RevoluteUnplaced { axis: AxisKind::Y } => return self.revolute_step::<2, 0, 1>(parent, &IDENTITY_COLS, &[1.0; 3], s, c, li, o),
            Step::RevoluteUnplaced { .. } => return self.revolute_step::<0, 1, 2>(parent, &IDENTITY_COLS, &[1.0; 3], s, c, li, o),
            Step::Other => {}
        }
        let (l, w) = match self.kind {
            JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
                let l = Transform { rot: rotate_about(&p.rot, self.axis_kind, &axis, s, c), trans: p.trans };
                let placed = self.placement_rotation.after(&parent.rot, &p.rot);
                (l, Transform { rot: rotate_about(&placed, self.axis_kind, &axis, s, c), trans: parent.rot * p.trans + parent.trans })
            }
            JointKind::Prismatic { axis } => {
                let l = Transform { rot: p.rot, trans: p.trans + p.rot * (axis * q[self.idx_q]) };
                (l, Transform { rot: self.placement_rotation.after(&parent.rot, &p.rot), trans: parent.rot * l.trans + parent.trans })
            }
            _ => {
                let l = self.transform(q);
                (l, parent.compose(&l))
            }
        };
        l.store_columns(li);
        w.store_columns(o);
    }

    /// [`Joint::place_after_sin_cos`] of a [`Step::Revolute`] joint about e_K, (A, B, K) =
    /// (K + 1, K + 2, K) mod 3: both rotations mixed and stored as [`Col3`] columns.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn revolute_step<const A: usize, const B: usize, const K: usize>(&self, parent: &Transform, cols: &[Column; 3], sign: &[f64; 3], s: f64, c: f64, li: &mut Transform, o: &mut Transform) {
        let p = &self.placement;
        let pm = &p.rot.data.0;
        let l = mix_columns::<A, B, K>(&pm[A], &pm[B], &pm[K], [1.0; 3], s, c);
        let m = &parent.rot.data.0;
        let w = mix_columns::<A, B, K>(&m[cols[A] as usize], &m[cols[B] as usize], &m[cols[K] as usize], [sign[A], sign[B], sign[K]], s, c);
        for k in 0..3 {
            l[k].store(&mut li.rot.data.0[k]);
            w[k].store(&mut o.rot.data.0[k]);
        }
        Col3::load(&p.trans.data.0[0]).store(&mut li.trans.data.0[0]);
        self.offset.apply(&parent.rot, &p.trans, &parent.trans).store(&mut o.trans.data.0[0]);
    }

    /// `X_tree · X_J(q)`: the pose of the joint's body in its parent body.
    /// `q` is the whole configuration vector. (Out of line: the passes over the tree
    /// take the sines and cosines first and call [`Joint::transform_sin_cos`] inline.)
    #[inline(never)]
    pub fn transform(&self, q: &[f64]) -> Transform {
        let (s, c) = self.angle(q).sin_cos();
        self.transform_sin_cos(q, s, c)
    }

    /// [`Joint::transform`] given `(s, c) = (sin q_i, cos q_i)` of a revolute or
    /// continuous joint's angle (ignored for other kinds).
    #[inline(always)]
    pub(crate) fn transform_sin_cos(&self, q: &[f64], s: f64, c: f64) -> Transform {
        let p = &self.placement;
        match self.kind {
            JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
                Transform { rot: rotate_about(&p.rot, self.axis_kind, &axis, s, c), trans: p.trans }
            }
            JointKind::Prismatic { axis } => Transform { rot: p.rot, trans: p.trans + p.rot * (axis * q[self.idx_q]) },
            JointKind::Floating => {
                let i = self.idx_q;
                let x = Transform { rot: quat_to_rot(q[i + 3], q[i + 4], q[i + 5], q[i + 6]), trans: Vec3::new(q[i], q[i + 1], q[i + 2]) };
                p.compose(&x)
            }
            JointKind::Ball => {
                let i = self.idx_q;
                Transform { rot: p.rot * quat_to_rot(q[i], q[i + 1], q[i + 2], q[i + 3]), trans: p.trans }
            }
            JointKind::Fixed => *p,
        }
    }

    /// `S x` in body axes (`x` is the whole nv vector: q̇, q̈, ...).
    #[inline(always)]
    pub fn motion_local(&self, x: &[f64]) -> Motion {
        let i = self.idx_v;
        match self.kind {
            JointKind::Revolute { axis } | JointKind::Continuous { axis } => Motion { ang: axis * x[i], lin: Vec3::zeros() },
            JointKind::Prismatic { axis } => Motion { ang: Vec3::zeros(), lin: axis * x[i] },
            JointKind::Floating => Motion { ang: Vec3::new(x[i + 3], x[i + 4], x[i + 5]), lin: Vec3::new(x[i], x[i + 1], x[i + 2]) },
            JointKind::Ball => Motion { ang: Vec3::new(x[i], x[i + 1], x[i + 2]), lin: Vec3::zeros() },
            JointKind::Fixed => Motion::zero(),
        }
    }

    /// `S x` in world axes at the world origin, given the body's world pose `o_m_i`.
    #[inline(always)]
    pub fn motion_world(&self, o_m_i: &Transform, x: &[f64]) -> Motion {
        match self.kind {
            JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
                let w = world_axis(&o_m_i.rot, self.axis_kind, &axis) * x[self.idx_v];
                Motion { ang: w, lin: o_m_i.trans.cross(&w) }
            }
            JointKind::Prismatic { axis } => Motion { ang: Vec3::zeros(), lin: world_axis(&o_m_i.rot, self.axis_kind, &axis) * x[self.idx_v] },
            JointKind::Floating | JointKind::Ball => o_m_i.act_motion(&self.motion_local(x)),
            JointKind::Fixed => Motion::zero(),
        }
    }

    /// `Sᵀ f` in body axes, written into `out[idx_v..idx_v + nv]`.
    #[inline(always)]
    pub fn project_local(&self, f: &Force, out: &mut [f64]) {
        self.kind.project(f, &mut out[self.idx_v..]);
    }

    /// Calls `put(dof, S_dof)` for each column of S in world axes at the world origin
    /// (a column fixed in the body, whose world pose is `x`).
    #[inline(always)]
    pub fn for_each_world_column(&self, x: &Transform, mut put: impl FnMut(usize, Motion)) {
        match self.kind {
            JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
                let w = world_axis(&x.rot, self.axis_kind, &axis);
                put(self.idx_v, Motion { ang: w, lin: x.trans.cross(&w) });
            }
            JointKind::Prismatic { axis } => put(self.idx_v, Motion { ang: Vec3::zeros(), lin: world_axis(&x.rot, self.axis_kind, &axis) }),
            JointKind::Floating => {
                for k in 0..3 {
                    let e = x.rot.column(k).into_owned();
                    put(self.idx_v + k, Motion { ang: Vec3::zeros(), lin: e });
                    put(self.idx_v + 3 + k, Motion { ang: e, lin: x.trans.cross(&e) });
                }
            }
            JointKind::Ball => {
                for k in 0..3 {
                    let e = x.rot.column(k).into_owned();
                    put(self.idx_v + k, Motion { ang: e, lin: x.trans.cross(&e) });
                }
            }
            JointKind::Fixed => {}
        }
    }

    /// Writes the world columns of S ([`Joint::for_each_world_column`]) into
    /// `s[idx_v..idx_v + nv]`.
    #[inline(always)]
    pub fn world_columns(&self, x: &Transform, s: &mut [Motion]) {
        self.for_each_world_column(x, |d, m| s[d] = m);
    }

    /// Calls `put(dof, v, ω)` with each column of the world Jacobian of the point `p`
    /// (world coordinates) moved by this joint (body world pose `x`): the point's velocity
    /// and the angular velocity per unit dof velocity. Direct formulas (`ω × (p − o)`)
    /// keep the round-off independent of the distance from the world origin.
    #[inline(always)]
    pub fn for_each_point_column(&self, x: &Transform, p: &Vec3, mut put: impl FnMut(usize, Vec3, Vec3)) {
        match self.kind {
            JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
                let w = world_axis(&x.rot, self.axis_kind, &axis);
                put(self.idx_v, w.cross(&(p - x.trans)), w);
            }
            JointKind::Prismatic { axis } => put(self.idx_v, world_axis(&x.rot, self.axis_kind, &axis), Vec3::zeros()),
            JointKind::Floating => {
                let d = p - x.trans;
                for k in 0..3 {
                    let e = x.rot.column(k).into_owned();
                    put(self.idx_v + k, e, Vec3::zeros());
                    put(self.idx_v + 3 + k, e.cross(&d), e);
                }
            }
            JointKind::Ball => {
                let d = p - x.trans;
                for k in 0..3 {
                    let e = x.rot.column(k).into_owned();
                    put(self.idx_v + k, e.cross(&d), e);
                }
            }
            JointKind::Fixed => {}
        }
    }
}

#[cfg(test)]
#[path = "joint_tests.rs"]
mod tests;
