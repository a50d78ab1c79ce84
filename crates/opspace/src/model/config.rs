//! Configurations: neutral, random within limits, integration on the
//! configuration manifold and its inverse, checks.

use super::{JointKind, Model};
use crate::error::{check_vector, Error, Result};
use crate::rng::Rng;
use crate::spatial::{quat_exp, quat_mul, quat_to_rot, Vec3};

impl Model {
    /// Checks that `q` has nq finite entries.
    #[inline]
    pub fn check_q(&self, q: &[f64]) -> Result<()> {
        check_vector("q", q, self.nq)
    }
    /// Checks that `v` has nv finite entries (`what` names it in the error).
    #[inline]
    pub fn check_v(&self, what: &str, v: &[f64]) -> Result<()> {
        check_vector(what, v, self.nv)
    }

    /// The neutral configuration: zero for each 1-dof joint (clamped into its
    /// limits), the identity pose for a floating base.
    pub fn neutral(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq];
        for j in &self.joints {
            match j.kind {
                JointKind::Floating => q[j.idx_q + 3] = 1.0,
                JointKind::Fixed => {}
                _ => {
                    let (lo, hi) = (self.lower[j.idx_q], self.upper[j.idx_q]);
                    q[j.idx_q] = 0.0f64.clamp(lo, hi);
                }
            }
        }
        q
    }

    /// A configuration drawn uniformly within the limits (seeded). Unbounded
    /// angles are drawn in [-π, π], unbounded positions in [-1, 1] m, a floating
    /// base's position in [-1, 1]³ m and its orientation uniformly on SO(3).
    pub fn random_configuration(&self, seed: u64) -> Vec<f64> {
        let mut rng = Rng::new(seed);
        self.random_configuration_with(&mut rng)
    }

    pub fn random_configuration_with(&self, rng: &mut Rng) -> Vec<f64> {
        let mut q = vec![0.0; self.nq];
        for j in &self.joints {
            let i = j.idx_q;
            match j.kind {
                JointKind::Floating => {
                    for k in 0..3 {
                        q[i + k] = rng.range(-1.0, 1.0);
                    }
                    let mut l = [rng.normal(), rng.normal(), rng.normal(), rng.normal()];
                    let n = l.iter().map(|x| x * x).sum::<f64>().sqrt();
                    l.iter_mut().for_each(|x| *x /= n);
                    if l[0] < 0.0 {
                        l.iter_mut().for_each(|x| *x = -*x);
                    }
                    q[i + 3..i + 7].copy_from_slice(&l);
                }
                JointKind::Fixed => {}
                _ => {
                    let default = if matches!(j.kind, JointKind::Prismatic { .. }) { 1.0 } else { std::f64::consts::PI };
                    let lo = if self.lower[i].is_finite() { self.lower[i] } else { -default };
                    let hi = if self.upper[i].is_finite() { self.upper[i] } else { default };
                    q[i] = rng.range(lo, hi);
                }
            }
        }
        q
    }

    /// `q ⊕ v dt`: moves along the velocity v for a time dt. A floating base
    /// moves by `p += R v_lin dt`, `λ ← λ ⊗ exp(ω dt)` (first order in dt for
    /// the position, exact for the rotation); other joints add `v dt`.
    pub fn integrate(&self, q: &[f64], v: &[f64], dt: f64, out: &mut [f64]) -> Result<()> {
        self.check_q(q)?;
        self.check_v("v", v)?;
        if out.len() != self.nq {
            return Err(Error::shape("out", format!("({},)", self.nq), format!("({},)", out.len())));
        }
        for j in &self.joints {
            let (iq, iv) = (j.idx_q, j.idx_v);
            match j.kind {
                JointKind::Floating => {
                    let r = quat_to_rot(q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]);
                    let dp = r * Vec3::new(v[iv], v[iv + 1], v[iv + 2]) * dt;
                    let w = Vec3::new(v[iv + 3], v[iv + 4], v[iv + 5]) * dt;
                    let l0 = [q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]];
                    // body-axes ω: λ ← λ ⊗ exp(ω dt), renormalised against drift
                    let l = quat_mul(&l0, &quat_exp(&w));
                    let n = l.iter().map(|x| x * x).sum::<f64>().sqrt();
                    for k in 0..3 {
                        out[iq + k] = q[iq + k] + dp[k];
                    }
                    for k in 0..4 {
                        out[iq + 3 + k] = l[k] / n;
                    }
                }
                JointKind::Fixed => {}
                _ => out[iq] = q[iq] + v[iv] * dt,
            }
        }
        Ok(())
    }

    /// The velocity `v` such that `integrate(q0, v, 1) = q1` (for a floating
    /// base: `v_lin = R0ᵀ (p1 − p0)`, `ω = log(R0ᵀ R1)`).
    pub fn difference(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) -> Result<()> {
        self.check_q(q0)?;
        check_vector("q1", q1, self.nq)?;
        if out.len() != self.nv {
            return Err(Error::shape("out", format!("({},)", self.nv), format!("({},)", out.len())));
        }
        for j in &self.joints {
            let (iq, iv) = (j.idx_q, j.idx_v);
            match j.kind {
                JointKind::Floating => {
                    let r0 = quat_to_rot(q0[iq + 3], q0[iq + 4], q0[iq + 5], q0[iq + 6]);
                    let r1 = quat_to_rot(q1[iq + 3], q1[iq + 4], q1[iq + 5], q1[iq + 6]);
                    let dp = r0.tr_mul(&Vec3::new(q1[iq] - q0[iq], q1[iq + 1] - q0[iq + 1], q1[iq + 2] - q0[iq + 2]));
                    let w = log_rotation(&r0.tr_mul(&r1));
                    for k in 0..3 {
                        out[iv + k] = dp[k];
                        out[iv + 3 + k] = w[k];
                    }
                }
                JointKind::Fixed => {}
                _ => out[iv] = q1[iq] - q0[iq],
            }
        }
        Ok(())
    }

    /// Normalises the quaternion of a floating base in place.
    pub fn normalize(&self, q: &mut [f64]) {
        for j in &self.joints {
            if j.kind == JointKind::Floating {
                let l = &mut q[j.idx_q + 3..j.idx_q + 7];
                let n = l.iter().map(|x| x * x).sum::<f64>().sqrt();
                if n > 0.0 {
                    l.iter_mut().for_each(|x| *x /= n);
                }
            }
        }
    }
}

/// The rotation vector θ u of a rotation matrix. Near θ = 0 it uses
/// θ = atan2(|w|, (tr R − 1)/2) with w = vee(R − Rᵀ)/2 = sin θ u: the `acos` of
/// the trace (nalgebra's `scaled_axis`) has an error of about 1e-16/θ, which
/// made `difference` of configurations 1e-6 apart wrong in the third digit.
/// Beyond π/2, where w loses the axis, nalgebra's form is accurate.
fn log_rotation(r: &crate::spatial::Mat3) -> Vec3 {
    let c = (r.trace() - 1.0) * 0.5;
    if c > 0.0 {
        let w = Vec3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]) * 0.5;
        let s = w.norm();
        if s == 0.0 {
            return Vec3::zeros();
        }
        w * (s.atan2(c) / s)
    } else {
        nalgebra::Rotation3::from_matrix_unchecked(*r).scaled_axis()
    }
}
