//! `Simulator::reset` makes a used simulator what `Simulator::new` makes: runs of a reset
//! simulator (after runs with other settings, contacts, a plane, another task dimension and
//! a divergence) give logs bit-identical to a fresh simulator's, for both integrators and
//! with a floating base; and `run_polled` stops where its poll says.

mod common;

use common::control::*;
use opspace::control::orientation::OrientationError;
use opspace::control::{FrameTask, JointPd, OpspaceController, Posture};
use opspace::io::models;
use opspace::sim::{Integrator, Log, Plane, SimConfig, Simulator};
use opspace::spatial::Vec3;
use opspace::Model;

fn same_log(a: &Log, b: &Log) {
    assert_eq!((a.nq, a.nv, a.ntask, a.ncontact, a.len()), (b.nq, b.nv, b.ntask, b.ncontact, b.len()));
    for (x, y) in [(&a.t, &b.t), (&a.q, &b.q), (&a.v, &b.v), (&a.tau, &b.tau), (&a.x, &b.x), (&a.x_d, &b.x_d), (&a.contact_force, &b.contact_force)] {
        // bit-identical (to_bits: NaN-safe, and -0.0 != 0.0)
        assert!(x.iter().map(|v| v.to_bits()).eq(y.iter().map(|v| v.to_bits())));
    }
}

/// A contact run (control_force.rs's set-up: the flange 2 mm under a compliant floor) with
/// the OSC controller (6-D pose task + posture), from small velocities, t0 = 0.25, on `sim`.
fn contact_run(model: &Model, sim: &mut Simulator) {
    let q0 = [0.0, 0.3, 0.0, -2.0, 0.0, 2.3, 0.8];
    let v0: Vec<f64> = (0..model.nv).map(|i| 0.05 * (i as f64).cos()).collect();
    let mut d = opspace::Data::new(model);
    opspace::kinematics::forward_kinematics(model, &mut d, &q0).unwrap();
    let p0 = opspace::kinematics::frame_pose(model, &d, model.frame_id("ee").unwrap()).unwrap().trans;
    let task = FrameTask::pose(model, "ee", OrientationError::DirectionCosines).unwrap().with_goal(&[p0.x, p0.y, p0.z]).unwrap().with_gains(100.0, 20.0).unwrap();
    let mut c = OpspaceController::new(model.clone()).with_task(task).unwrap().with_posture(Posture::new(&q0, 10.0, 2.0).unwrap()).unwrap();
    sim.set_plane(Plane::new(Vec3::new(0.0, 0.0, p0.z + 0.002), Vec3::z(), 2e4, 200.0, 5.0).unwrap());
    sim.add_contact("ee", Vec3::zeros()).unwrap();
    sim.set_state(&q0, &v0, 0.25).unwrap();
    sim.run(&mut c, 0.3).unwrap();
}

/// A position-task run (3-D, no contacts) from q0 at rest, on `sim`.
fn position_run(model: &Model, sim: &mut Simulator, q0: &[f64]) -> Log {
    let mut d = opspace::Data::new(model);
    opspace::kinematics::forward_kinematics(model, &mut d, q0).unwrap();
    let x0 = opspace::kinematics::frame_pose(model, &d, model.frame_id("ee").unwrap()).unwrap().trans;
    let goal = [x0.x + 0.05, x0.y - 0.04, x0.z + 0.03];
    let p = FrameTask::position(model, "ee", Vec3::zeros()).unwrap().with_goal(&goal).unwrap().with_gains(200.0, 30.0).unwrap();
    let mut c = OpspaceController::new(model.clone()).with_task(p).unwrap().with_posture(Posture::new(q0, 10.0, 2.0).unwrap()).unwrap();
    sim.set_state(q0, &vec![0.0; model.nv], 0.0).unwrap();
    sim.run(&mut c, 0.2).unwrap();
    std::mem::take(&mut sim.log)
}

#[test]
fn a_reset_simulator_runs_bit_identically_to_a_new_one() {
    let model = models::load("panda").unwrap();
    let q1 = model.random_configuration(4);
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        let used_cfg = SimConfig { dt: 5e-4, integrator, joint_limits: true, torque_limits: true, ..Default::default() };
        let cfg = SimConfig { dt: 1e-3, integrator, ..Default::default() };
        let mut used = Simulator::new(model.clone(), used_cfg).unwrap();
        contact_run(&model, &mut used);
        assert!(used.log.contact_force.iter().any(|f| *f != 0.0), "the contact run touches the plane");
        // a divergence (a runaway bound it cannot keep) leaves its state behind too
        used.config.max_speed = 1e-3;
        assert!(used.run(&mut JointPd::new(model.clone(), &q1, 50.0, 5.0).unwrap(), 0.1).is_err());
        used.reset(cfg).unwrap();
        let fresh = Simulator::new(model.clone(), cfg).unwrap();
        assert_eq!((&used.q, &used.v, used.t, used.steps), (&fresh.q, &fresh.v, fresh.t, fresh.steps));
        assert!(used.plane.is_none() && used.contacts.is_empty() && used.log.is_empty());
        let mut fresh = fresh;
        same_log(&position_run(&model, &mut used, &q1), &position_run(&model, &mut fresh, &q1));
        // and again with contacts after the reset: the same as a new simulator's contact run
        used.reset(cfg).unwrap();
        let mut fresh = Simulator::new(model.clone(), cfg).unwrap();
        contact_run(&model, &mut used);
        contact_run(&model, &mut fresh);
        same_log(&used.log, &fresh.log);
    }
}

#[test]
fn a_reset_floating_base_simulator_runs_bit_identically_to_a_new_one() {
    let model = floating_tree(7);
    let q0 = model.random_configuration(2);
    let v0: Vec<f64> = (0..model.nv).map(|i| 0.2 * (i as f64 + 1.0).sin()).collect();
    let cfg = SimConfig { dt: 1e-3, integrator: Integrator::Rk4, ..Default::default() };
    let run = |sim: &mut Simulator| {
        let mut c = JointPd::new(model.clone(), &model.neutral(), 20.0, 3.0).unwrap();
        sim.set_state(&q0, &v0, 0.0).unwrap();
        sim.run(&mut c, 0.1).unwrap();
        std::mem::take(&mut sim.log)
    };
    let mut used = Simulator::new(model.clone(), SimConfig { integrator: Integrator::SemiImplicitEuler, ..cfg }).unwrap();
    let _ = run(&mut used);
    used.reset(cfg).unwrap();
    let mut fresh = Simulator::new(model.clone(), cfg).unwrap();
    same_log(&run(&mut used), &run(&mut fresh));
}

#[test]
fn run_polled_stops_where_the_poll_says_and_continues_like_one_run() {
    let model = models::load("panda").unwrap();
    let q0 = model.random_configuration(5);
    let cfg = SimConfig { dt: 1e-3, integrator: Integrator::Rk4, ..Default::default() };
    let mut c = JointPd::new(model.clone(), &model.neutral(), 20.0, 3.0).unwrap();
    let mut sim = Simulator::new(model.clone(), cfg).unwrap();
    sim.set_state(&q0, &vec![0.0; model.nv], 0.0).unwrap();
    let mut polls = 0;
    sim.run_polled(&mut c, 0.05, || {
        polls += 1;
        polls <= 20
    })
    .unwrap();
    // polled before each step: 20 steps made, the 21st poll stopped the run
    assert_eq!((sim.log.len(), polls, sim.steps), (20, 21, 20));
    let mut whole = Simulator::new(model.clone(), cfg).unwrap();
    whole.set_state(&q0, &vec![0.0; model.nv], 0.0).unwrap();
    whole.run(&mut JointPd::new(model.clone(), &model.neutral(), 20.0, 3.0).unwrap(), 0.02).unwrap();
    same_log(&sim.log, &whole.log);
    // an invalid duration is refused before any poll
    let mut called = false;
    assert!(sim.run_polled(&mut c, -1.0, || { called = true; true }).is_err());
    assert!(!called);
}
