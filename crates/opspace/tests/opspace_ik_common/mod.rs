//! Fixtures shared by the opspace_ik_* tests: random matrices of a given rank, and
//! kinematic chains. The Panda and PUMA 560 here are built from their published DH
//! tables (kinematics only; unit point masses) until the `io` built-ins are on main.
#![allow(dead_code)]

use nalgebra::DMatrix;
use opspace::model::{JointKind, JointSpec, LinkSpec};
use opspace::rng::Rng;
use opspace::spatial::{axis_angle, Inertia, Mat3, Transform, Vec3};
use opspace::{Model, ModelBuilder};

pub fn gaussian(rng: &mut Rng, m: usize, n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(m, n, |_, _| rng.normal())
}

/// A random m×n matrix of rank r (a product of Gaussian m×r and r×n factors).
pub fn random_rank(rng: &mut Rng, m: usize, n: usize, r: usize) -> DMatrix<f64> {
    if r == 0 {
        return DMatrix::zeros(m, n);
    }
    gaussian(rng, m, r) * gaussian(rng, r, n)
}

/// A random symmetric positive definite s×s matrix.
pub fn random_spd(rng: &mut Rng, s: usize) -> DMatrix<f64> {
    let l = gaussian(rng, s, s);
    &l * l.transpose() + DMatrix::identity(s, s) * 0.5
}

pub fn random_unit(rng: &mut Rng) -> Vec3 {
    Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize()
}

pub fn random_rotation(rng: &mut Rng) -> Mat3 {
    let axis = random_unit(rng);
    axis_angle(&axis, rng.range(-3.1, 3.1))
}

fn rx(a: f64) -> Transform {
    Transform::rotation(axis_angle(&Vec3::x(), a))
}
fn rz(a: f64) -> Transform {
    Transform::rotation(axis_angle(&Vec3::z(), a))
}
fn tx(a: f64) -> Transform {
    Transform::translation(Vec3::new(a, 0.0, 0.0))
}
fn tz(d: f64) -> Transform {
    Transform::translation(Vec3::new(0.0, 0.0, d))
}

fn point_mass() -> Inertia {
    Inertia::new(1.0, Vec3::zeros(), Mat3::identity() * 1e-3)
}

/// A chain of revolute joints about z whose i-th joint frame sits at `origins[i]`
/// in the previous link; the frame "ee" at `flange` in the last link.
fn chain(name: &str, origins: &[Transform], limits: &[(f64, f64)], flange: Transform) -> Model {
    let mut b = ModelBuilder::new(name);
    b.source = format!("test fixture: {name}");
    b.link(LinkSpec::new("base", Inertia::zero()));
    for i in 0..origins.len() {
        b.link(LinkSpec::new(format!("link{}", i + 1), point_mass()));
    }
    b.link(LinkSpec::new("ee", Inertia::zero()));
    for (i, o) in origins.iter().enumerate() {
        let parent = if i == 0 { "base".to_string() } else { format!("link{i}") };
        b.joint(
            JointSpec::new(format!("joint{}", i + 1), JointKind::Revolute { axis: Vec3::z() }, parent, format!("link{}", i + 1), *o)
                .with_limits(limits[i].0, limits[i].1),
        );
    }
    b.joint(JointSpec::new("ee_fixed", JointKind::Fixed, format!("link{}", origins.len()), "ee", flange));
    b.build().expect("fixture builds")
}

/// Franka Emika Panda, Franka's published modified DH (Craig) parameters; "ee" at the flange.
pub fn panda() -> Model {
    use std::f64::consts::FRAC_PI_2 as H;
    // (a_{i-1}, d_i, alpha_{i-1})
    let rows = [(0.0, 0.333, 0.0), (0.0, 0.0, -H), (0.0, 0.316, H), (0.0825, 0.0, H), (-0.0825, 0.384, -H), (0.0, 0.0, H), (0.088, 0.0, H)];
    let origins: Vec<Transform> = rows.iter().map(|&(a, d, al)| rx(al).compose(&tx(a)).compose(&tz(d))).collect();
    let limits = [(-2.8973, 2.8973), (-1.7628, 1.7628), (-2.8973, 2.8973), (-3.0718, -0.0698), (-2.8973, 2.8973), (-0.0175, 3.7525), (-2.8973, 2.8973)];
    chain("panda", &origins, &limits, tz(0.107))
}

/// PUMA 560, standard DH parameters and joint limits of Corke's `mdl_puma560`;
/// "ee" at DH frame 6, which is the wrist centre (d6 = 0).
pub fn puma560() -> Model {
    use std::f64::consts::FRAC_PI_2 as H;
    // (a_i, alpha_i, d_i)
    let rows = [(0.0, H, 0.0), (0.4318, 0.0, 0.0), (0.0203, -H, 0.15005), (0.0, H, 0.4318), (0.0, -H, 0.0), (0.0, 0.0, 0.0)];
    let fixed: Vec<Transform> = rows.iter().map(|&(a, al, d)| tz(d).compose(&tx(a)).compose(&rx(al))).collect();
    let mut origins = vec![Transform::identity()];
    origins.extend(fixed[..5].iter().copied());
    let deg = std::f64::consts::PI / 180.0;
    let limits = [(-160.0, 160.0), (-45.0, 225.0), (-225.0, 45.0), (-110.0, 170.0), (-100.0, 100.0), (-266.0, 266.0)].map(|(a, b)| (a * deg, b * deg));
    chain("puma560", &origins, &limits, fixed[5])
}

/// A random 7-dof chain of revolute joints (seeded): random joint placements
/// (rotation, offsets up to 0.3 m), limits ±π.
pub fn random_chain(seed: u64, n: usize) -> Model {
    let mut rng = Rng::new(seed);
    let mut origins = Vec::new();
    for i in 0..n {
        let r = random_rotation(&mut rng);
        let t = if i == 0 { Vec3::zeros() } else { Vec3::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), rng.range(0.05, 0.3)) };
        origins.push(Transform::new(r, t));
    }
    let limits = vec![(-std::f64::consts::PI, std::f64::consts::PI); n];
    chain(&format!("random{n}"), &origins, &limits, Transform::translation(Vec3::new(0.0, 0.0, 0.1)))
}

/// World pose of frame `name` at q.
pub fn pose(model: &Model, q: &[f64], name: &str) -> Transform {
    let mut data = opspace::Data::new(model);
    opspace::kinematics::forward_kinematics(model, &mut data, q).unwrap();
    opspace::kinematics::frame_pose(model, &data, model.frame_id(name).unwrap()).unwrap()
}

/// The basic Jacobian (world) of the origin of frame `name` (or of `point` in it) at q.
pub fn jacobian_at(model: &Model, q: &[f64], name: &str, point: &Vec3) -> DMatrix<f64> {
    let mut data = opspace::Data::new(model);
    opspace::kinematics::forward_kinematics(model, &mut data, q).unwrap();
    let mut j = DMatrix::zeros(6, model.nv);
    opspace::kinematics::frame_jacobian(model, &data, model.frame_id(name).unwrap(), point, opspace::kinematics::Expressed::World, &mut j).unwrap();
    j
}

pub fn median(v: &mut [usize]) -> usize {
    v.sort_unstable();
    if v.is_empty() {
        0
    } else {
        v[v.len() / 2]
    }
}
