//! Configurations: neutral, random within limits, integration on the
//! configuration manifold and its inverse, checks.

use super::Model;
use crate::error::{check_vector, Error, Result};
use crate::rng::Rng;

/// The largest |‖λ‖ − 1| accepted for the quaternion of a configuration (floating and
/// ball joints); a quaternion further off is refused, never used.
pub const QUATERNION_TOLERANCE: f64 = 1e-6;

/// ‖(q[i], q[i+1], q[i+2], q[i+3])‖: the norm of the quaternion at `q[i..i + 4]`.
#[inline(always)]
fn quat_norm(q: &[f64], i: usize) -> f64 {
    (q[i] * q[i] + q[i + 1] * q[i + 1] + q[i + 2] * q[i + 2] + q[i + 3] * q[i + 3]).sqrt()
}

/// Whether a quaternion norm is within [`QUATERNION_TOLERANCE`] of 1 (false for NaN).
#[inline(always)]
fn unit_norm(n: f64) -> bool {
    (n - 1.0).abs() <= QUATERNION_TOLERANCE
}

impl Model {
    /// Checks that `q` has nq finite entries and unit quaternions (within
    /// [`QUATERNION_TOLERANCE`]; [`Error::Quaternion`] names the joint and the norm).
    #[inline(always)]
    pub fn check_q(&self, q: &[f64]) -> Result<()> {
        // an accepted q inline (a length compare, one pass of products by zero, ~20
        // instructions for nq = 9, and the norms of the quaternions); a refused one takes the
        // full check, which says what is wrong
        if q.len() == self.nq && crate::error::all_finite(q) && (self.quaternion_joints.is_empty() || self.quaternions_unit(q)) {
            return Ok(());
        }
        self.check_q_full(q)
    }

    /// Whether every quaternion of `q` (nq entries) has a norm within [`QUATERNION_TOLERANCE`] of 1.
    /// (Out of line: inlined, the test of an empty list cost Panda's FK 20 instructions.)
    #[inline(never)]
    fn quaternions_unit(&self, q: &[f64]) -> bool {
        self.quaternion_joints.iter().all(|&b| self.joints[b].quat_index().is_none_or(|i| unit_norm(quat_norm(q, i))))
    }

    /// [`Model::check_q`] in full.
    #[inline(never)]
    fn check_q_full(&self, q: &[f64]) -> Result<()> {
        check_vector("q", q, self.nq)?;
        // only the joints that have a quaternion (listed at build, in body order): a model
        // without one pays nothing here
        for &b in &self.quaternion_joints {
            let j = &self.joints[b];
            if let Some(i) = j.quat_index() {
                let n = quat_norm(q, i);
                if !unit_norm(n) {
                    return Err(Error::Quaternion { joint: j.name.clone(), index: i, norm: n, tol: QUATERNION_TOLERANCE });
                }
            }
        }
        Ok(())
    }

    /// Checks that `v` has nv finite entries (`what` names it in the error).
    #[inline(always)]
    pub fn check_v(&self, what: &str, v: &[f64]) -> Result<()> {
        check_vector(what, v, self.nv)
    }

    /// The neutral configuration: zero for each 1-dof joint (clamped into its
    /// limits), the identity pose for a floating base ([`super::Joint::neutral`]).
    pub fn neutral(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq];
        for j in &self.joints {
            j.neutral(&self.lower, &self.upper, &mut q);
        }
        q
    }

    /// The middle configuration into `q` (nq): the middle of each bounded 1-dof joint's
    /// range, else the neutral coordinates ([`super::Joint::middle`]).
    pub fn middle_configuration_into(&self, q: &mut [f64]) {
        for j in &self.joints {
            j.middle(&self.lower, &self.upper, q);
        }
    }

    /// A configuration drawn uniformly within the limits (seeded). Unbounded
    /// angles are drawn in [-π, π], unbounded positions in [-1, 1] m, a floating
    /// base's position in [-1, 1]³ m and its orientation uniformly on SO(3), with
    /// λ₀ ≥ 0 ([`super::Joint::random`] says why).
    pub fn random_configuration(&self, seed: u64) -> Vec<f64> {
        let mut rng = Rng::new(seed);
        self.random_configuration_with(&mut rng)
    }

    /// [`Model::random_configuration`] from a caller's generator.
    pub fn random_configuration_with(&self, rng: &mut Rng) -> Vec<f64> {
        let mut q = vec![0.0; self.nq];
        self.random_configuration_into(rng, &mut q);
        q
    }

    /// [`Model::random_configuration_with`] into `q` (nq entries; no allocation).
    pub fn random_configuration_into(&self, rng: &mut Rng, q: &mut [f64]) {
        for j in &self.joints {
            j.random(rng, &self.lower, &self.upper, q);
        }
    }

    /// `q ⊕ v dt`: moves along the velocity v for a time dt. A floating base
    /// moves by `p += R v_lin dt`, `λ ← λ ⊗ exp(ω dt)` (first order in dt for
    /// the position, exact for the rotation); other joints add `v dt`
    /// ([`super::Joint::integrate`]).
    pub fn integrate(&self, q: &[f64], v: &[f64], dt: f64, out: &mut [f64]) -> Result<()> {
        self.check_q(q)?;
        self.check_v("v", v)?;
        if out.len() != self.nq {
            return Err(Error::shape("out", format!("({},)", self.nq), format!("({},)", out.len())));
        }
        for j in &self.joints {
            j.integrate(q, v, dt, out);
        }
        Ok(())
    }

    /// The velocity `v` such that `integrate(q0, v, 1) = q1` (for a floating
    /// base: `v_lin = R0ᵀ (p1 − p0)`, `ω = log(R0ᵀ R1)`; [`super::Joint::difference`]).
    /// Errors: `q0` as [`Model::check_q`], `q1` not nq finite entries, `out` not nv.
    #[inline]
    pub fn difference(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) -> Result<()> {
        // a model without quaternions (revolute, prismatic, fixed joints): every coordinate is
        // its velocity's (nq = nv, idx_q = idx_v), q1 ⊖ q0 is q1 − q0 entry by entry (what
        // `Joint::difference` computes there); accepted inputs inline (three length compares
        // and a pass of products by zero each, the checks below in that case); anything else,
        // and every refusal, takes the general path
        if self.quaternion_joints.is_empty()
            && q0.len() == self.nq
            && q1.len() == self.nq
            && out.len() == self.nv
            && crate::error::all_finite(q0)
            && crate::error::all_finite(q1)
        {
            for ((o, a), b) in out.iter_mut().zip(q0).zip(q1) {
                *o = b - a;
            }
            return Ok(());
        }
        self.difference_joints(q0, q1, out)
    }

    /// [`Model::difference`] in full: the checks, then joint by joint.
    #[inline(never)]
    fn difference_joints(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) -> Result<()> {
        self.check_q(q0)?;
        check_vector("q1", q1, self.nq)?;
        if out.len() != self.nv {
            return Err(Error::shape("out", format!("({},)", self.nv), format!("({},)", out.len())));
        }
        for j in &self.joints {
            j.difference(q0, q1, out);
        }
        Ok(())
    }

    /// `q̇ = G(q) v` in the embedded coordinates ([`super::Joint::configuration_rate`]):
    /// v for 1-dof joints; for a floating base ṗ = R(λ) v_lin and λ̇ = ½ λ ⊗ (0, ω).
    pub fn configuration_rate(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        for j in &self.joints {
            j.configuration_rate(q, v, out);
        }
    }

    /// Normalises the quaternion of a floating base in place.
    pub fn normalize(&self, q: &mut [f64]) {
        for j in &self.joints {
            j.normalize(q);
        }
    }
}
