//! Forward kinematics on every class of joint placement that the composition treats apart
//! (the identity, the 24 rotations that are signed permutations, as URDF origins in
//! multiples of 90° give them, rotations about one coordinate axis, general rotations;
//! translations zero, along one coordinate axis or general) and
//! on near-permutations (angles 1e-9 and 3e-15 from a multiple of 90°, which must take the
//! general path), with every joint axis (±X, ±Y, ±Z, general) and every joint kind: each
//! body's pose in its parent and in the world equal, to round-off, to the textbook
//! `oM_λ · X_tree · X_J(q)` computed here with general products (Rodrigues for the joint
//! rotation); the support pass equal to the full pass, bit for bit.

mod common;

use opspace::kinematics;
use opspace::model::{JointKind, JointSpec, LinkSpec, PlacementRotation};
use opspace::rng::Rng;
use opspace::spatial::{axis_angle, quat_to_rot, rpy, Mat3, Transform, Vec3};
use opspace::{Data, Model, ModelBuilder};
use std::f64::consts::FRAC_PI_2;

/// A placement of one of the classes (by `class`), with a random translation.
fn placement(rng: &mut Rng, class: usize) -> Transform {
    let quarter = |rng: &mut Rng| FRAC_PI_2 * (rng.below(8) as f64 - 4.0);
    let rot = match class {
        0 => Mat3::identity(),
        1 => rpy(quarter(rng), quarter(rng), quarter(rng)),
        // one angle a multiple of 90° plus a small offset: near a permutation, not one
        2 => {
            let eps = if rng.below(2) == 0 { 1e-9 } else { 3e-15 };
            let e = if rng.below(2) == 0 { eps } else { -eps };
            let mut a = [quarter(rng), quarter(rng), quarter(rng)];
            a[rng.below(3)] += e;
            rpy(a[0], a[1], a[2])
        }
        3 => {
            let mut a = [0.0; 3];
            a[rng.below(3)] = rng.range(-3.0, 3.0);
            rpy(a[0], a[1], a[2])
        }
        _ => rpy(rng.range(-3.0, 3.0), rng.range(-1.5, 1.5), rng.range(-3.0, 3.0)),
    };
    // translations: zero, along one coordinate axis (Panda's), general
    let t = match rng.below(3) {
        0 => Vec3::zeros(),
        1 => Vec3::ith(rng.below(3), rng.range(-0.5, 0.5)),
        _ => Vec3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)),
    };
    Transform::new(rot, t)
}

fn axis(rng: &mut Rng) -> Vec3 {
    match rng.below(7) {
        k @ 0..=2 => Vec3::ith(k, 1.0),
        k @ 3..=5 => -Vec3::ith(k - 3, 1.0),
        _ => Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize(),
    }
}

/// A random tree (branching, optionally a floating base) whose joints take every kind,
/// every axis and placements of every class.
fn tree(seed: u64) -> Model {
    let mut rng = Rng::new(seed);
    let n = 2 + rng.below(14);
    let mut b = ModelBuilder::new("placements");
    b.floating_base = rng.below(3) == 0;
    for i in 0..=n {
        b.link(LinkSpec::new(format!("l{i}"), common::random_inertia(&mut rng)));
    }
    for i in 1..=n {
        let parent = rng.below(i);
        let a = axis(&mut rng);
        let kind = match rng.below(12) {
            0..=5 => JointKind::Revolute { axis: a },
            6..=7 => JointKind::Continuous { axis: a },
            8..=9 => JointKind::Prismatic { axis: a },
            10 => JointKind::Fixed,
            _ => JointKind::Ball,
        };
        let class = rng.below(5);
        let mut j = JointSpec::new(format!("j{i}"), kind, format!("l{parent}"), format!("l{i}"), placement(&mut rng, class));
        if matches!(kind, JointKind::Revolute { .. } | JointKind::Prismatic { .. }) {
            j = j.with_limits(-2.5, 2.5);
        }
        b.joint(j);
    }
    b.build().unwrap()
}

/// `X_J(q)` of joint i from its definition (Rodrigues, a translation, a quaternion).
fn joint_motion(m: &Model, i: usize, q: &[f64]) -> Transform {
    let j = &m.joints[i];
    let k = j.idx_q;
    match j.kind {
        JointKind::Revolute { axis } | JointKind::Continuous { axis } => Transform::new(axis_angle(&axis, q[k]), Vec3::zeros()),
        JointKind::Prismatic { axis } => Transform::new(Mat3::identity(), axis * q[k]),
        JointKind::Floating => Transform::new(quat_to_rot(q[k + 3], q[k + 4], q[k + 5], q[k + 6]), Vec3::new(q[k], q[k + 1], q[k + 2])),
        JointKind::Ball => Transform::new(quat_to_rot(q[k], q[k + 1], q[k + 2], q[k + 3]), Vec3::zeros()),
        JointKind::Fixed => Transform::identity(),
    }
}

fn distance(a: &Transform, b: &Transform) -> f64 {
    (a.rot - b.rot).amax().max((a.trans - b.trans).amax())
}

#[test]
fn fk_equals_the_textbook_composition_on_every_placement_class() {
    let mut rng = Rng::new(3);
    let mut seen = [0usize; 4]; // identity, permutation, about an axis, general
    for seed in 0..300 {
        let m = tree(seed);
        for j in &m.joints {
            seen[match j.placement_rotation {
                PlacementRotation::Identity => 0,
                PlacementRotation::Permutation { .. } => 1,
                PlacementRotation::About { .. } => 2,
                PlacementRotation::General => 3,
            }] += 1;
        }
        let mut d = Data::new(&m);
        for _ in 0..3 {
            let q = m.random_configuration_with(&mut rng);
            kinematics::forward_kinematics(&m, &mut d, &q).unwrap();
            let mut o_ref: Vec<Transform> = Vec::with_capacity(m.nbodies());
            for i in 0..m.nbodies() {
                let li = m.joints[i].placement.compose(&joint_motion(&m, i, &q));
                let o = m.parent[i].map_or(li, |p| o_ref[p].compose(&li));
                let k = &d.kinematics;
                assert!(distance(&k.li_m_i[i], &li) < 1e-14, "tree {seed}, body {i} ({:?}): li_m_i off by {:e}", m.joints[i].placement_rotation, distance(&k.li_m_i[i], &li));
                assert!(distance(&k.o_m_i(i), &o) < 1e-13, "tree {seed}, body {i} ({:?}): world pose off by {:e}", m.joints[i].placement_rotation, distance(&k.o_m_i(i), &o));
                o_ref.push(o);
            }
            // the support pass composes with the same kernels: the same numbers
            for f in 0..m.frames.len() {
                let mut ds = Data::new(&m);
                kinematics::forward_kinematics_support(&m, &mut ds, &q, f).unwrap();
                assert_eq!(kinematics::frame_pose(&m, &ds, f).unwrap(), kinematics::frame_pose(&m, &d, f).unwrap(), "tree {seed}, frame {f}");
            }
        }
    }
    assert!(seen.iter().all(|&n| n > 50), "each placement class is exercised: {seen:?}");
}

/// The near-permutations are general (or about one axis), never permutations; the exact
/// multiples of 90° are permutations.
#[test]
fn near_permutations_are_not_permutations() {
    for (a, b, c) in [(FRAC_PI_2, 0.0, 0.0), (0.0, -FRAC_PI_2, FRAC_PI_2), (2.0 * FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2)] {
        let mut bld = ModelBuilder::new("one");
        bld.link(LinkSpec::new("a", common::random_inertia(&mut Rng::new(1))));
        bld.link(LinkSpec::new("b", common::random_inertia(&mut Rng::new(2))));
        bld.link(LinkSpec::new("c", common::random_inertia(&mut Rng::new(3))));
        let z = JointKind::Revolute { axis: Vec3::z() };
        bld.joint(JointSpec::new("exact", z, "a", "b", Transform::new(rpy(a, b, c), Vec3::zeros())).with_limits(-1.0, 1.0));
        bld.joint(JointSpec::new("near", z, "b", "c", Transform::new(rpy(a + 3e-15, b, c), Vec3::zeros())).with_limits(-1.0, 1.0));
        let m = bld.build().unwrap();
        assert!(matches!(m.joints[0].placement_rotation, PlacementRotation::Permutation { .. }), "rpy({a}, {b}, {c}): {:?}", m.joints[0].placement_rotation);
        assert!(!matches!(m.joints[1].placement_rotation, PlacementRotation::Permutation { .. } | PlacementRotation::Identity), "rpy({a} + 3e-15, {b}, {c})");
    }
}
