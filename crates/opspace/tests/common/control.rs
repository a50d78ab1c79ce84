//! Helpers shared by the control, opspace and sim integration tests: test
//! models and independent reference computations (dense, textbook forms).
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use opspace::kinematics::{self, Expressed};
use opspace::model::{JointKind, JointSpec, LinkSpec};
use super::random_inertia_with;
use opspace::rng::Rng;
use opspace::spatial::{axis_angle, Inertia, Mat3, Transform, Vec3};
use opspace::{Data, Model, ModelBuilder};

fn rot_x(a: f64) -> Mat3 {
    axis_angle(&Vec3::x(), a)
}

/// A 7-dof arm with the Panda's published kinematics (Franka's modified DH
/// table) and plausible random inertias (seeded); frame "ee" at the flange.
/// Stands in for the built-in "panda" where a 7-dof arm is all a test needs.
pub fn arm7(seed: u64) -> Model {
    let mut rng = Rng::new(seed);
    // (a_{i-1}, d_i, alpha_{i-1})
    let dh = [
        (0.0, 0.333, 0.0),
        (0.0, 0.0, -std::f64::consts::FRAC_PI_2),
        (0.0, 0.316, std::f64::consts::FRAC_PI_2),
        (0.0825, 0.0, std::f64::consts::FRAC_PI_2),
        (-0.0825, 0.384, -std::f64::consts::FRAC_PI_2),
        (0.0, 0.0, std::f64::consts::FRAC_PI_2),
        (0.088, 0.0, std::f64::consts::FRAC_PI_2),
    ];
    let lim = [(-2.9, 2.9), (-1.76, 1.76), (-2.9, 2.9), (-3.07, -0.07), (-2.9, 2.9), (-0.02, 3.75), (-2.9, 2.9)];
    let mut b = ModelBuilder::new("arm7");
    b.source = "test: Panda kinematics (modified DH), random inertias".into();
    b.link(LinkSpec::new("base", Inertia::zero()));
    for i in 0..7 {
        let mass = rng.range(0.8, 4.0);
        let com = Vec3::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05), rng.range(-0.08, 0.02));
        b.link(LinkSpec::new(format!("link{}", i + 1), random_inertia_with(&mut rng, mass, com)));
        let (a, d, alpha) = dh[i];
        let r = rot_x(alpha);
        let origin = Transform::new(r, Vec3::new(a, 0.0, 0.0) + r * Vec3::new(0.0, 0.0, d));
        let parent = if i == 0 { "base".to_string() } else { format!("link{i}") };
        b.joint(
            JointSpec::new(format!("joint{}", i + 1), JointKind::Revolute { axis: Vec3::z() }, parent, format!("link{}", i + 1), origin)
                .with_limits(lim[i].0, lim[i].1),
        );
    }
    b.link(LinkSpec::new("ee", Inertia::new(0.5, Vec3::new(0.0, 0.0, 0.03), Mat3::from_diagonal(&Vec3::new(1e-3, 1e-3, 1e-3)))));
    b.joint(JointSpec::new("ee_fixed", JointKind::Fixed, "link7", "ee", Transform::translation(Vec3::new(0.0, 0.0, 0.107))));
    b.build().unwrap()
}

/// A branched tree on a floating base: a trunk with two 3-dof arms (one with
/// a prismatic joint); frames "left" and "right" at the tips.
pub fn floating_tree(seed: u64) -> Model {
    let mut rng = Rng::new(seed);
    let mut b = ModelBuilder::new("floating_tree");
    b.floating_base = true;
    b.link(LinkSpec::new("trunk", random_inertia_with(&mut rng, 5.0, Vec3::new(0.0, 0.0, 0.05))));
    for side in ["left", "right"] {
        let s = if side == "left" { 1.0 } else { -1.0 };
        let mut parent = "trunk".to_string();
        for k in 0..3 {
            let name = format!("{side}{k}");
            let mass = rng.range(0.5, 2.0);
            b.link(LinkSpec::new(name.clone(), random_inertia_with(&mut rng, mass, Vec3::new(0.1, 0.0, 0.0))));
            let kind = match k {
                0 => JointKind::Revolute { axis: Vec3::y() },
                1 => JointKind::Prismatic { axis: Vec3::x() },
                _ => JointKind::Revolute { axis: Vec3::new(1.0, 1.0, 0.0).normalize() },
            };
            let origin = if k == 0 { Transform::translation(Vec3::new(0.0, s * 0.2, 0.1)) } else { Transform::translation(Vec3::new(0.2, 0.0, 0.0)) };
            let lim = if k == 1 { (0.0, 0.3) } else { (-2.0, 2.0) };
            b.joint(JointSpec::new(format!("{name}_joint"), kind, parent.clone(), name.clone(), origin).with_limits(lim.0, lim.1));
            parent = name;
        }
        b.link(LinkSpec::new(side, Inertia::zero()));
        b.joint(JointSpec::new(format!("{side}_tip"), JointKind::Fixed, parent, side, Transform::translation(Vec3::new(0.15, 0.0, 0.0))));
    }
    b.build().unwrap()
}

/// The notes' explicit form A = Σᵢ mᵢ J_vᵢᵀ J_vᵢ + J_ωᵢᵀ ᶜIᵢ J_ωᵢ from the
/// Jacobians of each body's centre of mass (a reference independent of CRBA).
pub fn mass_matrix_explicit(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let mut data = Data::new(model);
    kinematics::forward_kinematics(model, &mut data, q).unwrap();
    let n = model.nv;
    let mut a = DMatrix::zeros(n, n);
    let mut j = DMatrix::zeros(6, n);
    for i in 0..model.nbodies() {
        let inertia = &model.inertias[i];
        let f = model.frame_id(&model.body_names[i]).unwrap();
        let placement = model.frames[f].placement;
        let com_in_frame = placement.inv_act_point(&inertia.com);
        kinematics::frame_jacobian(model, &data, f, &com_in_frame, Expressed::World, &mut j).unwrap();
        let jv = j.rows(0, 3).into_owned();
        let jw = j.rows(3, 3).into_owned();
        let r = data.kinematics.o_m_i[i].rot;
        let ic = r * inertia.inertia_com * r.transpose();
        let ic = DMatrix::from_fn(3, 3, |a, b| ic[(a, b)]);
        a += jv.transpose() * &jv * inertia.mass + jw.transpose() * ic * jw;
    }
    a
}

/// A frame's world Jacobian (6 × nv) at q.
pub fn jacobian(model: &Model, q: &[f64], frame: &str) -> DMatrix<f64> {
    let mut data = Data::new(model);
    kinematics::forward_kinematics(model, &mut data, q).unwrap();
    let mut j = DMatrix::zeros(6, model.nv);
    kinematics::frame_jacobian(model, &data, model.frame_id(frame).unwrap(), &Vec3::zeros(), Expressed::World, &mut j).unwrap();
    j
}

pub fn random_vector(rng: &mut Rng, n: usize) -> DVector<f64> {
    DVector::from_fn(n, |_, _| rng.normal())
}

/// max |a − b| / max(1, max |b|)
pub fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max() / b.abs().max().max(1.0)
}
