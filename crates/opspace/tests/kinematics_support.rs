//! Forward kinematics over a frame's support only, and the frame Jacobian's column
//! zeroing: on random trees (every joint kind, branching, floating bases), for every
//! frame, `forward_kinematics_support` followed by `frame_pose` / `frame_jacobian` gives
//! exactly what the full pass gives, whatever the workspace held before (stale poses of
//! another configuration, a Jacobian buffer full of NaN); columns of joints that do not
//! support the frame are zero and the others are not all zero.

mod common;

use nalgebra::DMatrix;
use opspace::kinematics::{self, Expressed};
use opspace::model::{JointKind, JointSpec, LinkSpec};
use opspace::rng::Rng;
use opspace::spatial::{Inertia, Mat3, Transform, Vec3};
use opspace::{Data, Model, ModelBuilder};

/// Full FK then the frame's pose and Jacobians on a fresh workspace: the reference.
fn reference(m: &Model, q: &[f64], f: usize, p: &Vec3) -> (Transform, DMatrix<f64>, DMatrix<f64>) {
    let mut d = Data::new(m);
    kinematics::forward_kinematics(m, &mut d, q).unwrap();
    let mut jw = DMatrix::zeros(6, m.nv);
    let mut jl = DMatrix::zeros(6, m.nv);
    kinematics::frame_jacobian(m, &d, f, p, Expressed::World, &mut jw).unwrap();
    kinematics::frame_jacobian(m, &d, f, p, Expressed::Local, &mut jl).unwrap();
    (kinematics::frame_pose(m, &d, f).unwrap(), jw, jl)
}

/// The dof columns of the joints that support body `b` (b and its ancestors).
fn support_columns(m: &Model, body: Option<usize>) -> Vec<bool> {
    let mut s = vec![false; m.nv];
    for (i, j) in m.joints.iter().enumerate() {
        if let Some(b) = body {
            if m.is_ancestor(i, b) {
                s[j.idx_v..j.idx_v + j.nv].iter_mut().for_each(|x| *x = true);
            }
        }
    }
    s
}

fn check_model(m: &Model, rng: &mut Rng) {
    let mut d = Data::new(m);
    for f in 0..m.frames.len() {
        let q = m.random_configuration_with(rng);
        let stale = m.random_configuration_with(rng);
        let p = Vec3::new(rng.range(-0.2, 0.2), rng.range(-0.2, 0.2), rng.range(-0.2, 0.2));
        let (x_ref, jw_ref, jl_ref) = reference(m, &q, f, &p);
        // the workspace holds another configuration's poses; the buffers hold NaN
        kinematics::forward_kinematics(m, &mut d, &stale).unwrap();
        kinematics::forward_kinematics_support(m, &mut d, &q, f).unwrap();
        let mut jw = DMatrix::from_element(6, m.nv, f64::NAN);
        let mut jl = DMatrix::from_element(6, m.nv, f64::NAN);
        kinematics::frame_jacobian(m, &d, f, &p, Expressed::World, &mut jw).unwrap();
        kinematics::frame_jacobian(m, &d, f, &p, Expressed::Local, &mut jl).unwrap();
        let name = &m.frames[f].name;
        assert_eq!(kinematics::frame_pose(m, &d, f).unwrap(), x_ref, "{}: pose of frame {name}", m.name);
        assert_eq!(jw, jw_ref, "{}: world Jacobian of frame {name}", m.name);
        assert_eq!(jl, jl_ref, "{}: local Jacobian of frame {name}", m.name);
        let sup = support_columns(m, m.frames[f].body);
        for c in 0..m.nv {
            let zero = (0..6).all(|r| jw[(r, c)] == 0.0);
            if !sup[c] {
                assert!(zero, "{}: column {c} of frame {name} is not zero, but its joint does not move the frame", m.name);
            }
        }
        // a supporting revolute or prismatic column has a unit axis part: never all zero
        for (i, j) in m.joints.iter().enumerate() {
            if sup[j.idx_v] && matches!(j.kind, JointKind::Revolute { .. } | JointKind::Continuous { .. } | JointKind::Prismatic { .. }) {
                let c = j.idx_v;
                assert!((0..6).any(|r| jw[(r, c)] != 0.0), "{}: column {c} (body {i}) of frame {name} is zero", m.name);
            }
        }
    }
}

#[test]
fn support_fk_and_jacobian_equal_the_full_pass_on_random_trees() {
    let mut rng = Rng::new(11);
    for seed in 0..150 {
        let m = common::random_tree_builder(seed).build().unwrap();
        check_model(&m, &mut rng);
    }
}

/// A chain deeper than the support pass's stack path (64 bodies) falls back to the full pass.
#[test]
fn support_fk_on_a_deep_chain() {
    let n = 100;
    let mut b = ModelBuilder::new("chain");
    let inertia = Inertia::new(1.0, Vec3::new(0.05, 0.0, 0.0), Mat3::from_diagonal(&Vec3::new(0.01, 0.02, 0.02)));
    for i in 0..=n {
        b.link(LinkSpec::new(format!("l{i}"), inertia));
    }
    for i in 0..n {
        let axis = [Vec3::x(), Vec3::y(), Vec3::z()][i % 3];
        b.joint(
            JointSpec::new(format!("j{i}"), JointKind::Revolute { axis }, format!("l{i}"), format!("l{}", i + 1), Transform::translation(Vec3::new(0.1, 0.0, 0.02)))
                .with_limits(-1.0, 1.0),
        );
    }
    let m = b.build().unwrap();
    let mut rng = Rng::new(5);
    // the tip (deeper than 64) and a frame in the middle (shallower)
    for name in ["l100", "l30"] {
        let f = m.frame_id(name).unwrap();
        let q = m.random_configuration_with(&mut rng);
        let (x_ref, jw_ref, _) = reference(&m, &q, f, &Vec3::zeros());
        let mut d = Data::new(&m);
        kinematics::forward_kinematics(&m, &mut d, &m.random_configuration_with(&mut rng)).unwrap();
        kinematics::forward_kinematics_support(&m, &mut d, &q, f).unwrap();
        let mut jw = DMatrix::from_element(6, m.nv, f64::NAN);
        kinematics::frame_jacobian(&m, &d, f, &Vec3::zeros(), Expressed::World, &mut jw).unwrap();
        assert_eq!(kinematics::frame_pose(&m, &d, f).unwrap(), x_ref, "{name}");
        assert_eq!(jw, jw_ref, "{name}");
    }
}

#[test]
fn support_fk_checks_its_input() {
    let m = common::random_tree_builder(3).build().unwrap();
    let mut d = Data::new(&m);
    let q = m.neutral();
    assert!(matches!(kinematics::forward_kinematics_support(&m, &mut d, &q, m.frames.len()), Err(opspace::Error::FrameIndex { .. })));
    let mut bad = q.clone();
    bad[0] = f64::NAN;
    assert!(matches!(kinematics::forward_kinematics_support(&m, &mut d, &bad, 0), Err(opspace::Error::NonFinite { index: 0, .. })));
    assert!(matches!(kinematics::forward_kinematics_support(&m, &mut d, &q[1..], 0), Err(opspace::Error::Shape { .. })));
}
