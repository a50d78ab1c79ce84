//! The control tick of every controller and the simulator step allocate
//! nothing after set-up (a counting global allocator; its own test binary).

mod common;

use common::control::*;
use opspace::control::orientation::OrientationError;
use opspace::control::trajectory::{ConstantOrientation, Quintic, Sinusoid, Slerp};
use opspace::control::{ComputedTorque, Controller, ForceControl, FrameTask, JointPd, Law, OpspaceController, Posture, TaskPd};
use opspace::task::dynamics::{self as osd, Regularization, TaskDynamics};
use opspace::sim::{Integrator, Plane, SimConfig, Simulator};
use opspace::spatial::{rpy, Vec3};
use opspace::{dynamics, kinematics, Data};
use std::sync::atomic::Ordering;

use common::alloc::ALLOCS;
#[global_allocator]
static A: common::alloc::Counting = common::alloc::Counting;

fn count<F: FnMut()>(mut f: F) -> usize {
    f(); // warm-up (first-use paths)
    let before = ALLOCS.load(Ordering::SeqCst);
    for _ in 0..20 {
        f();
    }
    ALLOCS.load(Ordering::SeqCst) - before
}

fn full_controller(model: &opspace::Model, q0: &[f64]) -> OpspaceController {
    let r0 = rpy(0.1, 0.2, 0.3);
    let pose = FrameTask::pose(model, "ee", OrientationError::Quaternion)
        .unwrap()
        .with_position_target(Box::new(Quintic::min_jerk(&[0.3, 0.1, 0.5], &[0.4, 0.0, 0.4], 0.0, 1.0).unwrap()))
        .unwrap()
        .with_orientation_target(Box::new(Slerp::new(&r0, &rpy(0.3, 0.0, 0.5), 0.0, 1.0).unwrap()))
        .with_law(Law::Tracking)
        .unwrap()
        .with_regularization(Regularization::Damped { threshold: 1e-4, k: 1e-3 })
        .unwrap();
    // (thresholds are ratios to the task's own scale: the elbow height, fixed by the pose task
    // at q0, starts with a ratio of 1e-30 in the pose task's nullspace and is cut until 1e-3)
    let elbow = FrameTask::new(model, "link4", Vec3::zeros(), &[2], None).unwrap().with_goal(&[0.5]).unwrap()
        .with_regularization(Regularization::Truncated { threshold: 1e-3 }).unwrap();
    OpspaceController::new(model.clone())
        .with_task(pose)
        .unwrap()
        .with_task(elbow)
        .unwrap()
        .with_posture(Posture::new(q0, 10.0, 5.0).unwrap())
        .unwrap()
}

fn control_ticks_allocate_nothing() {
    let model = arm7(51);
    let q = model.random_configuration(1);
    let v: Vec<f64> = (0..7).map(|i| 0.1 * i as f64).collect();
    let mut tau = vec![0.0; 7];
    let mut t = 0.0;

    let mut c = full_controller(&model, &q);
    assert_eq!(count(|| { t += 1e-3; c.torque(t, &q, &v, &mut tau).unwrap() }), 0, "operational-space controller");

    let vsat = FrameTask::new(&model, "ee", Vec3::zeros(), &[0, 1, 2], Some(OrientationError::DirectionCosines)).unwrap()
        .with_orientation_target(Box::new(ConstantOrientation(rpy(0.0, 0.0, 1.0))))
        .with_law(Law::VelocitySaturation { v_max: 0.2, w_max: 0.5 }).unwrap();
    let mut c = OpspaceController::new(model.clone()).with_task(vsat).unwrap();
    assert_eq!(count(|| c.torque(0.1, &q, &v, &mut tau).unwrap()), 0, "velocity saturation");

    let fc = ForceControl::new(3, &[vec![0.0, 0.0, 1.0]], &[0.0, 0.0, -5.0], 1.0, 1.0, 10.0, 0).unwrap();
    let mut c = OpspaceController::new(model.clone()).with_task(FrameTask::position(&model, "ee", Vec3::zeros()).unwrap()).unwrap()
        .with_force_control(fc).unwrap();
    let f = [Vec3::new(0.0, 0.0, 3.0)];
    assert_eq!(count(|| { t += 1e-3; c.sense_contacts(&f); c.torque(t, &q, &v, &mut tau).unwrap() }), 0, "motion/force");

    let mut c = TaskPd::new(model.clone(), FrameTask::position(&model, "ee", Vec3::zeros()).unwrap()).unwrap();
    assert_eq!(count(|| c.torque(0.0, &q, &v, &mut tau).unwrap()), 0, "JᵀF PD");
    let mut c = JointPd::new(model.clone(), &model.neutral(), 10.0, 1.0).unwrap();
    assert_eq!(count(|| c.torque(0.0, &q, &v, &mut tau).unwrap()), 0, "joint PD");
    let traj = Sinusoid { center: q.clone(), amplitude: vec![0.1; 7], omega: 1.0, phase: 0.0, phases: vec![] };
    let mut c = ComputedTorque::new(model.clone(), Box::new(traj), 10.0, 1.0).unwrap();
    assert_eq!(count(|| c.torque(0.3, &q, &v, &mut tau).unwrap()), 0, "computed torque");
}

fn operational_space_dynamics_allocates_nothing() {
    let model = arm7(52);
    let mut d = Data::new(&model);
    let q = model.random_configuration(2);
    let mut j = nalgebra::DMatrix::zeros(6, 7);
    let mut out = TaskDynamics::new(6, 7);
    let z6 = [0.1; 6];
    let z7 = [0.2; 7];
    let ee = model.frame_id("ee").unwrap();
    let n = count(|| {
        dynamics::crba(&model, &mut d, &q).unwrap();
        dynamics::factor_mass_matrix(&model, &mut d).unwrap();
        kinematics::frame_jacobian(&model, &d, ee, &Vec3::zeros(), kinematics::Expressed::World, &mut j).unwrap();
        let f = dynamics::mass_matrix_factor(&model, &d).unwrap();
        for reg in [Regularization::None, Regularization::Damped { threshold: 1.0, k: 0.1 }, Regularization::Truncated { threshold: 1e-3 }] {
            osd::task_dynamics(&f, &j, &z6, &z7, &z7, reg, &mut out).unwrap();
        }
    });
    assert_eq!(n, 0);
}

fn simulator_steps_allocate_nothing() {
    for integrator in [Integrator::Rk4, Integrator::SemiImplicitEuler] {
        let model = arm7(53);
        let q0 = [0.0, 0.3, 0.0, -2.0, 0.0, 2.3, 0.8];
        let mut c = full_controller(&model, &q0);
        let mut sim = Simulator::new(model.clone(), SimConfig { integrator, joint_limits: true, torque_limits: true, ..Default::default() }).unwrap();
        sim.set_plane(Plane::new(Vec3::new(0.0, 0.0, 0.3), Vec3::z(), 1e4, 10.0, 5.0).unwrap());
        sim.add_contact("ee", Vec3::zeros()).unwrap();
        sim.set_state(&q0, &[0.0; 7], 0.0).unwrap();
        sim.step(&mut c).unwrap(); // sets the log up for this controller
        sim.log.reserve(100);
        assert_eq!(count(|| sim.step(&mut c).unwrap()), 0, "{integrator:?}");
        // the floating-base RK4 path too
        let tree = floating_tree(54);
        let mut sim = Simulator::new(tree.clone(), SimConfig { integrator, ..Default::default() }).unwrap();
        let mut pd = JointPd::new(tree.clone(), &tree.neutral(), 1.0, 1.0).unwrap();
        sim.step(&mut pd).unwrap();
        sim.log.reserve(100);
        assert_eq!(count(|| sim.step(&mut pd).unwrap()), 0, "floating {integrator:?}");
    }
}

/// One test function: the counter is global, and the test harness runs tests on parallel threads.
#[test]
fn control_opspace_and_sim_allocate_nothing_after_setup() {
    common::alloc::track_this_thread();
    operational_space_dynamics_allocates_nothing();
    control_ticks_allocate_nothing();
    simulator_steps_allocate_nothing();
}
