//! DH tables: the loader's FK against a direct product of DH matrices (both
//! conventions, random rows), the built-in PUMA 560 and Panda against values
//! published with Corke's Robotics Toolbox, and row errors.

// The published values are printed to 4 decimals; some look like constants (0.7071).
#![allow(clippy::approx_constant)]

use nalgebra::{DMatrix, Matrix4, Vector3};
use opspace::io::{self, from_dh, DhConvention, DhOptions, DhRow};
use opspace::kinematics::{self, Expressed};
use opspace::rng::Rng;
use opspace::spatial::{rpy, Inertia, Mat3, Transform, Vec3};
use opspace::{Data, Error, Model};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

// Elementary homogeneous matrices, written out independently of the loader.
fn rz(t: f64) -> Matrix4<f64> {
    let (s, c) = t.sin_cos();
    Matrix4::new(c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
}
fn rx(t: f64) -> Matrix4<f64> {
    let (s, c) = t.sin_cos();
    Matrix4::new(1.0, 0.0, 0.0, 0.0, 0.0, c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0)
}
fn tz(d: f64) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m[(2, 3)] = d;
    m
}
fn tx(a: f64) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m[(0, 3)] = a;
    m
}

/// `T_i(q)` by the textbook formula.
fn dh_matrix(r: &DhRow, conv: DhConvention, q: f64) -> Matrix4<f64> {
    let (theta, d) = match r.kind {
        io::DhJoint::Revolute => (r.theta + q, r.d),
        io::DhJoint::Prismatic => (r.theta, r.d + q),
    };
    match conv {
        DhConvention::Standard => rz(theta) * tz(d) * tx(r.a) * rx(r.alpha),
        DhConvention::Modified => rx(r.alpha) * tx(r.a) * rz(theta) * tz(d),
    }
}

fn pose(m: &Model, d: &mut Data, q: &[f64], frame: &str) -> Matrix4<f64> {
    kinematics::forward_kinematics(m, d, q).unwrap();
    kinematics::frame_pose(m, d, m.frame_id(frame).unwrap()).unwrap().to_homogeneous()
}

fn max_err(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (a - b).abs().max()
}

fn random_transform(rng: &mut Rng) -> Transform {
    Transform::new(rpy(rng.range(-PI, PI), rng.range(-1.5, 1.5), rng.range(-PI, PI)), Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.3)
}

#[test]
fn dh_loader_fk_equals_the_product_of_dh_matrices() {
    for seed in 0..200 {
        let mut rng = Rng::new(seed);
        let n = 1 + rng.below(8);
        let rows: Vec<DhRow> = (0..n)
            .map(|_| {
                let (a, alpha, d, theta) = (rng.normal() * 0.5, rng.range(-PI, PI), rng.normal() * 0.5, rng.range(-PI, PI));
                let mut r = if rng.below(3) == 0 { DhRow::prismatic(a, alpha, d, theta) } else { DhRow::revolute(a, alpha, d, theta) };
                if rng.below(2) == 0 {
                    let c = Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.1;
                    r = r.with_inertia(Inertia::new(rng.range(0.1, 3.0), c, Mat3::from_diagonal(&Vec3::new(0.02, 0.03, 0.04))));
                }
                r
            })
            .collect();
        let mut opts = DhOptions::default();
        if seed % 2 == 1 {
            opts.base = random_transform(&mut rng);
            opts.tool = random_transform(&mut rng);
        }
        for conv in [DhConvention::Standard, DhConvention::Modified] {
            let m = from_dh("random", &rows, conv, &opts).unwrap();
            assert_eq!((m.nq, m.nv, m.nbodies()), (n, n, n));
            assert_eq!(m.joint_names(), (1..=n).map(|i| format!("joint{i}")).collect::<Vec<_>>());
            let mut d = Data::new(&m);
            for k in 0..3 {
                let q: Vec<f64> = (0..n).map(|_| rng.range(-PI, PI)).collect();
                let mut t = opts.base.to_homogeneous();
                assert!(max_err(&pose(&m, &mut d, &q, "base"), &Matrix4::identity()) < 1e-15);
                for (i, r) in rows.iter().enumerate() {
                    t *= dh_matrix(r, conv, q[i]);
                    let e = max_err(&pose(&m, &mut d, &q, &format!("link{}", i + 1)), &t);
                    assert!(e < 1e-12, "seed {seed} {conv:?} try {k}: link{} off by {e:e}", i + 1);
                }
                let t_ee = t * opts.tool.to_homogeneous();
                let e = max_err(&pose(&m, &mut d, &q, "ee"), &t_ee);
                assert!(e < 1e-12, "seed {seed} {conv:?}: ee off by {e:e}");
            }
            // The inertias given in the DH link frames: total mass and first moment at q.
            let q: Vec<f64> = (0..n).map(|_| rng.range(-PI, PI)).collect();
            kinematics::forward_kinematics(&m, &mut d, &q).unwrap();
            let (mut mass, mut h) = (0.0, Vec3::zeros());
            let mut t = opts.base.to_homogeneous();
            for (i, r) in rows.iter().enumerate() {
                t *= dh_matrix(r, conv, q[i]);
                if let Some(inr) = &r.inertia {
                    let c = t * inr.com.push(1.0);
                    mass += inr.mass;
                    h += Vec3::new(c.x, c.y, c.z) * inr.mass;
                }
            }
            let (mut mass1, mut h1) = (0.0, Vec3::zeros());
            for (b, inr) in m.inertias.iter().enumerate() {
                mass1 += inr.mass;
                h1 += d.kinematics.o_m_i[b].act_point(&inr.com) * inr.mass;
            }
            assert!((mass - mass1).abs() < 1e-12 && (h - h1).norm() < 1e-12, "seed {seed} {conv:?}: merged inertias");
        }
    }
}

/// The PUMA 560 table of Corke's mdl_puma560 (standard DH), written out here
/// independently of the built-in model.
fn puma_fk(q: &[f64]) -> Matrix4<f64> {
    let (a, d, alpha) = ([0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0], [0.0, 0.0, 0.15005, 0.4318, 0.0, 0.0], [FRAC_PI_2, 0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, 0.0]);
    (0..6).fold(Matrix4::identity(), |t, i| t * rz(q[i]) * tz(d[i]) * tx(a[i]) * rx(alpha[i]))
}

#[test]
fn puma560_forward_kinematics_at_the_toolbox_poses() {
    let m = io::models::load("puma560").unwrap();
    assert_eq!((m.nq, m.nv), (6, 6));
    let mut d = Data::new(&m);
    // Corke, Robotics, Vision and Control (2011), §7.2: p560.fkine(qz) and fkine(qr).
    let qz = [0.0; 6];
    let qr = [0.0, FRAC_PI_2, -FRAC_PI_2, 0.0, 0.0, 0.0];
    let expected = [(qz, Vector3::new(0.4521, -0.15005, 0.4318)), (qr, Vector3::new(0.0203, -0.15005, 0.8636))];
    for (q, p) in expected {
        let t = pose(&m, &mut d, &q, "ee");
        assert!((t.fixed_view::<3, 1>(0, 3) - p).abs().max() < 1e-12, "{t}");
        assert!((t.fixed_view::<3, 3>(0, 0) - Mat3::identity()).abs().max() < 1e-12, "{t}");
    }
    // qs (stretched along x), qn (nominal) and random poses against the DH product.
    let mut rng = Rng::new(3);
    let mut poses = vec![[0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0], [0.0, FRAC_PI_4, PI, 0.0, FRAC_PI_4, 0.0]];
    poses.extend((0..50).map(|_| std::array::from_fn(|_| rng.range(-PI, PI))));
    for q in poses {
        let e = max_err(&pose(&m, &mut d, &q, "ee"), &puma_fk(&q));
        assert!(e < 1e-12, "q = {q:?}: {e:e}");
    }
}

fn jacobian(m: &Model, d: &mut Data, q: &[f64], frame: &str, point: &Vec3, e: Expressed) -> DMatrix<f64> {
    kinematics::forward_kinematics(m, d, q).unwrap();
    let mut j = DMatrix::zeros(6, m.nv);
    kinematics::frame_jacobian(m, d, m.frame_id(frame).unwrap(), point, e, &mut j).unwrap();
    j
}

fn assert_matrix(got: &DMatrix<f64>, want: &[[f64; 6]], tol: f64, what: &str) {
    for (r, row) in want.iter().enumerate() {
        for (c, w) in row.iter().enumerate() {
            assert!((got[(r, c)] - w).abs() < tol, "{what}: ({r}, {c}) is {}, published {w}\n{got}", got[(r, c)]);
        }
    }
}

#[test]
fn puma560_jacobian_matches_the_toolbox_unit_tests() {
    // robotics-toolbox-matlab unit_test/SerialLinkTest.m, Test_jacob0 (4 decimals).
    let m = io::models::load("puma560").unwrap();
    let mut d = Data::new(&m);
    let q1 = [0.0, 1.0, 0.0, 0.0, 2.0, 0.0];
    let j1 = [
        [0.1501, -0.6137, -0.2504, 0.0, 0.0, 0.0],
        [-0.1191, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, -0.1191, -0.3524, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, -0.8415, 0.0, -0.1411],
        [0.0, -1.0, -1.0, 0.0, -1.0, 0.0],
        [1.0, 0.0, 0.0, 0.5403, 0.0, -0.9900],
    ];
    let qn = [0.0, FRAC_PI_4, -PI, 1.0, FRAC_PI_4, 0.0];
    let jn = [
        [0.1501, 0.0144, 0.3197, 0.0, 0.0, 0.0],
        [0.5963, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.5963, 0.2910, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.7071, -0.5950, 0.7702],
        [0.0, -1.0, -1.0, 0.0, -0.5403, -0.5950],
        [1.0, 0.0, 0.0, -0.7071, -0.5950, -0.2298],
    ];
    let z = Vec3::zeros();
    assert_matrix(&jacobian(&m, &mut d, &q1, "ee", &z, Expressed::World), &j1, 1e-4, "jacob0([0 1 0 0 2 0])");
    assert_matrix(&jacobian(&m, &mut d, &qn, "ee", &z, Expressed::World), &jn, 1e-4, "jacob0(qn)");
    // Test_jacobn: the same Jacobians in the end-effector frame.
    let j1n = [
        [-0.1485, 0.5908, 0.1982, 0.0, 0.0, 0.0],
        [-0.1191, 0.0, 0.0, 0.0, 0.0, 0.0],
        [-0.0212, 0.2045, 0.3842, 0.0, 0.0, 0.0],
        [0.1411, 0.0, 0.0, 0.9093, 0.0, 0.0],
        [0.0, -1.0, -1.0, 0.0, -1.0, 0.0],
        [-0.9900, 0.0, 0.0, -0.4161, 0.0, 1.0],
    ];
    let jnn = [
        [0.3893, -0.4559, -0.1506, 0.0, 0.0, 0.0],
        [0.4115, 0.3633, 0.3633, 0.0, 0.0, 0.0],
        [-0.2392, -0.1260, 0.1793, 0.0, 0.0, 0.0],
        [-0.7702, -0.5950, -0.5950, 0.7071, 0.0, 0.0],
        [0.5950, -0.5403, -0.5403, 0.0, -1.0, 0.0],
        [-0.2298, 0.5950, 0.5950, 0.7071, 0.0, 1.0],
    ];
    assert_matrix(&jacobian(&m, &mut d, &q1, "ee", &z, Expressed::Local), &j1n, 1e-4, "jacobn([0 1 0 0 2 0])");
    assert_matrix(&jacobian(&m, &mut d, &qn, "ee", &z, Expressed::Local), &jnn, 1e-4, "jacobn(qn)");
}

/// g(q) = Σ_b m_b J_v(c_b)ᵀ (−g0): the gravity torque from the merged body
/// inertias and the Jacobians of their centres of mass.
fn gravity_torque(m: &Model, q: &[f64]) -> Vec<f64> {
    let mut d = Data::new(m);
    kinematics::forward_kinematics(m, &mut d, q).unwrap();
    let mut tau = vec![0.0; m.nv];
    for (b, inr) in m.inertias.iter().enumerate() {
        // the frame of the body's link has the identity placement in the body
        let f = m.frame_id(&m.body_names[b]).unwrap();
        assert_eq!(m.frames[f].placement, Transform::identity());
        let mut j = DMatrix::zeros(6, m.nv);
        kinematics::frame_jacobian(m, &d, f, &inr.com, Expressed::World, &mut j).unwrap();
        for (c, t) in tau.iter_mut().enumerate() {
            *t -= inr.mass * (0..3).map(|r| j[(r, c)] * m.gravity[r]).sum::<f64>();
        }
    }
    tau
}

#[test]
fn puma560_gravity_load_matches_the_toolbox() {
    // Checks the transcription of the masses and centres of mass.
    let m = io::models::load("puma560").unwrap();
    let cases: [([f64; 6], [f64; 6]); 3] = [
        // robotics-toolbox-matlab unit_test/SerialLinkTest.m, Test_gravload
        ([0.0, FRAC_PI_4, -PI, 1.0, FRAC_PI_4, 0.0], [0.0, 31.6334, 6.0286, -0.0119, 0.0218, 0.0]),
        ([0.0, FRAC_PI_2, -PI, 1.0, FRAC_PI_2, 0.0], [0.0, 7.7198, 8.7439, -0.0238, 0.0, 0.0]),
        // robotics-toolbox-python tests/test_DHRobot.py, test_rne (q̇ = q̈ = 0)
        ([0.0, FRAC_PI_4, PI, 0.0, FRAC_PI_4, 0.0], [0.0, 31.6399, 6.0351, 0.0, 0.0283, 0.0]),
    ];
    for (q, want) in cases {
        let tau = gravity_torque(&m, &q);
        for i in 0..6 {
            assert!((tau[i] - want[i]).abs() < 1e-4, "q = {q:?}: g = {tau:?}, published {want:?}");
        }
    }
}

/// RTB's `fkine_all` of its DH Panda (robotics-toolbox-python
/// tests/test_DHRobot.py, test_fkine_all) at q = (1, 2, ..., 7). RTB puts the
/// flange offset d = 0.107 into row 7, so its 7th frame is our "panda_link8".
#[test]
fn panda_frames_match_the_toolbox() {
    let m = io::models::load("panda").unwrap();
    assert_eq!((m.nq, m.nv), (7, 7));
    let mut d = Data::new(&m);
    let q = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
    let published: [(&str, [[f64; 4]; 3]); 7] = [
        ("panda_link1", [[0.5403, -0.8415, 0.0, 0.0], [0.8415, 0.5403, 0.0, 0.0], [0.0, 0.0, 1.0, 0.333]]),
        ("panda_link2", [[-0.2248, -0.4913, -0.8415, 0.0], [-0.3502, -0.7651, 0.5403, 0.0], [-0.9093, 0.4161, 0.0, 0.333]]),
        ("panda_link3", [[0.1038, 0.8648, 0.4913, 0.1552], [0.4229, -0.4855, 0.7651, 0.2418], [0.9002, 0.1283, -0.4161, 0.2015]]),
        ("panda_link4", [[-0.4397, -0.2425, -0.8648, 0.1638], [-0.8555, -0.1801, 0.4855, 0.2767], [-0.2735, 0.9533, -0.1283, 0.2758]]),
        ("panda_link5", [[-0.9540, -0.1763, -0.2425, 0.107], [0.2229, -0.9581, -0.1801, 0.2781], [-0.2006, -0.2258, 0.9533, 0.6644]]),
        ("panda_link6", [[-0.8482, -0.4994, 0.1763, 0.107], [0.2643, -0.1106, 0.9581, 0.2781], [-0.4590, 0.8593, 0.2258, 0.6644]]),
        ("panda_link8", [[-0.5236, 0.6902, 0.4994, 0.08575], [0.8287, 0.5487, 0.1106, 0.3132], [-0.1977, 0.4718, -0.8593, 0.5321]]),
    ];
    for (name, t) in published {
        let got = pose(&m, &mut d, &q, name);
        for r in 0..3 {
            for c in 0..4 {
                assert!((got[(r, c)] - t[r][c]).abs() < 1.5e-4, "{name}: ({r}, {c}) is {}, published {}", got[(r, c)], t[r][c]);
            }
        }
    }
    assert!(max_err(&pose(&m, &mut d, &q, "ee"), &pose(&m, &mut d, &q, "panda_link8")) < 1e-15);

    // RTB's tool: Tz(0.103) Rz(−π/4) after the flange; fkine (test_fkine_panda) and
    // jacobe (test_jacobe_panda, the Jacobian in the tool frame).
    let mut m = m;
    let tool = Transform::new(rpy(0.0, 0.0, -FRAC_PI_4), Vec3::new(0.0, 0.0, 0.103));
    m.add_frame("rtb_tool", "panda_link8", tool).unwrap();
    let mut d = Data::new(&m);
    let t = [[-0.8583, 0.1178, 0.4994, 0.1372], [0.1980, 0.9739, 0.1106, 0.3246], [-0.4734, 0.1938, -0.8593, 0.4436]];
    let got = pose(&m, &mut d, &q, "rtb_tool");
    for r in 0..3 {
        for c in 0..4 {
            assert!((got[(r, c)] - t[r][c]).abs() < 1.5e-4, "fkine: ({r}, {c}) is {}, published {}", got[(r, c)], t[r][c]);
        }
    }
    let je = [
        [0.3058, 0.1315, -0.2364, -0.0323, 0.0018, 0.2095, 0.0],
        [0.0954, 0.0303, -0.0721, 0.1494, -0.0258, 0.0144, 0.0],
        [-0.1469, 0.3385, 0.0506, 0.0847, 0.0, -0.0880, 0.0],
        [-0.4734, 0.8292, -0.0732, 0.8991, -0.2788, -0.0685, 0.0],
        [0.1938, 0.4271, 0.7224, 0.3461, -0.0191, 0.9976, 0.0],
        [-0.8593, -0.3605, 0.6876, -0.2679, -0.9602, 0.0, 1.0],
    ];
    let j = jacobian(&m, &mut d, &q, "rtb_tool", &Vec3::zeros(), Expressed::Local);
    for r in 0..6 {
        for c in 0..7 {
            assert!((j[(r, c)] - je[r][c]).abs() < 1.5e-4, "jacobe: ({r}, {c}) is {}, published {}", j[(r, c)], je[r][c]);
        }
    }
}

#[test]
fn stanford_arm_is_the_standard_dh_product_with_a_prismatic_third_joint() {
    let m = io::models::load("stanford_arm").unwrap();
    assert!(matches!(m.joints[2].kind, opspace::model::JointKind::Prismatic { .. }));
    // AIM-177 table as in Corke's mdl_stanford: θ, d, a, α; joint 3 slides along z2.
    let theta = [0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0];
    let dd = [0.412, 0.154, 0.0, 0.0, 0.0, 0.263];
    let alpha = [-FRAC_PI_2, FRAC_PI_2, 0.0, -FRAC_PI_2, FRAC_PI_2, 0.0];
    let mut d = Data::new(&m);
    let mut rng = Rng::new(11);
    for _ in 0..50 {
        let q = m.random_configuration_with(&mut rng);
        assert!(q[2] >= 12.0 * 0.0254 && q[2] <= 50.0 * 0.0254);
        let t = (0..6).fold(Matrix4::identity(), |t, i| {
            if i == 2 {
                t * rz(theta[i]) * tz(dd[i] + q[i]) * rx(alpha[i])
            } else {
                t * rz(theta[i] + q[i]) * tz(dd[i]) * rx(alpha[i])
            }
        });
        assert!(max_err(&pose(&m, &mut d, &q, "ee"), &t) < 1e-12);
    }
    // the neutral configuration is clamped into the rack's stroke
    assert!((m.neutral()[2] - 12.0 * 0.0254).abs() < 1e-15);
}

#[test]
fn every_builtin_model_loads_and_names_its_source() {
    for name in io::models::NAMES {
        let m = io::models::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!m.floating_base, "{name}");
        assert!(m.source.starts_with("built-in"), "{name}: {}", m.source);
        assert!(m.frame_id("ee").is_ok(), "{name} has no 'ee' frame");
    }
    match io::models::load("puma") {
        Err(Error::UnknownModel { name, known }) => {
            assert_eq!(name, "puma");
            assert!(known.iter().any(|k| k == "puma560"));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn invalid_dh_rows_give_row_errors() {
    let ok = DhRow::revolute(0.1, 0.2, 0.3, 0.0);
    let cases: Vec<(Vec<DhRow>, usize, &str)> = vec![
        (vec![], 0, "no rows"),
        (vec![ok.clone(), DhRow::revolute(f64::NAN, 0.0, 0.0, 0.0)], 2, "a = NaN"),
        (vec![ok.clone(), ok.clone(), DhRow::prismatic(0.0, f64::INFINITY, 0.0, 0.0)], 3, "alpha = inf"),
        (vec![ok.clone().with_limits(1.0, -1.0)], 1, "lower limit 1 is above upper limit -1"),
        (vec![ok.clone().with_limits(f64::NAN, 1.0)], 1, "NaN"),
        (vec![ok.clone().with_velocity_effort(-1.0, 1.0)], 1, "negative velocity"),
        (vec![ok.clone(), ok.clone().with_inertia(Inertia::new(-1.0, Vec3::zeros(), Mat3::identity()))], 2, "negative mass"),
        (vec![ok.clone().with_inertia(Inertia::new(1.0, Vec3::zeros(), Mat3::from_diagonal(&Vec3::new(1.0, 1.0, 3.0))))], 1, "triangle inequality"),
        (vec![ok.clone().with_inertia(Inertia::new(1.0, Vec3::zeros(), Mat3::from_diagonal(&Vec3::new(1.0, -1.0, 1.0))))], 1, "not positive semi-definite"),
    ];
    for (rows, row, text) in cases {
        for conv in [DhConvention::Standard, DhConvention::Modified] {
            match from_dh("bad", &rows, conv, &DhOptions::default()) {
                Err(Error::Dh { row: r, message }) => {
                    assert_eq!(r, row, "{message}");
                    assert!(message.contains(text), "'{message}' should say '{text}'");
                }
                other => panic!("expected a DH error at row {row} ({text}), got {other:?}"),
            }
        }
    }
}
