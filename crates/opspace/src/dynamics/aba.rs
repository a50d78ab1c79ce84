//! Forward dynamics q̈ = ABA(q, q̇, Γ, f_ext) by the articulated-body algorithm
//! (Featherstone 2008, RBDA §7.3, Table 7.1), in world coordinates.
//!
//! All spatial quantities are in world axes at the world origin, so the
//! articulated inertias and bias forces pass to the parent without a
//! transform (as in Pinocchio's world-convention ABA). In these coordinates a
//! motion subspace fixed in body i changes as `Ṡ_i = v_i × S_i`, which gives
//! the velocity-product term `c_i = v_i × S_i q̇_i`:
//!
//! ```text
//! pass 1 (i = 1..N):  v_i = v_λ + S_i q̇_i,  c_i = v_i × S_i q̇_i,
//!                     I^A_i = I_i,  p^A_i = v_i ×* I_i v_i − f_i^ext
//! pass 2 (i = N..1):  U_i = I^A_i S_i,  D_i = S_iᵀ U_i,  u_i = τ_i − S_iᵀ p^A_i,
//!                     I^a = I^A_i − U_i D_i⁻¹ U_iᵀ,  p^a = p^A_i + I^a c_i + U_i D_i⁻¹ u_i,
//!                     I^A_λ += I^a,  p^A_λ += p^a
//! pass 3 (i = 1..N):  a'_i = a_λ + c_i (a_0 = −g),  q̈_i = D_i⁻¹ (u_i − U_iᵀ a'_i),
//!                     a_i = a'_i + S_i q̈_i
//! ```

use super::{check_fext, world_columns, world_inertia, DynamicsData};
use crate::data::Data;
use crate::error::{check_vector, Error, Result};
use crate::kinematics::joint_transform;
use crate::model::Model;
use crate::spatial::{Force, Motion, Vec3};
use nalgebra::{Matrix6, Vector6};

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

/// Forward dynamics: the q̈ that solves `A q̈ + b + g − Σ J_iᵀ f_i^ext = Γ`.
///
/// Reads `q` (nq), `v` (nv), `tau` (nv), optional external forces (one per
/// body, body axes at the body origin, as for [`super::rnea`]). Writes
/// `data.dynamics.ddq` (q̈), the ABA workspace of `data.dynamics` (`s`, `ov`,
/// `c`, `ia`, `pa`, `u_col`, `d_inv`, `u`, `oa`), and `data.li_m_i`,
/// `data.o_m_i` as [`crate::kinematics::forward_kinematics`] does. Needs
/// nothing to have run.
///
/// Errors: [`Error::Singular`] if a joint's articulated inertia `D_i` is not
/// positive (a massless subtree on a joint, so A is singular).
pub fn aba(model: &Model, data: &mut Data, q: &[f64], v: &[f64], tau: &[f64], f_ext: Option<&[Force]>) -> Result<()> {
    model.check_q(q)?;
    super::check_data(model, data)?;
    model.check_v("v", v)?;
    check_vector("tau", tau, model.nv)?;
    check_fext(model, f_ext)?;
    let Data { li_m_i, o_m_i, dynamics, .. } = data;
    let DynamicsData { s, ov, c, ia, pa, u_col, d_inv, u, oa, ddq, .. } = dynamics;
    let nb = model.nbodies();

    for (i, j) in model.joints.iter().enumerate() {
        let li = joint_transform(j, q);
        let o = match model.parent[i] {
            Some(p) => o_m_i[p].compose(&li),
            None => li,
        };
        li_m_i[i] = li;
        o_m_i[i] = o;
        world_columns(&j.kind, j.idx_v, &o, s);
        let mut vj = Motion::zero();
        for d in j.idx_v..j.idx_v + j.nv {
            vj += s[d].scale(v[d]);
        }
        let vi = match model.parent[i] {
            Some(p) => ov[p] + vj,
            None => vj,
        };
        ov[i] = vi;
        c[i] = vi.cross(&vj);
        let inertia = world_inertia(&model.inertias[i], &o);
        ia[i] = inertia.matrix();
        let mut p = vi.cross_force(&inertia.apply(&vi));
        if let Some(fe) = f_ext {
            p -= o.act_force(&fe[i]);
        }
        pa[i] = p;
    }

    for i in (0..nb).rev() {
        let j = &model.joints[i];
        let iai = ia[i];
        let pai = pa[i];
        if j.nv == 1 {
            let d = j.idx_v;
            let uu = iai * m6(&s[d]);
            let dd = s[d].dot(&f_of(&uu));
            if dd.is_nan() || dd <= 0.0 {
                return Err(Error::Singular(format!(
                    "articulated inertia of joint '{}' is {dd:e}: the subtree it moves has no inertia along it",
                    j.name
                )));
            }
            let dinv = 1.0 / dd;
            let ui = tau[d] - s[d].dot(&pai);
            u_col[d] = f_of(&uu);
            d_inv[i][(0, 0)] = dinv;
            u[d] = ui;
            if let Some(p) = model.parent[i] {
                let udi = uu * dinv;
                let ia_a = iai - udi * uu.transpose();
                let pa_a = f6(&pai) + ia_a * m6(&c[i]) + udi * ui;
                ia[p] += ia_a;
                pa[p] += f_of(&pa_a);
            }
        } else {
            // A multi-dof (floating) joint: S is 6 × nv_j with nv_j = 6.
            let n = j.nv;
            let mut sm = Matrix6::zeros();
            for k in 0..n {
                sm.set_column(k, &m6(&s[j.idx_v + k]));
            }
            let um = iai * sm;
            let dm = sm.transpose() * um;
            let chol = dm.cholesky().ok_or_else(|| {
                Error::Singular(format!("articulated inertia of joint '{}' is not positive definite", j.name))
            })?;
            let dinv = chol.inverse();
            let mut uv = Vector6::zeros();
            for k in 0..n {
                let dk = j.idx_v + k;
                u_col[dk] = f_of(&um.column(k).into_owned());
                uv[k] = tau[dk] - s[dk].dot(&pai);
                u[dk] = uv[k];
            }
            d_inv[i] = dinv;
            if let Some(p) = model.parent[i] {
                let udi = um * dinv;
                let ia_a = iai - udi * um.transpose();
                let pa_a = f6(&pai) + ia_a * m6(&c[i]) + udi * uv;
                ia[p] += ia_a;
                pa[p] += f_of(&pa_a);
            }
        }
    }

    let a0 = Motion { ang: Vec3::zeros(), lin: -model.gravity };
    let qdd = ddq.as_mut_slice();
    for (i, j) in model.joints.iter().enumerate() {
        let ap = match model.parent[i] {
            Some(p) => oa[p],
            None => a0,
        };
        let mut ai = ap + c[i];
        if j.nv == 1 {
            let d = j.idx_v;
            let x = (u[d] - ai.dot(&u_col[d])) * d_inv[i][(0, 0)];
            qdd[d] = x;
            ai += s[d].scale(x);
        } else {
            let n = j.nv;
            let mut r = Vector6::zeros();
            for k in 0..n {
                let dk = j.idx_v + k;
                r[k] = u[dk] - ai.dot(&u_col[dk]);
            }
            let x = d_inv[i] * r;
            for k in 0..n {
                let dk = j.idx_v + k;
                qdd[dk] = x[k];
                ai += s[dk].scale(x[k]);
            }
        }
        oa[i] = ai;
    }
    Ok(())
}
