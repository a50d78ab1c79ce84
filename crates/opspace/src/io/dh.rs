//! Denavit–Hartenberg tables: standard (Denavit & Hartenberg 1955, Paul 1981)
//! and modified (Craig 1986), revolute and prismatic rows, optional inertials.
//!
//! Row i (1-based) has the parameters `a, alpha, d, theta` and gives the pose
//! `T_i` of DH frame i in DH frame i−1:
//!
//! - standard: `T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`;
//! - modified: `T_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i)`, where the row
//!   holds `a_{i−1}, α_{i−1}` in its `a`, `alpha` (as Craig's table and
//!   Corke's `RevoluteMDH` do).
//!
//! The joint variable q_i is added to θ_i (revolute) or to d_i (prismatic), so
//! `theta` (revolute) and `d` (prismatic) are offsets: q = 0 gives the table's values.
//!
//! ## How a table becomes a model
//!
//! Our joints rotate about (or slide along) the z axis of the joint frame, which
//! the joint's origin places in the parent link frame, and the child link's
//! frame is the joint frame after the motion. Both conventions give
//! `T_i = J_z(q_i) · F_i` or `T_i = F_i · J_z(q_i)` for a fixed part F_i and the
//! motion `J_z(q) = Rz(q)` or `Tz(q)`, because `Rz` and `Tz` commute with each other:
//!
//! - modified: `T_i = [Rx(α) Tx(a) Rz(θ) Tz(d)] · J_z(q_i)`: the motion comes
//!   last, so joint i (origin `Rx(α) Tx(a) Rz(θ) Tz(d)` in link i−1, axis z)
//!   carries link i directly, and link i's frame is DH frame i.
//! - standard: `T_i = J_z(q_i) · [Rz(θ) Tz(d) Tx(a) Rx(α)]`: the motion comes
//!   first, about z_{i−1}, an axis of link i−1's frame. Joint i sits at DH frame
//!   i−1 (identity origin in link i−1) and carries a massless link
//!   `"{link_prefix}{i}_body"`; link i (DH frame i) hangs from it by the fixed
//!   joint `"{link_prefix}{i}_fixed"` with origin `Rz(θ) Tz(d) Tx(a) Rx(α)`. The
//!   builder merges link i's inertia into that body. In body terms, joint i's
//!   placement in body i−1 is the fixed part of row i−1.
//!
//! Links: `base_name` (the world-fixed root; DH frame 0 is at `opts.base` in it),
//! `"{link_prefix}1" .. "{link_prefix}N"` (DH frames 1..N), and the tool frame
//! `tool_name` at `opts.tool` in DH frame N. Joints `"{joint_prefix}1" ..`.
//! A row's inertia is given in its DH link frame (frame i, at the end of `T_i`).

use crate::error::{Error, Result};
use crate::model::{validate_inertia, JointKind, JointSpec, LinkSpec, Model, ModelBuilder};
use crate::spatial::{Inertia, Mat3, Transform, Vec3};

/// The joint of a DH row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DhJoint {
    /// q is added to θ.
    Revolute,
    /// q is added to d.
    Prismatic,
}

/// Which DH convention a table follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DhConvention {
    /// `T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`.
    Standard,
    /// Craig's `T_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i)`.
    Modified,
}

/// One row of a DH table. Lengths in m, angles in rad.
#[derive(Clone, Debug, PartialEq)]
pub struct DhRow {
    pub kind: DhJoint,
    pub a: f64,
    pub alpha: f64,
    pub d: f64,
    /// θ (the offset of a revolute joint, the fixed angle of a prismatic one).
    pub theta: f64,
    /// Position limits of q (±∞: unbounded).
    pub lower: f64,
    pub upper: f64,
    /// Velocity and effort limits (∞: none).
    pub velocity: f64,
    pub effort: f64,
    /// Inertia of link i in its DH frame (frame i); `None`: massless.
    pub inertia: Option<Inertia>,
}

impl DhRow {
    pub fn revolute(a: f64, alpha: f64, d: f64, theta: f64) -> Self {
        Self::new(DhJoint::Revolute, a, alpha, d, theta)
    }
    pub fn prismatic(a: f64, alpha: f64, d: f64, theta: f64) -> Self {
        Self::new(DhJoint::Prismatic, a, alpha, d, theta)
    }
    fn new(kind: DhJoint, a: f64, alpha: f64, d: f64, theta: f64) -> Self {
        Self {
            kind,
            a,
            alpha,
            d,
            theta,
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
            inertia: None,
        }
    }
    pub fn with_limits(mut self, lower: f64, upper: f64) -> Self {
        self.lower = lower;
        self.upper = upper;
        self
    }
    pub fn with_velocity_effort(mut self, velocity: f64, effort: f64) -> Self {
        self.velocity = velocity;
        self.effort = effort;
        self
    }
    pub fn with_inertia(mut self, inertia: Inertia) -> Self {
        self.inertia = Some(inertia);
        self
    }
    /// Inertia from Corke's Robotics Toolbox link parameters: mass `m`, centre
    /// of mass `r` and `I = [Ixx, Iyy, Izz, Ixy, Iyz, Ixz]` about the centre of
    /// mass, all in the DH link frame.
    pub fn with_rtb_inertia(self, m: f64, r: [f64; 3], i: [f64; 6]) -> Self {
        let [xx, yy, zz, xy, yz, xz] = i;
        self.with_inertia(Inertia::new(m, Vec3::from(r), Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)))
    }
}

/// Options of [`from_dh`]: names, base and tool placements, gravity.
#[derive(Clone, Debug)]
pub struct DhOptions {
    /// Name of the world-fixed root link (default "base").
    pub base_name: String,
    /// Links are named `{link_prefix}{i}` (default "link").
    pub link_prefix: String,
    /// Joints are named `{joint_prefix}{i}` (default "joint").
    pub joint_prefix: String,
    /// Name of the tool frame (a massless link; default "ee").
    pub tool_name: String,
    /// Name of the fixed joint that carries the tool frame (default "ee_fixed").
    pub tool_joint_name: String,
    /// Placement of DH frame 0 in the base link (default identity).
    pub base: Transform,
    /// Placement of the tool frame in DH frame N (default identity).
    pub tool: Transform,
    pub gravity: Vec3,
}

impl Default for DhOptions {
    fn default() -> Self {
        Self {
            base_name: "base".into(),
            link_prefix: "link".into(),
            joint_prefix: "joint".into(),
            tool_name: "ee".into(),
            tool_joint_name: "ee_fixed".into(),
            base: Transform::identity(),
            tool: Transform::identity(),
            gravity: Vec3::new(0.0, 0.0, -9.81),
        }
    }
}

fn rot_x(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn rot_z(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The fixed part F of a row (see the module doc): standard `Rz(θ) Tz(d) Tx(a) Rx(α)`,
/// modified `Rx(α) Tx(a) Rz(θ) Tz(d)`, with q = 0.
pub fn dh_fixed_part(row: &DhRow, convention: DhConvention) -> Transform {
    match convention {
        DhConvention::Standard => {
            let rz = rot_z(row.theta);
            // Rz(θ) Tz(d) Tx(a) Rx(α): translation Rz(θ)(a, 0, d), rotation Rz(θ) Rx(α).
            Transform::new(rz * rot_x(row.alpha), rz * Vec3::new(row.a, 0.0, row.d))
        }
        DhConvention::Modified => {
            let rx = rot_x(row.alpha);
            // Rx(α) Tx(a) Rz(θ) Tz(d): translation (a, 0, 0) + Rx(α)(0, 0, d).
            Transform::new(rx * rot_z(row.theta), Vec3::new(row.a, 0.0, 0.0) + rx * Vec3::new(0.0, 0.0, row.d))
        }
    }
}

/// `T_i(q)`, the pose of DH frame i in frame i−1 at joint value q.
pub fn dh_transform(row: &DhRow, convention: DhConvention, q: f64) -> Transform {
    let mut r = row.clone();
    match row.kind {
        DhJoint::Revolute => r.theta += q,
        DhJoint::Prismatic => r.d += q,
    }
    dh_fixed_part(&r, convention)
}

fn check_rows(rows: &[DhRow]) -> Result<()> {
    if rows.is_empty() {
        return Err(Error::Dh { row: 0, message: "the table has no rows".into() });
    }
    for (k, r) in rows.iter().enumerate() {
        let row = k + 1;
        let err = |m: String| Err(Error::Dh { row, message: m });
        for (name, v) in [("a", r.a), ("alpha", r.alpha), ("d", r.d), ("theta", r.theta)] {
            if !v.is_finite() {
                return err(format!("{name} = {v} is not finite"));
            }
        }
        if r.lower.is_nan() || r.upper.is_nan() || r.velocity.is_nan() || r.effort.is_nan() {
            return err("a limit is NaN".into());
        }
        if r.lower > r.upper {
            return err(format!("lower limit {} is above upper limit {}", r.lower, r.upper));
        }
        if r.velocity < 0.0 || r.effort < 0.0 {
            return err("negative velocity or effort limit".into());
        }
        if let Some(i) = &r.inertia {
            if let Err(e) = validate_inertia(&format!("link {row}"), i) {
                return err(e.to_string());
            }
        }
    }
    Ok(())
}

/// The [`ModelBuilder`] of a DH table (see the module doc), not yet built.
pub fn dh_builder(name: &str, rows: &[DhRow], convention: DhConvention, opts: &DhOptions) -> Result<ModelBuilder> {
    check_rows(rows)?;
    if !opts.base.is_finite() || !opts.tool.is_finite() {
        return Err(Error::invalid("DH options", "base or tool placement is not finite"));
    }
    let mut b = ModelBuilder::new(name);
    b.gravity = opts.gravity;
    b.source = format!(
        "DH table ({}, {} rows)",
        match convention {
            DhConvention::Standard => "standard",
            DhConvention::Modified => "modified",
        },
        rows.len()
    );
    b.link(LinkSpec::new(opts.base_name.clone(), Inertia::zero()));
    let mut prev = opts.base_name.clone();
    for (k, r) in rows.iter().enumerate() {
        let i = k + 1;
        let link = format!("{}{i}", opts.link_prefix);
        let jname = format!("{}{i}", opts.joint_prefix);
        let z = Vec3::z();
        let kind = match r.kind {
            DhJoint::Revolute => JointKind::Revolute { axis: z },
            DhJoint::Prismatic => JointKind::Prismatic { axis: z },
        };
        let inertia = r.inertia.unwrap_or_else(Inertia::zero);
        let fixed = dh_fixed_part(r, convention);
        let first = if k == 0 { opts.base } else { Transform::identity() };
        let mut j = match convention {
            DhConvention::Modified => {
                b.link(LinkSpec::new(link.clone(), inertia));
                JointSpec::new(jname, kind, prev.clone(), link.clone(), first.compose(&fixed))
            }
            DhConvention::Standard => {
                let body = format!("{link}_body");
                b.link(LinkSpec::new(body.clone(), Inertia::zero()));
                b.link(LinkSpec::new(link.clone(), inertia));
                b.joint(JointSpec::new(format!("{link}_fixed"), JointKind::Fixed, body.clone(), link.clone(), fixed));
                JointSpec::new(jname, kind, prev.clone(), body, first)
            }
        };
        j.lower = r.lower;
        j.upper = r.upper;
        j.velocity = r.velocity;
        j.effort = r.effort;
        b.joint(j);
        prev = link;
    }
    b.link(LinkSpec::new(opts.tool_name.clone(), Inertia::zero()));
    b.joint(JointSpec::new(opts.tool_joint_name.clone(), JointKind::Fixed, prev, opts.tool_name.clone(), opts.tool));
    Ok(b)
}

/// Builds a model from a DH table (see the module doc for the links, joints
/// and frames it creates). Invalid rows give [`Error::Dh`] with the 1-based row.
pub fn from_dh(name: &str, rows: &[DhRow], convention: DhConvention, opts: &DhOptions) -> Result<Model> {
    dh_builder(name, rows, convention, opts)?.build()
}
