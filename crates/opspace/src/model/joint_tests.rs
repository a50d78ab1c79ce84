//! Unit tests of the joint calculation (model/joint.rs).
use super::*;
use crate::rng::Rng;
use crate::spatial::{axis_angle, Mat3};

fn joints() -> Vec<Joint> {
    let general = Vec3::new(0.3, -0.5, 0.8).normalize();
    let kinds = [
        JointKind::Revolute { axis: Vec3::z() },
        JointKind::Revolute { axis: Vec3::y() },
        JointKind::Revolute { axis: -Vec3::z() },
        JointKind::Revolute { axis: general },
        JointKind::Continuous { axis: Vec3::x() },
        JointKind::Prismatic { axis: Vec3::y() },
        JointKind::Prismatic { axis: general },
        JointKind::Floating,
        JointKind::Ball,
    ];
    let placement = Transform::new(axis_angle(&Vec3::new(1.0, 2.0, -1.0).normalize(), 0.7), Vec3::new(0.1, -0.2, 0.3));
    kinds
        .iter()
        .map(|&kind| Joint::new(kind.name(), kind, placement, 0, 0))
        .collect()
}

fn close(a: &Motion, b: &Motion) -> bool {
    (a.ang - b.ang).norm() + (a.lin - b.lin).norm() < 1e-12
}

/// The products of S (`S x` in body and world axes, `Sᵀ f`, the Jacobian columns of a
/// point) agree with its columns, for every kind: the joint calculation is one.
#[test]
fn the_products_of_s_agree_with_its_columns() {
    let mut rng = Rng::new(5);
    for j in joints() {
        let x = Transform::new(axis_angle(&Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize(), 1.3), Vec3::new(0.4, 0.5, -0.6));
        let v: Vec<f64> = (0..j.nv).map(|_| rng.normal()).collect();
        let f = Force::new(Vec3::new(rng.normal(), rng.normal(), rng.normal()), Vec3::new(rng.normal(), rng.normal(), rng.normal()));
        let p = Vec3::new(rng.normal(), rng.normal(), rng.normal());
        let mut cols = vec![Motion::zero(); j.nv];
        j.world_columns(&x, &mut cols);
        let mut sv = Motion::zero();
        let mut stf = vec![0.0; j.nv];
        j.project_local(&f, &mut stf);
        for k in 0..j.nv {
            assert!(close(&cols[k], &x.act_motion(&j.kind.local_column(k))), "{}: column {k}", j.name);
            assert!((stf[k] - j.kind.local_column(k).dot(&f)).abs() < 1e-12, "{}: (Sᵀ f)[{k}]", j.name);
            sv += cols[k].scale(v[k]);
        }
        assert!(close(&sv, &j.motion_world(&x, &v)), "{}: S v in world axes", j.name);
        assert!(close(&sv, &x.act_motion(&j.motion_local(&v))), "{}: S v in body axes", j.name);
        j.for_each_point_column(&x, &p, |k, lin, ang| {
            let c = cols[k];
            assert!((lin - c.point_velocity(&p)).norm() + (ang - c.ang).norm() < 1e-12, "{}: point column {k}", j.name);
        });
    }
}

/// `difference(q, integrate(q, v))` is v, `configuration_rate` is the derivative of
/// `integrate`, and random and neutral configurations are within the limits.
#[test]
fn configuration_operations_agree() {
    let mut rng = Rng::new(6);
    for j in joints() {
        let (lower, upper) = (vec![-1.5; j.nq], vec![1.5; j.nq]);
        let mut q = vec![0.0; j.nq];
        j.neutral(&lower, &upper, &mut q);
        assert!(q.iter().all(|x| x.abs() <= 1.5), "{}: neutral {q:?}", j.name);
        j.random(&mut rng, &lower, &upper, &mut q);
        assert!(q.iter().all(|x| x.abs() <= 1.5), "{}: random {q:?}", j.name);
        let v: Vec<f64> = (0..j.nv).map(|_| 0.3 * rng.normal()).collect();
        let mut q1 = vec![0.0; j.nq];
        j.integrate(&q, &v, 1.0, &mut q1);
        let mut d = vec![0.0; j.nv];
        j.difference(&q, &q1, &mut d);
        assert!(d.iter().zip(&v).all(|(a, b)| (a - b).abs() < 1e-12), "{}: difference {d:?} vs {v:?}", j.name);
        let h = 1e-6;
        let (mut qp, mut qm, mut rate) = (vec![0.0; j.nq], vec![0.0; j.nq], vec![0.0; j.nq]);
        j.integrate(&q, &v, h, &mut qp);
        j.integrate(&q, &v, -h, &mut qm);
        j.configuration_rate(&q, &v, &mut rate);
        for k in 0..j.nq {
            assert!(((qp[k] - qm[k]) / (2.0 * h) - rate[k]).abs() < 1e-7, "{}: rate[{k}]", j.name);
        }
    }
}

/// The placement classes: URDF origins with one nonzero roll, pitch or yaw are rotations
/// about X, Y, Z (exactly), multiples of 90° signed permutations (their cosines of 6e-17
/// are zeros to round-off), anything else (two angles, an entry off by one ulp, an angle
/// 2e-15 from 90°) is general.
#[test]
fn placement_rotations_are_classified_exactly() {
    use crate::spatial::rpy;
    use std::f64::consts::{FRAC_PI_2, PI};
    use PlacementRotation::*;
    let about = |r: &Mat3| match classify_rotation(r) {
        About { axis, .. } => Some(axis),
        _ => None,
    };
    assert_eq!(classify_rotation(&Mat3::identity()), Identity);
    for a in [0.3, -2.9, 2.0e-15, FRAC_PI_2 + 2.0e-15, FRAC_PI_2 - 3.0e-15, PI - 2.0e-15] {
        assert_eq!(about(&rpy(a, 0.0, 0.0)), Some(AxisKind::X), "roll {a}");
        assert_eq!(about(&rpy(0.0, a, 0.0)), Some(AxisKind::Y), "pitch {a}");
        assert_eq!(about(&rpy(0.0, 0.0, a)), Some(AxisKind::Z), "yaw {a}");
        assert_eq!(classify_rotation(&rpy(a, 0.2, 0.0)), General, "roll {a} and pitch");
        let mut r = rpy(a, 0.0, 0.0);
        r[(1, 1)] = r[(1, 1)].next_up();
        assert_eq!(classify_rotation(&r), General, "roll {a}, one entry perturbed");
    }
    // every multiple of 90° in roll, pitch and yaw: a signed permutation whose column copy
    // is the product to round-off; a ±1 entry one ulp off, or a zero of 8 · 2⁻⁵², is not one
    let quarter = [-PI, -FRAC_PI_2, 0.0, FRAC_PI_2, PI, 3.0 * FRAC_PI_2];
    let mut rng = Rng::new(8);
    for &r0 in &quarter {
        for &p0 in &quarter {
            for &y0 in &quarter {
                let rot = rpy(r0, p0, y0);
                let class = classify_rotation(&rot);
                assert!(matches!(class, Permutation { .. } | Identity), "rpy({r0}, {p0}, {y0}): {class:?}");
                let x = axis_angle(&Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize(), 2.0);
                assert!((class.after(&x, &rot) - x * rot).amax() <= 8.0 * f64::EPSILON, "rpy({r0}, {p0}, {y0})");
                if let Permutation { cols, .. } = class {
                    for k in 0..3 {
                        let m = cols[k] as usize;
                        let mut off = rot;
                        off[(m, k)] = if rot[(m, k)] > 0.0 { rot[(m, k)].next_down() } else { rot[(m, k)].next_up() };
                        assert_eq!(classify_rotation(&off), General, "rpy({r0}, {p0}, {y0}), entry ({m}, {k}) off by one ulp");
                        let mut off = rot;
                        off[((m + 1) % 3, k)] = -8.0 * f64::EPSILON;
                        assert_eq!(classify_rotation(&off), General, "rpy({r0}, {p0}, {y0}), a zero of -1.8e-15");
                    }
                }
            }
        }
    }
    assert_eq!(classify_rotation(&rpy(FRAC_PI_2, 0.0, 0.0)), Permutation { cols: [Column::C0, Column::C2, Column::C1], sign: [1.0, 1.0, -1.0] });
}

/// `transform_after` (the forward-kinematics step, with the placement applied by its
/// class) is `parent ∘ transform(q)` for every joint kind and every placement class.
#[test]
fn transform_after_composes_the_joint_transform() {
    use crate::spatial::rpy;
    let mut rng = Rng::new(7);
    use std::f64::consts::FRAC_PI_2;
    let rots = [
        Mat3::identity(),
        rpy(1.1, 0.0, 0.0),
        rpy(0.0, -0.4, 0.0),
        rpy(0.0, 0.0, 2.5),
        rpy(0.3, -0.7, 1.9),
        rpy(FRAC_PI_2, 0.0, 0.0),
        rpy(-FRAC_PI_2, FRAC_PI_2, 2.0 * FRAC_PI_2),
        rpy(0.0, -FRAC_PI_2, 3.0 * FRAC_PI_2),
        rpy(FRAC_PI_2 + 3e-15, 0.0, 0.0),
    ];
    for mut j in joints() {
        for rot in rots {
            j.set_placement(Transform { rot, trans: j.placement.trans });
            let parent = Transform::new(axis_angle(&Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize(), 0.9), Vec3::new(0.2, -0.3, 0.5));
            let mut q = vec![0.0; j.nq];
            j.random(&mut rng, &vec![-2.0; j.nq], &vec![2.0; j.nq], &mut q);
            let (li, o) = j.transform_after(&parent, &q);
            let (li_ref, o_ref) = (j.transform(&q), parent.compose(&j.transform(&q)));
            let err = (li.rot - li_ref.rot).norm() + (li.trans - li_ref.trans).norm() + (o.rot - o_ref.rot).norm() + (o.trans - o_ref.trans).norm();
            assert!(err < 1e-14, "{} with placement {:?}: {err:e}", j.name, j.placement_rotation);
        }
    }
}

/// The middle coordinates: the middle of a bounded range, the neutral ones otherwise (a
/// unit quaternion for the floating and ball joints, never a zero one).
#[test]
fn middle_coordinates_are_valid_for_every_kind() {
    for j in joints() {
        let (lo, hi) = (vec![-0.4; j.nq], vec![1.0; j.nq]);
        let (inf, sup) = (vec![f64::NEG_INFINITY; j.nq], vec![f64::INFINITY; j.nq]);
        let mut q = vec![9.0; j.nq];
        let mut neutral = vec![9.0; j.nq];
        j.middle(&inf, &sup, &mut q);
        j.neutral(&inf, &sup, &mut neutral);
        assert_eq!(q, neutral, "{}", j.name);
        j.middle(&lo, &hi, &mut q);
        match j.kind {
            JointKind::Floating | JointKind::Ball => {
                let k = j.quat_index().unwrap();
                assert_eq!(&q[k..k + 4], &[1.0, 0.0, 0.0, 0.0], "{}", j.name);
            }
            JointKind::Fixed => {}
            _ => assert!((q[0] - 0.3).abs() < 1e-15, "{}: {q:?}", j.name),
        }
    }
}
