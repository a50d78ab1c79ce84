//! Kinetic and potential energy, body by body (independent of A and g, so
//! they check them: `T = ½ q̇ᵀ A q̇`, `g = ∂V/∂q`).

use super::DynamicsWorkspace;
use crate::error::Result;
use crate::kinematics::forward_kinematics;
use crate::model::Model;

/// Kinetic energy `T = Σ_i ½ v_iᵀ I_i v_i + Σ_k ½ armature_k q̇_k²` (body velocities
/// in body axes; the rotors' energy).
///
/// Reads `q`, `v`. Writes `data.li_m_i` and the RNEA workspace field `v` of
/// `data.dynamics`. Needs nothing to have run; allocates nothing.
pub fn kinetic_energy(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64], v: &[f64]) -> Result<f64> {
    model.check_q(q)?;
    super::check_data(model, data)?;
    model.check_v("v", v)?;
    let (kin, dd) = data.parts_mut();
    let li_m_i = &mut kin.li_m_i;
    let mut t = 0.0;
    for (i, j) in model.joints.iter().enumerate() {
        let x = j.transform(q);
        let vj = j.motion_local(v);
        let vi = match model.parent[i] {
            Some(p) => x.inv_act_motion(&dd.v[p]) + vj,
            None => vj,
        };
        li_m_i[i] = x;
        dd.v[i] = vi;
        t += model.inertias[i].kinetic_energy(&vi);
    }
    t += 0.5 * model.armature.iter().zip(v).map(|(a, x)| a * x * x).sum::<f64>();
    Ok(t)
}

/// Potential energy of gravity `V = −Σ_i m_i gᵀ c_i` (c_i the world centre of
/// mass of body i; V = 0 with every centre of mass at the world origin).
///
/// Reads `q`; runs forward kinematics (writes `data.li_m_i`, `data.o_m_i`).
pub fn potential_energy(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64]) -> Result<f64> {
    model.check_q(q)?;
    super::check_data(model, data)?;
    forward_kinematics(model, data, q)?;
    let mut v = 0.0;
    for (i, inertia) in model.inertias.iter().enumerate() {
        let c = data.parts().0.o_m_i[i].act_point(&inertia.com);
        v -= inertia.mass * model.gravity.dot(&c);
    }
    Ok(v)
}
