//! The notes' explicit forms of the joint-space dynamics, from the Jacobians of
//! the links' centres of mass: a reference and teaching API, independent of the
//! recursive algorithms (it uses only the kinematics' frame Jacobians).
//!
//! ```text
//! A(q) = Σ_i ( m_i J_viᵀ J_vi + J_ωiᵀ I_i J_ωi )      g(q) = −Σ_i J_viᵀ m_i g
//! ```
//!
//! with `J_vi` the Jacobian of the centre of mass of body i (world axes),
//! `J_ωi` its angular-velocity Jacobian and `I_i` its rotational inertia about
//! the centre of mass in world axes. (Each "link" here is a moving body: links
//! attached by fixed joints are already merged into it.)
//!
//! These functions allocate their results (they are not hot paths).

use crate::error::{Error, Result};
use crate::kinematics::{forward_kinematics, frame_jacobian, Expressed, KinematicsData};
use crate::model::Model;
use nalgebra::{DMatrix, DVector, Dyn, Matrix, StorageMut};

/// The 6 × nv Jacobian `[J_v; J_ω]` of the centre of mass of body `body`, world axes.
///
/// Needs [`crate::kinematics::forward_kinematics`]. Writes `out`.
pub fn com_jacobian<S: StorageMut<f64, Dyn, Dyn>>(model: &Model, data: &impl AsRef<KinematicsData>, body: usize, out: &mut Matrix<f64, Dyn, Dyn, S>) -> Result<()> {
    if body >= model.nbodies() {
        return Err(Error::invalid("body", format!("index {body} out of range (the model has {} bodies)", model.nbodies())));
    }
    let fid = model.frame_id(&model.body_names[body])?;
    let frame = &model.frames[fid];
    if frame.body != Some(body) {
        return Err(Error::InvalidModel(format!("frame '{}' is not carried by body {body}", frame.name)));
    }
    let point = frame.placement.inv_act_point(&model.inertias[body].com);
    frame_jacobian(model, data, fid, &point, Expressed::World, out)
}

/// `A(q) = Σ (m_i J_viᵀ J_vi + J_ωiᵀ I_i J_ωi) + diag(armature)`.
///
/// Reads `q`; runs forward kinematics (writes `data.li_m_i`, `data.o_m_i`).
pub fn mass_matrix_explicit(model: &Model, data: &mut impl AsMut<KinematicsData>, q: &[f64]) -> Result<DMatrix<f64>> {
    forward_kinematics(model, data, q)?;
    let data = data.as_mut();
    let nv = model.nv;
    let mut a = DMatrix::zeros(nv, nv);
    let mut j = DMatrix::zeros(6, nv);
    for b in 0..model.nbodies() {
        com_jacobian(model, &*data, b, &mut j)?;
        let inertia = &model.inertias[b];
        let r = data.o_m_i[b].rot;
        let i_world = r * inertia.inertia_com * r.transpose();
        let jv = j.rows(0, 3);
        let jw = j.rows(3, 3);
        a += jv.transpose() * jv * inertia.mass + jw.transpose() * (i_world * jw);
    }
    for (k, arm) in model.armature.iter().enumerate() {
        a[(k, k)] += arm;
    }
    Ok(a)
}

/// `g(q) = −Σ J_viᵀ m_i g`.
///
/// Reads `q`; runs forward kinematics (writes `data.li_m_i`, `data.o_m_i`).
pub fn gravity_explicit(model: &Model, data: &mut impl AsMut<KinematicsData>, q: &[f64]) -> Result<DVector<f64>> {
    forward_kinematics(model, data, q)?;
    let data = data.as_mut();
    let mut g = DVector::zeros(model.nv);
    let mut j = DMatrix::zeros(6, model.nv);
    for b in 0..model.nbodies() {
        com_jacobian(model, &*data, b, &mut j)?;
        let w = model.gravity * model.inertias[b].mass;
        g -= j.rows(0, 3).transpose() * w;
    }
    Ok(g)
}
