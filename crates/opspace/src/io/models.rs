//! Built-in models, each citing the source of its parameters.

use crate::error::{Error, Result};
use crate::model::{JointKind, JointSpec, LinkSpec, Model, ModelBuilder};
use crate::spatial::{Inertia, Mat3, Transform, Vec3};

/// Names of the built-in models.
pub const NAMES: &[&str] = &["planar_2r", "rp_arm"];

/// Loads a built-in model by name.
pub fn load(name: &str) -> Result<Model> {
    match name {
        "planar_2r" => planar_2r(1.0, 1.0, 1.0, 1.0),
        "rp_arm" => rp_arm(),
        _ => Err(Error::UnknownModel { name: name.into(), known: NAMES.iter().map(|s| s.to_string()).collect() }),
    }
}

fn rod(mass: f64, length: f64) -> Inertia {
    // slender rod along x, centre of mass at mid-length
    let i = mass * length * length / 12.0;
    Inertia::new(mass, Vec3::new(length / 2.0, 0.0, 0.0), Mat3::from_diagonal(&Vec3::new(1e-6 * mass, i, i)))
}

/// Planar arm with two revolute joints about z, links of length l1, l2 and
/// masses m1, m2 (uniform rods); the frame "ee" at the tip. Gravity along −y
/// would make it a vertical arm; the default −z keeps it horizontal.
pub fn planar_2r(l1: f64, l2: f64, m1: f64, m2: f64) -> Result<Model> {
    let z = Vec3::z();
    let mut b = ModelBuilder::new("planar_2r");
    b.source = "built-in: planar 2R arm (uniform rods)".into();
    b.link(LinkSpec::new("base", Inertia::zero()))
        .link(LinkSpec::new("link1", rod(m1, l1)))
        .link(LinkSpec::new("link2", rod(m2, l2)))
        .link(LinkSpec::new("ee", Inertia::zero()));
    b.joint(JointSpec::new("joint1", JointKind::Revolute { axis: z }, "base", "link1", Transform::identity()).with_limits(-3.1, 3.1))
        .joint(JointSpec::new("joint2", JointKind::Revolute { axis: z }, "link1", "link2", Transform::translation(Vec3::new(l1, 0.0, 0.0))).with_limits(-3.1, 3.1))
        .joint(JointSpec::new("ee_fixed", JointKind::Fixed, "link2", "ee", Transform::translation(Vec3::new(l2, 0.0, 0.0))));
    b.build()
}

/// The notes' revolute–prismatic arm: q1 a rotation about z, q2 = d2 a
/// translation along the rotated x axis; the frame "ee" at the tip,
/// x = (d2 c1, d2 s1).
///
/// Link 1: mass m1 = 2 kg, centre of mass at l1 = 0.3 m along x1, I1zz = 0.05 kg m².
/// Link 2: mass m2 = 1.5 kg, centre of mass at the tip, I2zz = 0.02 kg m².
/// Then A = diag(I1zz + m1 l1² + I2zz + m2 d2², m2) and
/// ¹Λ = diag(m2, m2 + m2') with m2' = (I1zz + I2zz + m1 l1²)/d2². (The notes
/// write m2' = (I_221 + I_222 + m2 l2'²)/d2²: the subscripts of the mass and
/// length there are a transcription error; the term is that of link 1's centre
/// of mass, which does not move with d2.)
pub fn rp_arm() -> Result<Model> {
    let z = Vec3::z();
    let mut b = ModelBuilder::new("rp_arm");
    b.source = "built-in: the notes' RP arm".into();
    b.link(LinkSpec::new("base", Inertia::zero()))
        .link(LinkSpec::new("link1", Inertia::new(2.0, Vec3::new(0.3, 0.0, 0.0), Mat3::from_diagonal(&Vec3::new(0.01, 0.05, 0.05)))))
        .link(LinkSpec::new("link2", Inertia::new(1.5, Vec3::zeros(), Mat3::from_diagonal(&Vec3::new(0.02, 0.02, 0.02)))))
        .link(LinkSpec::new("ee", Inertia::zero()));
    b.joint(JointSpec::new("q1", JointKind::Revolute { axis: z }, "base", "link1", Transform::identity()).with_limits(-3.1, 3.1))
        .joint(JointSpec::new("d2", JointKind::Prismatic { axis: Vec3::x() }, "link1", "link2", Transform::identity()).with_limits(0.1, 2.0))
        .joint(JointSpec::new("ee_fixed", JointKind::Fixed, "link2", "ee", Transform::identity()));
    b.build()
}
