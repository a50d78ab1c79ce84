//! The joint-space inertia matrix A(q) by the composite rigid body algorithm
//! (Featherstone 2008, RBDA §6.2, Table 6.2), in world coordinates.
//!
//! With every quantity in world axes at the origin of B (body 0's origin, see
//! [`crate::kinematics::KinematicsData::base`]: A does not depend on where the robot
//! stands, issue 14), composite inertias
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
use crate::model::{JointKind, Model};
use crate::spatial::{dot_pairs, force_of_pairs, pairs};

/// Computes `A(q)`, full and symmetric, with the armature ([`Model::armature`]) on
/// its diagonal.
///
/// Reads `q` (nq). Writes `data.dynamics.mass_matrix` (nv × nv), the world
/// motion subspace columns `data.dynamics.s` and the composite inertias
/// `data.dynamics.ic` (world), and — as its first pass is forward kinematics —
/// `data.li_m_i` and `data.b_m_i` exactly as
/// [`crate::kinematics::forward_kinematics`] does. Clears
/// `data.dynamics.factorized`. Needs nothing to have run.
pub fn crba(model: &Model, data: &mut impl DynamicsWorkspace, q: &[f64]) -> Result<()> {
    super::check_data(model, data)?;
    // (a separate pass: FK fused into the loop of world inertias ran 582 more instructions
    // per Panda call, the values live across each joint's sin/cos call spilled)
    crate::kinematics::forward_kinematics(model, data, q)?; // (checks q)
    crba_at_poses(model, data);
    Ok(())
}

/// CRBA from the body poses `data.b_m_i` of a forward-kinematics pass at the same q
/// (what [`crba`] runs first): writes what [`crba`] writes except `li_m_i`/`b_m_i`.
///
/// A is written on its branch-induced pattern only (the diagonal and the dof-parent chains,
/// both triangles); the entries outside it are the zeros of `DynamicsData::new`, which no
/// algorithm writes, so A is not cleared per call.
pub(crate) fn crba_at_poses(model: &Model, data: &mut impl DynamicsWorkspace) {
    // (two copies of the loop: with a floating base's block, and without a test for one)
    let floating = matches!(model.joints.first(), Some(j0) if matches!(j0.kind, JointKind::Floating) && j0.nv == 6)
        && model.parent.first() == Some(&None);
    if floating {
        crba_at_poses_impl::<true>(model, data)
    } else {
        crba_at_poses_impl::<false>(model, data)
    }
}

#[inline(always)]
fn crba_at_poses_impl<const FLOATING: bool>(model: &Model, data: &mut impl DynamicsWorkspace) {
    let (kin, dynamics) = data.parts_mut();
    let DynamicsData { s, ic, mass_matrix, factorized, .. } = dynamics;
    let dof_parent = &model.dof_parent;
    for (i, j) in model.joints.iter().enumerate() {
        let o = &kin.b_m_i[i]; // in B: A does not depend on where the robot stands
        ic[i] = world_inertia(&model.inertias[i], o);
        j.world_columns(o, s);
    }
    let nv = model.nv;
    let a = mass_matrix.as_mut_slice(); // column-major: (r, c) at r + c nv
    let arm = &model.armature;
    assert!(a.len() == nv * nv && s.len() == nv && dof_parent.len() == nv);
    // A floating base (the root body's joint): the last of its six dofs, where the chains of
    // the other dofs enter it (usize::MAX: none); the other dofs' entries in its six rows are
    // formed as a block (below). Its own 6 × 6 block takes the general walk.
    let base = kin.b_m_i.first();
    let base_last = if FLOATING { model.joints[0].idx_v + 5 } else { usize::MAX };
    assert!(base_last == usize::MAX || base_last < nv);
    for i in (0..model.nbodies()).rev() {
        let j = &model.joints[i];
        // (borrowed, not copied: the composite is added into the parent's below, p < i)
        let (ic_lo, ic_hi) = ic.split_at_mut(i);
        let ici = &ic_hi[0];
        // (the base's own dofs walk their chains down to dof 0 as any other)
        let base_last = if FLOATING && i > 0 { base_last } else { usize::MAX };
        for c in j.idx_v..j.idx_v + j.nv {
            let fp = ici.apply_pairs(&s[c]); // F = I^c S_c (c < s.len() = nv from here on)
            a[c + c * nv] = dot_pairs(&pairs(s[c].as_array()), &fp) + arm[c];
            // the ancestors d of c: λ(c), λ(λ(c)), ... (usize::MAX ends the chain), down to
            // the floating base's dofs if there is one (`base_last`, below)
            let mut d = dof_parent[c];
            while d < nv && d != base_last {
                // SAFETY: c < nv and d < nv = s.len(), so s[d] exists and c + d nv and d + c nv
                // are at most nv − 1 + (nv − 1) nv = nv² − 1 < a.len(). (The hot loop of CRBA:
                // these bounds checks, which the compiler cannot drop, are a tenth of it.)
                unsafe {
                    let val = dot_pairs(&pairs(s.get_unchecked(d).as_array()), &fp);
                    *a.get_unchecked_mut(c + d * nv) = val;
                    *a.get_unchecked_mut(d + c * nv) = val;
                }
                d = dof_parent[d];
            }
            if let (true, true, Some(base)) = (FLOATING, d < nv, base) {
                // (the walk stopped at d = base_last) The six dofs of a floating base (body 0,
                // pose (R, p) in B): S = (0, r_k) and (r_k, p × r_k) with r_k the columns of R,
                // so S · F is r_k · f and r_k · (n − p × f): Rᵀ f and Rᵀ (n − p × f), 39 flops
                // for the six entries instead of 66.
                let f = force_of_pairs(&fp);
                let (lin, ang) = (base.rot.tr_mul(&f.lin), base.rot.tr_mul(&(f.ang - base.trans.cross(&f.lin))));
                let d0 = base_last - 5;
                for k in 0..3 {
                    // SAFETY: d0 + 5 = base_last < nv (a dof of the model) and c < nv, so every
                    // index is below nv² = a.len().
                    unsafe {
                        *a.get_unchecked_mut(c + (d0 + k) * nv) = lin[k];
                        *a.get_unchecked_mut(d0 + k + c * nv) = lin[k];
                        *a.get_unchecked_mut(c + (d0 + 3 + k) * nv) = ang[k];
                        *a.get_unchecked_mut(d0 + 3 + k + c * nv) = ang[k];
                    }
                }
            }
        }
        if let Some(p) = model.parent[i] {
            ic_lo[p].add_assign(ici);
        }
    }
    *factorized = false;
}
