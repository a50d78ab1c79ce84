//! Inverse dynamics by the recursive Newton–Euler algorithm
//! (Featherstone 2008, RBDA §5.3, Table 5.1), with every body quantity in its
//! own body axes, and the two special cases b(q, q̇) and g(q).
//!
//! Forward pass (i = 1..N): `ⁱX_λ` from the joint, `v_i = ⁱX_λ v_λ + S_i q̇_i`,
//! `a_i = ⁱX_λ a_λ + S_i q̈_i + v_i × S_i q̇_i` (S constant in body axes for every
//! joint kind here, so `c_J = 0`), `a_0 = −g`,
//! `f_i = I_i a_i + v_i ×* I_i v_i − f_i^ext`.
//! Backward pass (i = N..1): `τ_i = S_iᵀ f_i`, `f_λ += λX_i* f_i`.

use super::{check_fext, DynamicsData, DynamicsWorkspace};
use crate::error::Result;
use crate::kinematics::each_joint_sin_cos;
use crate::model::Model;
use crate::spatial::{Force, Motion, Transform, Vec3};

#[derive(Clone, Copy)]
enum Out {
    Tau,
    B,
}

/// Inverse dynamics `Γ = A(q) q̈ + b(q, q̇) + g(q) − Σ J_iᵀ f_i^ext`.
///
/// Reads `q` (nq), `v` (nv), `a` (nv) and optional external forces (one per
/// body, body axes at the body origin, applied to the body; see the
/// [module doc](super)). Writes `data.dynamics.tau` (Γ), the workspace
/// fields `v`, `a`, `f` of `data.dynamics` and the body poses in their parents
/// `data.li_m_i` (as forward kinematics does; `data.b_m_i` is not written). Needs
/// nothing to have run.
pub fn rnea(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64], v: &[f64], a: &[f64], f_ext: Option<&[Force]>) -> Result<()> {
    model.check_q(q)?;
    super::check_data(model, data)?;
    model.check_v("v", v)?;
    model.check_v("a", a)?;
    check_fext(model, f_ext)?;
    let a0 = Motion { ang: Vec3::zeros(), lin: -model.gravity };
    pass(model, data, q, Some(v), Some(a), a0, f_ext, Out::Tau);
    for ((t, arm), ak) in data.parts_mut().1.tau.iter_mut().zip(&model.armature).zip(a) {
        *t += arm * ak; // the rotor inertia of the joint's own dof (A's armature diagonal)
    }
    Ok(())
}

/// The centrifugal and Coriolis vector `b(q, q̇)`: RNEA with `q̈ = 0` and no gravity.
///
/// Reads `q`, `v`. Writes `data.dynamics.b` and what [`rnea`] writes but Γ.
pub fn coriolis_centrifugal(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64], v: &[f64]) -> Result<()> {
    model.check_q(q)?;
    super::check_data(model, data)?;
    model.check_v("v", v)?;
    pass(model, data, q, Some(v), None, Motion::zero(), None, Out::B);
    Ok(())
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pass(
    model: &Model,
    data: &mut impl DynamicsWorkspace,
    q: &[f64],
    v: Option<&[f64]>,
    a: Option<&[f64]>,
    a0: Motion,
    f_ext: Option<&[Force]>,
    which: Out,
) {
    let (kin, dynamics) = data.parts_mut();
    let x_up = &mut kin.li_m_i;
    let DynamicsData { v: vb, a: ab, f, tau, b, .. } = dynamics;
    let out = match which {
        Out::Tau => tau.as_mut_slice(),
        Out::B => b.as_mut_slice(),
    };
    each_joint_sin_cos(model, model.nbodies(), |k| k, q, |i, s, c| {
        let j = &model.joints[i];
        let x = j.transform_sin_cos(q, s, c);
        let (vp, ap) = match model.parent[i] {
            Some(p) => (vb[p], ab[p]),
            None => (Motion::zero(), a0),
        };
        let inertia = &model.inertias[i];
        let mut ai = x.inv_act_motion(&ap);
        let fi = match v {
            Some(v) => {
                let vj = j.motion_local(v);
                let vi = x.inv_act_motion(&vp) + vj;
                ai += vi.cross(&vj);
                if let Some(a) = a {
                    ai += j.motion_local(a);
                }
                vb[i] = vi;
                inertia.apply(&ai) + vi.cross_force(&inertia.apply(&vi))
            }
            None => {
                if let Some(a) = a {
                    ai += j.motion_local(a);
                }
                vb[i] = Motion::zero();
                inertia.apply(&ai)
            }
        };
        x_up[i] = x;
        ab[i] = ai;
        f[i] = match f_ext {
            Some(fe) => fi - fe[i],
            None => fi,
        };
    });
    backward(model, x_up, f, out);
}

/// b + g (RNEA at q̈ = 0 with gravity) from the joint transforms `data.li_m_i` of a
/// forward-kinematics pass at the same q (no joint transform, no sin/cos recomputed).
/// Reads `v` (nv, checked by the caller). Writes `data.dynamics.tau` (= b + g) and the RNEA
/// workspace; `data.dynamics.b` and `g` are left as they were.
pub(crate) fn bias_at_poses(model: &Model, data: &mut impl DynamicsWorkspace, v: &[f64]) {
    let (kin, dynamics) = data.parts_mut();
    let x_up = &mut kin.li_m_i;
    let DynamicsData { v: vb, a: ab, f, tau, .. } = dynamics;
    let a0 = Motion { ang: Vec3::zeros(), lin: -model.gravity };
    for (i, j) in model.joints.iter().enumerate() {
        let x = x_up[i];
        let (vp, ap) = match model.parent[i] {
            Some(p) => (vb[p], ab[p]),
            None => (Motion::zero(), a0),
        };
        let inertia = &model.inertias[i];
        let vj = j.motion_local(v);
        let vi = x.inv_act_motion(&vp) + vj;
        let ai = x.inv_act_motion(&ap) + vi.cross(&vj);
        vb[i] = vi;
        ab[i] = ai;
        f[i] = inertia.apply(&ai) + vi.cross_force(&inertia.apply(&vi));
    }
    backward(model, x_up, f, tau.as_mut_slice());
}

#[inline(always)]
fn backward(model: &Model, x_up: &[Transform], f: &mut [Force], out: &mut [f64]) {
    for i in (0..model.nbodies()).rev() {
        let j = &model.joints[i];
        let fi = f[i];
        j.project_local(&fi, out);
        if let Some(p) = model.parent[i] {
            f[p] += x_up[i].act_force(&fi);
        }
    }
}

/// The gravity vector `g(q) = RNEA(q, 0, 0)`, by a pass that carries only the
/// (purely linear, body-axes) fictitious acceleration `−g` and the resulting
/// gravity wrenches.
///
/// Reads `q`. Writes `data.dynamics.g`, the RNEA workspace (`a`, `f`) and `data.li_m_i`.
pub fn gravity(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64]) -> Result<()> {
    model.check_q(q)?;
    super::check_data(model, data)?;
    let (kin, dynamics) = data.parts_mut();
    let x_up = &mut kin.li_m_i;
    let DynamicsData { a: ab, f, g, .. } = dynamics;
    let g0 = -model.gravity;
    each_joint_sin_cos(model, model.nbodies(), |k| k, q, |i, s, c| {
        let j = &model.joints[i];
        let x = j.transform_sin_cos(q, s, c);
        let ap = match model.parent[i] {
            Some(p) => ab[p].lin,
            None => g0,
        };
        // ⁱX_λ (0, a) = (0, Rᵀ a)
        let al = x.rot.tr_mul(&ap);
        let inertia = &model.inertias[i];
        let lin = al * inertia.mass;
        x_up[i] = x;
        ab[i] = Motion { ang: Vec3::zeros(), lin: al };
        f[i] = Force { ang: inertia.com.cross(&lin), lin };
    });
    backward(model, x_up, f, g.as_mut_slice());
    Ok(())
}

/// The bias forces: b(q, q̇) and g(q) of `A q̈ + b + g = Γ`, from one RNEA pass at
/// q̈ = 0 with gravity (b + g) and the gravity pass (g); b = (b + g) − g.
///
/// Reads `q` (nq), `v` (nv). Writes `data.dynamics.b`, `data.dynamics.g`,
/// `data.dynamics.tau` (= b + g) and the RNEA workspace. Needs nothing to have run.
pub fn bias_forces(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64], v: &[f64]) -> Result<()> {
    model.check_q(q)?;
    super::check_data(model, data)?;
    model.check_v("v", v)?;
    let a0 = Motion { ang: Vec3::zeros(), lin: -model.gravity };
    pass(model, data, q, Some(v), None, a0, None, Out::Tau);
    gravity(model, data, q)?;
    let DynamicsData { tau, b, g, .. } = data.parts_mut().1;
    b.copy_from(tau);
    *b -= &*g;
    Ok(())
}
