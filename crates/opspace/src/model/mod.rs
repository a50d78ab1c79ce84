//! The immutable robot model: joints, bodies, frames, limits, gravity.
//!
//! A [`Model`] is built once, by [`ModelBuilder::build`], which validates the
//! whole description (topology, numbers, inertias, names). After that nothing
//! in it changes; all state lives in the caller's workspace (`Data`).
//!
//! Bodies are indexed in depth-first order so that `parent[i] < i`. A body is
//! created by each *moving* joint (revolute, continuous, prismatic, floating);
//! links attached by fixed joints are merged into their moving ancestor (their
//! inertia is added to its body) and kept as frames.

mod builder;
mod config;
mod axis;
mod joint;
mod joint_config;

pub use builder::{FrameSpec, JointSpec, LinkSpec, ModelBuilder};
pub use config::QUATERNION_TOLERANCE;
pub use joint::{AxisKind, Column, Joint, JointKind, PlacementRotation};

use crate::error::{Error, Result};
use crate::spatial::{Inertia, Mat3, Transform, Vec3};
use std::collections::HashMap;

/// What a frame stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// A URDF link (or a DH link).
    Link,
    /// A joint frame (moving or fixed), at the joint's origin.
    Joint,
    /// A frame added by the user.
    User,
}

/// A named frame, rigidly attached to a body (or to the world for `body == None`).
#[derive(Clone, Debug)]
pub struct Frame {
    pub name: String,
    pub kind: FrameKind,
    /// The moving body that carries the frame; `None` for frames fixed to the world.
    pub body: Option<usize>,
    /// Placement of the frame in the body frame (or in the world).
    pub placement: Transform,
}

/// A visual shape for viewers.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    Box { size: [f64; 3] },
    Cylinder { radius: f64, length: f64 },
    Sphere { radius: f64 },
    /// A mesh file; `filename` as written in the URDF, `path` resolved on disk if found.
    Mesh { filename: String, path: Option<String>, scale: [f64; 3] },
}

/// A visual element attached to a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// Index of the (link) frame that carries it.
    pub frame: usize,
    /// Placement of the geometry in that frame.
    pub origin: Transform,
    pub geometry: Geometry,
    pub rgba: Option<[f64; 4]>,
}

/// The immutable robot model. Build it with [`ModelBuilder`] or a loader in [`crate::io`].
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub nq: usize,
    pub nv: usize,
    /// Moving joints, one per body, in depth-first order.
    pub joints: Vec<Joint>,
    /// `parent[i]` is the parent body of body i (`None`: the world); `parent[i] < i`.
    pub parent: Vec<Option<usize>>,
    /// λ(k) of RBDA §6.5 over the degrees of freedom (nv): the dof just above dof k
    /// in the tree (the previous dof of the same joint, else the last dof of the
    /// nearest ancestor body that has dofs), `usize::MAX` for none; `λ(k) < k`.
    pub dof_parent: Vec<usize>,
    /// The body that owns each dof (nv).
    pub dof_body: Vec<usize>,
    /// Merged inertia of each body, in its body (joint) frame.
    pub inertias: Vec<Inertia>,
    /// Name of the link each body is (the child link of its joint).
    pub body_names: Vec<String>,
    /// Every frame: links, joints, user frames.
    pub frames: Vec<Frame>,
    pub(crate) frame_index: HashMap<String, usize>,
    /// The bodies whose joint has a quaternion in q (floating and ball joints), in body
    /// order: the joints that [`Model::check_q`] checks for a unit norm.
    pub(crate) quaternion_joints: Vec<usize>,
    /// Gravity in the world frame.
    pub gravity: Vec3,
    /// Position limits (nq); ±∞ where unbounded. A floating base gets ±∞ (position) and ±1 (quaternion).
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Velocity and effort limits (nv); ∞ where none is given.
    pub velocity_limit: Vec<f64>,
    pub effort_limit: Vec<f64>,
    /// Rotor inertia per dof (nv; 0 unless the description gives it): added to the
    /// diagonal of A (CRBA), to each joint's D_i (ABA) and as `armature · q̈` to Γ (RNEA),
    /// as MuJoCo and Pinocchio add it.
    pub armature: Vec<f64>,
    /// Viscous damping (N m s/rad, N s/m) and Coulomb friction loss (N m, N) per dof, as
    /// the description gives them (0 otherwise): kept for simulators, not part of A, b, g.
    pub damping: Vec<f64>,
    pub friction_loss: Vec<f64>,
    /// Bodies (link names) whose merged inertia is positive semi-definite but violates
    /// the triangle inequality (loaded; the bindings warn once).
    pub inertia_warnings: Vec<String>,
    pub visuals: Vec<Visual>,
    /// Sum of the masses of all links, including those fixed to the world.
    pub total_mass: f64,
    /// `true` when the first joint is a floating base.
    pub floating_base: bool,
    /// Where the model came from (file path, built-in name, ...), for summaries.
    pub source: String,
}

impl Model {
    /// Number of bodies (= moving joints).
    #[inline]
    pub fn nbodies(&self) -> usize {
        self.joints.len()
    }

    /// Names of the joints that have coordinates, in q order.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    pub fn frame_names(&self) -> Vec<String> {
        self.frames.iter().map(|f| f.name.clone()).collect()
    }

    /// Index of a frame by name, or [`Error::UnknownFrame`] listing the known names.
    pub fn frame_id(&self, name: &str) -> Result<usize> {
        self.frame_index
            .get(name)
            .copied()
            .ok_or_else(|| Error::UnknownFrame { name: name.to_string(), known: self.frame_names() })
    }

    /// Checks a frame index.
    #[inline]
    pub fn check_frame(&self, frame: usize) -> Result<()> {
        if frame < self.frames.len() {
            Ok(())
        } else {
            Err(Error::FrameIndex { index: frame, count: self.frames.len() })
        }
    }

    /// Whether body `ancestor` is `body` or one of its ancestors.
    pub fn is_ancestor(&self, ancestor: usize, body: usize) -> bool {
        let mut b = Some(body);
        while let Some(i) = b {
            if i == ancestor {
                return true;
            }
            if i < ancestor {
                return false;
            }
            b = self.parent[i];
        }
        false
    }

    /// Adds a user frame (name, parent frame, placement in the parent frame); returns its index.
    pub fn add_frame(&mut self, name: &str, parent_frame: &str, placement: Transform) -> Result<usize> {
        if self.frame_index.contains_key(name) {
            return Err(Error::InvalidModel(format!("a frame named '{name}' exists already")));
        }
        if !placement.is_finite() {
            return Err(Error::InvalidModel(format!("frame '{name}': placement is not finite")));
        }
        let p = self.frame_id(parent_frame)?;
        let parent = &self.frames[p];
        let frame = Frame {
            name: name.to_string(),
            kind: FrameKind::User,
            body: parent.body,
            placement: parent.placement.compose(&placement),
        };
        self.frames.push(frame);
        let id = self.frames.len() - 1;
        self.frame_index.insert(name.to_string(), id);
        Ok(id)
    }

    /// Fills [`Model::dof_parent`] and [`Model::dof_body`] from the joints and
    /// `parent` (the builder's last step).
    pub(crate) fn dof_topology(&mut self) {
        self.dof_parent = vec![usize::MAX; self.nv];
        self.dof_body = vec![0; self.nv];
        for (i, j) in self.joints.iter().enumerate() {
            for k in 0..j.nv {
                let d = j.idx_v + k;
                self.dof_body[d] = i;
                self.dof_parent[d] = if k > 0 { d - 1 } else { self.last_dof_above(i) };
            }
        }
    }

    /// The last dof of the nearest strict ancestor of body `i` that has dofs
    /// (`usize::MAX` for none).
    fn last_dof_above(&self, i: usize) -> usize {
        let mut p = self.parent[i];
        while let Some(pi) = p {
            let pj = &self.joints[pi];
            if pj.nv > 0 {
                return pj.idx_v + pj.nv - 1;
            }
            p = self.parent[pi];
        }
        usize::MAX
    }

    /// Mass of body i (merged).
    pub fn body_mass(&self, i: usize) -> f64 {
        self.inertias[i].mass
    }

    /// A readable summary: name, dof, joints with kinds and limits, masses, frames.
    pub fn summary(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Robot '{}': nq = {}, nv = {}, {} bodies, {} frames, total mass {:.3} kg{}",
            self.name,
            self.nq,
            self.nv,
            self.nbodies(),
            self.frames.len(),
            self.total_mass,
            if self.floating_base { ", floating base" } else { ", fixed base" }
        );
        if !self.source.is_empty() {
            let _ = writeln!(s, "  source: {}", self.source);
        }
        let _ = writeln!(s, "  joints (q order):");
        for (i, j) in self.joints.iter().enumerate() {
            let parent = match self.parent[i] {
                Some(p) => self.body_names[p].as_str(),
                None => "world",
            };
            let lim = if j.nq == 1 {
                let (lo, hi) = (self.lower[j.idx_q], self.upper[j.idx_q]);
                if lo.is_finite() || hi.is_finite() {
                    format!(" [{lo:.4}, {hi:.4}]")
                } else {
                    " (unbounded)".to_string()
                }
            } else {
                String::new()
            };
            let _ = writeln!(
                s,
                "    {:>2} {:<24} {:<10} q[{}..{}]{}  {} -> {} (mass {:.3} kg)",
                i,
                j.name,
                j.kind.name(),
                j.idx_q,
                j.idx_q + j.nq,
                lim,
                parent,
                self.body_names[i],
                self.inertias[i].mass
            );
        }
        let _ = writeln!(s, "  gravity: [{}, {}, {}]", self.gravity.x, self.gravity.y, self.gravity.z);
        s
    }
}

/// What [`check_inertia`] found in an inertia it accepts.
#[derive(Clone, Debug, PartialEq)]
pub enum InertiaNote {
    /// Physical: positive semi-definite principal moments that obey the triangle inequality.
    Physical,
    /// Positive semi-definite, but the principal moments (given) violate the triangle
    /// inequality (a placeholder, a rod, a textbook link with only I_zz): no algorithm
    /// needs the inequality, so such a body loads, with a warning.
    TriangleViolated([f64; 3]),
}

/// The round-off tolerance of the inertia checks for a body of mass `mass` whose
/// rotational inertia has largest entry `scale`: relative 1e-9, with an absolute floor
/// 1e-12 (m + 1 g) · (1 m)², so that a point mass with round-off (iCub's head: all
/// moments 0 but I_xz = 2.4e-35) is a point mass.
pub fn inertia_tolerance(mass: f64, scale: f64) -> f64 {
    1e-9 * scale + 1e-12 * (mass.max(0.0) + 1e-3)
}

/// Checks a body's inertia: finite, non-negative mass, a symmetric rotational inertia
/// whose principal moments are non-negative (to [`inertia_tolerance`]); the triangle
/// inequality is reported, not required ([`InertiaNote`]). Errors name the body and
/// the moments.
pub fn check_inertia(body: &str, i: &Inertia) -> Result<InertiaNote> {
    let err = |m: String| Err(Error::Inertia { body: body.to_string(), message: m });
    if !i.mass.is_finite() || !i.com.iter().all(|x| x.is_finite()) || !i.inertia_com.iter().all(|x| x.is_finite()) {
        return err("non-finite value".into());
    }
    if i.mass < 0.0 {
        return err(format!("negative mass {}", i.mass));
    }
    let m: &Mat3 = &i.inertia_com;
    let scale = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let tol = inertia_tolerance(i.mass, scale);
    if (m - m.transpose()).iter().any(|x| x.abs() > tol) {
        return err("rotational inertia is not symmetric".into());
    }
    if m.iter().all(|x| *x == 0.0) {
        return Ok(InertiaNote::Physical);
    }
    let eig = m.symmetric_eigenvalues();
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    if a < -tol || b < -tol || c < -tol {
        return err(format!("rotational inertia is not positive semi-definite (principal moments {a:.6e}, {b:.6e}, {c:.6e} kg m²)"));
    }
    if a + b < c - tol || a + c < b - tol || b + c < a - tol {
        return Ok(InertiaNote::TriangleViolated([a, b, c]));
    }
    Ok(InertiaNote::Physical)
}

/// [`check_inertia`], strict: a triangle-violating inertia is an error too.
pub fn validate_inertia(body: &str, i: &Inertia) -> Result<()> {
    match check_inertia(body, i)? {
        InertiaNote::Physical => Ok(()),
        InertiaNote::TriangleViolated([a, b, c]) => Err(Error::Inertia {
            body: body.to_string(),
            message: format!("principal moments {a:.6e}, {b:.6e}, {c:.6e} violate the triangle inequality"),
        }),
    }
}
