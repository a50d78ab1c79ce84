//! The model builder: a description of links and joints (as in a URDF),
//! validated once and turned into a [`Model`].

use super::{check_inertia, inertia_tolerance, Frame, FrameKind, InertiaNote, Joint, JointKind, Model, Visual};
use crate::error::{Error, Result};
use crate::spatial::{Inertia, Transform, Vec3};
use std::collections::HashMap;

/// A link: its name, inertia (zero for a massless link) and visuals.
#[derive(Clone, Debug)]
pub struct LinkSpec {
    pub name: String,
    /// Inertia in the link frame (centre of mass and rotational inertia about it).
    pub inertia: Inertia,
    /// Visuals, with `frame` ignored (set by the builder to the link's frame).
    pub visuals: Vec<Visual>,
}

impl LinkSpec {
    pub fn new(name: impl Into<String>, inertia: Inertia) -> Self {
        Self { name: name.into(), inertia, visuals: Vec::new() }
    }
}

/// A joint between two links. `kind` carries the axis in the joint frame.
#[derive(Clone, Debug)]
pub struct JointSpec {
    pub name: String,
    pub kind: JointKind,
    pub parent: String,
    pub child: String,
    /// Placement of the joint frame (= child link frame) in the parent link frame.
    pub origin: Transform,
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
    /// Rotor inertia, viscous damping and friction loss of each of the joint's dofs
    /// (see [`Model::armature`]); 0 by default.
    pub armature: f64,
    pub damping: f64,
    pub friction_loss: f64,
}

impl JointSpec {
    pub fn new(name: impl Into<String>, kind: JointKind, parent: impl Into<String>, child: impl Into<String>, origin: Transform) -> Self {
        Self {
            name: name.into(),
            kind,
            parent: parent.into(),
            child: child.into(),
            origin,
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
            armature: 0.0,
            damping: 0.0,
            friction_loss: 0.0,
        }
    }
    pub fn with_limits(mut self, lower: f64, upper: f64) -> Self {
        self.lower = lower;
        self.upper = upper;
        self
    }
}

/// A user frame: name, the frame it is attached to, its placement there.
#[derive(Clone, Debug)]
pub struct FrameSpec {
    pub name: String,
    pub parent_frame: String,
    pub placement: Transform,
}

/// Collects a description and validates it once in [`ModelBuilder::build`].
#[derive(Clone, Debug)]
pub struct ModelBuilder {
    pub name: String,
    pub links: Vec<LinkSpec>,
    pub joints: Vec<JointSpec>,
    pub frames: Vec<FrameSpec>,
    /// Attach the root link to the world by a floating joint named `root_joint`.
    pub floating_base: bool,
    pub gravity: Vec3,
    pub source: String,
}

impl Default for ModelBuilder {
    fn default() -> Self {
        Self::new("robot")
    }
}

impl ModelBuilder {
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            links: Vec::new(),
            joints: Vec::new(),
            frames: Vec::new(),
            floating_base: false,
            gravity: Vec3::new(0.0, 0.0, -9.81),
            source: String::new(),
        }
    }
    pub fn link(&mut self, l: LinkSpec) -> &mut Self {
        self.links.push(l);
        self
    }
    pub fn joint(&mut self, j: JointSpec) -> &mut Self {
        self.joints.push(j);
        self
    }

    /// Validates the description and builds the model.
    ///
    /// Checks: unique link, joint and frame names; every joint names existing
    /// links; every link has at most one parent joint; exactly one root; no
    /// cycle; finite numbers; non-negative masses and physical inertias; unit-able
    /// axes; `lower ≤ upper`.
    ///
    /// Steps: [`Self::validate_links`], [`Self::validate_joints`] (the tree's
    /// edges), [`Self::root`], [`Self::walk`] (depth-first body order with
    /// `parent[i] < i`, links on fixed joints merged into their moving ancestor),
    /// [`name_joint_frames`], the user frames, and the dof topology.
    pub fn build(&self) -> Result<Model> {
        if self.links.is_empty() {
            return Err(Error::Topology("the model has no link".into()));
        }
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return Err(Error::InvalidModel("gravity is not finite".into()));
        }
        let link_index = self.validate_links()?;
        let tree = self.validate_joints(&link_index)?;
        let root = self.root(&tree)?;
        let mut m = Model {
            name: self.name.clone(),
            nq: 0,
            nv: 0,
            joints: Vec::new(),
            parent: Vec::new(),
            dof_parent: Vec::new(),
            dof_body: Vec::new(),
            inertias: Vec::new(),
            body_names: Vec::new(),
            frames: Vec::new(),
            frame_index: HashMap::new(),
            quaternion_joints: Vec::new(),
            gravity: self.gravity,
            lower: Vec::new(),
            upper: Vec::new(),
            velocity_limit: Vec::new(),
            effort_limit: Vec::new(),
            armature: Vec::new(),
            damping: Vec::new(),
            friction_loss: Vec::new(),
            inertia_warnings: Vec::new(),
            visuals: Vec::new(),
            total_mass: self.links.iter().map(|l| l.inertia.mass).sum(),
            floating_base: self.floating_base,
            source: self.source.clone(),
        };
        let joint_frames = self.walk(&mut m, &link_index, &tree, root)?;
        check_body_inertias(&mut m)?;
        name_joint_frames(&mut m, joint_frames, self.floating_base);
        for fs in &self.frames {
            m.add_frame(&fs.name, &fs.parent_frame, fs.placement)?;
        }
        m.parent.iter().enumerate().for_each(|(i, p)| debug_assert!(p.map_or(true, |p| p < i)));
        m.dof_topology();
        Ok(m)
    }

    /// Unique non-empty link names and valid inertias; the index of each link by name.
    fn validate_links(&self) -> Result<HashMap<&str, usize>> {
        let mut link_index: HashMap<&str, usize> = HashMap::new();
        for (i, l) in self.links.iter().enumerate() {
            if l.name.is_empty() {
                return Err(Error::InvalidModel(format!("link {i} has an empty name")));
            }
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(Error::InvalidModel(format!("two links are named '{}'", l.name)));
            }
            check_link_inertia(&l.name, &l.inertia)?;
        }
        Ok(link_index)
    }

    /// Checks every joint (names, links, one parent per link, numbers, axis, limits);
    /// returns the tree's edges and each joint's kind with a unit axis.
    fn validate_joints(&self, link_index: &HashMap<&str, usize>) -> Result<Edges> {
        let nl = self.links.len();
        let mut t = Edges { parent_joint: vec![None; nl], children: vec![Vec::new(); nl], kinds: Vec::with_capacity(self.joints.len()) };
        let mut joint_names: HashMap<&str, usize> = HashMap::new();
        for (ji, j) in self.joints.iter().enumerate() {
            if j.name.is_empty() {
                return Err(Error::InvalidModel(format!("joint {ji} has an empty name")));
            }
            if joint_names.insert(j.name.as_str(), ji).is_some() {
                return Err(Error::InvalidModel(format!("two joints are named '{}'", j.name)));
            }
            let link = |name: &str, role: &str| {
                link_index.get(name).copied().ok_or_else(|| {
                    Error::Topology(format!("joint '{}' names {role} link '{name}', which does not exist", j.name))
                })
            };
            let (p, c) = (link(&j.parent, "parent")?, link(&j.child, "child")?);
            if p == c {
                return Err(Error::Topology(format!("joint '{}' connects link '{}' to itself", j.name, j.parent)));
            }
            if let Some(other) = t.parent_joint[c] {
                return Err(Error::Topology(format!(
                    "link '{}' is the child of two joints, '{}' and '{}'",
                    j.child, self.joints[other].name, j.name
                )));
            }
            t.parent_joint[c] = Some(ji);
            t.children[p].push(ji);
            if !j.origin.is_finite() {
                return Err(Error::InvalidModel(format!("joint '{}': origin is not finite", j.name)));
            }
            t.kinds.push(j.kind.with_unit_axis(&j.name)?);
            check_limits(j)?;
        }
        Ok(t)
    }

    /// The one link without a parent joint.
    fn root(&self, t: &Edges) -> Result<usize> {
        let roots: Vec<usize> = (0..self.links.len()).filter(|&i| t.parent_joint[i].is_none()).collect();
        match roots.len() {
            0 => Err(Error::Topology("every link has a parent joint: the joints form a cycle".into())),
            1 => Ok(roots[0]),
            _ => {
                let names: Vec<&str> = roots.iter().map(|&i| self.links[i].name.as_str()).collect();
                Err(Error::Topology(format!(
                    "the links do not form one tree: several links have no parent joint ({})",
                    names.join(", ")
                )))
            }
        }
    }

    /// Depth-first walk from the root: creates a body for each moving joint (numbered in
    /// visit order, so `parent[i] < i`), merges each link's inertia into the body that
    /// carries it, and adds the link and joint frames and the visuals. Returns the joint
    /// frames to name (frame index, joint name).
    fn walk(&self, m: &mut Model, link_index: &HashMap<&str, usize>, t: &Edges, root: usize) -> Result<Vec<(usize, String)>> {
        let mut link_frame: Vec<Option<usize>> = vec![None; self.links.len()];
        let mut joint_frames: Vec<(usize, String)> = Vec::new();
        let mut visited = 0usize;
        let mut root_body: Option<usize> = None;
        if self.floating_base {
            m.push_joint("root_joint", JointKind::Floating, None, Transform::identity(), &self.links[root].name, None);
            root_body = Some(0);
        }
        // An entry is a link reached through `via` (a joint) from a link carried by `body`
        // at `place`. A moving joint creates its body when popped.
        struct Item {
            link: usize,
            body: Option<usize>,
            place: Transform,
            via: Option<usize>,
        }
        let mut stack = vec![Item { link: root, body: root_body, place: Transform::identity(), via: None }];
        while let Some(Item { link, mut body, mut place, via }) = stack.pop() {
            visited += 1;
            let l = &self.links[link];
            if let Some(ji) = via {
                let j = &self.joints[ji];
                if t.kinds[ji] != JointKind::Fixed {
                    body = Some(m.push_joint(&j.name, t.kinds[ji], body, place, &l.name, Some(j)));
                    place = Transform::identity();
                }
            }
            if let Some(b) = body {
                m.inertias[b] = m.inertias[b].add(&l.inertia.transformed(&place));
            }
            // The frame of the joint that led here sits where its child link's frame is.
            if let Some(ji) = via {
                m.frames.push(Frame { name: String::new(), kind: FrameKind::Joint, body, placement: place });
                joint_frames.push((m.frames.len() - 1, self.joints[ji].name.clone()));
            }
            m.frames.push(Frame { name: l.name.clone(), kind: FrameKind::Link, body, placement: place });
            let fid = m.frames.len() - 1;
            link_frame[link] = Some(fid);
            m.visuals.extend(l.visuals.iter().map(|v| Visual { frame: fid, ..v.clone() }));
            for &ji in t.children[link].iter().rev() {
                let j = &self.joints[ji];
                stack.push(Item { link: link_index[j.child.as_str()], body, place: place.compose(&j.origin), via: Some(ji) });
            }
        }
        if visited != self.links.len() {
            let unreached: Vec<&str> =
                (0..self.links.len()).filter(|&i| link_frame[i].is_none()).map(|i| self.links[i].name.as_str()).collect();
            return Err(Error::Topology(format!(
                "links not reachable from root '{}' (a cycle): {}",
                self.links[root].name,
                unreached.join(", ")
            )));
        }
        Ok(joint_frames)
    }
}

/// A link's own inertia: finite, non-negative mass, symmetric. Whether it is positive
/// semi-definite is checked on the bodies, after fixed links are merged
/// ([`check_body_inertias`]): a link fixed to the world does not enter the dynamics.
fn check_link_inertia(name: &str, i: &crate::spatial::Inertia) -> Result<()> {
    let err = |m: String| Err(Error::Inertia { body: name.to_string(), message: m });
    if !i.mass.is_finite() || !i.com.iter().all(|x| x.is_finite()) || !i.inertia_com.iter().all(|x| x.is_finite()) {
        return err("non-finite value".into());
    }
    if i.mass < 0.0 {
        return err(format!("negative mass {}", i.mass));
    }
    let m = &i.inertia_com;
    let tol = inertia_tolerance(i.mass, m.iter().fold(0.0f64, |a, x| a.max(x.abs())));
    if (m - m.transpose()).iter().any(|x| x.abs() > tol) {
        return err("rotational inertia is not symmetric".into());
    }
    Ok(())
}

/// Checks each body's merged inertia ([`check_inertia`]): refuses one that is not
/// positive semi-definite, records those that violate the triangle inequality in
/// `m.inertia_warnings`.
fn check_body_inertias(m: &mut Model) -> Result<()> {
    for b in 0..m.nbodies() {
        if let InertiaNote::TriangleViolated(_) = check_inertia(&m.body_names[b], &m.inertias[b])? {
            m.inertia_warnings.push(m.body_names[b].clone());
        }
    }
    Ok(())
}

/// The edges of the link tree from [`ModelBuilder::validate_joints`].
struct Edges {
    /// The joint whose child each link is.
    parent_joint: Vec<Option<usize>>,
    /// The joints whose parent each link is.
    children: Vec<Vec<usize>>,
    /// Each joint's kind, with a unit axis.
    kinds: Vec<JointKind>,
}

fn check_limits(j: &JointSpec) -> Result<()> {
    if j.lower.is_nan() || j.upper.is_nan() || j.velocity.is_nan() || j.effort.is_nan() {
        return Err(Error::InvalidModel(format!("joint '{}': a limit is NaN", j.name)));
    }
    if j.lower > j.upper {
        return Err(Error::InvalidModel(format!("joint '{}': lower limit {} is above upper limit {}", j.name, j.lower, j.upper)));
    }
    for (what, x) in [("armature", j.armature), ("damping", j.damping), ("friction loss", j.friction_loss)] {
        if !(x >= 0.0 && x.is_finite()) {
            return Err(Error::InvalidModel(format!("joint '{}': {what} must be finite and ≥ 0, got {x}", j.name)));
        }
    }
    if j.velocity < 0.0 || j.effort < 0.0 {
        return Err(Error::InvalidModel(format!("joint '{}': negative velocity or effort limit", j.name)));
    }
    Ok(())
}

/// Names the joint frames (links keep theirs; a joint frame whose name a link has gets a
/// suffix), adds the floating base's frame `root_joint`, and indexes every frame by name.
fn name_joint_frames(m: &mut Model, joint_frames: Vec<(usize, String)>, floating_base: bool) {
    for f in &m.frames {
        if f.kind == FrameKind::Link {
            m.frame_index.insert(f.name.clone(), 0);
        }
    }
    for (fid, jname) in joint_frames {
        let mut name = jname.clone();
        let mut k = 0;
        while m.frame_index.contains_key(&name) {
            name = if k == 0 { format!("{jname}_joint") } else { format!("{jname}_joint{k}") };
            k += 1;
        }
        m.frame_index.insert(name.clone(), 0);
        m.frames[fid].name = name;
    }
    if floating_base && !m.frame_index.contains_key("root_joint") {
        // The floating joint gets a frame too, at the base.
        m.frames.insert(0, Frame { name: "root_joint".into(), kind: FrameKind::Joint, body: Some(0), placement: Transform::identity() });
        for v in &mut m.visuals {
            v.frame += 1;
        }
    }
    m.frame_index.clear();
    for (i, f) in m.frames.iter().enumerate() {
        m.frame_index.insert(f.name.clone(), i);
    }
}

impl Model {
    /// Appends a moving joint (`kind` with a unit axis) and its body to the model: the
    /// coordinates, the body slots, and the limits — those of `spec` where the kind has
    /// them, a continuous joint unbounded, a floating joint ±∞ (position) and ±1
    /// (quaternion). Returns the body index.
    pub(crate) fn push_joint(&mut self, name: &str, kind: JointKind, parent: Option<usize>, placement: Transform, link_name: &str, spec: Option<&JointSpec>) -> usize {
        let (nq, nv) = (kind.nq(), kind.nv());
        self.joints.push(Joint::new(name, kind, placement, self.nq, self.nv));
        if self.joints[self.joints.len() - 1].quat_index().is_some() {
            self.quaternion_joints.push(self.joints.len() - 1);
        }
        self.parent.push(parent);
        self.inertias.push(crate::spatial::Inertia::zero());
        self.body_names.push(link_name.to_string());
        let velocity = spec.map_or(f64::INFINITY, |s| s.velocity);
        let effort = spec.map_or(f64::INFINITY, |s| s.effort);
        match kind {
            JointKind::Floating => {
                self.lower.extend_from_slice(&[f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY, -1.0, -1.0, -1.0, -1.0]);
                self.upper.extend_from_slice(&[f64::INFINITY, f64::INFINITY, f64::INFINITY, 1.0, 1.0, 1.0, 1.0]);
                self.velocity_limit.extend_from_slice(&[f64::INFINITY; 6]);
                self.effort_limit.extend_from_slice(&[f64::INFINITY; 6]);
            }
            JointKind::Ball => {
                self.lower.extend_from_slice(&[-1.0; 4]);
                self.upper.extend_from_slice(&[1.0; 4]);
                self.velocity_limit.extend_from_slice(&[velocity; 3]);
                self.effort_limit.extend_from_slice(&[effort; 3]);
            }
            JointKind::Continuous { .. } => {
                self.lower.push(f64::NEG_INFINITY);
                self.upper.push(f64::INFINITY);
                self.velocity_limit.push(velocity);
                self.effort_limit.push(effort);
            }
            JointKind::Fixed => {}
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => {
                self.lower.push(spec.map_or(f64::NEG_INFINITY, |s| s.lower));
                self.upper.push(spec.map_or(f64::INFINITY, |s| s.upper));
                self.velocity_limit.push(velocity);
                self.effort_limit.push(effort);
            }
        }
        for (to, x) in [(&mut self.armature, spec.map_or(0.0, |s| s.armature)), (&mut self.damping, spec.map_or(0.0, |s| s.damping)),
                        (&mut self.friction_loss, spec.map_or(0.0, |s| s.friction_loss))] {
            to.extend(std::iter::repeat_n(x, nv));
        }
        self.nq += nq;
        self.nv += nv;
        self.joints.len() - 1
    }
}
