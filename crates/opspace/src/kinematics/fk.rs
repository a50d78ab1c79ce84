//! Forward kinematics: one forward pass over the tree (Featherstone 2008, §4.?):
//! `liMi = X_tree · X_J(q_i)`, `oMi = oM_λ(i) · liMi`.

use crate::data::Data;
use crate::error::Result;
use crate::model::{AxisKind, Joint, JointKind, Model};
use crate::spatial::{quat_to_rot, Mat3, Motion, Transform, Vec3};

/// `R · Rot(axis, angle)` for a unit axis, cheap for coordinate axes.
#[inline(always)]
fn rotate_about(r: &Mat3, kind: AxisKind, axis: &Vec3, s: f64, c: f64) -> Mat3 {
    match kind {
        AxisKind::Z => {
            let (c0, c1) = (r.column(0), r.column(1));
            Mat3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, r.column(2).into_owned()])
        }
        AxisKind::Y => {
            let (c0, c2) = (r.column(0), r.column(2));
            Mat3::from_columns(&[c0 * c - c2 * s, r.column(1).into_owned(), c2 * c + c0 * s])
        }
        AxisKind::X => {
            let (c1, c2) = (r.column(1), r.column(2));
            Mat3::from_columns(&[r.column(0).into_owned(), c1 * c + c2 * s, c2 * c - c1 * s])
        }
        AxisKind::General => {
            let t = 1.0 - c;
            let (x, y, z) = (axis.x, axis.y, axis.z);
            let rj = Mat3::new(
                t * x * x + c,
                t * x * y - s * z,
                t * x * z + s * y,
                t * x * y + s * z,
                t * y * y + c,
                t * y * z - s * x,
                t * x * z - s * y,
                t * y * z + s * x,
                t * z * z + c,
            );
            r * rj
        }
    }
}

/// `X_tree · X_J(q)` of one joint: the pose of its body in the parent body.
/// `q` is the whole configuration vector.
#[inline]
pub fn joint_transform(j: &Joint, q: &[f64]) -> Transform {
    let p = &j.placement;
    match j.kind {
        JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
            let (s, c) = q[j.idx_q].sin_cos();
            Transform { rot: rotate_about(&p.rot, j.axis_kind, &axis, s, c), trans: p.trans }
        }
        JointKind::Prismatic { axis } => Transform { rot: p.rot, trans: p.trans + p.rot * (axis * q[j.idx_q]) },
        JointKind::Floating => {
            let i = j.idx_q;
            let x = Transform { rot: quat_to_rot(q[i + 3], q[i + 4], q[i + 5], q[i + 6]), trans: Vec3::new(q[i], q[i + 1], q[i + 2]) };
            p.compose(&x)
        }
        JointKind::Fixed => *p,
    }
}

/// Forward kinematics of every body.
///
/// Reads `q` (nq, finite). Writes `data.li_m_i` and `data.o_m_i`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    model.check_q(q)?;
    for (i, j) in model.joints.iter().enumerate() {
        let li = joint_transform(j, q);
        data.o_m_i[i] = match model.parent[i] {
            Some(p) => data.o_m_i[p].compose(&li),
            None => li,
        };
        data.li_m_i[i] = li;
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
pub fn forward_kinematics_support(model: &Model, data: &mut Data, q: &[f64], frame: usize) -> Result<()> {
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
    for &i in path[..n].iter().rev() {
        let li = joint_transform(&model.joints[i], q);
        data.o_m_i[i] = match model.parent[i] {
            Some(p) => data.o_m_i[p].compose(&li),
            None => li,
        };
        data.li_m_i[i] = li;
    }
    Ok(())
}

/// The joint's velocity `S q̇` in world axes at the world origin; needs `data.o_m_i`.
#[inline]
pub(crate) fn joint_velocity_world(j: &Joint, o_m_i: &Transform, v: &[f64]) -> Motion {
    match j.kind {
        JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
            let w = o_m_i.rot * axis * v[j.idx_v];
            Motion { ang: w, lin: o_m_i.trans.cross(&w) }
        }
        JointKind::Prismatic { axis } => Motion { ang: Vec3::zeros(), lin: o_m_i.rot * axis * v[j.idx_v] },
        JointKind::Floating => {
            let i = j.idx_v;
            let local = Motion { ang: Vec3::new(v[i + 3], v[i + 4], v[i + 5]), lin: Vec3::new(v[i], v[i + 1], v[i + 2]) };
            o_m_i.act_motion(&local)
        }
        JointKind::Fixed => Motion::zero(),
    }
}

/// Forward kinematics with velocities and the bias accelerations (q̈ = 0).
///
/// Reads `q` (nq), `v` (nv). Writes what [`forward_kinematics`] writes and
/// `data.ov`, `data.oa` (world axes, at the world origin):
/// `V_i = V_λ + S_i q̇_i`, `A_i = A_λ + V_i × S_i q̇_i`.
pub fn forward_kinematics_with_velocity(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    forward_kinematics(model, data, q)?;
    model.check_v("v", v)?;
    for (i, j) in model.joints.iter().enumerate() {
        let vj = joint_velocity_world(j, &data.o_m_i[i], v);
        let (vp, ap) = match model.parent[i] {
            Some(p) => (data.ov[p], data.oa[p]),
            None => (Motion::zero(), Motion::zero()),
        };
        let vi = vp + vj;
        data.ov[i] = vi;
        data.oa[i] = ap + vi.cross(&vj);
    }
    Ok(())
}

/// World pose of one frame; needs FK.
#[inline]
pub fn frame_pose(model: &Model, data: &Data, frame: usize) -> Result<Transform> {
    model.check_frame(frame)?;
    let f = &model.frames[frame];
    Ok(match f.body {
        Some(b) => data.o_m_i[b].compose(&f.placement),
        None => f.placement,
    })
}

/// World poses of all frames. Needs FK; writes `data.o_m_f`.
pub fn update_frames(model: &Model, data: &mut Data) {
    for (k, f) in model.frames.iter().enumerate() {
        data.o_m_f[k] = match f.body {
            Some(b) => data.o_m_i[b].compose(&f.placement),
            None => f.placement,
        };
    }
}
