//! Forward dynamics q̈ = ABA(q, q̇, Γ, f_ext) by the articulated-body algorithm
//! (Featherstone 2008, RBDA §7.3, Table 7.1), in world coordinates.
//!
//! All spatial quantities are in world axes at the origin of B (body 0's origin, see
//! [`crate::kinematics::KinematicsData::base`]: q̈ does not depend on where the robot
//! stands, issue 14), so the
//! articulated inertias and bias forces pass to the parent without a
//! transform (as in Pinocchio's world-convention ABA). In these coordinates a
//! motion subspace fixed in body i changes as `Ṡ_i = v_i × S_i`, which gives
//! the velocity-product term `c_i = v_i × S_i q̇_i`:
//!
//! ```text
//! pass 1 (i = 1..N):  v_i = v_λ + S_i q̇_i,  c_i = v_i × S_i q̇_i,
//!                     I^A_i = I_i,  p^A_i = v_i ×* I_i v_i − f_i^ext
//! pass 2 (i = N..1):  U_i = I^A_i S_i,  D_i = S_iᵀ U_i + diag(armature_i),  u_i = τ_i − S_iᵀ p^A_i,
//!                     I^a = I^A_i − U_i D_i⁻¹ U_iᵀ,  p^a = p^A_i + I^a c_i + U_i D_i⁻¹ u_i,
//!                     I^A_λ += I^a,  p^A_λ += p^a
//! pass 3 (i = 1..N):  a'_i = a_λ + c_i (a_0 = −g),  q̈_i = D_i⁻¹ (u_i − U_iᵀ a'_i),
//!                     a_i = a'_i + S_i q̈_i
//! ```

use super::{check_fext, world_inertia, DynamicsData, DynamicsWorkspace};
use crate::error::{check_vector, Error, Result};
use crate::kinematics::{body_pose, body_velocity, each_joint_sin_cos};
use crate::model::{Joint, Model};
use crate::spatial::{Force, Motion, Vec3};
use nalgebra::{SMatrix, SVector, Vector6};

#[inline(always)]
fn m6(m: &Motion) -> Vector6<f64> {
    Vector6::new(m.ang.x, m.ang.y, m.ang.z, m.lin.x, m.lin.y, m.lin.z)
}

#[inline(always)]
fn f_of(v: &Vector6<f64>) -> Force {
    Force { ang: Vec3::new(v[0], v[1], v[2]), lin: Vec3::new(v[3], v[4], v[5]) }
}

#[inline(always)]
fn f6(f: &Force) -> Vector6<f64> {
    Vector6::new(f.ang.x, f.ang.y, f.ang.z, f.lin.x, f.lin.y, f.lin.z)
}

/// Runs `$body` with the constant `$n` equal to the joint's number of dofs `$nv`, so that
/// each joint goes through one kernel, monomorphic in its dof count (S is 6 × n). A moving
/// joint has 1 to 6 dofs (S has full column rank), whatever its kind.
macro_rules! with_dofs {
    ($nv:expr, $n:ident => $body:expr) => {
        match $nv {
            1 => {
                const $n: usize = 1;
                $body
            }
            2 => {
                const $n: usize = 2;
                $body
            }
            3 => {
                const $n: usize = 3;
                $body
            }
            4 => {
                const $n: usize = 4;
                $body
            }
            5 => {
                const $n: usize = 5;
                $body
            }
            6 => {
                const $n: usize = 6;
                $body
            }
            nv => unreachable!("a moving joint has 1 to 6 dofs, not {nv}"),
        }
    };
}

/// Forward dynamics: the q̈ that solves `A q̈ + b + g − Σ J_iᵀ f_i^ext = Γ`.
///
/// Reads `q` (nq), `v` (nv), `tau` (nv), optional external forces (one per
/// body, body axes at the body origin, as for [`super::rnea`]). Writes
/// `data.dynamics.ddq` (q̈), the ABA workspace of `data.dynamics` (`s`, `c`, `ia`,
/// `pa`, `u_col`, `d_inv`, `u`, `a_world`), and — its first pass is forward kinematics
/// with velocity — `data.li_m_i`, `data.b_m_i` and `data.ov` as
/// [`crate::kinematics::forward_kinematics_with_velocity`] does (not the bias
/// accelerations `data.oa`, which ABA does not need: run that function before a J̇q̇).
/// Needs nothing to have run.
///
/// Errors: [`Error::Singular`] if a joint's articulated inertia `D_i` is not
/// positive (a massless subtree on a joint, so A is singular).
pub fn aba(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64], v: &[f64], tau: &[f64], f_ext: Option<&[Force]>) -> Result<()> {
    model.check_q(q)?;
    super::check_data(model, data)?;
    model.check_v("v", v)?;
    check_vector("tau", tau, model.nv)?;
    check_fext(model, f_ext)?;
    velocities_and_bias(model, data, q, v, f_ext);
    let dd = data.parts_mut().1;
    for i in (0..model.nbodies()).rev() {
        with_dofs!(model.joints[i].nv, N => articulate::<N>(model, dd, tau, i)?);
    }
    let a0 = Motion { ang: Vec3::zeros(), lin: -model.gravity };
    for (i, j) in model.joints.iter().enumerate() {
        let ap = match model.parent[i] {
            Some(p) => dd.a_world[p],
            None => a0,
        };
        dd.a_world[i] = with_dofs!(j.nv, N => accelerate::<N>(j, dd, i, ap + dd.c[i]));
    }
    Ok(())
}

/// Pass 1 (i = 1..N): body poses and velocities (as forward kinematics), the world
/// columns of S, `c_i = v_i × S_i q̇_i`,
/// `I^A_i = I_i` and `p^A_i = v_i ×* I_i v_i − f_i^ext`.
#[inline(always)]
fn velocities_and_bias(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64], v: &[f64], f_ext: Option<&[Force]>) {
    let (kin, dynamics) = data.parts_mut();
    let DynamicsData { s, c, ia, pa, .. } = dynamics;
    each_joint_sin_cos(model, model.nbodies(), |k| k, q, |i, sn, cs| {
        let j = &model.joints[i];
        let o = body_pose(model, i, q, kin, sn, cs); // in B: q̈ does not depend on where the robot stands
        j.world_columns(&o, s);
        // S_i q̇_i from the columns just written (cheaper than from the joint again)
        let mut vj = Motion::zero();
        for d in j.idx_v..j.idx_v + j.nv {
            vj += s[d].scale(v[d]);
        }
        let vi = body_velocity(model, i, vj, &mut kin.ov);
        c[i] = vi.cross(&vj);
        let inertia = world_inertia(&model.inertias[i], &o);
        ia[i] = inertia.matrix();
        let mut p = vi.cross_force(&inertia.apply(&vi));
        if let Some(fe) = f_ext {
            p -= o.act_force(&fe[i]);
        }
        pa[i] = p;
    });
}

/// `D⁻¹` of a joint with N dofs: `1/D` (with a check that D > 0) for one dof, else
/// through the Cholesky factor of D.
#[inline(always)]
fn invert_d<const N: usize>(d: &SMatrix<f64, N, N>, j: &Joint) -> Result<SMatrix<f64, N, N>> {
    if N == 1 {
        let dd = d[(0, 0)];
        if dd.is_nan() || dd <= 0.0 {
            return Err(Error::Singular(format!(
                "articulated inertia of joint '{}' is {dd:e}: the subtree it moves has no inertia along it",
                j.name
            )));
        }
        return Ok(SMatrix::from_element(1.0 / dd));
    }
    let chol = d.cholesky().ok_or_else(|| Error::Singular(format!("articulated inertia of joint '{}' is not positive definite", j.name)))?;
    Ok(chol.inverse())
}

/// Pass 2 at body i (i = N..1), joint with N dofs: `U_i = I^A_i S_i`, `D_i = S_iᵀ U_i`,
/// `u_i = τ_i − S_iᵀ p^A_i`, and the articulated inertia and bias passed to the parent.
#[inline(always)]
fn articulate<const N: usize>(model: &Model, dd: &mut DynamicsData, tau: &[f64], i: usize) -> Result<()> {
    let DynamicsData { s, c, ia, pa, u_col, d_inv, u, .. } = dd;
    let j = &model.joints[i];
    let (iai, pai) = (ia[i], pa[i]);
    let mut sm = SMatrix::<f64, 6, N>::zeros();
    for k in 0..N {
        sm.set_column(k, &m6(&s[j.idx_v + k]));
    }
    let um = iai * sm;
    let mut d = sm.transpose() * um;
    for k in 0..N {
        d[(k, k)] += model.armature[j.idx_v + k]; // rotor inertia: D_i = S_iᵀ I^A_i S_i + diag(armature)
    }
    let dinv = invert_d::<N>(&d, j)?;
    let mut uv = SVector::<f64, N>::zeros();
    for k in 0..N {
        let dk = j.idx_v + k;
        u_col[dk] = f_of(&um.column(k).into_owned());
        uv[k] = tau[dk] - s[dk].dot(&pai);
        u[dk] = uv[k];
    }
    d_inv[i].fixed_view_mut::<N, N>(0, 0).copy_from(&dinv);
    if let Some(p) = model.parent[i] {
        let udi = um * dinv;
        let ia_a = iai - udi * um.transpose();
        let pa_a = f6(&pai) + ia_a * m6(&c[i]) + udi * uv;
        ia[p] += ia_a;
        pa[p] += f_of(&pa_a);
    }
    Ok(())
}

/// Pass 3 at body i (i = 1..N), joint with N dofs, given `a'_i = a_λ + c_i`:
/// `q̈_i = D_i⁻¹ (u_i − U_iᵀ a'_i)` into `ddq`; returns `a_i = a'_i + S_i q̈_i`.
#[inline(always)]
fn accelerate<const N: usize>(j: &Joint, dd: &mut DynamicsData, i: usize, mut ai: Motion) -> Motion {
    let DynamicsData { s, u_col, d_inv, u, ddq, .. } = dd;
    let mut r = SVector::<f64, N>::zeros();
    for k in 0..N {
        let dk = j.idx_v + k;
        r[k] = u[dk] - ai.dot(&u_col[dk]);
    }
    let x = d_inv[i].fixed_view::<N, N>(0, 0) * r;
    for k in 0..N {
        let dk = j.idx_v + k;
        ddq[dk] = x[k];
        ai += s[dk].scale(x[k]);
    }
    ai
}
