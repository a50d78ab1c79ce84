//! Forward kinematics: one forward pass over the tree (Featherstone 2008, §4.?):
//! `liMi = X_tree · X_J(q_i)`, `oMi = oM_λ(i) · liMi`.

use super::KinematicsData;
use crate::error::Result;
use crate::model::{Joint, Model};
use crate::spatial::{sin_cos_each, Motion, Transform, Vec3};

/// One body of the forward pass: `liMi = X_tree · X_J(q_i)` and the pose in B (world
/// axes, origin at body 0's origin), `bMi = bM_λ(i) · liMi` (the parent's entry must be
/// current; body 0 sets `base`; the world pose is `(R_i, b_m_i.trans + base)`), given
/// `(s, c)`, the sine and cosine of the joint's angle from [`each_joint_sin_cos`]. Writes
/// `li_m_i[i]`, `b_m_i[i]`; returns `bMi`, the pose that the world-axes algorithms (CRBA,
/// ABA, Jacobians) use, so that their results do not depend on where the robot stands.
/// The FK loop of [`forward_kinematics`], [`forward_kinematics_support`], CRBA and ABA.
#[inline(always)]
pub(crate) fn body_pose(model: &Model, i: usize, q: &[f64], kin: &mut KinematicsData, s: f64, c: f64) -> Transform {
    pose_into(&model.joints[i], model.parent[i], i, q, &mut kin.li_m_i, &mut kin.b_m_i, &mut kin.base, s, c)
}

/// [`body_pose`] of body `i` (joint `j`, parent `parent`) into the slices of poses.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pose_into(j: &Joint, parent: Option<usize>, i: usize, q: &[f64], li_m_i: &mut [Transform], b_m_i: &mut [Transform], base: &mut Vec3, s: f64, c: f64) -> Transform {
    let (before, rest) = b_m_i.split_at_mut(i);
    let b = &mut rest[0];
    match parent {
        Some(p) => j.place_after_sin_cos(&before[p], q, s, c, &mut li_m_i[i], b),
        None => {
            let li = j.transform_sin_cos(q, s, c);
            if i == 0 {
                *base = li.trans;
            }
            li.store_columns(&mut li_m_i[i]);
            Transform { rot: li.rot, trans: li.trans - *base }.store_columns(b);
        }
    }
    *b
}

/// One body of the velocity recursion, given the joint's velocity `vj = S_i q̇_i` (world
/// axes, at the origin of B): `V_i = V_λ + vj`, written into `ov[i]` and returned. Used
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
/// Reads `q` (nq, finite). Writes `data.li_m_i`, `data.b_m_i` and `data.base`.
pub fn forward_kinematics(model: &Model, data: &mut impl AsMut<KinematicsData>, q: &[f64]) -> Result<()> {
    model.check_q(q)?;
    poses_below(model, model.nbodies(), q, data.as_mut());
    Ok(())
}

/// [`body_pose`] of bodies `0..n` in order.
#[inline(always)]
fn poses_below(model: &Model, n: usize, q: &[f64], kin: &mut KinematicsData) {
    poses_along(model, n, |k| k, q, kin);
}

/// [`body_pose`] of bodies `body(0), …, body(n − 1)`, in that order (each body's parent
/// before it), with their joint angles' sines and cosines from [`each_joint_sin_cos`].
#[inline(always)]
fn poses_along(model: &Model, n: usize, body: impl Fn(usize) -> usize, q: &[f64], kin: &mut KinematicsData) {
    let nb = model.nbodies();
    let (joints, parents, li_m_i, b_m_i) = (&model.joints[..nb], &model.parent[..nb], &mut kin.li_m_i[..nb], &mut kin.b_m_i[..nb]);
    let base = &mut kin.base;
    each_joint_sin_cos(model, n, &body, q, #[inline(always)] |k, s, c| {
        let i = body(k);
        pose_into(&joints[i], parents[i], i, q, li_m_i, b_m_i, base, s, c);
    });
}

/// Calls `f(k, s, c)` for k = 0, …, n − 1 in order, with `(s, c)` the sine and cosine of
/// the angle of body `body(k)`'s joint ((0, 1) for a joint that does not turn). The
/// sines and cosines come first, sixteen at a time, from [`sin_cos_each`], two per SIMD
/// instruction, where the standard library's `sin_cos` is two calls per joint that also
/// keep the pass's values on the stack across them (Panda FK: 2 427 → 2 059
/// instructions per call). Every pass that places the bodies runs through it.
#[inline(always)]
pub(crate) fn each_joint_sin_cos(model: &Model, n: usize, body: impl Fn(usize) -> usize, q: &[f64], mut f: impl FnMut(usize, f64, f64)) {
    const CHUNK: usize = 16;
    let joints = &model.joints[..];
    let (mut s, mut c) = ([0.0; CHUNK], [0.0; CHUNK]);
    let mut start = 0;
    while start < n {
        let m = CHUNK.min(n - start);
        sin_cos_each(m, |k| joints[body(start + k)].angle(q), &mut s[..m], &mut c[..m]);
        for k in 0..m {
            f(start + k, s[k], c[k]);
        }
        start += m;
    }
}

/// Forward kinematics of the bodies that support `frame` only: its body and that body's
/// ancestors, which is all that [`frame_pose`] and [`super::frame_jacobian`] of this frame
/// read. On a tree it is much cheaper than [`forward_kinematics`] (Talos's hand: 9 of 34
/// bodies); on a chain it is the same work.
///
/// Reads `q` (nq, finite). Writes `data.li_m_i`, `data.b_m_i` of those
/// bodies (and of body 0, which places B: `data.base`); the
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
    if n > 0 && path[0] == n - 1 {
        // the path's n indices decrease from n − 1: it is bodies 0..n (a serial arm from
        // the root), the plain loop
        poses_below(model, n, q, data);
        return Ok(());
    }
    if (n == 0 || path[n - 1] != 0) && model.nbodies() > 0 {
        poses_along(model, 1, |_| 0, q, data); // B's origin: body 0 is in another tree (or none)
    }
    poses_along(model, n, |k| path[n - 1 - k], q, data);
    Ok(())
}

/// Forward kinematics with velocities and the bias accelerations (q̈ = 0).
///
/// Reads `q` (nq), `v` (nv). Writes what [`forward_kinematics`] writes and
/// `data.ov`, `data.oa` (world axes, at the origin of B, `data.base`):
/// `V_i = V_λ + S_i q̇_i`, `A_i = A_λ + V_i × S_i q̇_i`.
pub fn forward_kinematics_with_velocity(model: &Model, data: &mut impl AsMut<KinematicsData>, q: &[f64], v: &[f64]) -> Result<()> {
    forward_kinematics(model, data, q)?;
    model.check_v("v", v)?;
    let data = data.as_mut();
    for (i, j) in model.joints.iter().enumerate() {
        let vj = j.motion_world(&data.b_m_i[i], v);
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
        Some(b) => data.o_m_i(b).compose(&f.placement),
        None => f.placement,
    })
}

/// Pose of one frame in B (world axes, origin at `data.base`); needs FK. The world-axes
/// functions (Jacobians, velocities) work with it, so that their round-off does not grow
/// with the distance from the world origin.
#[inline]
pub(crate) fn frame_pose_b(model: &Model, data: &KinematicsData, frame: usize) -> Result<Transform> {
    model.check_frame(frame)?;
    let f = &model.frames[frame];
    Ok(match f.body {
        Some(b) => data.b_m_i[b].compose(&f.placement),
        None => Transform { rot: f.placement.rot, trans: f.placement.trans - data.base },
    })
}

/// World poses of all frames. Needs FK; writes `data.o_m_f`.
pub fn update_frames(model: &Model, data: &mut impl AsMut<KinematicsData>) {
    let data = data.as_mut();
    for (k, f) in model.frames.iter().enumerate() {
        data.o_m_f[k] = match f.body {
            Some(b) => data.o_m_i(b).compose(&f.placement),
            None => f.placement,
        };
    }
}
