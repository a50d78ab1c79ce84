//! Frame Jacobians ⁰J and ¹J of a point fixed in a frame, J̇q̇ and J̇.
//!
//! Rows are `[linear; angular]`. `Expressed::World` gives ⁰J (the notes'
//! basic Jacobian J0): the velocity of the point and the angular velocity in
//! world axes. `Expressed::Local` gives ¹J = diag(Rᵀ, Rᵀ) ⁰J, the same
//! velocities in the frame's own axes (R = world orientation of the frame).

use super::KinematicsData;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::spatial::{Mat3, Motion, Transform, Vec3};
use nalgebra::{Dyn, Matrix, StorageMut, Vector6};

/// The axes a Jacobian (and its J̇q̇) is expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expressed {
    World,
    Local,
}

impl std::str::FromStr for Expressed {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "world" => Ok(Expressed::World),
            "local" => Ok(Expressed::Local),
            _ => Err(Error::invalid("expressed", format!("'{s}' is neither 'world' nor 'local'"))),
        }
    }
}

fn check_out<S: StorageMut<f64, Dyn, Dyn>>(model: &Model, out: &Matrix<f64, Dyn, Dyn, S>) -> Result<()> {
    if out.nrows() != 6 || out.ncols() != model.nv {
        return Err(Error::shape("jacobian output", format!("(6, {})", model.nv), format!("({}, {})", out.nrows(), out.ncols())));
    }
    Ok(())
}

/// Pose of the frame and position of the point `point` (frame coordinates) in B (world
/// axes, origin at `data.base`, where the body poses `b_m_i`, `ov` and `oa` are).
#[inline]
fn frame_and_point(model: &Model, data: &KinematicsData, frame: usize, point: &Vec3) -> Result<(Transform, Vec3)> {
    let x = super::fk::frame_pose_b(model, data, frame)?;
    let p = x.act_point(point);
    Ok((x, p))
}

/// Calls `f(body, column, S)` with each world spatial column S (at the origin of B)
/// of each joint that supports `body`.
#[inline]
fn for_each_support_column(model: &Model, data: &KinematicsData, body: Option<usize>, mut f: impl FnMut(usize, usize, Motion)) {
    let mut b = body;
    while let Some(i) = b {
        model.joints[i].for_each_world_column(&data.b_m_i[i], |c, s| f(i, c, s));
        b = model.parent[i];
    }
}

/// Column `c` of a 6-row `out` = `[lin; ang]` (one bounds check for the column, none per entry).
#[inline(always)]
fn write_col<S: StorageMut<f64, Dyn, Dyn>>(out: &mut Matrix<f64, Dyn, Dyn, S>, c: usize, lin: &Vec3, ang: &Vec3) {
    let mut col = out.fixed_view_mut::<6, 1>(0, c);
    for r in 0..3 {
        col[r] = lin[r];
        col[r + 3] = ang[r];
    }
}

/// Jacobian of the point `point` (coordinates in the frame) of frame `frame`.
///
/// Needs [`super::forward_kinematics`] (or [`super::forward_kinematics_support`] of this
/// frame: only the poses of the bodies that support the frame are read). Writes all of
/// `out` (6 × nv); columns of joints that do not move the frame are zero.
pub fn frame_jacobian<S: StorageMut<f64, Dyn, Dyn>>(
    model: &Model,
    data: &impl AsRef<KinematicsData>,
    frame: usize,
    point: &Vec3,
    expressed: Expressed,
    out: &mut Matrix<f64, Dyn, Dyn, S>,
) -> Result<()> {
    let data = data.as_ref();
    check_out(model, out)?;
    let (x, p) = frame_and_point(model, data, frame, point)?;
    // one loop per choice of axes, so that each column's write is inlined into it
    match expressed {
        Expressed::World => point_columns(model, data, frame, &p, out, |lin, ang| (lin, ang)),
        Expressed::Local => {
            let rt: Mat3 = x.rot.transpose();
            point_columns(model, data, frame, &p, out, |lin, ang| (rt * lin, rt * ang))
        }
    }
    Ok(())
}

/// The columns of [`frame_jacobian`] (world axes, then `axes(lin, ang)`), every column
/// written once: the support's columns, the others zeroed in the gaps between them (dofs
/// are numbered in body order, so the columns of the bodies between a support body and
/// its child on the path are exactly those of bodies that do not support the frame).
/// Cheaper than `out.fill(0.0)` (nalgebra's element iterator over a generic, possibly
/// strided view) followed by the writes.
#[inline(always)]
fn point_columns<S: StorageMut<f64, Dyn, Dyn>>(
    model: &Model,
    data: &KinematicsData,
    frame: usize,
    p: &Vec3,
    out: &mut Matrix<f64, Dyn, Dyn, S>,
    axes: impl Fn(Vec3, Vec3) -> (Vec3, Vec3),
) {
    let zero = Vec3::zeros();
    let mut hi = model.nv; // columns hi.. are written
    let mut b = model.frames[frame].body;
    while let Some(i) = b {
        let j = &model.joints[i];
        let xi = &data.b_m_i[i];
        for c in j.idx_v + j.nv..hi {
            write_col(out, c, &zero, &zero);
        }
        hi = j.idx_v;
        j.for_each_point_column(xi, p, |c, lin, ang| {
            let (l, a) = axes(lin, ang);
            write_col(out, c, &l, &a)
        });
        b = model.parent[i];
    }
    for c in 0..hi {
        write_col(out, c, &zero, &zero);
    }
}

/// Velocity `J q̇ = [v_p; ω]` of the point; needs [`super::forward_kinematics_with_velocity`].
pub fn frame_velocity(model: &Model, data: &impl AsRef<KinematicsData>, frame: usize, point: &Vec3, expressed: Expressed) -> Result<Vector6<f64>> {
    let data = data.as_ref();
    let (x, p) = frame_and_point(model, data, frame, point)?;
    let (lin, ang) = match model.frames[frame].body {
        Some(b) => {
            let v = &data.ov[b];
            (v.point_velocity(&p), v.ang)
        }
        None => (Vec3::zeros(), Vec3::zeros()),
    };
    Ok(stack(expressed, &x.rot, &lin, &ang))
}

#[inline]
fn stack(expressed: Expressed, r: &Mat3, lin: &Vec3, ang: &Vec3) -> Vector6<f64> {
    let (l, a) = match expressed {
        Expressed::World => (*lin, *ang),
        Expressed::Local => (r.tr_mul(lin), r.tr_mul(ang)),
    };
    Vector6::new(l.x, l.y, l.z, a.x, a.y, a.z)
}

/// J̇q̇: the classical acceleration of the point (and the angular acceleration)
/// when q̈ = 0, i.e. `d/dt (J q̇) − J q̈`. With `Expressed::Local` it is that same
/// world vector in the frame's axes, `diag(Rᵀ, Rᵀ) ⁰J̇ q̇` (not `¹J̇ q̇`).
///
/// Needs [`super::forward_kinematics_with_velocity`].
pub fn frame_jacobian_dot_times_v(model: &Model, data: &impl AsRef<KinematicsData>, frame: usize, point: &Vec3, expressed: Expressed) -> Result<Vector6<f64>> {
    let data = data.as_ref();
    let (x, p) = frame_and_point(model, data, frame, point)?;
    let (lin, ang) = match model.frames[frame].body {
        Some(b) => {
            let (v, a) = (&data.ov[b], &data.oa[b]);
            let vp = v.point_velocity(&p);
            (a.point_velocity(&p) + v.ang.cross(&vp), a.ang)
        }
        None => (Vec3::zeros(), Vec3::zeros()),
    };
    Ok(stack(expressed, &x.rot, &lin, &ang))
}

/// J̇, the time derivative of the Jacobian matrix in the chosen expression:
/// `d/dt ⁰J` for `World`, `d/dt ¹J` for `Local`. (`⁰J̇ q̇` equals
/// [`frame_jacobian_dot_times_v`] in world axes.)
///
/// Needs [`super::forward_kinematics_with_velocity`]. Writes all of `out` (6 × nv).
pub fn frame_jacobian_dot<S: StorageMut<f64, Dyn, Dyn>>(
    model: &Model,
    data: &impl AsRef<KinematicsData>,
    frame: usize,
    point: &Vec3,
    expressed: Expressed,
    out: &mut Matrix<f64, Dyn, Dyn, S>,
) -> Result<()> {
    let data = data.as_ref();
    check_out(model, out)?;
    let (x, p) = frame_and_point(model, data, frame, point)?;
    out.fill(0.0);
    let body = model.frames[frame].body;
    let Some(fb) = body else { return Ok(()) };
    let vf = data.ov[fb];
    let pdot = vf.point_velocity(&p);
    let w = vf.ang;
    let rt = x.rot.transpose();
    for_each_support_column(model, data, body, |owner, c, s| {
        // S is fixed in the owning body: Ṡ = V_owner × S.
        let sd = data.ov[owner].cross(&s);
        let lin = s.lin + s.ang.cross(&p);
        let ang = s.ang;
        let dlin = sd.lin + sd.ang.cross(&p) + s.ang.cross(&pdot);
        let dang = sd.ang;
        match expressed {
            Expressed::World => write_col(out, c, &dlin, &dang),
            Expressed::Local => write_col(out, c, &(rt * (dlin - w.cross(&lin))), &(rt * (dang - w.cross(&ang)))),
        }
    });
    Ok(())
}

