//! Built-in models, each citing the source of its parameters.

use super::dh::{dh_builder, DhConvention, DhOptions, DhRow};
use crate::error::{Error, Result};
use crate::model::{FrameSpec, JointKind, JointSpec, LinkSpec, Model, ModelBuilder};
use crate::spatial::{Inertia, Mat3, Transform, Vec3};
use std::f64::consts::FRAC_PI_2;

/// Names of the built-in models.
pub const NAMES: &[&str] = &["planar_2r", "rp_arm", "puma560", "stanford_arm", "panda"];

/// Loads a built-in model by name.
pub fn load(name: &str) -> Result<Model> {
    match name {
        "planar_2r" => planar_2r(1.0, 1.0, 1.0, 1.0),
        "rp_arm" => rp_arm(),
        "puma560" => puma560(),
        "stanford_arm" => stanford_arm(),
        "panda" => panda(),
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

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The Unimation PUMA 560, standard DH, fixed base; links "base", "link1" ..
/// "link6" (DH frames), the tool frame "ee" = DH frame 6.
///
/// Source: Corke's Robotics Toolbox for MATLAB, `models/mdl_puma560.m` (RTB 10):
/// kinematics and inertial parameters from P. Corke and B. Armstrong-Hélouvry,
/// "A search for consensus among model parameters reported for the PUMA 560
/// robot", ICRA 1994, which builds on B. Armstrong, O. Khatib and J. Burdick,
/// "The explicit dynamic model and inertial parameters of the PUMA 560 arm",
/// ICRA 1986; joint limits from Wang & Chen, IEEE T-RA 7(4), 1991. Masses,
/// centres of mass and inertias about the centre of mass are in the DH link
/// frames, as in the toolbox. Motor inertias, gear ratios and friction are not
/// modelled.
///
/// Two entries of the toolbox table are not a physical rigid body, which our
/// builder refuses, and are changed:
/// - link 1: the toolbox gives I = diag(0, 0.35, 0) (and m = 0): only I_yy, the
///   moment about the joint-1 axis (y1 = z0), is known and enters the dynamics.
///   We take I_xx = I_zz = 0.175 kg m², the smallest values for which the
///   principal moments obey the triangle inequality; as link 1 only turns about
///   y1, this changes neither A(q), b nor g.
/// - link 3: the toolbox's diag(0.066, 0.086, 0.0125) violates the triangle
///   inequality (0.066 + 0.0125 < 0.086). We use I_yy = 0.066, Armstrong, Khatib
///   and Burdick's own value (their I_zz of link 3, axes y and z swapped between
///   their modified-DH frame and this standard-DH frame), with which
///   diag(0.066, 0.066, 0.0125) is physical.
pub fn puma560() -> Result<Model> {
    let rows = [
        DhRow::revolute(0.0, FRAC_PI_2, 0.0, 0.0)
            .with_limits(-160.0 * DEG, 160.0 * DEG)
            .with_rtb_inertia(0.0, [0.0, 0.0, 0.0], [0.175, 0.35, 0.175, 0.0, 0.0, 0.0]),
        DhRow::revolute(0.4318, 0.0, 0.0, 0.0)
            .with_limits(-45.0 * DEG, 225.0 * DEG)
            .with_rtb_inertia(17.4, [-0.3638, 0.006, 0.2275], [0.13, 0.524, 0.539, 0.0, 0.0, 0.0]),
        DhRow::revolute(0.0203, -FRAC_PI_2, 0.15005, 0.0)
            .with_limits(-225.0 * DEG, 45.0 * DEG)
            .with_rtb_inertia(4.8, [-0.0203, -0.0141, 0.070], [0.066, 0.066, 0.0125, 0.0, 0.0, 0.0]),
        DhRow::revolute(0.0, FRAC_PI_2, 0.4318, 0.0)
            .with_limits(-110.0 * DEG, 170.0 * DEG)
            .with_rtb_inertia(0.82, [0.0, 0.019, 0.0], [1.8e-3, 1.3e-3, 1.8e-3, 0.0, 0.0, 0.0]),
        DhRow::revolute(0.0, -FRAC_PI_2, 0.0, 0.0)
            .with_limits(-100.0 * DEG, 100.0 * DEG)
            .with_rtb_inertia(0.34, [0.0, 0.0, 0.0], [0.3e-3, 0.4e-3, 0.3e-3, 0.0, 0.0, 0.0]),
        DhRow::revolute(0.0, 0.0, 0.0, 0.0)
            .with_limits(-266.0 * DEG, 266.0 * DEG)
            .with_rtb_inertia(0.09, [0.0, 0.0, 0.032], [0.15e-3, 0.15e-3, 0.04e-3, 0.0, 0.0, 0.0]),
    ];
    let mut b = dh_builder("puma560", &rows, DhConvention::Standard, &DhOptions::default())?;
    b.source = "built-in: PUMA 560, standard DH (Corke's RTB mdl_puma560; Corke & Armstrong-Helouvry 1994; Armstrong, Khatib & Burdick 1986)".into();
    b.build()
}

/// The Stanford (Scheinman) arm, standard DH, joint 3 prismatic, fixed base;
/// links "base", "link1" .. "link6", tool frame "ee" = DH frame 6.
///
/// Source: Corke's Robotics Toolbox for MATLAB, `models/mdl_stanford.m`:
/// kinematics from Stanford AIM-177 (fig. 2.3), d6 = 0.263 m; dynamic data from
/// R. P. Paul, *Robot Manipulators: Mathematics, Programming and Control*, MIT
/// Press 1981, tables 6.5 and 6.6; limits from Dobrotin & Scheinman, IJCAI 1973
/// (rack stroke 12 to 50 in). Inertial parameters in the DH link frames.
///
/// Link 5: the current toolbox gives I = diag(0.003, 0.0004, 0), which violates
/// the triangle inequality; we use the entry of the toolbox's earlier
/// `stanford.m` (RTB 1990–2002, same sources): r = (0, 0, 0.566), I =
/// diag(0.003, 0.003, 0.0004). Note that several centres of mass of this table
/// (e.g. −6.447 m for link 3) look like unit slips of the original (cm); they are
/// kept as published so that results compare with the toolbox.
pub fn stanford_arm() -> Result<Model> {
    let inch = 0.0254;
    let lim = 170.0 * DEG;
    let rows = [
        DhRow::revolute(0.0, -FRAC_PI_2, 0.412, 0.0)
            .with_limits(-lim, lim)
            .with_rtb_inertia(9.29, [0.0, 0.0175, -0.1105], [0.276, 0.255, 0.071, 0.0, 0.0, 0.0]),
        DhRow::revolute(0.0, FRAC_PI_2, 0.154, 0.0)
            .with_limits(-lim, lim)
            .with_rtb_inertia(5.01, [0.0, -1.054, 0.0], [0.108, 0.018, 0.100, 0.0, 0.0, 0.0]),
        DhRow::prismatic(0.0, 0.0, 0.0, -FRAC_PI_2)
            .with_limits(12.0 * inch, (12.0 + 38.0) * inch)
            .with_rtb_inertia(4.25, [0.0, 0.0, -6.447], [2.51, 2.51, 0.006, 0.0, 0.0, 0.0]),
        DhRow::revolute(0.0, -FRAC_PI_2, 0.0, 0.0)
            .with_limits(-lim, lim)
            .with_rtb_inertia(1.08, [0.0, 0.092, -0.054], [0.002, 0.001, 0.001, 0.0, 0.0, 0.0]),
        DhRow::revolute(0.0, FRAC_PI_2, 0.0, 0.0)
            .with_limits(-90.0 * DEG, 90.0 * DEG)
            .with_rtb_inertia(0.630, [0.0, 0.0, 0.566], [0.003, 0.003, 0.0004, 0.0, 0.0, 0.0]),
        DhRow::revolute(0.0, 0.0, 0.263, 0.0)
            .with_limits(-lim, lim)
            .with_rtb_inertia(0.51, [0.0, 0.0, 1.554], [0.013, 0.013, 0.0003, 0.0, 0.0, 0.0]),
    ];
    let mut b = dh_builder("stanford_arm", &rows, DhConvention::Standard, &DhOptions::default())?;
    b.source = "built-in: Stanford arm, standard DH (Corke's RTB mdl_stanford; Paul 1981 tables 6.5, 6.6)".into();
    b.build()
}

/// The Franka Emika Panda arm (7 joints, no hand), modified DH, fixed base.
/// Links and joints carry the names of Franka's URDF: "panda_link0" (base) ..
/// "panda_link7", joints "panda_joint1" .. "panda_joint7", the flange
/// "panda_link8" (fixed joint "panda_joint8", d = 0.107 m along z7) and the
/// frame "ee" at the flange. The link frames coincide with those of the URDF.
///
/// Kinematics, joint position, velocity and torque limits: Franka's published
/// parameters (<https://frankaemika.github.io/docs/control_parameters.html>).
/// Inertial parameters: C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano and
/// A. De Luca, "Dynamic identification of the Franka Emika Panda robot with
/// retrieval of feasible parameters using penalty-based optimization", IEEE
/// RA-L 4(4):4147–4154, 2019, supplementary tables VIII–IX, as transcribed by the
/// authors in `matlab/ConvertDynPars2VREP/DynPars2VREP.m` of
/// github.com/marcocognetti/FrankaEmikaPandaDynModel (centre of mass and inertia
/// about it, in link-frame axes). The z coordinate of link 1's centre of mass,
/// which no joint torque depends on (link 1 only turns about its z axis), is 0
/// there and here. Friction is not modelled.
pub fn panda() -> Result<Model> {
    let lower = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973];
    let upper = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973];
    let velocity = [2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100];
    let effort = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0];
    // (a_{i-1}, alpha_{i-1}, d_i)
    let dh = [
        (0.0, 0.0, 0.333),
        (0.0, -FRAC_PI_2, 0.0),
        (0.0, FRAC_PI_2, 0.316),
        (0.0825, FRAC_PI_2, 0.0),
        (-0.0825, -FRAC_PI_2, 0.384),
        (0.0, FRAC_PI_2, 0.0),
        (0.088, FRAC_PI_2, 0.0),
    ];
    let mass = [4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 7.35522e-01];
    let com = [
        [3.875e-03, 2.081e-03, 0.0],
        [-3.141e-03, -2.872e-02, 3.495e-03],
        [2.7518e-02, 3.9252e-02, -6.6502e-02],
        [-5.317e-02, 1.04419e-01, 2.7454e-02],
        [-1.1953e-02, 4.1065e-02, -3.8437e-02],
        [6.0149e-02, -1.4117e-02, -1.0517e-02],
        [1.0517e-02, -4.252e-03, 6.1597e-02],
    ];
    // [Ixx, Ixy, Ixz, Iyy, Iyz, Izz] about the centre of mass
    let inertia = [
        [7.0337e-01, -1.3900e-04, 6.7720e-03, 7.0661e-01, 1.9169e-02, 9.1170e-03],
        [7.9620e-03, -3.9250e-03, 1.0254e-02, 2.8110e-02, 7.0400e-04, 2.5995e-02],
        [3.7242e-02, -4.7610e-03, -1.1396e-02, 3.6155e-02, -1.2805e-02, 1.0830e-02],
        [2.5853e-02, 7.7960e-03, -1.3320e-03, 1.9552e-02, 8.6410e-03, 2.8323e-02],
        [3.5549e-02, -2.1170e-03, -4.0370e-03, 2.9474e-02, 2.2900e-04, 8.6270e-03],
        [1.9640e-03, 1.0900e-04, -1.1580e-03, 4.3540e-03, 3.4100e-04, 5.4330e-03],
        [1.2516e-02, -4.2800e-04, -1.1960e-03, 1.0027e-02, -7.4100e-04, 4.8150e-03],
    ];
    let rows: Vec<DhRow> = (0..7)
        .map(|i| {
            let (a, alpha, d) = dh[i];
            let [xx, xy, xz, yy, yz, zz] = inertia[i];
            DhRow::revolute(a, alpha, d, 0.0)
                .with_limits(lower[i], upper[i])
                .with_velocity_effort(velocity[i], effort[i])
                .with_inertia(Inertia::new(mass[i], Vec3::from(com[i]), Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)))
        })
        .collect();
    let opts = DhOptions {
        base_name: "panda_link0".into(),
        link_prefix: "panda_link".into(),
        joint_prefix: "panda_joint".into(),
        tool_name: "panda_link8".into(),
        tool_joint_name: "panda_joint8".into(),
        tool: Transform::translation(Vec3::new(0.0, 0.0, 0.107)),
        ..DhOptions::default()
    };
    let mut b = dh_builder("panda", &rows, DhConvention::Modified, &opts)?;
    b.frames.push(FrameSpec { name: "ee".into(), parent_frame: "panda_link8".into(), placement: Transform::identity() });
    b.source = "built-in: Franka Emika Panda, modified DH (Franka's published kinematics and limits; inertials of Gaz et al., RA-L 2019)".into();
    b.build()
}
