//! `Model::difference` (its fast path for models without quaternions and the joint-by-joint
//! path) against `Joint::difference` and `Model::integrate`, on the built-in models, random
//! trees (fixed and floating bases, inner floating joints, fixed joints) and trees with ball
//! joints; its typed errors (shapes, non-finite entries, non-unit quaternions) on every path,
//! and those of `Model::check_q` / `Model::check_v`.

mod common;

use opspace::model::{JointKind, JointSpec, LinkSpec, ModelBuilder, QUATERNION_TOLERANCE};
use opspace::rng::Rng;
use opspace::{Error, Model};

/// A tree of revolute, prismatic, fixed and ball joints (a quaternion inside the tree).
fn ball_tree(seed: u64) -> Model {
    let mut rng = Rng::new(seed);
    let n = 2 + rng.below(8);
    let mut b = ModelBuilder::new("balls");
    b.floating_base = rng.below(2) == 0;
    for i in 0..=n {
        b.link(LinkSpec::new(format!("l{i}"), common::random_inertia(&mut rng)));
    }
    for i in 1..=n {
        let axis = common::random_axis(&mut rng);
        let kind = match rng.below(4) {
            0 => JointKind::Revolute { axis },
            1 => JointKind::Prismatic { axis },
            2 => JointKind::Fixed,
            _ => JointKind::Ball,
        };
        let mut j = JointSpec::new(format!("j{i}"), kind, format!("l{}", rng.below(i)), format!("l{i}"), common::random_transform(&mut rng));
        if matches!(kind, JointKind::Revolute { .. } | JointKind::Prismatic { .. }) {
            j = j.with_limits(-2.0, 2.0);
        }
        b.joint(j);
    }
    b.build().unwrap()
}

fn has_quaternion(m: &Model) -> bool {
    m.joints.iter().any(|j| matches!(j.kind, JointKind::Floating | JointKind::Ball))
}

/// The models: (built-ins, random trees, ball trees); both kinds are present.
fn models() -> Vec<Model> {
    let mut v: Vec<Model> = opspace::io::models::NAMES.iter().map(|n| opspace::io::models::load(n).unwrap()).collect();
    v.extend((0..40).map(|s| common::random_tree_builder(s).build().unwrap()));
    v.extend((0..3).map(|s| common::random_tree(100 + s, 6, true)));
    v.extend((0..8).map(ball_tree));
    let with = v.iter().filter(|m| has_quaternion(m)).count();
    assert!(with >= 10 && v.len() - with >= 20, "{with} of {} models have a quaternion", v.len());
    v
}

#[test]
fn difference_is_the_joint_by_joint_difference_and_inverts_integrate() {
    let mut rng = Rng::new(71);
    for m in &models() {
        assert_eq!(has_quaternion(m), m.nq != m.nv, "{}", m.name);
        for _ in 0..20 {
            let q0 = m.random_configuration_with(&mut rng);
            let q1 = m.random_configuration_with(&mut rng);
            let mut d = vec![f64::NAN; m.nv]; // every entry must be written
            m.difference(&q0, &q1, &mut d).unwrap();
            let mut r = vec![f64::NAN; m.nv];
            for j in &m.joints {
                j.difference(&q0, &q1, &mut r);
            }
            for k in 0..m.nv {
                assert_eq!(d[k].to_bits(), r[k].to_bits(), "{}: entry {k}: {} against the joints' {}", m.name, d[k], r[k]);
            }
            // q0 ⊕ (q1 ⊖ q0) = q1: exactly up to round-off of one add without quaternions,
            // as a displacement (q1 ⊖ (q0 ⊕ d) ≈ 0) with them (λ and −λ are the same rotation)
            let mut back = vec![0.0; m.nq];
            m.integrate(&q0, &d, 1.0, &mut back).unwrap();
            if has_quaternion(m) {
                let mut e = vec![0.0; m.nv];
                m.difference(&q1, &back, &mut e).unwrap();
                assert!(e.iter().all(|x| x.abs() < 1e-9), "{}: q1 ⊖ (q0 ⊕ (q1 ⊖ q0)) = {e:?}", m.name);
            } else {
                for k in 0..m.nq {
                    assert!((back[k] - q1[k]).abs() <= 4.0 * f64::EPSILON * q1[k].abs().max(q0[k].abs()).max(1.0), "{}: {k}", m.name);
                }
            }
        }
    }
}

/// `Err(Error::Shape { what, .. })`.
fn shape_of(r: opspace::Result<()>) -> String {
    match r {
        Err(Error::Shape { what, .. }) => what,
        other => panic!("expected a shape error, got {other:?}"),
    }
}

#[test]
fn difference_refuses_bad_input_with_typed_errors_and_leaves_out_untouched() {
    let mut rng = Rng::new(72);
    for m in models().iter().filter(|m| m.nq > 0) {
        let q0 = m.random_configuration_with(&mut rng);
        let q1 = m.random_configuration_with(&mut rng);
        let mut out = vec![7.0; m.nv];
        let long = |q: &[f64]| [q, &[0.0]].concat();
        // shapes, in the order q0, q1, out
        assert_eq!(shape_of(m.difference(&long(&q0), &q1, &mut out)), "q", "{}", m.name);
        assert_eq!(shape_of(m.difference(&q0[1..], &q1, &mut out)), "q", "{}", m.name);
        assert_eq!(shape_of(m.difference(&q0, &long(&q1), &mut out)), "q1", "{}", m.name);
        assert_eq!(shape_of(m.difference(&q0, &q1[1..], &mut out)), "q1", "{}", m.name);
        assert_eq!(shape_of(m.difference(&q0, &q1, &mut vec![0.0; m.nv + 1])), "out", "{}", m.name);
        assert_eq!(shape_of(m.difference(&q0[1..], &q1[1..], &mut vec![0.0; m.nv + 1])), "q", "{}", m.name);
        // non-finite entries: the first one named, q0 ("q") before q1
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for i in 0..m.nq {
                for (which, name) in [(0, "q"), (1, "q1"), (2, "q")] {
                    let (mut a, mut b) = (q0.clone(), q1.clone());
                    if which != 1 {
                        a[i] = bad;
                    }
                    if which != 0 {
                        b[i] = bad;
                    }
                    if i + 1 < m.nq {
                        a[i + 1] = f64::NAN; // a later one is not the one reported
                        if which == 1 {
                            a[i + 1] = q0[i + 1];
                            b[i + 1] = f64::NAN;
                        }
                    }
                    match m.difference(&a, &b, &mut out) {
                        Err(Error::NonFinite { what, index, value }) => {
                            assert_eq!((what.as_str(), index), (name, i), "{}: {bad} at {i} of {which}", m.name);
                            assert!(value.is_nan() == bad.is_nan() && (bad.is_nan() || value == bad));
                        }
                        other => panic!("{}: {bad} at {i} of {which}: {other:?}", m.name),
                    }
                }
            }
        }
        // a non-unit quaternion in q0 is refused; q1's is differenced as given
        for j in m.joints.iter().filter(|j| j.quat_index().is_some()) {
            let i = j.quat_index().unwrap();
            let mut a = q0.clone();
            a[i..i + 4].iter_mut().for_each(|x| *x *= 1.5);
            match m.difference(&a, &q1, &mut out) {
                Err(Error::Quaternion { joint, index, norm, .. }) => {
                    assert_eq!((joint.as_str(), index), (j.name.as_str(), i));
                    assert!((norm - 1.5).abs() < 1e-14, "{norm}");
                }
                other => panic!("{}: {other:?}", m.name),
            }
            let mut b = q1.clone();
            b[i..i + 4].iter_mut().for_each(|x| *x *= 1.5);
            m.difference(&q0, &b, &mut vec![0.0; m.nv]).unwrap();
        }
        assert!(out.iter().all(|&x| x == 7.0), "{}: a refused call wrote out", m.name);
    }
}

#[test]
fn check_q_and_check_v_refuse_with_the_full_checks_errors() {
    let mut rng = Rng::new(73);
    for m in models().iter().filter(|m| m.nq > 0) {
        let q = m.random_configuration_with(&mut rng);
        m.check_q(&q).unwrap();
        assert_eq!(shape_of(m.check_q(&q[1..])), "q");
        for j in m.joints.iter().filter(|j| j.quat_index().is_some()) {
            let i = j.quat_index().unwrap();
            // the tolerance on the norm, both sides of it
            for (f, ok) in [(1.0 + 0.9 * QUATERNION_TOLERANCE, true), (1.0 - 0.9 * QUATERNION_TOLERANCE, true), (1.0 + 1.1 * QUATERNION_TOLERANCE, false), (1.0 - 1.1 * QUATERNION_TOLERANCE, false), (0.0, false)] {
                let mut a = q.clone();
                a[i..i + 4].iter_mut().for_each(|x| *x *= f);
                match m.check_q(&a) {
                    Ok(()) => assert!(ok, "{}: norm {f} accepted", m.name),
                    Err(Error::Quaternion { index, norm, tol, .. }) => {
                        assert!(!ok && index == i && tol == QUATERNION_TOLERANCE && (norm - f).abs() < 1e-15, "{}: norm {f}: {norm}", m.name);
                    }
                    Err(e) => panic!("{}: {e:?}", m.name),
                }
            }
            let mut a = q.clone();
            a[i + 2] = f64::NAN; // non-finite before non-unit
            assert!(matches!(m.check_q(&a), Err(Error::NonFinite { index, .. }) if index == i + 2));
        }
        let v: Vec<f64> = (0..m.nv).map(|_| rng.normal()).collect();
        m.check_v("w", &v).unwrap();
        assert_eq!(shape_of(m.check_v("w", &[v.as_slice(), &[0.0]].concat())), "w");
        for i in 0..m.nv {
            let mut w = v.clone();
            w[i] = f64::INFINITY;
            assert!(matches!(m.check_v("w", &w), Err(Error::NonFinite { what, index, .. }) if what == "w" && index == i));
        }
    }
}
