//! Inverse kinematics: success rates over 1000 random reachable targets (FK of random
//! configurations within the limits) per arm, pose and position, from the default seed
//! with a fixed restart count (deterministic); every success checked by FK, every q within
//! the limits; the Panda case of issue 13; the out-of-reach rule; quadratic convergence.
//! Bounded steps near singularities, limits, the nullspace objectives, partial, weighted
//! and orientation targets, the batch form and bad input are in opspace_ik_tasks.rs.

mod common;
use common::ik::*;

use opspace::ik::*;
use opspace::linalg::inverse::Damping;
use opspace::rng::Rng;
use opspace::spatial::{Transform, Vec3};
use opspace::task::rotation::rotation_vector_error;
use opspace::{Data, Model};

pub struct Stats {
    pub success: usize,
    pub total: usize,
    pub first_run: usize,
    pub iterations: Vec<usize>,
    pub restarts: usize,
}

/// Solves `count` targets = FK of random configurations (seeded) from the default seed,
/// checks every success independently (FK residual) and every q against the limits.
fn run_targets(model: &Model, frame: &str, count: usize, pose_target: bool, opts: &IkOptions, seed: u64) -> Stats {
    let fid = model.frame_id(frame).unwrap();
    let mut data = Data::new(model);
    let mut ws = IkWorkspace::new(model);
    let mut rng = Rng::new(seed);
    let q0 = middle_configuration(model);
    let mut q = vec![0.0; model.nq];
    let mut st = Stats { success: 0, total: 0, first_run: 0, iterations: Vec::new(), restarts: 0 };
    for _ in 0..count {
        let qt = model.random_configuration_with(&mut rng);
        let x = pose(model, &qt, frame);
        let target = if pose_target { IkTarget::Pose(x) } else { IkTarget::Position(x.trans) };
        let r = solve_into(model, &mut data, &mut ws, fid, &target, &q0, opts, &mut q).unwrap();
        st.total += 1;
        st.restarts += r.restarts;
        for (i, qi) in q.iter().enumerate() {
            assert!(*qi >= model.lower[i] && *qi <= model.upper[i], "q[{i}] = {qi} outside the limits");
        }
        // a reachable target is never declared out of reach
        assert_ne!(r.reason, IkStatus::OutOfReach);
        if r.success {
            st.success += 1;
            st.first_run += (r.restarts == 0) as usize;
            st.iterations.push(r.iterations);
            let got = pose(model, &q, frame);
            let ep = (got.trans - x.trans).norm();
            assert!(ep <= opts.tol_position, "false success: position residual {ep:e}");
            assert!((ep - r.position_residual).abs() < 1e-12);
            if pose_target {
                let er = rotation_vector_error(&x.rot, &got.rot).norm();
                assert!(er <= opts.tol_rotation, "false success: rotation residual {er:e}");
            }
        }
    }
    st
}

fn arms() -> Vec<(&'static str, Model)> {
    vec![
        ("panda", panda()),
        ("puma560", puma560()),
        ("stanford_arm", opspace::io::models::load("stanford_arm").unwrap()),
        ("random 7-dof chain", random_chain(60, 7)),
        ("random 6-dof chain", random_chain(61, 6)),
    ]
}

#[test]
fn defaults_solve_reachable_pose_and_position_targets() {
    // The defaults with the time budget replaced by a restart cap (deterministic).
    let opts = IkOptions::deterministic(200);
    for (name, model) in arms() {
        for (pose_target, floor) in [(true, 0.995), (false, 0.999)] {
            let mut st = run_targets(&model, "ee", 1000, pose_target, &opts, 61);
            let rate = st.success as f64 / st.total as f64;
            println!(
                "IK {name} ({}): success {}/{} ({:.1} %), {} in the first run, median iterations {}, {:.2} restarts per target",
                if pose_target { "pose" } else { "position" },
                st.success,
                st.total,
                100.0 * rate,
                st.first_run,
                median(&mut st.iterations),
                st.restarts as f64 / st.total as f64
            );
            assert!(rate >= floor, "{name}: {rate}");
        }
    }
}

#[test]
fn every_inverse_solves_panda_and_puma_targets_with_restarts() {
    for (name, model) in [("panda", panda()), ("puma560", puma560())] {
        let n = model.nv;
        let w = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_fn(n, |i, _| 1.0 + (n - i) as f64));
        for (label, method) in [
            ("pseudo-inverse", IkMethod::Pseudo { tol: None }),
            ("weighted (W = diag(n+1-i)), undamped", IkMethod::Weighted { w: w.clone(), damping: Damping::Fixed(0.0) }),
            // (with adaptive damping the weighted inverse converges linearly wherever σ_min(JW^-1/2) < ε)
            ("weighted, Levenberg–Marquardt damping", IkMethod::Weighted { w, damping: Damping::Fixed(1e-12) }),
            ("SR, adaptive", IkMethod::Damped(Damping::Adaptive { k_max: 2.5e-3, epsilon: 0.05 })),
        ] {
            let opts = IkOptions { method, max_iterations: 100, ..IkOptions::deterministic(200) };
            let st = run_targets(&model, "ee", 200, true, &opts, 62);
            let rate = st.success as f64 / st.total as f64;
            println!("IK {name} (pose), {label}: {}/{} ({} in the first run)", st.success, st.total, st.first_run);
            // adaptive damping (not vanishing where σ_min < ε) converges linearly near singular
            // solutions, and some runs end at max_iterations before 1e-9
            let floor = if label.contains("adaptive") { 0.93 } else { 0.98 };
            assert!(rate >= floor, "{name} {label}: {rate}");
        }
    }
}

#[test]
fn panda_position_target_of_issue_13_succeeds_from_the_default_seed() {
    // `robot.inverse_kinematics([0.5, 0, 0.5], "ee")` returned joint_limits from q = 0
    let model = panda();
    let fid = model.frame_id("ee").unwrap();
    let mut data = Data::new(&model);
    let target = IkTarget::Position(Vec3::new(0.5, 0.0, 0.5));
    let r = inverse_kinematics(&model, &mut data, fid, &target, None, &IkOptions::deterministic(50)).unwrap();
    println!("{}", r.report);
    assert!(r.success, "{:?}", r.reason);
    assert!((pose(&model, &r.q, "ee").trans - Vec3::new(0.5, 0.0, 0.5)).norm() <= 1e-9);
    // from the old start q = 0 (upright, singular) as well
    let r = inverse_kinematics(&model, &mut data, fid, &target, Some(&model.neutral()), &IkOptions::deterministic(50)).unwrap();
    assert!(r.success, "{:?}", r.reason);
}

#[test]
fn the_reach_bound_holds_and_targets_beyond_it_are_out_of_reach() {
    let mut rng = Rng::new(8);
    for (name, model) in arms().into_iter().chain([("planar_2r", opspace::io::models::load("planar_2r").unwrap())]) {
        let fid = model.frame_id("ee").unwrap();
        let (c, reach_r) = reach(&model, fid).unwrap();
        // the bound: no configuration gets farther; some get close (within 15 %)
        let mut far: f64 = 0.0;
        for _ in 0..2000 {
            let d = (pose(&model, &model.random_configuration_with(&mut rng), "ee").trans - c).norm();
            assert!(d <= reach_r + 1e-12, "{name}: {d} beyond the reach bound {reach_r}");
            far = far.max(d);
        }
        println!("{name}: reach bound {reach_r:.4} m about {c:?}, farthest sampled {far:.4} m");
        assert!(far > 0.6 * reach_r, "{name}: the bound is loose: {far} of {reach_r}");
        // targets beyond the sphere: out_of_reach, with the closest pose of a run
        let mut data = Data::new(&model);
        for k in 0..5 {
            let dir = random_unit(&mut rng);
            let p = c + dir * reach_r * (1.05 + 0.1 * k as f64);
            let target = if name == "planar_2r" { IkTarget::Position(Vec3::new(p.x, p.y, 0.0)) } else { IkTarget::Position(p) };
            if name == "planar_2r" && (Vec3::new(p.x, p.y, 0.0) - c).norm() <= reach_r {
                continue;
            }
            let r = inverse_kinematics(&model, &mut data, fid, &target, None, &IkOptions::default()).unwrap();
            assert!(!r.success);
            assert_eq!(r.reason, IkStatus::OutOfReach, "{name}");
            assert_eq!(r.restarts, 0, "established at once: no restarts");
            let dist = (target.position().unwrap() - c).norm();
            assert!(r.position_residual >= dist - reach_r - 1e-9);
        }
    }
    // planar 2R (reach 2): a target at 2.5 m ends stretched towards it, residual 0.5
    let model = opspace::io::models::load("planar_2r").unwrap();
    let fid = model.frame_id("ee").unwrap();
    let dir = Vec3::new(0.6, 0.8, 0.0);
    let r = inverse_kinematics(&model, &mut Data::new(&model), fid, &IkTarget::Position(dir * 2.5), Some(&[0.3, 0.8]), &IkOptions::default()).unwrap();
    assert_eq!(r.reason, IkStatus::OutOfReach);
    assert!((r.position_residual - 0.5).abs() < 1e-6, "{}", r.position_residual);
    assert!(pose(&model, &r.q, "ee").trans.normalize().dot(&dir) > 1.0 - 1e-9);
}

#[test]
fn a_target_within_the_reach_that_limits_forbid_is_not_converged_with_the_closest_pose() {
    // planar 2R with joint 2 limited to [0.5, 1.0]: a target at distance 1.99 needs q2 ≈ 0.14
    let mut model = opspace::io::models::planar_2r(1.0, 1.0, 1.0, 1.0).unwrap();
    model.lower[1] = 0.5;
    model.upper[1] = 1.0;
    let fid = model.frame_id("ee").unwrap();
    let mut data = Data::new(&model);
    let target = IkTarget::Position(Vec3::new(1.99, 0.0, 0.0));
    let r = inverse_kinematics(&model, &mut data, fid, &target, Some(&[0.0, 0.8]), &IkOptions::deterministic(20)).unwrap();
    println!("planar_2r with q2 in [0.5, 1.0], target at 1.99 m: {}", r.report);
    assert_eq!(r.reason, IkStatus::NotConverged);
    assert_eq!(r.restarts, 20);
    assert!((r.q[1] - 0.5).abs() < 1e-9, "held at the lower limit of joint 2: {}", r.q[1]);
    // the closest the limits allow: reach at q2 = 0.5 is √(2 + 2 cos 0.5)
    let best = (2.0 + 2.0 * 0.5f64.cos()).sqrt();
    assert!((r.position_residual - (1.99 - best)).abs() < 1e-6, "{}", r.position_residual);
    // without limits it converges
    let r = inverse_kinematics(&model, &mut data, fid, &target, Some(&[0.0, 0.8]), &IkOptions { respect_limits: false, ..IkOptions::deterministic(20) }).unwrap();
    assert!(r.success);
}

/// ‖e_k‖ (‖e_p‖ + ‖e_r‖) after k = 0, 1, 2, ... iterations of one run from q0.
fn error_sequence(model: &Model, target: &IkTarget, q0: &[f64], opts: &IkOptions, k_max: usize) -> Vec<f64> {
    let fid = model.frame_id("ee").unwrap();
    let mut data = Data::new(model);
    let x = pose(model, q0, "ee");
    let IkTarget::Pose(t) = target else { unreachable!() };
    let mut out = vec![(t.trans - x.trans).norm() + rotation_vector_error(&t.rot, &x.rot).norm()];
    for k in 1..=k_max {
        let o = IkOptions { max_iterations: k, restarts: 0, time_budget: None, tol_position: 1e-15, tol_rotation: 1e-15, ..opts.clone() };
        let r = inverse_kinematics(model, &mut data, fid, target, Some(q0), &o).unwrap();
        out.push(r.position_residual + r.rotation_residual);
    }
    out
}

#[test]
fn convergence_is_quadratic_near_a_regular_solution() {
    let model = panda();
    let mut rng = Rng::new(21);
    for trial in 0..5 {
        let qs = model.random_configuration_with(&mut rng);
        let j = jacobian_at(&model, &qs, "ee", &Vec3::zeros());
        let sv = j.clone().svd(false, false).singular_values;
        if sv.min() < 0.05 {
            continue; // near singular: not the regular case
        }
        let q0: Vec<f64> = qs.iter().map(|v| v + rng.range(-0.05, 0.05)).collect();
        let target = IkTarget::Pose(pose(&model, &qs, "ee"));
        let e = error_sequence(&model, &target, &q0, &IkOptions::default(), 5);
        println!("trial {trial}: errors {e:?}");
        // ratios e_{k+1}/e_k² bounded while e_k is above round-off, and e_{k+1}/e_k → 0
        let mut used = 0;
        for k in 0..e.len() - 1 {
            if e[k] < 1e-7 || e[k + 1] < 1e-13 {
                break;
            }
            let q_ratio = e[k + 1] / (e[k] * e[k]);
            assert!(q_ratio < 20.0, "trial {trial}, k {k}: e_(k+1)/e_k² = {q_ratio}");
            used += 1;
        }
        assert!(used >= 2, "too few iterations above round-off: {e:?}");
        let last = e.iter().rposition(|v| *v > 1e-13).unwrap();
        assert!(e[last] / e[last - 1] < 1e-3, "superlinear: {e:?}");
        // Sugihara's constant bias w̄_N (here 1e-2, no error terms) makes it linear
        let lin = IkOptions { method: IkMethod::Damped(Damping::Fixed(1e-2)), error_damping: 0.0, linear_damping: 0.0, ..IkOptions::default() };
        let e = error_sequence(&model, &target, &q0, &lin, 6);
        let ratios: Vec<f64> = (2..6).map(|k| e[k + 1] / e[k]).collect();
        println!("  constant damping 1e-2: errors {e:?}, ratios {ratios:.3?}");
        assert!(ratios.iter().all(|r| *r > 1e-3 && *r < 1.0), "linear: {ratios:?}");
    }
}

#[test]
fn restart_cap_and_time_budget_bound_the_work() {
    let model = panda();
    let fid = model.frame_id("ee").unwrap();
    let mut data = Data::new(&model);
    // a pose within the reach that no configuration attains: the flange at the base, pointing down
    let target = IkTarget::Pose(Transform::new(opspace::spatial::axis_angle(&Vec3::x(), std::f64::consts::PI), Vec3::new(0.0, 0.0, 0.05)));
    let r = inverse_kinematics(&model, &mut data, fid, &target, None, &IkOptions::deterministic(7)).unwrap();
    assert_eq!(r.reason, IkStatus::NotConverged);
    assert_eq!(r.restarts, 7);
    assert!(r.iterations <= 8 * IkOptions::default().max_iterations);
    // a budget that is spent after the first run: no restart
    let r = inverse_kinematics(&model, &mut data, fid, &target, None, &IkOptions { time_budget: Some(1e-9), ..IkOptions::default() }).unwrap();
    assert_eq!((r.reason, r.restarts), (IkStatus::NotConverged, 0));
    println!("{}", r.report);
}

#[test]
fn the_budget_counts_the_solving_threads_cpu_time() {
    // the thread CPU clock does not advance while the thread sleeps (it is descheduled)
    let t0 = thread_cpu_time().expect("a thread CPU clock on this platform");
    std::thread::sleep(std::time::Duration::from_millis(30));
    let slept = thread_cpu_time().unwrap() - t0;
    assert!(slept < 0.015, "CPU time advanced by {slept} s during a 30 ms sleep");
    // a target no configuration attains: every run fails, so the solve ends only when the
    // budget is spent, on the clock asked for
    let model = panda();
    let fid = model.frame_id("ee").unwrap();
    let mut data = Data::new(&model);
    let target = IkTarget::Pose(Transform::new(opspace::spatial::axis_angle(&Vec3::x(), std::f64::consts::PI), Vec3::new(0.0, 0.0, 0.05)));
    for clock in [BudgetClock::ThreadCpu, BudgetClock::Wall] {
        let opts = IkOptions { time_budget: Some(2e-3), budget_clock: clock, ..IkOptions::default() };
        let r = inverse_kinematics(&model, &mut data, fid, &target, None, &opts).unwrap();
        assert_eq!(r.reason, IkStatus::NotConverged);
        assert!(r.restarts > 0);
        let spent = if clock == BudgetClock::ThreadCpu { r.cpu_time } else { r.time };
        assert!(spent >= 2e-3, "{clock:?}: stopped after {spent} s of a 2 ms budget");
        // the thread's CPU time within the solve never exceeds the elapsed time
        assert!(r.cpu_time <= r.time + 1e-4, "cpu {} > wall {}", r.cpu_time, r.time);
        println!("{clock:?}: {}", r.report);
    }
}
