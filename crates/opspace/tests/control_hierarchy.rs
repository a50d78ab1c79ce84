//! Redundancy: a posture in the nullspace leaves the primary task's
//! acceleration unchanged to round-off, for one task and for a stack; every
//! task of a strict hierarchy gets ẍ_k = F*_k, unaffected by those below it.
//! (Accelerations from the forward dynamics, ABA, of the same model.)

mod common;

use common::control::*;
use nalgebra::DVector;
use opspace::control::orientation::OrientationError;
use opspace::control::trajectory::ConstantOrientation;
use opspace::control::{Controller, FrameTask, OpspaceController, Posture};
use opspace::spatial::{rpy, Vec3};
use opspace::{dynamics, kinematics, Data, Model};
use opspace::task::dynamics::Regularization;

/// q̈ of the model under Γ, then ẍ = J q̈ + J̇q̇ of each task of `ctl`.
fn task_accelerations(model: &Model, ctl: &OpspaceController, q: &[f64], v: &[f64], tau: &[f64]) -> Vec<DVector<f64>> {
    let mut d = Data::new(model);
    dynamics::aba(model, &mut d, q, v, tau, None).unwrap();
    let qdd = d.dynamics.ddq.clone();
    ctl.tasks.iter().map(|t| &t.j * &qdd + &t.jdot_v).collect()
}

/// A pose task with the exact Λ (`Regularization::None`): the identities of the textbook
/// (dynamic consistency, strict priorities) hold for it at every non-singular state; the
/// default blend trades them for bounded torques near singularities (tested below).
fn pose_task(model: &Model, goal: Vec3) -> FrameTask {
    FrameTask::pose(model, "ee", OrientationError::DirectionCosines)
        .unwrap()
        .with_goal(goal.as_slice())
        .unwrap()
        .with_orientation_target(Box::new(ConstantOrientation(rpy(0.1, 0.2, 0.3))))
        .with_regularization(Regularization::None)
        .unwrap()
}

/// SAI's hand-off under the default blend: at states where the pose task is treated, the
/// posture changes the task's acceleration only along the treated directions — in the
/// equilibrated coordinates S ẍ, the component along a direction w_i changes by (1 − α_i)
/// times the posture's push, so along every direction kept whole (α = 1) not at all — and it
/// does act along the removed ones.
#[test]
fn the_blend_hands_only_the_treated_directions_to_the_posture() {
    let model = arm7(21);
    let mut rng = opspace::rng::Rng::new(3);
    let mut treated = 0;
    for s in 0..400 {
        let q = model.random_configuration(s);
        let v: Vec<f64> = (0..7).map(|_| rng.normal()).collect();
        let task = || pose_task(&model, Vec3::new(0.3, 0.1, 0.5)).with_regularization(Regularization::default()).unwrap();
        let mut with = OpspaceController::new(model.clone()).with_task(task()).unwrap()
            .with_posture(Posture::new(&model.random_configuration(100 + s), 50.0, 5.0).unwrap()).unwrap();
        let mut without = OpspaceController::new(model.clone()).with_task(task()).unwrap();
        let (mut t1, mut t2) = (vec![0.0; 7], vec![0.0; 7]);
        with.torque(0.0, &q, &v, &mut t1).unwrap();
        without.torque(0.0, &q, &v, &mut t2).unwrap();
        let rep = with.singularity().remove(0);
        if !rep.status.applied {
            continue;
        }
        treated += 1;
        let (a1, a2) = (task_accelerations(&model, &with, &q, &v, &t1), task_accelerations(&model, &without, &q, &v, &t2));
        let w = &with.tasks[0].treatment();
        // S Δẍ in the equilibrated coordinates, and each direction w_i ∝ S⁻¹ u_i
        let d = DVector::from_iterator(6, (0..6).map(|r| w.scale[r] * (a1[0][r] - a2[0][r])));
        let scale = d.norm().max(1e-12);
        let mut pushed = 0.0f64;
        for i in 0..6 {
            let wi = DVector::from_iterator(6, (0..6).map(|r| w.directions[(r, i)] / w.scale[r])).normalize();
            let along = wi.dot(&d);
            if w.weights[i] == 1.0 {
                assert!(along.abs() < 1e-7 * scale, "state {s}: a direction kept whole moved by {along:e} ({scale:e})");
            } else {
                pushed = pushed.max(along.abs());
            }
        }
        assert!(pushed > 1e-6 * scale, "state {s}: the posture acts along the treated directions");
    }
    println!("{treated} of 400 random states treated by the default blend");
    assert!(treated >= 3, "{treated}");
}

#[test]
fn posture_in_the_nullspace_leaves_one_task_unchanged() {
    let model = arm7(21);
    let mut rng = opspace::rng::Rng::new(3);
    for s in 0..10 {
        let q = model.random_configuration(s);
        let v: Vec<f64> = (0..7).map(|_| rng.normal()).collect();
        let goal = Vec3::new(0.3, 0.1, 0.5);
        let mut with = OpspaceController::new(model.clone()).with_task(pose_task(&model, goal)).unwrap()
            .with_posture(Posture::new(&model.random_configuration(100 + s), 50.0, 5.0).unwrap()).unwrap();
        let mut without = OpspaceController::new(model.clone()).with_task(pose_task(&model, goal)).unwrap();
        let (mut t1, mut t2) = (vec![0.0; 7], vec![0.0; 7]);
        with.torque(0.0, &q, &v, &mut t1).unwrap();
        without.torque(0.0, &q, &v, &mut t2).unwrap();
        let a1 = task_accelerations(&model, &with, &q, &v, &t1);
        let a2 = task_accelerations(&model, &without, &q, &v, &t2);
        let dtau = t1.iter().zip(&t2).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(dtau > 1e-3, "the posture does act");
        let scale = a2[0].abs().max().max(1.0);
        assert!((&a1[0] - &a2[0]).abs().max() < 1e-9 * scale, "posture changed ẍ by {:e}", (&a1[0] - &a2[0]).abs().max());
        // and the decoupled task gets exactly F*
        assert!((&a1[0] - &with.tasks[0].fstar).abs().max() < 1e-9 * scale);
    }
}

#[test]
fn strict_hierarchy_each_task_gets_its_acceleration_and_lower_ones_do_not_disturb() {
    let model = arm7(22);
    let mut rng = opspace::rng::Rng::new(4);
    for s in 0..10 {
        let q = model.random_configuration(200 + s);
        let v: Vec<f64> = (0..7).map(|_| rng.normal()).collect();
        // 1: ee position (3), 2: ee orientation (3), 3: elbow (link4 origin) height (1), then a posture
        let t1 = || FrameTask::position(&model, "ee", Vec3::zeros()).unwrap().with_goal(&[0.3, 0.2, 0.5]).unwrap();
        let t2 = || FrameTask::orientation(&model, "ee", OrientationError::Quaternion).unwrap()
            .with_orientation_target(Box::new(ConstantOrientation(rpy(0.5, -0.2, 0.1))));
        let t3 = || FrameTask::new(&model, "link4", Vec3::zeros(), &[2], None).unwrap().with_goal(&[0.6]).unwrap();
        let posture = || Posture::new(&model.random_configuration(300 + s), 40.0, 4.0).unwrap();
        let mut full = OpspaceController::new(model.clone()).with_task(t1()).unwrap().with_task(t2()).unwrap().with_task(t3()).unwrap()
            .with_posture(posture()).unwrap();
        let mut two = OpspaceController::new(model.clone()).with_task(t1()).unwrap().with_task(t2()).unwrap();
        let mut one = OpspaceController::new(model.clone()).with_task(t1()).unwrap();
        let mut tau = [vec![0.0; 7], vec![0.0; 7], vec![0.0; 7]];
        full.torque(0.0, &q, &v, &mut tau[0]).unwrap();
        two.torque(0.0, &q, &v, &mut tau[1]).unwrap();
        one.torque(0.0, &q, &v, &mut tau[2]).unwrap();
        let af = task_accelerations(&model, &full, &q, &v, &tau[0]);
        let a2 = task_accelerations(&model, &two, &q, &v, &tau[1]);
        let a1 = task_accelerations(&model, &one, &q, &v, &tau[2]);
        let sc = |x: &DVector<f64>| x.abs().max().max(1.0);
        // 3 + 3 + 1 = 7 rows on 7 dofs: every level keeps full rank here, so each gets F*
        for k in 0..3 {
            let e = (&af[k] - &full.tasks[k].fstar).abs().max();
            assert!(e < 1e-8 * sc(&af[k]), "task {k}: ẍ − F* = {e:e}");
        }
        // lower levels and the posture do not change the higher ones
        assert!((&af[0] - &a1[0]).abs().max() < 1e-8 * sc(&a1[0]));
        assert!((&af[0] - &a2[0]).abs().max() < 1e-8 * sc(&a2[0]));
        assert!((&af[1] - &a2[1]).abs().max() < 1e-8 * sc(&a2[1]));
        // with the whole nullspace used, the nullspace projector left is zero
        assert!(full.nullspace.abs().max() < 1e-8);
    }
}

#[test]
fn posture_in_the_nullspace_of_a_stack_leaves_the_stack_unchanged() {
    let model = arm7(23);
    let q = model.random_configuration(7);
    let v = vec![0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6];
    let t1 = || FrameTask::position(&model, "ee", Vec3::zeros()).unwrap().with_goal(&[0.3, 0.2, 0.5]).unwrap();
    let t2 = || FrameTask::new(&model, "link5", Vec3::zeros(), &[0, 1], None).unwrap().with_goal(&[0.1, 0.1]).unwrap();
    let mut a = OpspaceController::new(model.clone()).with_task(t1()).unwrap().with_task(t2()).unwrap()
        .with_posture(Posture::new(&model.random_configuration(8), 100.0, 10.0).unwrap()).unwrap();
    let mut b = OpspaceController::new(model.clone()).with_task(t1()).unwrap().with_task(t2()).unwrap();
    let (mut ta, mut tb) = (vec![0.0; 7], vec![0.0; 7]);
    a.torque(0.0, &q, &v, &mut ta).unwrap();
    b.torque(0.0, &q, &v, &mut tb).unwrap();
    let aa = task_accelerations(&model, &a, &q, &v, &ta);
    let ab = task_accelerations(&model, &b, &q, &v, &tb);
    for k in 0..2 {
        assert!((&aa[k] - &ab[k]).abs().max() < 1e-9 * ab[k].abs().max().max(1.0));
        assert!((&aa[k] - &a.tasks[k].fstar).abs().max() < 1e-8 * ab[k].abs().max().max(1.0));
    }
    assert!(ta.iter().zip(&tb).any(|(x, y)| (x - y).abs() > 1e-3));
    // the frame tasks' J really are rows of J0
    let mut d = Data::new(&model);
    kinematics::forward_kinematics(&model, &mut d, &q).unwrap();
    let j0 = jacobian(&model, &q, "ee");
    assert!((a.tasks[0].j.clone() - j0.rows(0, 3)).abs().max() < 1e-14);
}

/// The one-task tick's closed form Γ = Jᵀ Λ (F* − J̇q̇ − J q̈₀) + A q̈₀ + b + g is the
/// textbook Γ = Jᵀ(Λ F* + μ + p) + Nᵀ(A q̈₀ + b + g), with Λ, μ, p, J̄, N from
/// `task_dynamics` (an independent route: J̄ and N formed, b and g from RNEA and the gravity
/// pass), for states near and far from singularities, with and without a posture.
#[test]
fn one_task_closed_form_is_the_textbook_torque() {
    use opspace::task::dynamics::{self as osd, Regularization, TaskDynamics};
    let model = arm7(23);
    let mut rng = opspace::rng::Rng::new(5);
    let (kq, dq) = (40.0, 6.0);
    for s in 0..20 {
        let q = model.random_configuration(s);
        let v: Vec<f64> = (0..7).map(|_| rng.normal()).collect();
        let q_d = model.random_configuration(200 + s);
        // no treatment; a damping that always engages (the eigen path); the default blend (the
        // regular case's triangular solves on most states)
        let reg = match s % 3 {
            0 => Regularization::None,
            1 => Regularization::Damped { threshold: 10.0, k: 0.5 },
            _ => Regularization::default(),
        };
        for with_posture in [true, false] {
            let task = pose_task(&model, Vec3::new(0.3, 0.1, 0.5)).with_regularization(reg).unwrap();
            let mut ctl = OpspaceController::new(model.clone()).with_task(task).unwrap();
            if with_posture {
                ctl = ctl.with_posture(Posture::new(&q_d, kq, dq).unwrap()).unwrap();
            }
            let mut tau = vec![0.0; 7];
            ctl.torque(0.0, &q, &v, &mut tau).unwrap();
            // the textbook route on a fresh workspace
            let mut d = Data::new(&model);
            dynamics::crba(&model, &mut d, &q).unwrap();
            dynamics::factor_mass_matrix(&model, &mut d).unwrap();
            let a = d.dynamics.mass_matrix.clone();
            dynamics::gravity(&model, &mut d, &q).unwrap();
            let g = d.dynamics.g.clone();
            dynamics::rnea(&model, &mut d, &q, &v, &[0.0; 7], None).unwrap();
            let b = &d.dynamics.tau - &g;
            let t = &ctl.tasks[0];
            let mut td = TaskDynamics::new(t.j.nrows(), 7);
            // a pose task's rows are two unit groups for the (relative) treatment: linear, angular
            td.set_unit_groups(&[0, 0, 0, 1, 1, 1]).unwrap();
            let f = dynamics::mass_matrix_factor(&model, &d).unwrap();
            osd::task_dynamics(&f, &t.j, t.jdot_v.as_slice(), b.as_slice(), g.as_slice(), reg, &mut td).unwrap();
            let force = &td.lambda * &t.fstar + &td.mu + &td.p;
            let mut want = t.j.transpose() * force;
            if with_posture {
                let mut e = vec![0.0; 7];
                model.difference(&q_d, &q, &mut e).unwrap();
                let qdd0 = DVector::from_iterator(7, (0..7).map(|i| -kq * e[i] - dq * v[i]));
                let gamma0 = &a * qdd0 + &b + &g;
                want += td.nullspace.transpose() * gamma0;
            }
            let err = (DVector::from_column_slice(&tau) - &want).abs().max();
            assert!(err < 1e-9 * want.abs().max().max(1.0), "state {s}, posture {with_posture}: |Γ − Γ_textbook| = {err:e}");
            // and the same report of the singularity treatment as the general route
            assert_eq!(ctl.status[0], td.status, "state {s}, posture {with_posture}");
        }
    }
}
