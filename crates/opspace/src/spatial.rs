//! Small `Copy` types of spatial algebra: rigid transforms, motion and force
//! vectors, rigid-body inertia (Featherstone, *Rigid Body Dynamics Algorithms*,
//! ch. 2). Nothing here allocates or knows about trees.
//!
//! Conventions: a [`Transform`] `X = (R, t)` places frame B in frame A, so that a
//! point with coordinates `p_B` in B has coordinates `p_A = R p_B + t` in A (the
//! same as Pinocchio's `aMb`). A [`Motion`] is a spatial velocity or acceleration
//! `(ω, v)` where `v` is the velocity of the body point that coincides with the
//! origin of the frame of expression; a [`Force`] is `(n, f)`, the moment about
//! that origin and the force.

use nalgebra::{Matrix3, Matrix4, Matrix6, UnitQuaternion, Vector3};

pub type Vec3 = Vector3<f64>;
pub type Mat3 = Matrix3<f64>;

/// The skew-symmetric matrix `[a]×` with `[a]× b = a × b`.
#[inline]
pub fn skew(a: &Vec3) -> Mat3 {
    Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation of angle `angle` about the unit axis `axis` (Rodrigues).
#[inline]
pub fn axis_angle(axis: &Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    rotation_sin_cos(axis, s, c)
}

/// Rodrigues' formula `R = c 1 + s [a]× + (1 − c) a aᵀ` from `s = sin θ`, `c = cos θ`
/// (unit axis `a`): the one Rodrigues of the crate.
#[inline(always)]
pub fn rotation_sin_cos(axis: &Vec3, s: f64, c: f64) -> Mat3 {
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Mat3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// The rotation vector θu of a rotation matrix (θ ∈ [0, π]), accurate to round-off at
/// every angle: θ = atan2(‖v‖, (tr R − 1)/2) with v = vee(R − Rᵀ)/2 = sin θ u, and near
/// θ = π the axis from the symmetric part (R + Rᵀ)/2 − cos θ 1 = (1 − cos θ) u uᵀ.
/// (An acos of the trace, as in nalgebra's `Rotation3::scaled_axis`, loses half the
/// digits for small angles: at θ = 1e-9 it is wrong by about 1e-8, which made
/// `Model::difference` of configurations 1e-6 apart wrong in the third digit.)
pub fn log_so3(r: &Mat3) -> Vec3 {
    let v = 0.5 * Vec3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]);
    let s = v.norm();
    let c = 0.5 * (r.trace() - 1.0);
    let angle = s.atan2(c);
    if c > -0.5 {
        if s < 1e-300 {
            return Vec3::zeros();
        }
        return v * (angle / s);
    }
    let b = 0.5 * (r + r.transpose()) - Mat3::identity() * c;
    let k = (0..3).max_by(|&i, &j| b[(i, i)].total_cmp(&b[(j, j)])).unwrap_or(0);
    let mut u: Vec3 = b.column(k).into_owned() / (b[(k, k)] * (1.0 - c)).sqrt();
    if u.dot(&v) < 0.0 {
        u = -u;
    }
    u * angle
}

/// URDF's roll-pitch-yaw: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> Mat3 {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Mat3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Rotation matrix of a scalar-first unit quaternion `(w, x, y, z)`.
/// The quaternion is normalised first.
pub fn quat_to_rot(w: f64, x: f64, y: f64, z: f64) -> Mat3 {
    let n = (w * w + x * x + y * y + z * z).sqrt();
    let (w, x, y, z) = (w / n, x / n, y / n, z / n);
    Mat3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// Scalar-first unit quaternion `[w, x, y, z]` of a rotation matrix (w ≥ 0).
pub fn rot_to_quat(r: &Mat3) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*r));
    let mut out = [q.w, q.i, q.j, q.k];
    if out[0] < 0.0 {
        for c in &mut out {
            *c = -*c;
        }
    }
    out
}

/// Scalar-first quaternion product `a ⊗ b`.
#[inline]
pub fn quat_mul(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// The unit quaternion `exp(θ/2 · u)` of the rotation vector `w = θ u`.
#[inline]
pub fn quat_exp(w: &Vec3) -> [f64; 4] {
    let theta = w.norm();
    let half = 0.5 * theta;
    // sin(θ/2)/θ, with its Taylor series near 0
    let k = if theta > 1e-8 { half.sin() / theta } else { 0.5 - theta * theta / 48.0 };
    [half.cos(), w.x * k, w.y * k, w.z * k]
}

/// A rigid transform `(R, t)`; see the module doc for its meaning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub rot: Mat3,
    pub trans: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    #[inline]
    pub fn identity() -> Self {
        Self { rot: Mat3::identity(), trans: Vec3::zeros() }
    }
    #[inline]
    pub fn new(rot: Mat3, trans: Vec3) -> Self {
        Self { rot, trans }
    }
    /// `*dst = *self`, each column of R and t written as a [`Col3`] (the pieces in which
    /// the forward passes read a parent's pose).
    #[inline(always)]
    pub(crate) fn store_columns(&self, dst: &mut Transform) {
        for c in 0..3 {
            Col3::load(&self.rot.data.0[c]).store(&mut dst.rot.data.0[c]);
        }
        Col3::load(&self.trans.data.0[0]).store(&mut dst.trans.data.0[0]);
    }
    /// URDF `<origin xyz rpy>`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy_: [f64; 3]) -> Self {
        Self { rot: rpy(rpy_[0], rpy_[1], rpy_[2]), trans: Vec3::new(xyz[0], xyz[1], xyz[2]) }
    }
    pub fn translation(t: Vec3) -> Self {
        Self { rot: Mat3::identity(), trans: t }
    }
    pub fn rotation(r: Mat3) -> Self {
        Self { rot: r, trans: Vec3::zeros() }
    }
    /// `self * other`: if `self = aMb` and `other = bMc`, the result is `aMc`.
    #[inline]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform { rot: self.rot * other.rot, trans: self.rot * other.trans + self.trans }
    }
    #[inline]
    pub fn inverse(&self) -> Transform {
        let rt = self.rot.transpose();
        Transform { rot: rt, trans: -(rt * self.trans) }
    }
    /// `self⁻¹ * other` without forming the inverse.
    #[inline]
    pub fn inv_compose(&self, other: &Transform) -> Transform {
        let rt = self.rot.transpose();
        Transform { rot: rt * other.rot, trans: rt * (other.trans - self.trans) }
    }
    #[inline]
    pub fn act_point(&self, p: &Vec3) -> Vec3 {
        self.rot * p + self.trans
    }
    #[inline]
    pub fn inv_act_point(&self, p: &Vec3) -> Vec3 {
        self.rot.tr_mul(&(p - self.trans))
    }
    /// Motion expressed in B to the same motion expressed in A.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let ang = self.rot * m.ang;
        Motion { ang, lin: self.rot * m.lin + self.trans.cross(&ang) }
    }
    /// Motion expressed in A to the same motion expressed in B.
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.rot.tr_mul(&m.ang),
            lin: self.rot.tr_mul(&(m.lin - self.trans.cross(&m.ang))),
        }
    }
    /// Force expressed in B to the same force expressed in A.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rot * f.lin;
        Force { ang: self.rot * f.ang + self.trans.cross(&lin), lin }
    }
    /// Force expressed in A to the same force expressed in B.
    #[inline]
    pub fn inv_act_force(&self, f: &Force) -> Force {
        Force {
            ang: self.rot.tr_mul(&(f.ang - self.trans.cross(&f.lin))),
            lin: self.rot.tr_mul(&f.lin),
        }
    }
    pub fn to_homogeneous(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.trans);
        m
    }
    pub fn is_finite(&self) -> bool {
        self.rot.iter().all(|x| x.is_finite()) && self.trans.iter().all(|x| x.is_finite())
    }
}

/// The vector-space operators of a spatial vector type with fields `ang`, `lin`
/// ([`Motion`], [`Force`]): `zero`, `new`, `scale`, and `+`, `−`, `+=`, `−=`, unary `−`,
/// component-wise.
macro_rules! spatial_vector_ops {
    ($t:ident) => {
        impl $t {
            #[inline]
            pub fn zero() -> Self {
                Self { ang: Vec3::zeros(), lin: Vec3::zeros() }
            }
            #[inline]
            pub fn new(ang: Vec3, lin: Vec3) -> Self {
                Self { ang, lin }
            }
            #[inline]
            pub fn scale(&self, s: f64) -> $t {
                $t { ang: self.ang * s, lin: self.lin * s }
            }
        }
        impl std::ops::Add for $t {
            type Output = $t;
            #[inline]
            fn add(self, o: $t) -> $t {
                $t { ang: self.ang + o.ang, lin: self.lin + o.lin }
            }
        }
        impl std::ops::Sub for $t {
            type Output = $t;
            #[inline]
            fn sub(self, o: $t) -> $t {
                $t { ang: self.ang - o.ang, lin: self.lin - o.lin }
            }
        }
        impl std::ops::AddAssign for $t {
            #[inline]
            fn add_assign(&mut self, o: $t) {
                self.ang += o.ang;
                self.lin += o.lin;
            }
        }
        impl std::ops::SubAssign for $t {
            #[inline]
            fn sub_assign(&mut self, o: $t) {
                self.ang -= o.ang;
                self.lin -= o.lin;
            }
        }
        impl std::ops::Neg for $t {
            type Output = $t;
            #[inline]
            fn neg(self) -> $t {
                $t { ang: -self.ang, lin: -self.lin }
            }
        }
    };
}

/// `as_array` of a `repr(C)` spatial vector type of two `Vec3` fields ([`Motion`], [`Force`]).
macro_rules! spatial_array {
    ($t:ident) => {
        // two Vec3 (each a repr(C) [f64; 3]) in a repr(C) struct: six contiguous f64
        const _: () = assert!(std::mem::size_of::<$t>() == 48 && std::mem::align_of::<$t>() == 8);
        impl $t {
            /// The six numbers `[ang; lin]`.
            #[inline(always)]
            pub fn as_array(&self) -> &[f64; 6] {
                // SAFETY: `$t` is repr(C) with the two fields `ang`, `lin`, each a nalgebra
                // Vector3<f64> (repr(C) storage [[f64; 3]; 1]): 48 bytes of six f64 in that
                // order, alignment 8 (asserted above), as [f64; 6].
                unsafe { &*(self as *const $t as *const [f64; 6]) }
            }
        }
    };
}

/// Spatial motion `(ω, v)`. (`repr(C)`: the six numbers in this order, [`Motion::as_array`].)
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Motion {
    pub ang: Vec3,
    pub lin: Vec3,
}

impl Motion {
    /// `self ×ₘ m` (Featherstone's `crm`).
    #[inline]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion { ang: self.ang.cross(&m.ang), lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang) }
    }
    /// `self ×* f` (Featherstone's `crf`).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin), lin: self.ang.cross(&f.lin) }
    }
    /// Linear velocity of the body point at `p` (same axes, `p` from the origin of expression).
    #[inline]
    pub fn point_velocity(&self, p: &Vec3) -> Vec3 {
        self.lin + self.ang.cross(p)
    }
    /// The power `self · f`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }
}

spatial_vector_ops!(Motion);
spatial_array!(Motion);

/// Spatial force `(n, f)`. (`repr(C)`: the six numbers in this order, [`Force::as_array`].)
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Force {
    pub ang: Vec3,
    pub lin: Vec3,
}

spatial_vector_ops!(Force);
spatial_array!(Force);

mod lanes;
mod trig;
pub use trig::{sin_cos_each, FAST_RANGE};
pub(crate) use lanes::{dot_pairs, force_of_pairs, pairs, Col3, F64x2};

/// A symmetric 3 × 3 matrix by its six distinct entries: the diagonal, then the entries
/// below it, `[xx, yy, zz, xy, xz, yz]` (so that [`crate::dynamics::OriginInertia`] is
/// ten numbers and a sum of two is ten additions).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Sym3(pub [f64; 6]);

impl Sym3 {
    #[inline]
    pub const fn zero() -> Self {
        Sym3([0.0; 6])
    }
    /// From the six entries (`xy` is both (0, 1) and (1, 0), and so on).
    #[inline(always)]
    pub const fn new(xx: f64, yy: f64, zz: f64, xy: f64, xz: f64, yz: f64) -> Self {
        Sym3([xx, yy, zz, xy, xz, yz])
    }
    /// The lower triangle of `m` (the upper one is not read).
    #[inline]
    pub fn from_lower(m: &Mat3) -> Self {
        Sym3::new(m[(0, 0)], m[(1, 1)], m[(2, 2)], m[(1, 0)], m[(2, 0)], m[(2, 1)])
    }
    /// The full matrix.
    #[inline]
    pub fn to_mat3(&self) -> Mat3 {
        let [xx, yy, zz, xy, xz, yz] = self.0;
        Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    }
    /// `S w`.
    #[inline(always)]
    pub fn mul_vec(&self, w: &Vec3) -> Vec3 {
        let [xx, yy, zz, xy, xz, yz] = self.0;
        Vec3::new(xx * w.x + xy * w.y + xz * w.z, xy * w.x + yy * w.y + yz * w.z, xz * w.x + yz * w.y + zz * w.z)
    }
    /// `self += o`, entry by entry.
    #[inline(always)]
    pub fn add_assign(&mut self, o: &Sym3) {
        for k in 0..6 {
            self.0[k] += o.0[k];
        }
    }
}

/// Rigid-body inertia: mass, centre of mass `com` and rotational inertia
/// `inertia_com` about the centre of mass, all in the body's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    pub mass: f64,
    pub com: Vec3,
    pub inertia_com: Mat3,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    pub fn zero() -> Self {
        Self { mass: 0.0, com: Vec3::zeros(), inertia_com: Mat3::zeros() }
    }
    pub fn new(mass: f64, com: Vec3, inertia_com: Mat3) -> Self {
        Self { mass, com, inertia_com }
    }
    /// Momentum `I v` of the motion `v` (both in the body frame).
    #[inline]
    pub fn apply(&self, v: &Motion) -> Force {
        let lin = (v.lin - self.com.cross(&v.ang)) * self.mass;
        Force { ang: self.inertia_com * v.ang + self.com.cross(&lin), lin }
    }
    /// Rotational inertia about the frame origin.
    pub fn inertia_origin(&self) -> Mat3 {
        let c = skew(&self.com);
        self.inertia_com - c * c * self.mass
    }
    /// The same inertia expressed in the frame A, given `aMb` (self in B).
    pub fn transformed(&self, x: &Transform) -> Inertia {
        Inertia {
            mass: self.mass,
            com: x.act_point(&self.com),
            inertia_com: x.rot * self.inertia_com * x.rot.transpose(),
        }
    }
    /// Sum of two inertias expressed in the same frame (parallel-axis theorem).
    pub fn add(&self, o: &Inertia) -> Inertia {
        let m = self.mass + o.mass;
        if m <= 0.0 {
            return Inertia { mass: 0.0, com: Vec3::zeros(), inertia_com: self.inertia_com + o.inertia_com };
        }
        let com = (self.com * self.mass + o.com * o.mass) / m;
        let d1 = skew(&(self.com - com));
        let d2 = skew(&(o.com - com));
        let inertia_com =
            self.inertia_com - d1 * d1 * self.mass + o.inertia_com - d2 * d2 * o.mass;
        Inertia { mass: m, com, inertia_com }
    }
    /// The 6×6 spatial inertia matrix in `[angular; linear]` order.
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut out = Matrix6::zeros();
        let c = skew(&self.com);
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.inertia_origin());
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(c * self.mass));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-c * self.mass));
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Mat3::identity() * self.mass));
        out
    }
    /// Kinetic energy `½ vᵀ I v`.
    pub fn kinetic_energy(&self, v: &Motion) -> f64 {
        0.5 * v.dot(&self.apply(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn motion_transform_roundtrip_and_force_duality() {
        let x = Transform::new(axis_angle(&Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7), Vec3::new(0.3, -0.2, 0.5));
        let m = Motion::new(Vec3::new(0.1, 0.2, -0.3), Vec3::new(1.0, -1.0, 0.5));
        let f = Force::new(Vec3::new(-0.4, 0.2, 0.9), Vec3::new(0.3, 0.7, -0.1));
        let back = x.inv_act_motion(&x.act_motion(&m));
        assert_relative_eq!(back.ang, m.ang, epsilon = 1e-14);
        assert_relative_eq!(back.lin, m.lin, epsilon = 1e-14);
        // power is frame invariant
        assert_relative_eq!(x.act_motion(&m).dot(&x.act_force(&f)), m.dot(&f), epsilon = 1e-13);
        let fb = x.inv_act_force(&x.act_force(&f));
        assert_relative_eq!(fb.lin, f.lin, epsilon = 1e-14);
        assert_relative_eq!(fb.ang, f.ang, epsilon = 1e-14);
    }

    #[test]
    fn inertia_apply_matches_matrix_and_transform() {
        let i = Inertia::new(2.0, Vec3::new(0.1, -0.2, 0.3), Mat3::new(0.3, 0.01, 0.0, 0.01, 0.2, 0.02, 0.0, 0.02, 0.25));
        let m = Motion::new(Vec3::new(0.3, -0.1, 0.2), Vec3::new(0.5, 0.4, -0.7));
        let h = i.apply(&m);
        let v6 = nalgebra::Vector6::new(m.ang.x, m.ang.y, m.ang.z, m.lin.x, m.lin.y, m.lin.z);
        let h6 = i.matrix() * v6;
        assert_relative_eq!(h.ang, Vec3::new(h6[0], h6[1], h6[2]), epsilon = 1e-13);
        assert_relative_eq!(h.lin, Vec3::new(h6[3], h6[4], h6[5]), epsilon = 1e-13);
        let x = Transform::new(rpy(0.2, -0.4, 1.1), Vec3::new(0.2, 0.1, -0.3));
        let it = i.transformed(&x);
        let ha = it.apply(&x.act_motion(&m));
        let hb = x.act_force(&h);
        assert_relative_eq!(ha.ang, hb.ang, epsilon = 1e-12);
        assert_relative_eq!(ha.lin, hb.lin, epsilon = 1e-12);
        // energy is the same in both frames
        assert_relative_eq!(it.kinetic_energy(&x.act_motion(&m)), i.kinetic_energy(&m), epsilon = 1e-12);
    }

    #[test]
    fn inertia_sum_is_additive_in_momentum() {
        let a = Inertia::new(1.5, Vec3::new(0.1, 0.0, 0.2), Mat3::from_diagonal(&Vec3::new(0.1, 0.2, 0.15)));
        let b = Inertia::new(0.5, Vec3::new(-0.3, 0.2, 0.0), Mat3::from_diagonal(&Vec3::new(0.05, 0.02, 0.04)));
        let m = Motion::new(Vec3::new(0.3, -0.1, 0.2), Vec3::new(0.5, 0.4, -0.7));
        let s = a.add(&b).apply(&m);
        let t = a.apply(&m) + b.apply(&m);
        assert_relative_eq!(s.ang, t.ang, epsilon = 1e-13);
        assert_relative_eq!(s.lin, t.lin, epsilon = 1e-13);
    }

    #[test]
    fn rpy_and_quaternion_agree_with_nalgebra() {
        let r = rpy(0.3, -0.5, 1.2);
        let n = nalgebra::Rotation3::from_euler_angles(0.3, -0.5, 1.2);
        assert_relative_eq!(r, *n.matrix(), epsilon = 1e-14);
        let q = rot_to_quat(&r);
        assert_relative_eq!(quat_to_rot(q[0], q[1], q[2], q[3]), r, epsilon = 1e-14);
    }
}
