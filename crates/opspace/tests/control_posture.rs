//! The posture's acceleration q̈₀ = −k_p (q ⊖ q_d) − k_v q̇ against `Model::difference`, on
//! models without quaternions (the entry-by-entry path) and with them (joint by joint); the
//! logged task state of a tick (the frame's position and rotation vector, taken when asked).

mod common;

use common::control::*;
use nalgebra::DVector;
use opspace::control::opspace_controller::PostureWork;
use opspace::control::Posture;
use opspace::rng::Rng;

#[test]
fn the_posture_acceleration_is_minus_kp_difference_minus_kv_v() {
    let mut rng = Rng::new(31);
    let models = [arm7(3), floating_tree(4), opspace::io::models::rp_arm().unwrap()];
    assert!(models[1].nq > models[1].nv && models[2].nq == models[2].nv);
    for model in &models {
        for _ in 0..20 {
            let qd = model.random_configuration_with(&mut rng);
            let q = model.random_configuration_with(&mut rng);
            let v: Vec<f64> = (0..model.nv).map(|_| rng.normal()).collect();
            let (kp, kv) = (7.0, 1.5);
            let p = Posture::new(&qd, kp, kv).unwrap();
            p.check(model).unwrap();
            let mut ws = PostureWork::new(model.nv, model.nq);
            let mut out = DVector::zeros(model.nv);
            p.acceleration(model, 0.0, &q, &v, &mut ws, &mut out).unwrap();
            let mut e = vec![0.0; model.nv];
            model.difference(&qd, &q, &mut e).unwrap();
            for i in 0..model.nv {
                assert_eq!(out[i], -kp * e[i] - kv * v[i], "nq {} nv {}: entry {i}", model.nq, model.nv);
            }
            // a q of the wrong length is an error, not a panic
            assert!(p.acceleration(model, 0.0, &q[1..], &v, &mut ws, &mut out).is_err());
        }
    }
}

#[test]
fn the_logged_task_state_is_the_frame_position_and_rotation_vector() {
    use opspace::control::orientation::OrientationError;
    use opspace::control::{Controller, FrameTask, OpspaceController, TaskPd};
    let model = arm7(5);
    let fid = model.frame_id("ee").unwrap();
    let mut rng = Rng::new(32);
    let goal = [0.4, 0.1, 0.5];
    let task = || FrameTask::pose(&model, "ee", OrientationError::DirectionCosines).unwrap().with_goal(&goal).unwrap();
    let posture = Posture::new(&model.neutral(), 10.0, 2.0).unwrap();
    let mut controllers: Vec<Box<dyn Controller>> = vec![
        Box::new(OpspaceController::new(model.clone()).with_task(task()).unwrap().with_posture(posture).unwrap()),
        Box::new(TaskPd::new(model.clone(), task()).unwrap()),
    ];
    let mut data = opspace::Data::new(&model);
    for c in controllers.iter_mut() {
        assert_eq!(c.task_dim(), 6);
        for _ in 0..10 {
            let q = model.random_configuration_with(&mut rng);
            let v: Vec<f64> = (0..model.nv).map(|_| rng.normal()).collect();
            let mut tau = vec![0.0; model.nv];
            c.torque(0.0, &q, &v, &mut tau).unwrap();
            let (mut x, mut xd) = (vec![0.0; 6], vec![0.0; 6]);
            c.task_state(&mut x, &mut xd);
            opspace::kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
            let pose = opspace::kinematics::frame_pose(&model, &data, fid).unwrap();
            let rv = opspace::spatial::log_so3(&pose.rot);
            for k in 0..3 {
                assert!((x[k] - pose.trans[k]).abs() < 1e-14 && (x[3 + k] - rv[k]).abs() < 1e-14, "{x:?} against {pose:?}");
                assert_eq!((xd[k], xd[3 + k]), (goal[k], 0.0));
            }
        }
    }
}
