//! Whole-body identities on random floating-base trees (tests/common):
//! the centre of mass and its Jacobian against an independent sum over the bodies and
//! finite differences, J̇_c q̇ against a finite difference of J_c q̇, the centroidal
//! momentum against M J_c q̇ and A_G q̇; the support quantities (J_s N_s = 0, N_s² = N_s,
//! Ā⁻¹ symmetric positive semi-definite), Λ* symmetric positive definite, N* idempotent,
//! the task acceleration independent of the posture torque, by the constrained forward
//! dynamics solved independently (the KKT system [A J_sᵀ; J_s 0]).

mod common;

use common::{legged_tree, random_tree_with, random_v, step, TreeOptions};
use nalgebra::{DMatrix, DVector};
use opspace::control::{ComTask, Contact, ContactKind, Controller, FrameTask, Posture, WholeBodyController, WholeBodyTask};
use opspace::dynamics;
use opspace::kinematics::{self, Expressed};
use opspace::rng::Rng;
use opspace::spatial::Vec3;
use opspace::task::support::{constrained_inertia, support_dynamics, SupportDynamics};
use opspace::task::{Regularization, TaskDynamics};
use opspace::{Data, Model};

const SEEDS: u64 = 120;

fn close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    let scale = 1.0 + b.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    let err = a.iter().zip(b).fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    assert!(err <= tol * scale, "{what}: error {err:e} (scale {scale:e})\n got {a:?}\nwant {b:?}");
}

fn floating_tree(seed: u64) -> Model {
    let mut rng = Rng::new(seed);
    let links = 1 + rng.below(13);
    random_tree_with(&mut rng, TreeOptions { links, floating_base: true, edge_cases: true }).build().unwrap()
}



fn com_of(m: &Model, d: &mut Data, q: &[f64]) -> Vec3 {
    kinematics::forward_kinematics(m, d, q).unwrap();
    kinematics::center_of_mass(m, d).unwrap()
}

#[test]
fn com_jacobian_and_bias_match_independent_sums_and_finite_differences() {
    let eps = 1e-6;
    for seed in 0..SEEDS {
        let m = floating_tree(seed);
        let mut d = Data::new(&m);
        let mut rng = Rng::new(500 + seed);
        let q = m.random_configuration(seed);
        let v = random_v(&m, &mut rng);
        // c against Σ m_i c_i / M from the body poses
        let c = com_of(&m, &mut d, &q);
        let mut sum = Vec3::zeros();
        for (i, inr) in m.inertias.iter().enumerate() {
            sum += d.kinematics.o_m_i(i).act_point(&inr.com) * inr.mass;
        }
        close(c.as_slice(), (sum / m.total_mass).as_slice(), 1e-12, &format!("seed {seed}: com"));
        // J_c v against (c(q ⊕ εv) − c(q ⊖ εv)) / 2ε
        let mut jc = DMatrix::zeros(3, m.nv);
        kinematics::com_jacobian(&m, &d, &mut jc).unwrap();
        let fd = (com_of(&m, &mut d, &step(&m, &q, &v, eps)) - com_of(&m, &mut d, &step(&m, &q, &v, -eps))) / (2.0 * eps);
        let jv = &jc * DVector::from_column_slice(&v);
        close(jv.as_slice(), fd.as_slice(), 1e-6, &format!("seed {seed}: J_c v"));
        // J̇_c q̇ against d/dt (J_c(q(t)) q̇) at fixed q̇, q(t) = q ⊕ t q̇
        let jcv_at = |qq: &[f64], d: &mut Data| {
            com_of(&m, d, qq);
            let mut j = DMatrix::zeros(3, m.nv);
            kinematics::com_jacobian(&m, d, &mut j).unwrap();
            j * DVector::from_column_slice(&v)
        };
        let fd_dot = (jcv_at(&step(&m, &q, &v, eps), &mut d) - jcv_at(&step(&m, &q, &v, -eps), &mut d)) / (2.0 * eps);
        kinematics::forward_kinematics_with_velocity(&m, &mut d, &q, &v).unwrap();
        kinematics::center_of_mass(&m, &mut d).unwrap();
        let h = kinematics::com_jacobian_dot_times_v(&m, &d);
        close(h.as_slice(), fd_dot.as_slice(), 1e-5, &format!("seed {seed}: J̇_c q̇"));
        // centroidal momentum: linear = M J_c v; A_G v = h_G
        let (lin, ang) = kinematics::centroidal_momentum(&m, &d);
        close(lin.as_slice(), (jv.clone() * m.total_mass).as_slice(), 1e-10, &format!("seed {seed}: linear momentum"));
        let mut ag = DMatrix::zeros(6, m.nv);
        kinematics::centroidal_momentum_matrix(&m, &d, &mut ag).unwrap();
        let hg = &ag * DVector::from_column_slice(&v);
        close(hg.as_slice(), &[lin.as_slice(), ang.as_slice()].concat(), 1e-10, &format!("seed {seed}: A_G v"));
    }
}

/// Support Jacobian of random contacts: 1 surface (6 rows) + 1 point (3 rows) on distinct
/// frames of bodies other than the base, when the tree has them.
fn supports(m: &Model, d: &Data, _rng: &mut Rng) -> Option<(DMatrix<f64>, DVector<f64>)> {
    let (a, b) = (m.frame_id("foot0").ok()?, m.frame_id("foot1").ok()?);
    if m.nv < 12 {
        return None;
    }
    let mut js = DMatrix::zeros(9, m.nv);
    let mut hs = DVector::zeros(9);
    let mut j6 = DMatrix::zeros(6, m.nv);
    kinematics::frame_jacobian(m, d, a, &Vec3::zeros(), Expressed::World, &mut j6).unwrap();
    js.rows_mut(0, 6).copy_from(&j6);
    let ha = kinematics::frame_jacobian_dot_times_v(m, d, a, &Vec3::zeros(), Expressed::World).unwrap();
    kinematics::frame_jacobian(m, d, b, &Vec3::zeros(), Expressed::World, &mut j6).unwrap();
    js.rows_mut(6, 3).copy_from(&j6.rows(0, 3));
    let hb = kinematics::frame_jacobian_dot_times_v(m, d, b, &Vec3::zeros(), Expressed::World).unwrap();
    for r in 0..6 {
        hs[r] = ha[r];
    }
    for r in 0..3 {
        hs[6 + r] = hb[r];
    }
    Some((js, hs))
}

#[test]
fn support_quantities_and_contact_consistent_task_identities() {
    let mut checked = 0;
    // worst over the trees: |J_s N_s|, |N_s² − N_s|, |N*² − N*|, |Λ* − Λ*ᵀ|/|Λ*|, min eig(Λ*)/max eig(Λ*)
    let (mut w_jsns, mut w_ns2, mut w_nstar, mut w_asym, mut w_spd) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, f64::INFINITY);
    for seed in 0..SEEDS {
        let m = legged_tree(seed);
        let mut d = Data::new(&m);
        let mut rng = Rng::new(900 + seed);
        let q = m.random_configuration(seed);
        let v = random_v(&m, &mut rng);
        kinematics::forward_kinematics_with_velocity(&m, &mut d, &q, &v).unwrap();
        let Some((js, hs)) = supports(&m, &d, &mut rng) else { continue };
        dynamics::crba(&m, &mut d, &q).unwrap();
        if dynamics::factor_mass_matrix(&m, &mut d).is_err() {
            continue; // a massless subtree on a joint: A is singular, nothing to control
        }
        let a = d.dynamics.mass_matrix.clone();
        let b = DVector::zeros(m.nv);
        let g = DVector::zeros(m.nv);
        let factor = dynamics::mass_matrix_factor(&m, &d).unwrap();
        let mut sd = SupportDynamics::new(9, m.nv);
        if support_dynamics(&factor, &js, hs.as_slice(), b.as_slice(), g.as_slice(), &mut sd).is_err() {
            continue; // supports on a chain that cannot hold 9 independent rows
        }
        let es = sd.support.lambda_inv.clone().symmetric_eigen().eigenvalues;
        if !(es.min() > 0.0) || es.max() / es.min() > 1e8 {
            continue; // supports that (nearly) hold the same directions
        }
        let ns = &sd.support.nullspace;
        assert!((&js * ns).abs().max() < 1e-9, "seed {seed}: J_s N_s = {:e}", (&js * ns).abs().max());
        assert!((ns * ns - ns).abs().max() < 1e-9, "seed {seed}: N_s idempotent");
        w_jsns = w_jsns.max((&js * ns).abs().max());
        w_ns2 = w_ns2.max((ns * ns - ns).abs().max());
        let abar = &sd.a_bar_inv;
        assert!((abar - abar.transpose()).abs().max() < 1e-10 * (1.0 + abar.abs().max()), "seed {seed}: Ā⁻¹ symmetric");
        let ea = a.clone().symmetric_eigen().eigenvalues;
        if !(ea.min() > 0.0) || ea.max() / ea.min() > 1e10 {
            continue; // a nearly massless subtree: no identity survives the round-off
        }
        let ainv = a.clone().try_inverse().unwrap();
        let ref_abar = ns * &ainv * ns.transpose();
        let err = (abar - &ref_abar).abs().max();
        assert!(err < 1e-8 * (1.0 + ainv.abs().max()), "seed {seed}: Ā⁻¹ = N_s A⁻¹ N_sᵀ: error {err:e}, |A⁻¹| {:e}", ainv.abs().max());
        let eig = abar.clone().symmetric_eigen();
        let tol = 1e-9 * eig.eigenvalues.abs().max();
        assert!(eig.eigenvalues.iter().all(|&x| x > -tol), "seed {seed}: Ā⁻¹ PSD");
        assert_eq!(eig.eigenvalues.iter().filter(|&&x| x > tol).count(), m.nv - 9, "seed {seed}: rank of Ā⁻¹");
        // a 3-row task: Λ* SPD
        let frame = rng.below(m.frames.len());
        let mut j6 = DMatrix::zeros(6, m.nv);
        kinematics::frame_jacobian(&m, &d, frame, &Vec3::zeros(), Expressed::World, &mut j6).unwrap();
        let jt = j6.rows(0, 3).into_owned();
        if (&jt * abar * jt.transpose()).symmetric_eigen().eigenvalues.min() < 1e-8 {
            continue;
        }
        let mut td = TaskDynamics::new(3, m.nv);
        constrained_inertia(&factor, &sd, &jt, Regularization::None, &mut td).unwrap();
        let l = &td.lambda;
        assert!((l - l.transpose()).abs().max() < 1e-9 * (1.0 + l.abs().max()), "seed {seed}: Λ* symmetric");
        let el = l.clone().symmetric_eigen().eigenvalues;
        assert!(el.min() > 0.0, "seed {seed}: Λ* positive definite");
        w_asym = w_asym.max((l - l.transpose()).abs().max() / l.abs().max());
        w_spd = w_spd.min(el.min() / el.max());
        // N* = I − J̄* J idempotent, and J Ā⁻¹ N*ᵀ = 0
        let nstar = DMatrix::identity(m.nv, m.nv) - &td.jbar * &jt;
        assert!((&nstar * &nstar - &nstar).abs().max() < 1e-8, "seed {seed}: N* idempotent");
        w_nstar = w_nstar.max((&nstar * &nstar - &nstar).abs().max() / (1.0 + nstar.abs().max()));
        assert!((&jt * abar * nstar.transpose()).abs().max() < 1e-8 * (1.0 + abar.abs().max()), "seed {seed}: J Ā⁻¹ N*ᵀ = 0");
        checked += 1;
    }
    println!(
        "{checked} random floating trees (1 surface + 1 point support, a 3-row task): max |J_s N_s| {w_jsns:.1e}, max |N_s² − N_s| {w_ns2:.1e}, \
         max |N*² − N*|/(1+|N*|) {w_nstar:.1e}, max |Λ* − Λ*ᵀ|/|Λ*| {w_asym:.1e}, min λ_min(Λ*)/λ_max(Λ*) {w_spd:.1e} (> 0: SPD)"
    );
    assert!(checked > 20, "only {checked} trees checked");
}

/// q̈ and the support wrenches f_s (robot on its supports) of the torque `gamma` by the
/// KKT system [A J_sᵀ; J_s 0] [q̈; f_s] = [Γ − b − g; −J̇_s q̇], solved densely.
fn constrained_forward_dynamics(a: &DMatrix<f64>, bg: &DVector<f64>, js: &DMatrix<f64>, hs: &DVector<f64>, gamma: &[f64]) -> (DVector<f64>, DVector<f64>) {
    let (n, ms) = (a.nrows(), js.nrows());
    let mut k = DMatrix::zeros(n + ms, n + ms);
    k.view_mut((0, 0), (n, n)).copy_from(a);
    k.view_mut((0, n), (n, ms)).copy_from(&js.transpose());
    k.view_mut((n, 0), (ms, n)).copy_from(js);
    let mut rhs = DVector::zeros(n + ms);
    for i in 0..n {
        rhs[i] = gamma[i] - bg[i];
    }
    for i in 0..ms {
        rhs[n + i] = -hs[i];
    }
    let x = k.lu().solve(&rhs).expect("KKT system singular");
    (x.rows(0, n).into_owned(), x.rows(n, ms).into_owned())
}

#[test]
fn whole_body_torque_gives_the_task_acceleration_the_predicted_forces_and_ignores_the_posture() {
    let mut checked = 0;
    // worst over the trees: |ẍ − F*|, |ẍ(posture 1) − ẍ(posture 2)|, |Γ₁ − Γ₂| (the postures' torques differ)
    let (mut w_acc, mut w_post, mut min_dgamma) = (0.0f64, 0.0f64, f64::INFINITY);
    for seed in 0..SEEDS {
        let m = legged_tree(seed);
        let mut rng = Rng::new(1300 + seed);
        let foot = m.frame_id("foot0").unwrap();
        let hand = m.frame_id("foot1").unwrap();
        let name = |f: usize| m.frames[f].name.clone();
        let q = m.random_configuration(seed);
        let v = random_v(&m, &mut rng);
        let build = |qd: &[f64]| -> WholeBodyController {
            let c = Contact::new(&m, &name(foot), ContactKind::Surface { size: None }, 1e3, None).unwrap();
            let task = FrameTask::position(&m, &name(hand), Vec3::zeros()).unwrap().with_goal(&[0.1, 0.2, 0.3]).unwrap();
            let mut w = WholeBodyController::new(m.clone(), vec![c]).unwrap().with_task(WholeBodyTask::Frame(task)).unwrap();
            w = w.with_posture(Posture::new(qd, 30.0, 8.0).unwrap()).unwrap();
            // no inequality in the way of the identities: unbounded friction, no CoP, no f_min
            w.distribution.margins.min_normal_fraction = -1e9;
            w
        };
        let mut c1 = build(&m.random_configuration(seed + 1));
        let mut c2 = build(&m.random_configuration(seed + 2));
        let (mut g1, mut g2) = (vec![0.0; m.nv], vec![0.0; m.nv]);
        if c1.torque(0.0, &q, &v, &mut g1).is_err() || c2.torque(0.0, &q, &v, &mut g2).is_err() {
            continue; // a singular task on this tree
        }
        assert!(g1[..6].iter().all(|x| x.abs() < 1e-9), "seed {seed}: base torques {:?}", &g1[..6]);
        let mut d = Data::new(&m);
        kinematics::forward_kinematics_with_velocity(&m, &mut d, &q, &v).unwrap();
        dynamics::crba(&m, &mut d, &q).unwrap();
        let a = d.dynamics.mass_matrix.clone();
        dynamics::rnea(&m, &mut d, &q, &v, &vec![0.0; m.nv], None).unwrap();
        let bg = d.dynamics.tau.clone();
        let (qdd1, f1) = constrained_forward_dynamics(&a, &bg, &c1.js, &c1.hs, &g1);
        let (qdd2, _) = constrained_forward_dynamics(&a, &bg, &c2.js, &c2.hs, &g2);
        let WholeBodyTask::Frame(t) = &c1.tasks[0] else { unreachable!() };
        let es = c1.support.support.lambda_inv.clone().symmetric_eigen().eigenvalues;
        if !(es.min() > 0.0) || es.max() / es.min() > 1e8 {
            continue;
        }
        let ev = c1.levels[0].dynamics.lambda_inv.clone().symmetric_eigen().eigenvalues;
        let cond = ev.max() / ev.min();
        let ea = a.clone().symmetric_eigen().eigenvalues;
        if !(ev.min() > 0.0 && ea.min() > 0.0) || cond > 1e8 || ea.max() / ea.min() > 1e10 {
            continue; // a task (nearly) held by the supports, or a (nearly) massless subtree
        }
        let acc1 = &t.j * &qdd1 + &t.jdot_v;
        let acc2 = &t.j * &qdd2 + &t.jdot_v;
        close(acc1.as_slice(), t.fstar.as_slice(), 1e-6, &format!("seed {seed}: ẍ = F*"));
        close(acc2.as_slice(), acc1.as_slice(), 1e-6, &format!("seed {seed}: ẍ independent of the posture"));
        close((-f1).as_slice(), c1.contact_wrenches.as_slice(), 1e-6, &format!("seed {seed}: predicted wrenches"));
        let dgamma = g1.iter().zip(&g2).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(dgamma > 1e-9, "seed {seed}: the postures should differ");
        w_acc = w_acc.max((&acc1 - &t.fstar).amax() / (1.0 + t.fstar.amax()));
        w_post = w_post.max((&acc2 - &acc1).amax() / (1.0 + acc1.amax()));
        min_dgamma = min_dgamma.min(dgamma);
        checked += 1;
    }
    println!(
        "{checked} random floating trees (KKT forward dynamics): max |ẍ − F*|/(1+|F*|) {w_acc:.1e}; two postures: max |ẍ₁ − ẍ₂|/(1+|ẍ|) {w_post:.1e} \
         while their torques differ by ≥ {min_dgamma:.2e}"
    );
    assert!(checked > 15, "only {checked} trees checked");
}

/// (J, J̇q̇, F*) of a whole-body task after the last tick.
fn task_parts(t: &WholeBodyTask) -> (&DMatrix<f64>, &DVector<f64>, &DVector<f64>) {
    match t {
        WholeBodyTask::Frame(k) => (&k.j, &k.jdot_v, &k.fstar),
        WholeBodyTask::Com(k) => (&k.j, &k.jdot_v, &k.fstar),
    }
}

/// Three strict priorities (a foot, the centre of mass, another foot) over one support: the
/// controller's thin hierarchy (no n × n matrix) against the dense projectors written out
/// (A⁻¹ by a dense inverse, Ā⁻¹ = N_s A⁻¹, N* = Π(I − J̄* J_{k|p}), J_{k|p} = J_k N*), and
/// every task's acceleration in the constrained forward dynamics (KKT) equal to its F*.
#[test]
fn three_task_hierarchy_matches_the_dense_projectors_and_every_task_gets_its_acceleration() {
    let mut checked = 0;
    let (mut w_nstar, mut w_acc) = (0.0f64, 0.0f64);
    for seed in 0..SEEDS {
        let m = legged_tree(seed);
        if m.frame_id("foot2").is_err() {
            continue;
        }
        let mut rng = Rng::new(1700 + seed);
        let q = m.random_configuration(seed);
        let v = random_v(&m, &mut rng);
        let c = Contact::new(&m, "foot0", ContactKind::Surface { size: None }, 1e3, None).unwrap();
        let t1 = FrameTask::position(&m, "foot1", Vec3::zeros()).unwrap().with_goal(&[0.1, 0.2, 0.3]).unwrap();
        let com = ComTask::new(&m, &[0, 2]).unwrap().with_goal(&[0.0, 0.4]).unwrap();
        let t2 = FrameTask::position(&m, "foot2", Vec3::zeros()).unwrap().with_goal(&[-0.2, 0.1, 0.2]).unwrap();
        let Ok(w) = WholeBodyController::new(m.clone(), vec![c]) else { continue };
        let Ok(w) = w.with_task(WholeBodyTask::Frame(t1)).and_then(|w| w.with_task(WholeBodyTask::Com(com))).and_then(|w| w.with_task(WholeBodyTask::Frame(t2))) else {
            continue; // fewer free dofs than task rows
        };
        let qd = m.random_configuration(seed + 7);
        let mut w = w.with_posture(Posture::new(&qd, 30.0, 8.0).unwrap()).unwrap();
        w.distribution.margins.min_normal_fraction = -1e9;
        let mut gamma = vec![0.0; m.nv];
        if w.torque(0.0, &q, &v, &mut gamma).is_err() {
            continue; // a singular task on this tree
        }
        let n = m.nv;
        let mut d = Data::new(&m);
        kinematics::forward_kinematics_with_velocity(&m, &mut d, &q, &v).unwrap();
        dynamics::crba(&m, &mut d, &q).unwrap();
        let a = d.dynamics.mass_matrix.clone();
        dynamics::rnea(&m, &mut d, &q, &v, &vec![0.0; n], None).unwrap();
        let bg = d.dynamics.tau.clone();
        let ea = a.clone().symmetric_eigen().eigenvalues;
        if !(ea.min() > 0.0) || ea.max() / ea.min() > 1e8 {
            continue; // a nearly massless subtree: no identity survives the round-off
        }
        let ainv = a.clone().try_inverse().unwrap();
        let (js, hs) = (&w.js, &w.hs);
        let ls_inv = js * &ainv * js.transpose();
        let es = ls_inv.clone().symmetric_eigen().eigenvalues;
        if !(es.min() > 0.0) || es.max() / es.min() > 1e8 {
            continue;
        }
        let jbar_s = &ainv * js.transpose() * ls_inv.try_inverse().unwrap();
        let abar = (DMatrix::identity(n, n) - &jbar_s * js) * &ainv;
        let (mut nstar, mut tau) = (DMatrix::identity(n, n), DVector::zeros(n));
        let mut well = true;
        for (k, task) in w.tasks.iter().enumerate() {
            let (j, h, fstar) = task_parts(task);
            let jp = j * &nstar;
            let li = &jp * &abar * jp.transpose();
            let ev = li.clone().symmetric_eigen().eigenvalues;
            if !(ev.min() > 0.0) || ev.max() / ev.min() > 1e6 {
                well = false; // a task (nearly) held by the supports and the tasks above
                break;
            }
            let lambda = li.try_inverse().unwrap();
            let qdd_free = &abar * (&tau - &bg) - &jbar_s * hs;
            let f = &lambda * (fstar - h - j * qdd_free);
            tau += jp.transpose() * f;
            let scale = 1.0 + lambda.abs().max();
            close(w.levels[k].jp.as_slice(), jp.as_slice(), 1e-8, &format!("seed {seed}: J_{{{k}|p}}"));
            close(w.levels[k].dynamics.lambda.as_slice(), lambda.as_slice(), 1e-7 * scale, &format!("seed {seed}: Λ*_{k}"));
            nstar -= &abar * jp.transpose() * &lambda * &jp;
        }
        if !well {
            continue;
        }
        let mut qdd0 = DVector::zeros(n);
        let p = Posture::new(&qd, 30.0, 8.0).unwrap();
        p.acceleration(&m, 0.0, &q, &v, &mut opspace::control::opspace_controller::PostureWork::new(n, m.nq), &mut qdd0).unwrap();
        tau += nstar.transpose() * (&bg + &a * qdd0);
        close(w.task_nullspace().as_slice(), nstar.as_slice(), 1e-7, &format!("seed {seed}: N*"));
        let ns = w.task_nullspace();
        let idem = (&ns * &ns - &ns).abs().max();
        assert!(idem < 1e-7 * (1.0 + ns.abs().max()), "seed {seed}: N* of the hierarchy idempotent: {idem:e}");
        w_nstar = w_nstar.max(idem / (1.0 + ns.abs().max()));
        close(w.tau.as_slice(), tau.as_slice(), 1e-7, &format!("seed {seed}: τ"));
        let (qdd, _) = constrained_forward_dynamics(&a, &bg, js, hs, &gamma);
        for (k, task) in w.tasks.iter().enumerate() {
            let (j, h, fstar) = task_parts(task);
            close((j * &qdd + h).as_slice(), fstar.as_slice(), 1e-6, &format!("seed {seed}: ẍ_{k} = F*_{k}"));
            w_acc = w_acc.max((j * &qdd + h - fstar).amax() / (1.0 + fstar.amax()));
        }
        checked += 1;
    }
    println!("{checked} random floating trees, 3 strict priorities: max |N*² − N*|/(1+|N*|) {w_nstar:.1e}, max |ẍ_k − F*_k|/(1+|F*_k|) {w_acc:.1e}");
    assert!(checked > 40, "only {checked} trees checked");
}

/// Desired internal tensions (virtual linkage, control/tension.rs): with a tension between a
/// surface and a point contact the controller's torque, fed to the independent KKT system,
/// gives the same q̈ (so every task acceleration, ẍ = F*) as without it, contact forces whose
/// tension ½ (f_b − f_a)·e_ab is the desired one, and those forces are the predicted ones.
#[test]
fn desired_tensions_are_tracked_without_changing_the_motion() {
    use opspace::control::Tension;
    let mut checked = 0;
    for seed in 0..SEEDS {
        let m = legged_tree(seed);
        if m.frame_id("foot2").is_err() || m.nv < 16 {
            continue;
        }
        let mut rng = Rng::new(2100 + seed);
        let q = m.random_configuration(seed);
        let v = random_v(&m, &mut rng);
        let (fa, fb) = (m.frame_id("foot0").unwrap(), m.frame_id("foot1").unwrap());
        let point = Vec3::new(0.01, -0.02, 0.03);
        let build = |tension: Option<f64>| -> WholeBodyController {
            let cs = vec![
                Contact::new(&m, "foot0", ContactKind::Surface { size: None }, 1e3, None).unwrap(),
                Contact::new(&m, "foot1", ContactKind::Point, 1e3, Some(point)).unwrap(),
            ];
            let task = FrameTask::position(&m, "foot2", Vec3::zeros()).unwrap().with_goal(&[0.1, 0.2, 0.3]).unwrap();
            let mut w = WholeBodyController::new(m.clone(), cs).unwrap().with_task(WholeBodyTask::Frame(task)).unwrap();
            w = w.with_posture(Posture::new(&q, 30.0, 8.0).unwrap()).unwrap();
            w.distribution.margins.min_normal_fraction = -1e9; // no inequality in the way
            if let Some(t) = tension {
                let WholeBodyController { distribution, contacts, .. } = &mut w;
                distribution.set_tensions(contacts, &[Tension { a: 0, b: 1, value: t }]).unwrap();
            }
            w
        };
        let desired = 40.0 * (rng.uniform() - 0.5);
        let (mut c0, mut c1) = (build(None), build(Some(desired)));
        let (mut g0, mut g1) = (vec![0.0; m.nv], vec![0.0; m.nv]);
        if c0.torque(0.0, &q, &v, &mut g0).is_err() || c1.torque(0.0, &q, &v, &mut g1).is_err() {
            continue; // a singular task or supports that do not hold the base on this tree
        }
        let mut d = Data::new(&m);
        kinematics::forward_kinematics_with_velocity(&m, &mut d, &q, &v).unwrap();
        dynamics::crba(&m, &mut d, &q).unwrap();
        let a = d.dynamics.mass_matrix.clone();
        let ea = a.clone().symmetric_eigen().eigenvalues;
        let es = c0.support.support.lambda_inv.clone().symmetric_eigen().eigenvalues;
        if !(ea.min() > 0.0 && es.min() > 0.0) || ea.max() / ea.min() > 1e10 || es.max() / es.min() > 1e8 {
            continue; // a (nearly) massless subtree or (nearly) dependent supports
        }
        dynamics::rnea(&m, &mut d, &q, &v, &vec![0.0; m.nv], None).unwrap();
        let bg = d.dynamics.tau.clone();
        let (qdd0, f0) = constrained_forward_dynamics(&a, &bg, &c0.js, &c0.hs, &g0);
        let (qdd1, f1) = constrained_forward_dynamics(&a, &bg, &c1.js, &c1.hs, &g1);
        let scale = 1.0 + qdd0.amax();
        close(qdd1.as_slice(), qdd0.as_slice(), 1e-6 * scale, &format!("seed {seed}: q̈ unchanged by the tension"));
        let WholeBodyTask::Frame(t) = &c1.tasks[0] else { unreachable!() };
        close((&t.j * &qdd1 + &t.jdot_v).as_slice(), t.fstar.as_slice(), 1e-6, &format!("seed {seed}: ẍ = F* with the tension"));
        close((-&f1).as_slice(), c1.contact_wrenches.as_slice(), 1e-6, &format!("seed {seed}: predicted wrenches"));
        // the tension of the KKT forces (ground on robot = −f): ½ (f_b − f_a)·e_ab
        let pa = kinematics::frame_pose(&m, &d, fa).unwrap().trans;
        let pb = kinematics::frame_pose(&m, &d, fb).unwrap().act_point(&point);
        let e = (pb - pa).normalize();
        let tension = |f: &DVector<f64>| -> f64 { 0.5 * (0..3).map(|k| (-f[6 + k] + f[k]) * e[k]).sum::<f64>() };
        close(&[tension(&f1)], &[desired], 1e-6, &format!("seed {seed}: tension"));
        close(&[c1.distribution.tensions.as_ref().unwrap().measured[0]], &[desired], 1e-9, &format!("seed {seed}: reported tension"));
        assert!((tension(&f0) - desired).abs() > 1e-6 || desired.abs() < 1e-6, "seed {seed}: the default distribution has the desired tension already");
        checked += 1;
    }
    assert!(checked > 10, "only {checked} trees checked");
}
