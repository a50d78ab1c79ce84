//! The configuration-space operations of one joint (its part of q and v): neutral,
//! middle and random coordinates, `q ⊕ v dt`, `q1 ⊖ q0`, normalisation and
//! `q̇ = G(q) v` — the other half of the one joint calculation ([`super::joint`]); the
//! model-level operations over every joint are in `config.rs`.

use super::joint::{Joint, JointKind};
use crate::rng::Rng;
use crate::spatial::{log_so3, quat_exp, quat_mul, quat_to_rot, Vec3};

/// The scalar-first quaternion of a configuration at `q[i..i + 4]`.
#[inline(always)]
fn quat_at(q: &[f64], i: usize) -> [f64; 4] {
    [q[i], q[i + 1], q[i + 2], q[i + 3]]
}

/// A uniform random rotation: a normalised 4-D Gaussian (uniform on S³), on the
/// hemisphere λ₀ ≥ 0 (see [`Joint::random`]).
fn random_quat(rng: &mut Rng) -> [f64; 4] {
    let mut l = [rng.normal(), rng.normal(), rng.normal(), rng.normal()];
    let n = l.iter().map(|x| x * x).sum::<f64>().sqrt();
    l.iter_mut().for_each(|x| *x /= n);
    if l[0] < 0.0 {
        l.iter_mut().for_each(|x| *x = -*x);
    }
    l
}

/// `λ ← λ ⊗ exp(ω dt)` for body-axes `w = ω dt`, from `q[i..i + 4]` into `out[i..i + 4]`,
/// renormalised against drift.
#[inline]
fn integrate_quat(q: &[f64], i: usize, w: &Vec3, out: &mut [f64]) {
    let l = quat_mul(&quat_at(q, i), &quat_exp(w));
    let n = l.iter().map(|x| x * x).sum::<f64>().sqrt();
    for k in 0..4 {
        out[i + k] = l[k] / n;
    }
}

/// `λ̇ = ½ λ ⊗ (0, ω)` (body-axes ω) into `out` (4).
#[inline]
fn quat_rate(l: &[f64; 4], w: &[f64; 3], out: &mut [f64]) {
    let ld = quat_mul(l, &[0.0, w[0], w[1], w[2]]);
    for k in 0..4 {
        out[k] = 0.5 * ld[k];
    }
}

impl Joint {
    /// The neutral coordinates into `q[idx_q..]`: zero clamped into the limits for a
    /// 1-dof joint, the identity pose for a floating joint.
    pub fn neutral(&self, lower: &[f64], upper: &[f64], q: &mut [f64]) {
        let i = self.idx_q;
        match self.kind {
            JointKind::Floating => {
                q[i..i + 7].fill(0.0);
                q[i + 3] = 1.0;
            }
            JointKind::Ball => q[i..i + 4].copy_from_slice(&[1.0, 0.0, 0.0, 0.0]),
            JointKind::Fixed => {}
            JointKind::Revolute { .. } | JointKind::Continuous { .. } | JointKind::Prismatic { .. } => q[i] = 0.0f64.clamp(lower[i], upper[i]),
        }
    }

    /// The middle coordinates into `q[idx_q..]` (the IK solver's default seed): the middle
    /// of a bounded 1-dof joint's range, zero clamped into the limits for an unbounded one,
    /// the identity pose for a floating or ball joint.
    pub fn middle(&self, lower: &[f64], upper: &[f64], q: &mut [f64]) {
        let i = self.idx_q;
        match self.kind {
            JointKind::Revolute { .. } | JointKind::Continuous { .. } | JointKind::Prismatic { .. } if lower[i].is_finite() && upper[i].is_finite() => {
                q[i] = 0.5 * (lower[i] + upper[i])
            }
            _ => self.neutral(lower, upper, q),
        }
    }

    /// Random coordinates into `q[idx_q..]`, uniform within the limits: unbounded angles
    /// in [−π, π], unbounded positions in [−1, 1] m, a floating base's position in
    /// [−1, 1]³ m and its orientation uniform on SO(3).
    ///
    /// The orientation is a normalised 4-D Gaussian (uniform on S³, hence on SO(3)),
    /// then put on the hemisphere λ₀ ≥ 0. λ and −λ are the same rotation, so both
    /// choices are uniform on SO(3); λ₀ ≥ 0 is the canonical representative, the one
    /// [`crate::spatial::rot_to_quat`] returns, so that a configuration survives the
    /// round trip through its rotation matrix unchanged.
    pub fn random(&self, rng: &mut Rng, lower: &[f64], upper: &[f64], q: &mut [f64]) {
        let i = self.idx_q;
        let within = |rng: &mut Rng, default: f64| {
            let lo = if lower[i].is_finite() { lower[i] } else { -default };
            let hi = if upper[i].is_finite() { upper[i] } else { default };
            rng.range(lo, hi)
        };
        match self.kind {
            JointKind::Floating => {
                for k in 0..3 {
                    q[i + k] = rng.range(-1.0, 1.0);
                }
                q[i + 3..i + 7].copy_from_slice(&random_quat(rng));
            }
            JointKind::Ball => q[i..i + 4].copy_from_slice(&random_quat(rng)),
            JointKind::Fixed => {}
            JointKind::Prismatic { .. } => q[i] = within(rng, 1.0),
            JointKind::Revolute { .. } | JointKind::Continuous { .. } => q[i] = within(rng, std::f64::consts::PI),
        }
    }

    /// `q ⊕ v dt` of this joint's coordinates into `out[idx_q..]`. A floating joint
    /// moves by `p += R v_lin dt`, `λ ← λ ⊗ exp(ω dt)` (first order in dt for the
    /// position, exact for the rotation; λ renormalised against drift); other joints
    /// add `v dt`.
    #[inline]
    pub fn integrate(&self, q: &[f64], v: &[f64], dt: f64, out: &mut [f64]) {
        let (iq, iv) = (self.idx_q, self.idx_v);
        match self.kind {
            JointKind::Floating => {
                let r = quat_to_rot(q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]);
                let dp = r * Vec3::new(v[iv], v[iv + 1], v[iv + 2]) * dt;
                for k in 0..3 {
                    out[iq + k] = q[iq + k] + dp[k];
                }
                integrate_quat(q, iq + 3, &(Vec3::new(v[iv + 3], v[iv + 4], v[iv + 5]) * dt), out);
            }
            JointKind::Ball => integrate_quat(q, iq, &(Vec3::new(v[iv], v[iv + 1], v[iv + 2]) * dt), out),
            JointKind::Fixed => {}
            JointKind::Revolute { .. } | JointKind::Continuous { .. } | JointKind::Prismatic { .. } => out[iq] = q[iq] + v[iv] * dt,
        }
    }

    /// The velocity (into `out[idx_v..]`) that [`Joint::integrate`]s `q0` to `q1` in unit
    /// time (floating: `v_lin = R0ᵀ (p1 − p0)`, `ω = log(R0ᵀ R1)`).
    #[inline]
    pub fn difference(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) {
        let (iq, iv) = (self.idx_q, self.idx_v);
        match self.kind {
            JointKind::Floating => {
                let r0 = quat_to_rot(q0[iq + 3], q0[iq + 4], q0[iq + 5], q0[iq + 6]);
                let r1 = quat_to_rot(q1[iq + 3], q1[iq + 4], q1[iq + 5], q1[iq + 6]);
                let dp = r0.tr_mul(&Vec3::new(q1[iq] - q0[iq], q1[iq + 1] - q0[iq + 1], q1[iq + 2] - q0[iq + 2]));
                let w = log_so3(&r0.tr_mul(&r1));
                out[iv..iv + 3].copy_from_slice(dp.as_slice());
                out[iv + 3..iv + 6].copy_from_slice(w.as_slice());
            }
            JointKind::Ball => {
                let r0 = quat_to_rot(q0[iq], q0[iq + 1], q0[iq + 2], q0[iq + 3]);
                let r1 = quat_to_rot(q1[iq], q1[iq + 1], q1[iq + 2], q1[iq + 3]);
                out[iv..iv + 3].copy_from_slice(log_so3(&r0.tr_mul(&r1)).as_slice());
            }
            JointKind::Fixed => {}
            JointKind::Revolute { .. } | JointKind::Continuous { .. } | JointKind::Prismatic { .. } => out[iv] = q1[iq] - q0[iq],
        }
    }

    /// Normalises the joint's quaternion (if it has one) in place.
    pub fn normalize(&self, q: &mut [f64]) {
        if let Some(i) = self.quat_index() {
            let l = &mut q[i..i + 4];
            let n = l.iter().map(|x| x * x).sum::<f64>().sqrt();
            if n > 0.0 {
                l.iter_mut().for_each(|x| *x /= n);
            }
        }
    }

    /// Index in q of the joint's scalar-first quaternion (floating and ball joints).
    #[inline]
    pub fn quat_index(&self) -> Option<usize> {
        match self.kind {
            JointKind::Floating => Some(self.idx_q + 3),
            JointKind::Ball => Some(self.idx_q),
            _ => None,
        }
    }

    /// `q̇ = G(q) v` in the embedded coordinates, into `out[idx_q..]`: v for 1-dof
    /// joints; for a floating joint ṗ = R(λ) v_lin and λ̇ = ½ λ ⊗ (0, ω) (body-axes ω).
    #[inline]
    pub fn configuration_rate(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        let (iq, iv) = (self.idx_q, self.idx_v);
        match self.kind {
            JointKind::Floating => {
                let l = quat_at(q, iq + 3);
                let r = quat_to_rot(l[0], l[1], l[2], l[3]);
                let p = r * Vec3::new(v[iv], v[iv + 1], v[iv + 2]);
                out[iq..iq + 3].copy_from_slice(p.as_slice());
                quat_rate(&l, &[v[iv + 3], v[iv + 4], v[iv + 5]], &mut out[iq + 3..iq + 7]);
            }
            JointKind::Ball => quat_rate(&quat_at(q, iq), &[v[iv], v[iv + 1], v[iv + 2]], &mut out[iq..iq + 4]),
            JointKind::Fixed => {}
            JointKind::Revolute { .. } | JointKind::Continuous { .. } | JointKind::Prismatic { .. } => out[iq] = v[iv],
        }
    }
}
