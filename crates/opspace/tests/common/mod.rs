//! Shared test helpers: random kinematic trees and finite differences.
//!
//! Use from a test file with `mod common;`. Not every test binary uses every
//! helper, hence the `dead_code` allowance.
#![allow(dead_code)]

use opspace::model::{FrameSpec, JointKind, JointSpec, LinkSpec, ModelBuilder};
use opspace::rng::Rng;
use opspace::spatial::{rpy, Inertia, Mat3, Transform, Vec3};
use opspace::Model;

/// A random axis: often an exact coordinate axis (the fast kernels), sometimes
/// its negative, otherwise a general direction (not normalised: the builder does it).
pub fn random_axis(rng: &mut Rng) -> Vec3 {
    match rng.below(6) {
        0 => Vec3::x(),
        1 => Vec3::y(),
        2 => Vec3::z(),
        3 => -Vec3::ith(rng.below(3), 1.0),
        _ => Vec3::new(rng.normal(), rng.normal(), rng.normal()) * rng.range(0.5, 2.0),
    }
}

/// A random rigid transform: translation in [-0.5, 0.5]³ m, random roll-pitch-yaw.
pub fn random_transform(rng: &mut Rng) -> Transform {
    let pi = std::f64::consts::PI;
    Transform::new(
        rpy(rng.range(-pi, pi), rng.range(-pi / 2.0, pi / 2.0), rng.range(-pi, pi)),
        Vec3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)),
    )
}

/// A random physical inertia: mass in [0.1, 5] kg, centre of mass in
/// [-0.3, 0.3]³ m, principal moments obeying the triangle inequality, random
/// principal axes.
pub fn random_inertia(rng: &mut Rng) -> Inertia {
    let a = rng.range(0.01, 0.5);
    let b = rng.range(0.01, 0.5);
    let c = rng.range((a - b).abs(), a + b);
    let r = random_transform(rng).rot;
    let i = r * Mat3::from_diagonal(&Vec3::new(a, b, c)) * r.transpose();
    let com = Vec3::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
    Inertia::new(rng.range(0.1, 5.0), com, (i + i.transpose()) * 0.5)
}

/// A random tree, deterministic in `seed`: 2 to 14 links, each new link hung
/// from a random earlier one (branching), joints revolute (with limits),
/// continuous, prismatic (with limits), fixed, and rarely an inner floating
/// joint; a floating base for one seed in three; random origins and axes; a
/// random valid inertia for most links (some massless); links and joints
/// listed in shuffled order; sometimes a joint named like its child link and a
/// user frame.
pub fn random_tree_builder(seed: u64) -> ModelBuilder {
    let mut rng = Rng::new(seed.wrapping_mul(0x2545_F491_4F6C_DD1D).wrapping_add(17));
    let floating = rng.below(3) == 0;
    random_tree_builder_with(&mut rng, floating)
}

/// [`random_tree_builder`] with an explicit generator and floating-base choice.
pub fn random_tree_builder_with(rng: &mut Rng, floating_base: bool) -> ModelBuilder {
    let n = 2 + rng.below(13);
    let mut b = ModelBuilder::new("random_tree");
    b.floating_base = floating_base;
    let names: Vec<String> = (0..n).map(|i| format!("l{i}")).collect();
    let mut links: Vec<LinkSpec> = names
        .iter()
        .map(|name| {
            let inertia = if rng.below(5) == 0 { Inertia::zero() } else { random_inertia(rng) };
            LinkSpec::new(name.clone(), inertia)
        })
        .collect();
    let mut joints = Vec::new();
    for i in 1..n {
        let parent = rng.below(i);
        let axis = random_axis(rng);
        let (kind, limits) = match rng.below(20) {
            0..=6 => (JointKind::Revolute { axis }, Some((-rng.range(0.3, 3.0), rng.range(0.3, 3.0)))),
            7..=9 => (JointKind::Continuous { axis }, None),
            10..=13 => (JointKind::Prismatic { axis }, Some((-rng.range(0.1, 1.0), rng.range(0.1, 1.0)))),
            14..=18 => (JointKind::Fixed, None),
            _ => (JointKind::Floating, None),
        };
        let name = if rng.below(8) == 0 { names[i].clone() } else { format!("j{i}") };
        let mut j = JointSpec::new(name, kind, names[parent].clone(), names[i].clone(), random_transform(rng));
        if let Some((lo, hi)) = limits {
            j = j.with_limits(lo, hi);
        }
        joints.push(j);
    }
    // Shuffled so that the root is not always first and joints come in any order.
    shuffle(&mut links, rng);
    shuffle(&mut joints, rng);
    b.links = links;
    b.joints = joints;
    if rng.below(3) == 0 {
        b.frames.push(FrameSpec { name: "tool".into(), parent_frame: names[rng.below(n)].clone(), placement: random_transform(rng) });
    }
    b
}

/// Fisher–Yates shuffle.
pub fn shuffle<T>(v: &mut [T], rng: &mut Rng) {
    for k in (1..v.len()).rev() {
        let r = rng.below(k + 1);
        v.swap(k, r);
    }
}

/// The rotation vector θ·u of a rotation matrix (log map), accurate for small
/// angles (θ = atan2(|w|, (tr R − 1)/2) with w = vee(R − Rᵀ)/2 = sin θ · u;
/// an `acos` of the trace loses half the digits near θ = 0). For θ < π.
pub fn log3(r: &Mat3) -> Vec3 {
    let w = Vec3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]) * 0.5;
    let s = w.norm();
    let c = (r.trace() - 1.0) * 0.5;
    let theta = s.atan2(c);
    if s < 1e-300 {
        return Vec3::zeros();
    }
    w * (theta / s)
}

/// `integrate(q, v, dt)` as a new vector.
pub fn step(model: &Model, q: &[f64], v: &[f64], dt: f64) -> Vec<f64> {
    let mut out = vec![0.0; model.nq];
    model.integrate(q, v, dt, &mut out).unwrap();
    out
}

/// A random direction in the tangent space (nv standard normal entries).
pub fn random_v(model: &Model, rng: &mut Rng) -> Vec<f64> {
    (0..model.nv).map(|_| rng.normal()).collect()
}
