//! Λ, μ, p, J̄, N against dense references (explicit inverse of A, built only
//! here), the notes' closed forms, the identities they must satisfy, and the
//! singularity treatments.

mod common;

use common::control::*;
use nalgebra::{DMatrix, DVector};
use opspace::io::models;
use opspace::dynamics::Ltdl;
use opspace::task::dynamics::{self as osd, Regularization, TaskDynamics};
use opspace::rng::Rng;
use opspace::{Error, Model};

struct Reference {
    lambda: DMatrix<f64>,
    jbar: DMatrix<f64>,
    mu: DVector<f64>,
    p: DVector<f64>,
    n: DMatrix<f64>,
}

fn reference(a: &DMatrix<f64>, j: &DMatrix<f64>, h: &DVector<f64>, b: &DVector<f64>, g: &DVector<f64>) -> Reference {
    let ainv = a.clone().try_inverse().unwrap();
    let lambda = (j * &ainv * j.transpose()).try_inverse().unwrap();
    let jbar = &ainv * j.transpose() * &lambda;
    let mu = jbar.transpose() * b - &lambda * h;
    let p = jbar.transpose() * g;
    let n = DMatrix::identity(a.nrows(), a.nrows()) - &jbar * j;
    Reference { lambda, jbar, mu, p, n }
}

fn compute(model: &Model, a: &DMatrix<f64>, j: &DMatrix<f64>, h: &DVector<f64>, b: &DVector<f64>, g: &DVector<f64>) -> TaskDynamics {
    let mut f = Ltdl::new(model);
    f.factorize(a).unwrap();
    let mut out = TaskDynamics::new(j.nrows(), model.nv);
    let st = osd::task_dynamics(&f.view(), j, h.as_slice(), b.as_slice(), g.as_slice(), Regularization::None, &mut out)
        .unwrap_or_else(|e| panic!("{}: {e}; J = {j}", model.name));
    assert!(!st.applied);
    out
}

fn check_against_reference(model: &Model, q: &[f64], j: &DMatrix<f64>, rng: &mut Rng, tol: f64) {
    let n = model.nv;
    let a = mass_matrix_explicit(model, q);
    let (h, b, g) = (random_vector(rng, j.nrows()), random_vector(rng, n), random_vector(rng, n));
    let r = reference(&a, j, &h, &b, &g);
    let out = compute(model, &a, j, &h, &b, &g);
    // the references carry round-off ~ κ(Λ⁻¹) ε: scale the tolerance by the conditioning
    let ev = (j * a.clone().try_inverse().unwrap() * j.transpose()).symmetric_eigenvalues();
    let kappa = ev.max() / ev.min();
    let tol = tol * (kappa / 100.0).max(1.0);
    let scale = r.lambda.abs().max();
    assert!(rel_err(&out.lambda, &r.lambda) < tol * scale.max(1.0), "{}: Λ {:e}", model.name, rel_err(&out.lambda, &r.lambda));
    assert!(rel_err(&out.jbar, &r.jbar) < tol * scale.max(1.0), "{}: J̄ {:e} scale {scale:e} m {}", model.name, rel_err(&out.jbar, &r.jbar), j.nrows());
    assert!(rel_err(&out.nullspace, &r.n) < tol * scale.max(1.0), "{}: N {:e} κ {kappa:e}", model.name, rel_err(&out.nullspace, &r.n));
    let mu = DMatrix::from_column_slice(j.nrows(), 1, out.mu.as_slice());
    let p = DMatrix::from_column_slice(j.nrows(), 1, out.p.as_slice());
    assert!(rel_err(&mu, &DMatrix::from_column_slice(j.nrows(), 1, r.mu.as_slice())) < tol * scale.max(1.0), "{}: μ", model.name);
    assert!(rel_err(&p, &DMatrix::from_column_slice(j.nrows(), 1, r.p.as_slice())) < tol * scale.max(1.0), "{}: p", model.name);
    // Λ⁻¹ from the factorization equals J A⁻¹ Jᵀ
    let li = j * a.clone().try_inverse().unwrap() * j.transpose();
    assert!(rel_err(&out.lambda_inv, &li) < tol);
}

#[test]
fn lambda_mu_p_match_dense_references_on_random_states() {
    let mut rng = Rng::new(11);
    let arm = arm7(1);
    let tree = floating_tree(2);
    let p2r = models::load("planar_2r").unwrap();
    for s in 0..20 {
        // 7-dof, full 6-D task (redundant), position only (3 rows), a stack of two frames
        let q = arm.random_configuration(s);
        let j = jacobian(&arm, &q, "ee");
        check_against_reference(&arm, &q, &j, &mut rng, 1e-9);
        check_against_reference(&arm, &q, &j.rows(0, 3).into_owned(), &mut rng, 1e-9);
        let j4 = jacobian(&arm, &q, "link5");
        let mut stack = DMatrix::zeros(6, arm.nv);
        stack.rows_mut(0, 3).copy_from(&j.rows(0, 3));
        stack.rows_mut(3, 3).copy_from(&j4.rows(0, 3));
        // (a stack of two points loses rank on a set of configurations: keep the regular ones)
        if stack.clone().svd(false, false).singular_values.min() > 1e-2 {
            check_against_reference(&arm, &q, &stack, &mut rng, 1e-9);
        }
        // floating tree: one tip (6-D), and both tips' positions stacked
        let q = tree.random_configuration(s);
        let jl = jacobian(&tree, &q, "left");
        let jr = jacobian(&tree, &q, "right");
        check_against_reference(&tree, &q, &jl, &mut rng, 1e-9);
        let mut both = DMatrix::zeros(6, tree.nv);
        both.rows_mut(0, 3).copy_from(&jl.rows(0, 3));
        both.rows_mut(3, 3).copy_from(&jr.rows(0, 3));
        check_against_reference(&tree, &q, &both, &mut rng, 1e-9);
        // planar 2R, the two position rows in the plane (non-redundant), away from q2 = 0
        let mut q = p2r.random_configuration(s);
        if q[1].abs() < 0.2 {
            q[1] = 0.5;
        }
        let j = jacobian(&p2r, &q, "ee").rows(0, 2).into_owned();
        check_against_reference(&p2r, &q, &j, &mut rng, 1e-9);
    }
}

#[test]
fn non_redundant_task_gives_the_notes_inverse_forms() {
    // Λ = J⁻ᵀ A J⁻¹, μ = J⁻ᵀ b − Λ h, p = J⁻ᵀ g for a square J
    let model = models::load("planar_2r").unwrap();
    let mut rng = Rng::new(4);
    for s in 0..10 {
        let mut q = model.random_configuration(s);
        q[1] = 0.3 + q[1].abs();
        let a = mass_matrix_explicit(&model, &q);
        let j = jacobian(&model, &q, "ee").rows(0, 2).into_owned();
        let (h, b, g) = (random_vector(&mut rng, 2), random_vector(&mut rng, 2), random_vector(&mut rng, 2));
        let jinv = j.clone().try_inverse().unwrap();
        let out = compute(&model, &a, &j, &h, &b, &g);
        let lambda = jinv.transpose() * &a * &jinv;
        assert!(rel_err(&out.lambda, &lambda) < 1e-11);
        let mu = jinv.transpose() * &b - &lambda * &h;
        let p = jinv.transpose() * &g;
        assert!((&out.mu - mu).abs().max() < 1e-10 && (&out.p - p).abs().max() < 1e-10);
        // non-redundant: the dynamically consistent inverse is J⁻¹ and N = 0
        assert!(rel_err(&out.jbar, &jinv) < 1e-10);
        assert!(out.nullspace.abs().max() < 1e-10);
    }
}

#[test]
fn rp_arm_lambda_equals_the_notes_closed_form() {
    let model = models::rp_arm().unwrap();
    // link 1: m1 = 2, l1 = 0.3, I1zz = 0.05; link 2: m2 = 1.5, I2zz = 0.02 (see io::models::rp_arm)
    let (m1, l1, i1, m2, i2) = (2.0, 0.3, 0.05, 1.5, 0.02);
    for &(q1, d2) in &[(0.3, 0.5), (-1.2, 1.1), (2.5, 0.2), (0.0, 1.7)] {
        let q = [q1, d2];
        let a = mass_matrix_explicit(&model, &q);
        let j = jacobian(&model, &q, "ee").rows(0, 2).into_owned();
        let z = DVector::zeros(2);
        let out = compute(&model, &a, &j, &z, &z, &z);
        let mp = (i1 + i2 + m1 * l1 * l1) / (d2 * d2);
        let (s1, c1) = (q1 as f64).sin_cos();
        let closed = DMatrix::from_row_slice(2, 2, &[m2 + mp * s1 * s1, -mp * s1 * c1, -mp * s1 * c1, m2 + mp * c1 * c1]);
        assert!(rel_err(&out.lambda, &closed) < 1e-12, "{}", out.lambda);
    }
}

#[test]
fn dynamically_consistent_inverse_and_projector_identities() {
    let model = arm7(3);
    let mut rng = Rng::new(9);
    for s in 0..10 {
        let q = model.random_configuration(100 + s);
        let a = mass_matrix_explicit(&model, &q);
        let j = jacobian(&model, &q, "ee");
        let z6 = DVector::zeros(6);
        let z7 = DVector::zeros(7);
        let out = compute(&model, &a, &j, &z6, &z7, &z7);
        let n = &out.nullspace;
        let i6 = DMatrix::identity(6, 6);
        assert!((&j * &out.jbar - &i6).abs().max() < 1e-10, "J J̄ = I");
        assert!((&j * n).abs().max() < 1e-10, "J N = 0");
        assert!((n * n - n).abs().max() < 1e-10, "N² = N");
        let ainv = a.clone().try_inverse().unwrap();
        assert!((n * &ainv - &ainv * n.transpose()).abs().max() < 1e-9, "N A⁻¹ = A⁻¹ Nᵀ");
        // a nullspace torque produces no task acceleration: J A⁻¹ Nᵀ Γ0 = 0
        let g0 = random_vector(&mut rng, 7);
        assert!((&j * &ainv * n.transpose() * g0).abs().max() < 1e-9);
        // solve_a agrees with the dense inverse
        let x = random_vector(&mut rng, 7);
        let mut f = Ltdl::new(&model);
        f.factorize(&a).unwrap();
        let mut y = vec![0.0; 7];
        osd::solve_a(&f.view(), x.as_slice(), &mut y).unwrap();
        assert!((DVector::from_vec(y) - &ainv * x).abs().max() < 1e-9);
    }
}

#[test]
fn singular_task_is_refused_damped_or_truncated_with_a_flag() {
    // planar 2R stretched out (q2 = 0): the radial direction is singular
    let model = models::load("planar_2r").unwrap();
    let q = [0.4, 0.0];
    let a = mass_matrix_explicit(&model, &q);
    let j = jacobian(&model, &q, "ee").rows(0, 2).into_owned();
    let mut f = Ltdl::new(&model);
    f.factorize(&a).unwrap();
    let z = [0.0; 2];
    let mut out = TaskDynamics::new(2, 2);
    let e = osd::task_dynamics(&f.view(), &j, &z, &z, &z, Regularization::None, &mut out);
    assert!(matches!(e, Err(Error::Singular(_))), "{e:?}");

    // thresholds and k are relative to the largest eigenvalue λ_max of Λ⁻¹ (one unit group:
    // the equilibrated Λ⁻¹ is Λ⁻¹/mean(diag), whose ratios are those of Λ⁻¹)
    let k = 0.05;
    let ainv = a.clone().try_inverse().unwrap();
    let li = &j * &ainv * j.transpose();
    let e = li.clone().symmetric_eigen();
    let (lmin, lmax) = (e.eigenvalues.min().max(0.0), e.eigenvalues.max());
    let st = osd::task_dynamics(&f.view(), &j, &z, &z, &z, Regularization::Damped { threshold: 1e-3, k }, &mut out).unwrap();
    assert!(st.applied && out.status.applied && st.singular == 1);
    let k_e = k * lmax * (1.0 - (lmin / lmax / 1e-3).powi(2));
    let damped = (&li + DMatrix::identity(2, 2) * k_e).try_inverse().unwrap();
    assert!(rel_err(&out.lambda, &damped) < 1e-10, "{}", rel_err(&out.lambda, &damped));
    assert!(out.lambda.symmetric_eigenvalues().max() <= 1.0 / (k * lmax) * (1.0 + 1e-9), "bounded by 1/(k λ_max)");

    let st = osd::task_dynamics(&f.view(), &j, &z, &z, &z, Regularization::Truncated { threshold: 1e-6 }, &mut out).unwrap();
    assert!(st.applied && st.dropped == 1);
    let mut trunc = DMatrix::zeros(2, 2);
    for i in 0..2 {
        if e.eigenvalues[i] >= 1e-6 * lmax {
            let u = e.eigenvectors.column(i);
            trunc += u * u.transpose() / e.eigenvalues[i];
        }
    }
    assert!(rel_err(&out.lambda, &trunc) < 1e-9);
    // the truncated and the blended Λ exert nothing along the singular (radial) direction,
    // and the blend reports it
    let radial = nalgebra::Vector2::new(0.4f64.cos(), 0.4f64.sin());
    let rl = DMatrix::from_column_slice(2, 1, radial.as_slice());
    assert!((&out.lambda * &rl).abs().max() < 1e-8);
    let st = osd::task_dynamics(&f.view(), &j, &z, &z, &z, Regularization::default(), &mut out).unwrap();
    assert!(st.applied && st.dropped == 1 && st.singular == 1);
    assert!(rel_err(&out.lambda, &trunc) < 1e-9, "below the lower threshold the blend is the truncation");
    let u = out.treatment.directions.column(0);
    assert!((u.dot(&radial).abs() - 1.0).abs() < 1e-9, "the reported direction is the radial one: {u}");
    assert!(out.treatment.ratios[0] < 1e-15 && out.treatment.weights[0] == 0.0);

    // far from the singularity the bounded options change nothing and say so
    let q = [0.4, 1.2];
    let a = mass_matrix_explicit(&model, &q);
    let j = jacobian(&model, &q, "ee").rows(0, 2).into_owned();
    f.factorize(&a).unwrap();
    let exact = {
        let ainv = a.clone().try_inverse().unwrap();
        (&j * ainv * j.transpose()).try_inverse().unwrap()
    };
    for reg in [Regularization::Damped { threshold: 1e-3, k }, Regularization::Truncated { threshold: 1e-6 }, Regularization::default()] {
        let st = osd::task_dynamics(&f.view(), &j, &z, &z, &z, reg, &mut out).unwrap();
        assert!(!st.applied && st.singular == 0);
        assert!(rel_err(&out.lambda, &exact) < 1e-10);
    }
}

/// The blend between its thresholds, against a dense reference (eigen-decomposition of Λ⁻¹
/// and the smoothstep written out), along a sweep of the 2R's elbow towards the stretched
/// configuration: Λ changes continuously, the weight falls monotonically from 1 to 0, and the
/// force of a unit acceleration along the singular direction, projected to torques, stays
/// bounded (it grows as 1/√r without the treatment).
#[test]
fn the_blend_is_smooth_and_bounds_the_singular_force() {
    let model = models::load("planar_2r").unwrap();
    let (lower, upper) = (osd::BLEND_LOWER, osd::BLEND_UPPER);
    let mut f = Ltdl::new(&model);
    let mut out = TaskDynamics::new(2, 2);
    let z = [0.0; 2];
    let (mut prev_w, mut prev_lambda): (f64, Option<DMatrix<f64>>) = (1.0, None);
    let (mut worst_torque, mut worst_plain, mut scale) = (0.0f64, 0.0f64, 0.0f64);
    let mut q2 = 0.2;
    while q2 > 1e-3 {
        let q = [0.4, q2];
        let a = mass_matrix_explicit(&model, &q);
        let j = jacobian(&model, &q, "ee").rows(0, 2).into_owned();
        f.factorize(&a).unwrap();
        let st = osd::task_dynamics(&f.view(), &j, &z, &z, &z, Regularization::default(), &mut out).unwrap();
        let li = &j * a.clone().try_inverse().unwrap() * j.transpose();
        let e = li.clone().symmetric_eigen();
        let lmax = e.eigenvalues.max();
        let mut blended = DMatrix::zeros(2, 2);
        let mut w_min = 1.0f64;
        for i in 0..2 {
            let r = e.eigenvalues[i] / lmax;
            let w = if r >= upper { 1.0 } else if r <= lower { 0.0 } else {
                let t = (r / lower).ln() / (upper / lower).ln();
                3.0 * t * t - 2.0 * t * t * t
            };
            w_min = w_min.min(w);
            if w > 0.0 {
                let u = e.eigenvectors.column(i);
                blended += u * u.transpose() * (w / e.eigenvalues[i]);
            }
        }
        assert!(rel_err(&out.lambda, &blended) < 1e-9, "q2 = {q2}: {}", rel_err(&out.lambda, &blended));
        assert_eq!(st.applied, w_min < 1.0);
        assert!(w_min <= prev_w + 1e-12, "the weight falls monotonically");
        scale = scale.max(out.lambda.abs().max());
        if let Some(p) = &prev_lambda {
            // a 0.5 % step in q2 changes Λ by a few % of the largest Λ of the sweep (the
            // blend's steepest part, where its weight starts to rise, is ≈ 2 %); a hard cut
            // at the threshold (truncation) changes it by 100 %
            let jump = (&out.lambda - p).abs().max() / scale;
            assert!(jump < 0.05, "q2 = {q2}: jump {jump}");
        }
        // Jᵀ Λ a for a unit acceleration a along the weakest direction
        let u = e.eigenvectors.column(if e.eigenvalues[0] < e.eigenvalues[1] { 0 } else { 1 }).into_owned();
        worst_torque = worst_torque.max((j.transpose() * &out.lambda * &u).norm());
        worst_plain = worst_plain.max((j.transpose() * li.clone().try_inverse().unwrap() * &u).norm());
        prev_w = w_min;
        prev_lambda = Some(out.lambda.clone());
        q2 *= 0.995;
    }
    assert!(prev_w == 0.0, "the sweep ends below the lower threshold");
    // bounded by the torque at the ratio `lower` (≈ 1/√lower times the regular one), while the
    // untreated torque keeps growing as 1/q2
    println!("max |Jᵀ Λ u|: blended {worst_torque:.3}, untreated {worst_plain:.3}");
    assert!(worst_torque < 0.2 * worst_plain, "{worst_torque} vs {worst_plain}");
}

#[test]
fn bad_inputs_give_specific_errors() {
    let model = arm7(5);
    let q = model.neutral();
    let a = mass_matrix_explicit(&model, &q);
    let mut f = Ltdl::new(&model);
    f.factorize(&a).unwrap();
    let mut out = TaskDynamics::new(6, 7);
    let z6 = [0.0; 6];
    let z7 = [0.0; 7];
    let wrong = DMatrix::zeros(6, 6);
    assert!(matches!(osd::task_dynamics(&f.view(), &wrong, &z6, &z7, &z7, Regularization::None, &mut out), Err(Error::Shape { .. })));
    let mut j = jacobian(&model, &q, "ee");
    j[(2, 3)] = f64::NAN;
    assert!(matches!(osd::task_dynamics(&f.view(), &j, &z6, &z7, &z7, Regularization::None, &mut out), Err(Error::NonFinite { .. })));
    let j = jacobian(&model, &q, "ee");
    assert!(matches!(osd::task_dynamics(&f.view(), &j, &z6[..5], &z7, &z7, Regularization::None, &mut out), Err(Error::Shape { .. })));
    let bad = Regularization::Damped { threshold: 1e-3, k: -1.0 };
    assert!(matches!(osd::task_dynamics(&f.view(), &j, &z6, &z7, &z7, bad, &mut out), Err(Error::InvalidArgument { .. })));
    let mut nanb = z7;
    nanb[0] = f64::INFINITY;
    assert!(matches!(osd::task_dynamics(&f.view(), &j, &z6, &nanb, &z7, Regularization::None, &mut out), Err(Error::NonFinite { .. })));
    // a workspace made for another task dimension
    let mut out3 = TaskDynamics::new(3, 7);
    assert!(matches!(osd::task_dynamics(&f.view(), &j, &z6, &z7, &z7, Regularization::None, &mut out3), Err(Error::Shape { .. })));
    // a matrix that is not positive definite cannot be factored
    let mut notpd = a.clone();
    notpd[(6, 6)] = -1.0;
    assert!(matches!(f.factorize(&notpd), Err(Error::Singular(_))));
}

#[test]
fn a_non_finite_task_jacobian_entry_is_named_wherever_it_is() {
    // (the finiteness check sums in four lanes and a remainder: every position, every kind)
    let model = arm7(5);
    let q = model.neutral();
    let mut f = Ltdl::new(&model);
    f.factorize(&mass_matrix_explicit(&model, &q)).unwrap();
    let (z6, z7) = ([0.0; 6], [0.0; 7]);
    let mut out = TaskDynamics::new(6, 7);
    let j0 = jacobian(&model, &q, "ee");
    assert!(osd::task_dynamics(&f.view(), &j0, &z6, &z7, &z7, Regularization::None, &mut out).is_ok());
    for index in 0..42 {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut j = j0.clone();
            j[index] = bad;
            match osd::task_dynamics(&f.view(), &j, &z6, &z7, &z7, Regularization::None, &mut out) {
                Err(Error::NonFinite { index: i, .. }) => assert_eq!(i, index),
                other => panic!("J[{index}] = {bad}: {other:?}"),
            }
        }
    }
}

#[test]
fn model_task_dynamics_uses_the_models_own_a_b_g() {
    // against the dense reference with A from the explicit form, b and g from RNEA
    let model = models::load("panda").unwrap();
    let mut data = opspace::Data::new(&model);
    let mut rng = Rng::new(77);
    for s in 0..5 {
        let q = model.random_configuration(s);
        let v: Vec<f64> = (0..7).map(|_| rng.normal()).collect();
        let ee = model.frame_id("ee").unwrap();
        osd::model_task_dynamics(&model, &mut data, &q, &v, osd::TaskSpec::Frame(ee), Regularization::None).unwrap();
        let a = mass_matrix_explicit(&model, &q);
        let j = jacobian(&model, &q, "ee");
        let mut d2 = opspace::Data::new(&model);
        opspace::kinematics::forward_kinematics_with_velocity(&model, &mut d2, &q, &v).unwrap();
        let h = opspace::kinematics::frame_jacobian_dot_times_v(&model, &d2, ee, &opspace::spatial::Vec3::zeros(), opspace::kinematics::Expressed::World).unwrap();
        let h = DVector::from_column_slice(h.as_slice());
        opspace::dynamics::gravity(&model, &mut d2, &q).unwrap();
        let g = d2.dynamics.g.clone();
        opspace::dynamics::coriolis_centrifugal(&model, &mut d2, &q, &v).unwrap();
        let b = d2.dynamics.b.clone();
        let r = reference(&a, &j, &h, &b, &g);
        let t = &data.task.task;
        assert!(rel_err(&t.lambda, &r.lambda) < 1e-9);
        assert!((&t.mu - &r.mu).abs().max() < 1e-9 * r.lambda.abs().max().max(1.0) * (1.0 + r.mu.abs().max()));
        assert!((&t.p - &r.p).abs().max() < 1e-9 * (1.0 + r.p.abs().max()));
        // the Jacobian form gives the same with the same J and J̇q̇
        let jd = j.rows(0, 3).into_owned();
        osd::model_task_dynamics(&model, &mut data, &q, &v, osd::TaskSpec::Jacobian { j: &jd, jdot_v: &h.as_slice()[..3] }, Regularization::None).unwrap();
        assert_eq!(data.task.task.m, 3);
        let r3 = reference(&a, &jd, &DVector::from_column_slice(&h.as_slice()[..3]), &b, &g);
        assert!(rel_err(&data.task.task.lambda, &r3.lambda) < 1e-9);
    }
}
