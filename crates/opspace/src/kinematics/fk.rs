//! Forward kinematics: one forward pass over the tree (Featherstone 2008, §4.?):
//! `liMi = X_tree · X_J(q_i)`, `oMi = oM_λ(i) · liMi`.

use super::KinematicsData;
use crate::error::Result;
use crate::model::Model;
use crate::spatial::{Motion, Transform};

/// One body of the forward pass: `liMi = X_tree · X_J(q_i)`, `oMi = oM_λ(i) · liMi`,
/// written into `li_m_i[i]` and `o_m_i[i]` (the parent's `o_m_i` must be current);
/// returns `oMi`. The FK loop of [`forward_kinematics`], [`forward_kinematics_support`],
/// CRBA and ABA.
#[inline(always)]
pub(crate) fn body_pose(model: &Model, i: usize, q: &[f64], li_m_i: &mut [Transform], o_m_i: &mut [Transform]) -> Transform {
    let (li, o) = match model.parent[i] {
        Some(p) => model.joints[i].transform_after(&o_m_i[p], q),
        None => {
            let li = model.joints[i].transform(q);
            (li, li)
        }
    };
    li_m_i[i] = li;
    o_m_i[i] = o;
    o
}

/// One body of the velocity recursion, given the joint's velocity `vj = S_i q̇_i` (world
/// axes, at the world origin): `V_i = V_λ + vj`, written into `ov[i]` and returned. Used
/// by [`forward_kinematics_with_velocity`] and ABA.
#[inline(always)]
pub(crate) fn body_velocity(model: &Model, i: usize, vj: Motion, ov: &mut [Motion]) -> Motion {
    let vi = match model.parent[i] {
        Some(p) => ov[p] + vj,
        None => vj,
    };
    ov[i] = vi;
    vi
}

/// Forward kinematics of every body.
///
/// Reads `q` (nq, finite). Writes `data.li_m_i` and `data.o_m_i`.
pub fn forward_kinematics(model: &Model, data: &mut impl AsMut<KinematicsData>, q: &[f64]) -> Result<()> {
    model.check_q(q)?;
    let data = data.as_mut();
    for i in 0..model.nbodies() {
        body_pose(model, i, q, &mut data.li_m_i, &mut data.o_m_i);
    }
    Ok(())
}

/// Forward kinematics of the bodies that support `frame` only: its body and that body's
/// ancestors, which is all that [`frame_pose`] and [`super::frame_jacobian`] of this frame
/// read. On a tree it is much cheaper than [`forward_kinematics`] (Talos's hand: 9 of 34
/// bodies); on a chain it is the same work.
///
/// Reads `q` (nq, finite). Writes `data.li_m_i` and `data.o_m_i` of those bodies; the
/// entries of the other bodies are left as they were (stale), so run
/// [`forward_kinematics`] before anything that reads them.
pub fn forward_kinematics_support(model: &Model, data: &mut impl AsMut<KinematicsData>, q: &[f64], frame: usize) -> Result<()> {
    model.check_q(q)?;
    model.check_frame(frame)?;
    // The path root → body, collected leaf-first on the stack (no allocation); a path
    // deeper than MAX_DEPTH falls back to the full pass (same result, more work).
    const MAX_DEPTH: usize = 64;
    let mut path = [0usize; MAX_DEPTH];
    let mut n = 0;
    let mut b = model.frames[frame].body;
    while let Some(i) = b {
        if n == MAX_DEPTH {
            return forward_kinematics(model, data, q);
        }
        path[n] = i;
        n += 1;
        b = model.parent[i];
    }
    let data = data.as_mut();
    for &i in path[..n].iter().rev() {
        body_pose(model, i, q, &mut data.li_m_i, &mut data.o_m_i);
    }
    Ok(())
}

/// Forward kinematics with velocities and the bias accelerations (q̈ = 0).
///
/// Reads `q` (nq), `v` (nv). Writes what [`forward_kinematics`] writes and
/// `data.ov`, `data.oa` (world axes, at the world origin):
/// `V_i = V_λ + S_i q̇_i`, `A_i = A_λ + V_i × S_i q̇_i`.
pub fn forward_kinematics_with_velocity(model: &Model, data: &mut impl AsMut<KinematicsData>, q: &[f64], v: &[f64]) -> Result<()> {
    forward_kinematics(model, data, q)?;
    model.check_v("v", v)?;
    let data = data.as_mut();
    for (i, j) in model.joints.iter().enumerate() {
        let vj = j.motion_world(&data.o_m_i[i], v);
        let vi = body_velocity(model, i, vj, &mut data.ov);
        let ap = model.parent[i].map_or(Motion::zero(), |p| data.oa[p]);
        data.oa[i] = ap + vi.cross(&vj);
    }
    Ok(())
}

/// World pose of one frame; needs FK.
#[inline]
pub fn frame_pose(model: &Model, data: &impl AsRef<KinematicsData>, frame: usize) -> Result<Transform> {
    let data = data.as_ref();
    model.check_frame(frame)?;
    let f = &model.frames[frame];
    Ok(match f.body {
        Some(b) => data.o_m_i[b].compose(&f.placement),
        None => f.placement,
    })
}

/// World poses of all frames. Needs FK; writes `data.o_m_f`.
pub fn update_frames(model: &Model, data: &mut impl AsMut<KinematicsData>) {
    let data = data.as_mut();
    for (k, f) in model.frames.iter().enumerate() {
        data.o_m_f[k] = match f.body {
            Some(b) => data.o_m_i[b].compose(&f.placement),
            None => f.placement,
        };
    }
}
