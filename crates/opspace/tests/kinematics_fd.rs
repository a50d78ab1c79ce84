//! Kinematics against finite differences on a hand-built branching tree with
//! every joint kind (floating base, revolute about x/y/z and a general axis,
//! continuous, prismatic, fixed).

use nalgebra::{DMatrix, DVector, Vector3};
use opspace::kinematics::{self, Expressed};
use opspace::model::{JointKind, JointSpec, LinkSpec};
use opspace::spatial::{rpy, Inertia, Mat3, Transform, Vec3};
use opspace::{Data, Model, ModelBuilder};

fn body(m: f64) -> Inertia {
    Inertia::new(m, Vec3::new(0.05, -0.02, 0.1), Mat3::from_diagonal(&Vec3::new(0.02, 0.03, 0.025)))
}

fn tree(floating: bool) -> Model {
    let mut b = ModelBuilder::new("tree");
    b.floating_base = floating;
    for n in ["base", "a1", "a2", "a3", "b1", "b2", "tool", "c1"] {
        b.link(LinkSpec::new(n, body(1.0)));
    }
    let o = |x: f64, y: f64, z: f64, r: f64, p: f64, yw: f64| Transform::new(rpy(r, p, yw), Vec3::new(x, y, z));
    b.joint(JointSpec::new("j1", JointKind::Revolute { axis: Vec3::z() }, "base", "a1", o(0.0, 0.0, 0.3, 0.0, 0.0, 0.0)).with_limits(-2.0, 2.0));
    b.joint(JointSpec::new("j2", JointKind::Revolute { axis: Vec3::y() }, "a1", "a2", o(0.1, 0.0, 0.2, 0.3, 0.0, 0.0)).with_limits(-2.0, 2.0));
    b.joint(JointSpec::new("j3", JointKind::Prismatic { axis: Vec3::new(1.0, 1.0, 0.0) }, "a2", "a3", o(0.0, 0.2, 0.0, 0.0, 0.4, 0.1)).with_limits(-0.3, 0.3));
    b.joint(JointSpec::new("j4", JointKind::Continuous { axis: Vec3::new(0.2, -0.5, 1.0) }, "base", "b1", o(-0.1, 0.1, 0.0, 0.5, -0.2, 0.9)));
    b.joint(JointSpec::new("j5", JointKind::Revolute { axis: Vec3::x() }, "b1", "b2", o(0.0, 0.0, 0.25, 0.0, 0.0, 0.0)).with_limits(-1.0, 1.0));
    b.joint(JointSpec::new("fix", JointKind::Fixed, "a3", "tool", o(0.05, 0.0, 0.1, 0.1, 0.2, 0.3)));
    b.joint(JointSpec::new("j6", JointKind::Revolute { axis: Vec3::z() }, "tool", "c1", o(0.0, 0.1, 0.0, 0.0, 0.0, 0.0)).with_limits(-2.0, 2.0));
    b.build().unwrap()
}

fn pose(m: &Model, d: &mut Data, q: &[f64], f: usize) -> Transform {
    kinematics::forward_kinematics(m, d, q).unwrap();
    kinematics::frame_pose(m, d, f).unwrap()
}

fn jac(m: &Model, d: &mut Data, q: &[f64], f: usize, p: &Vec3, e: Expressed) -> DMatrix<f64> {
    kinematics::forward_kinematics(m, d, q).unwrap();
    let mut j = DMatrix::zeros(6, m.nv);
    kinematics::frame_jacobian(m, d, f, p, e, &mut j).unwrap();
    j
}

fn step(m: &Model, q: &[f64], v: &[f64], h: f64) -> Vec<f64> {
    let mut out = vec![0.0; m.nq];
    m.integrate(q, v, h, &mut out).unwrap();
    out
}

/// Rotation vector of a rotation R close to the identity: vee((R − Rᵀ)/2)
/// (exact to O(θ³); acos-based logs lose half the digits near the identity).
fn log3(r: &Mat3) -> Vec3 {
    Vec3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]) * 0.5
}

#[test]
fn jacobian_matches_finite_differences_of_the_pose() {
    for floating in [false, true] {
        let m = tree(floating);
        let mut d = Data::new(&m);
        let point = Vec3::new(0.03, -0.07, 0.11);
        for seed in 0..20 {
            let q = m.random_configuration(seed);
            for f in 0..m.frames.len() {
                let x0 = pose(&m, &mut d, &q, f);
                let jw = jac(&m, &mut d, &q, f, &point, Expressed::World);
                let jl = jac(&m, &mut d, &q, f, &point, Expressed::Local);
                let h = 1e-6;
                for k in 0..m.nv {
                    let mut e = vec![0.0; m.nv];
                    e[k] = 1.0;
                    let xp = pose(&m, &mut d, &step(&m, &q, &e, h), f);
                    let xm = pose(&m, &mut d, &step(&m, &q, &e, -h), f);
                    let dp = (xp.act_point(&point) - xm.act_point(&point)) / (2.0 * h);
                    // angular velocity in world axes: log(R+ R-ᵀ)/2h
                    let w = log3(&(xp.rot * xm.rot.transpose())) / (2.0 * h);
                    for r in 0..3 {
                        assert!((jw[(r, k)] - dp[r]).abs() < 1e-7, "lin col {k} frame {f}: {} vs {}", jw[(r, k)], dp[r]);
                        assert!((jw[(r + 3, k)] - w[r]).abs() < 1e-7, "ang col {k} frame {f} floating {floating}: {} vs {} q={q:?}", jw[(r + 3, k)], w[r]);
                    }
                    let lin_l = x0.rot.transpose() * dp;
                    let ang_l = x0.rot.transpose() * w;
                    for r in 0..3 {
                        assert!((jl[(r, k)] - lin_l[r]).abs() < 1e-7);
                        assert!((jl[(r + 3, k)] - ang_l[r]).abs() < 1e-7);
                    }
                }
            }
        }
    }
}

#[test]
fn jdot_v_and_jdot_match_finite_differences_along_the_motion() {
    for floating in [false, true] {
        let m = tree(floating);
        let mut d = Data::new(&m);
        let point = Vec3::new(-0.02, 0.05, 0.04);
        let mut rng = opspace::rng::Rng::new(7);
        for seed in 0..20 {
            let q = m.random_configuration(100 + seed);
            let v: Vec<f64> = (0..m.nv).map(|_| rng.range(-1.5, 1.5)).collect();
            let vv = DVector::from_column_slice(&v);
            for f in [m.frame_id("a3").unwrap(), m.frame_id("tool").unwrap(), m.frame_id("c1").unwrap(), m.frame_id("b2").unwrap()] {
                for e in [Expressed::World, Expressed::Local] {
                    let h = 1e-6;
                    let (qp, qm) = (step(&m, &q, &v, h), step(&m, &q, &v, -h));
                    let jd_fd = (jac(&m, &mut d, &qp, f, &point, e) - jac(&m, &mut d, &qm, f, &point, e)) / (2.0 * h);
                    kinematics::forward_kinematics_with_velocity(&m, &mut d, &q, &v).unwrap();
                    let mut jd = DMatrix::zeros(6, m.nv);
                    kinematics::frame_jacobian_dot(&m, &d, f, &point, e, &mut jd).unwrap();
                    assert!((&jd - &jd_fd).amax() < 1e-6, "J̇ vs FD ({e:?}, frame {f}): {}", (&jd - &jd_fd).amax());
                    let a = kinematics::frame_jacobian_dot_times_v(&m, &d, f, &point, e).unwrap();
                    // classical acceleration bias: d/dt (⁰J q̇) at q̈ = 0, in the chosen axes
                    let jw_p = jac(&m, &mut d, &qp, f, &point, Expressed::World) * &vv;
                    let jw_m = jac(&m, &mut d, &qm, f, &point, Expressed::World) * &vv;
                    let acc_w = (jw_p - jw_m) / (2.0 * h);
                    let expect = match e {
                        Expressed::World => acc_w.clone(),
                        Expressed::Local => {
                            let r = pose(&m, &mut d, &q, f).rot.transpose();
                            let l = r * Vector3::new(acc_w[0], acc_w[1], acc_w[2]);
                            let w = r * Vector3::new(acc_w[3], acc_w[4], acc_w[5]);
                            DVector::from_column_slice(&[l.x, l.y, l.z, w.x, w.y, w.z])
                        }
                    };
                    for r in 0..6 {
                        assert!((a[r] - expect[r]).abs() < 1e-6, "J̇q̇ row {r} ({e:?}): {} vs {}", a[r], expect[r]);
                    }
                    if e == Expressed::World {
                        let jdv = &jd * &vv;
                        for r in 0..6 {
                            assert!((jdv[r] - a[r]).abs() < 1e-10, "⁰J̇ q̇ equals J̇q̇");
                        }
                    }
                    // frame velocity = J q̇
                    kinematics::forward_kinematics_with_velocity(&m, &mut d, &q, &v).unwrap();
                    let vel = kinematics::frame_velocity(&m, &d, f, &point, e).unwrap();
                    let jv = jac(&m, &mut d, &q, f, &point, e) * &vv;
                    for r in 0..6 {
                        assert!((vel[r] - jv[r]).abs() < 1e-12);
                    }
                }
            }
        }
    }
}

#[test]
fn fixed_links_are_merged_and_kept_as_frames() {
    let m = tree(false);
    // 8 links, 7 joints of which 1 fixed -> 6 bodies; every link and joint is a frame
    assert_eq!(m.nbodies(), 6);
    assert_eq!(m.nq, 6);
    assert_eq!(m.frames.len(), 8 + 7);
    // a3 carries a3 and tool: 2 kg
    let a3 = m.body_names.iter().position(|n| n == "a3").unwrap();
    assert!((m.inertias[a3].mass - 2.0).abs() < 1e-15);
    let mf = tree(true);
    assert_eq!(mf.nq, 6 + 7);
    assert_eq!(mf.nv, 6 + 6);
    assert_eq!(mf.joints[0].name, "root_joint");
    for (i, p) in mf.parent.iter().enumerate() {
        if let Some(p) = p {
            assert!(*p < i);
        }
    }
}

#[test]
fn integrate_and_difference_are_inverse() {
    let m = tree(true);
    let mut rng = opspace::rng::Rng::new(3);
    for seed in 0..20 {
        let q0 = m.random_configuration(seed);
        let v: Vec<f64> = (0..m.nv).map(|_| rng.range(-1.0, 1.0)).collect();
        let q1 = step(&m, &q0, &v, 0.3);
        let mut back = vec![0.0; m.nv];
        m.difference(&q0, &q1, &mut back).unwrap();
        // the position part is first-order, the rotation part exact
        for k in 0..m.nv {
            assert!((back[k] - 0.3 * v[k]).abs() < 1e-12, "k={k}: {} vs {}", back[k], 0.3 * v[k]);
        }
    }
}

#[test]
fn bad_inputs_are_errors() {
    let m = tree(false);
    let mut d = Data::new(&m);
    let e = kinematics::forward_kinematics(&m, &mut d, &[0.0; 3]).unwrap_err();
    assert!(matches!(e, opspace::Error::Shape { .. }), "{e}");
    let mut q = m.neutral();
    q[2] = f64::NAN;
    let e = kinematics::forward_kinematics(&m, &mut d, &q).unwrap_err();
    assert!(matches!(e, opspace::Error::NonFinite { index: 2, .. }), "{e}");
    let e = m.frame_id("nope").unwrap_err();
    assert!(e.to_string().contains("known frames") && e.to_string().contains("tool"), "{e}");
    let mut j = DMatrix::zeros(6, m.nv + 1);
    kinematics::forward_kinematics(&m, &mut d, &m.neutral()).unwrap();
    let e = kinematics::frame_jacobian(&m, &d, 0, &Vec3::zeros(), Expressed::World, &mut j).unwrap_err();
    assert!(e.to_string().contains("expected shape (6, 6)"), "{e}");
}
