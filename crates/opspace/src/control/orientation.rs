//! Orientation errors of the notes' rotation representations, as an
//! instantaneous angular error δφ (world axes) such that, for a small error,
//! R = Rot(δφ) R_d, and so the error of a rotational task whose Jacobian is the
//! angular part Jω of J0 (ẋ = ω).
//!
//! * Direction cosines (columns r_i of R): δφ = −½ Σᵢ rᵢ × r_dᵢ
//!   (the notes' δφ = ½ E_Rᵀ δx_R with E_R = −[r̂₁; r̂₂; r̂₃]); |δφ| = sin θ.
//! * Euler parameters (scalar-first λ): δφ = E_r⁺(λ) (λ − λ_d) = −2 λ̌(λ)ᵀ λ_d
//!   with the notes' E_r⁺ = 2 λ̌ᵀ (since λ̌ᵀλ = 0); |δφ| = 2 sin(θ/2), the sign
//!   of λ_d chosen so that λ·λ_d ≥ 0 (the shorter way round).

use crate::spatial::{rot_to_quat, Mat3, Vec3};

/// Which representation a rotational task takes its error from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OrientationError {
    DirectionCosines,
    Quaternion,
}

/// δφ = −½ Σ rᵢ × r_dᵢ.
pub fn direction_cosine_error(r: &Mat3, r_d: &Mat3) -> Vec3 {
    let mut s = Vec3::zeros();
    for i in 0..3 {
        s += r.column(i).cross(&r_d.column(i));
    }
    -0.5 * s
}

/// The notes' λ̌ (4 × 3), with λ̇ = ½ λ̌ ω for the world angular velocity ω.
pub fn lambda_check(l: &[f64; 4]) -> nalgebra::Matrix4x3<f64> {
    let [l0, l1, l2, l3] = *l;
    nalgebra::Matrix4x3::new(-l1, -l2, -l3, l0, l3, -l2, -l3, l0, l1, l2, -l1, l0)
}

/// δφ = −2 λ̌(λ)ᵀ λ_d (λ_d taken with λ·λ_d ≥ 0).
pub fn quaternion_error(l: &[f64; 4], l_d: &[f64; 4]) -> Vec3 {
    let dot: f64 = (0..4).map(|i| l[i] * l_d[i]).sum();
    let s = if dot < 0.0 { -1.0 } else { 1.0 };
    let d = nalgebra::Vector4::new(l_d[0] * s, l_d[1] * s, l_d[2] * s, l_d[3] * s);
    -2.0 * lambda_check(l).transpose() * d
}

/// δφ of `r` relative to `r_d` in the chosen representation.
pub fn orientation_error(kind: OrientationError, r: &Mat3, r_d: &Mat3) -> Vec3 {
    match kind {
        OrientationError::DirectionCosines => direction_cosine_error(r, r_d),
        OrientationError::Quaternion => quaternion_error(&rot_to_quat(r), &rot_to_quat(r_d)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::{axis_angle, rpy};

    #[test]
    fn both_errors_are_the_rotation_vector_to_first_order_and_exact_in_size() {
        let rd = rpy(0.4, -0.7, 1.9);
        let u = Vec3::new(0.3, -0.5, 0.8).normalize();
        for &th in &[1e-4, 0.3, 1.2, 2.5] {
            let r = axis_angle(&u, th) * rd;
            let e1 = direction_cosine_error(&r, &rd);
            let e2 = orientation_error(OrientationError::Quaternion, &r, &rd);
            assert!((e1 - u * th.sin()).norm() < 1e-13, "{th}");
            assert!((e2 - u * 2.0 * (th / 2.0).sin()).norm() < 1e-13, "{th}");
        }
    }

    #[test]
    fn lambda_check_gives_the_quaternion_rate() {
        let r = rpy(0.2, 0.5, -1.1);
        let w = Vec3::new(0.7, -0.2, 0.4);
        let h = 1e-6;
        let lp = rot_to_quat(&(axis_angle(&w.normalize(), w.norm() * h) * r));
        let lm = rot_to_quat(&(axis_angle(&w.normalize(), -w.norm() * h) * r));
        let l = rot_to_quat(&r);
        let rate = 0.5 * lambda_check(&l) * w;
        for i in 0..4 {
            assert!(((lp[i] - lm[i]) / (2.0 * h) - rate[i]).abs() < 1e-8);
        }
    }
}
