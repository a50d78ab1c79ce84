//! The joint-space inertia matrix A(q) by the composite rigid body algorithm
//! (Featherstone 2008, RBDA §6.2, Table 6.2), in world coordinates.
//!
//! With every quantity in world axes at the world origin, composite inertias
//! are plain sums and the force `F = I^c_i S_c` needs no transform on its way
//! up the tree:
//!
//! ```text
//! I^c_i = Σ_{k ∈ subtree(i)} I_k,        A_cd = A_dc = S_dᵀ I^c_i S_c
//! ```
//!
//! for every dof c of body i and every dof d of i or of an ancestor of i
//! (walked with λ, [`Model::dof_parent`]). Other entries are zero
//! (branch-induced sparsity). Multi-dof (floating) joints are handled column by
//! column through their motion subspace.

use super::{world_inertia, DynamicsData, DynamicsWorkspace};
use crate::error::Result;
use crate::model::Model;

/// Computes `A(q)`, full and symmetric, with the armature ([`Model::armature`]) on
/// its diagonal.
///
/// Reads `q` (nq). Writes `data.dynamics.mass_matrix` (nv × nv), the world
/// motion subspace columns `data.dynamics.s` and the composite inertias
/// `data.dynamics.ic` (world), and — as its first pass is forward kinematics —
/// `data.li_m_i` and `data.o_m_i` exactly as
/// [`crate::kinematics::forward_kinematics`] does. Clears
/// `data.dynamics.factorized`. Needs nothing to have run.
pub fn crba(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64]) -> Result<()> {
    model.check_q(q)?;
    super::check_data(model, data)?;
    crate::kinematics::forward_kinematics(model, data, q)?;
    crba_at_poses(model, data);
    Ok(())
}

/// CRBA from the body poses `data.o_m_i` of a forward-kinematics pass at the same q
/// (what [`crba`] runs first): writes what [`crba`] writes except `li_m_i`/`o_m_i`.
///
/// A is written on its branch-induced pattern only (the diagonal and the dof-parent chains,
/// both triangles); the entries outside it are the zeros of `DynamicsData::new`, which no
/// algorithm writes, so A is not cleared per call.
pub(crate) fn crba_at_poses(model: &Model, data: &mut impl DynamicsWorkspace) {
    let (kin, dynamics) = data.parts_mut();
    let o_m_i = &kin.o_m_i;
    let DynamicsData { s, ic, mass_matrix, factorized, .. } = dynamics;
    let dof_parent = &model.dof_parent;
    for (i, j) in model.joints.iter().enumerate() {
        let o = o_m_i[i];
        ic[i] = world_inertia(&model.inertias[i], &o);
        j.world_columns(&o, s);
    }
    let nv = model.nv;
    let a = mass_matrix.as_mut_slice(); // column-major: (r, c) at r + c nv
    for i in (0..model.nbodies()).rev() {
        let j = &model.joints[i];
        let ici = ic[i];
        for c in j.idx_v..j.idx_v + j.nv {
            let f = ici.apply(&s[c]);
            let mut d = c;
            loop {
                let val = s[d].dot(&f);
                a[c + d * nv] = val;
                a[d + c * nv] = val;
                d = dof_parent[d];
                if d == usize::MAX {
                    break;
                }
            }
        }
        if let Some(p) = model.parent[i] {
            ic[p].add_assign(&ici);
        }
    }
    for (k, arm) in model.armature.iter().enumerate() {
        a[k + k * nv] += arm;
    }
    *factorized = false;
}
