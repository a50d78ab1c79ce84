//! Identities between independent dynamics algorithms, finite differences and
//! physical laws, on the built-in models, a Panda-like chain and random trees
//! (fixed and floating base).

mod common;

use common::dynamics::*;
use nalgebra::{DMatrix, DVector};
use opspace::dynamics::{self, Tensor3};
use opspace::kinematics::{self, Expressed};
use opspace::rng::Rng;
use opspace::spatial::{Force, Vec3};
use opspace::{Data, Error, Model};

const STATES: usize = 5;

fn states(model: &Model, seed: u64) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut rng = Rng::new(seed);
    (0..STATES)
        .map(|_| {
            let q = model.random_configuration_with(&mut rng);
            let v = random_vec(&mut rng, model.nv, 1.0);
            let a = random_vec(&mut rng, model.nv, 2.0);
            (q, v, a)
        })
        .collect()
}

fn mass_matrix(model: &Model, data: &mut Data, q: &[f64]) -> DMatrix<f64> {
    dynamics::crba(model, data, q).unwrap();
    data.dynamics.mass_matrix.clone()
}

fn random_fext(model: &Model, rng: &mut Rng) -> Vec<Force> {
    (0..model.nbodies())
        .map(|_| Force::new(Vec3::new(rng.normal(), rng.normal(), rng.normal()), Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 3.0))
        .collect()
}

#[test]
fn inverse_then_forward_dynamics_is_identity() {
    for (mi, model) in test_models().iter().enumerate() {
        let mut data = Data::new(model);
        let mut rng = Rng::new(mi as u64);
        for (q, v, a) in states(model, mi as u64) {
            dynamics::rnea(model, &mut data, &q, &v, &a, None).unwrap();
            let tau = data.dynamics.tau.as_slice().to_vec();
            dynamics::aba(model, &mut data, &q, &v, &tau, None).unwrap();
            assert_close(data.dynamics.ddq.as_slice(), &a, 1e-9, &format!("{}: aba(rnea(a))", model.name));
            // with external forces
            let fext = random_fext(model, &mut rng);
            dynamics::rnea(model, &mut data, &q, &v, &a, Some(&fext)).unwrap();
            let tau = data.dynamics.tau.as_slice().to_vec();
            dynamics::aba(model, &mut data, &q, &v, &tau, Some(&fext)).unwrap();
            assert_close(data.dynamics.ddq.as_slice(), &a, 1e-9, &format!("{}: aba(rnea(a, fext), fext)", model.name));
        }
    }
}

#[test]
fn rnea_splits_into_mass_matrix_bias_and_gravity() {
    for (mi, model) in test_models().iter().enumerate() {
        let mut data = Data::new(model);
        let zero = vec![0.0; model.nv];
        for (q, v, a) in states(model, 10 + mi as u64) {
            let am = mass_matrix(model, &mut data, &q);
            dynamics::gravity(model, &mut data, &q).unwrap();
            let g = data.dynamics.g.clone();
            dynamics::coriolis_centrifugal(model, &mut data, &q, &v).unwrap();
            let b = data.dynamics.b.clone();
            // g = RNEA(q, 0, 0)
            dynamics::rnea(model, &mut data, &q, &zero, &zero, None).unwrap();
            assert_close(g.as_slice(), data.dynamics.tau.as_slice(), 1e-12, &format!("{}: gravity pass", model.name));
            // RNEA(q, 0, a) = A a + g
            dynamics::rnea(model, &mut data, &q, &zero, &a, None).unwrap();
            let expect = &am * dv(&a) + &g;
            assert_close(data.dynamics.tau.as_slice(), expect.as_slice(), 1e-10, &format!("{}: rnea(q,0,a) = A a + g", model.name));
            // RNEA(q, v, a) = A a + b + g
            dynamics::rnea(model, &mut data, &q, &v, &a, None).unwrap();
            let expect = &am * dv(&a) + &b + &g;
            assert_close(data.dynamics.tau.as_slice(), expect.as_slice(), 1e-10, &format!("{}: rnea = A a + b + g", model.name));
        }
    }
}

#[test]
fn kinetic_energy_is_half_vt_a_v() {
    for (mi, model) in test_models().iter().enumerate() {
        let mut data = Data::new(model);
        for (q, v, _) in states(model, 20 + mi as u64) {
            let am = mass_matrix(model, &mut data, &q);
            let t = dynamics::kinetic_energy(model, &mut data, &q, &v).unwrap();
            let vv = dv(&v);
            let quad = 0.5 * vv.dot(&(&am * &vv));
            assert!((t - quad).abs() <= 1e-11 * t.abs().max(1.0), "{}: T = {t}, ½vᵀAv = {quad}", model.name);
            assert!(t > 0.0, "{}: kinetic energy {t} not positive", model.name);
        }
    }
}

#[test]
fn crba_equals_explicit_form_and_gravity_equals_explicit_form() {
    for (mi, model) in test_models().iter().enumerate() {
        let mut data = Data::new(model);
        for (q, _, _) in states(model, 30 + mi as u64) {
            let am = mass_matrix(model, &mut data, &q);
            let ae = dynamics::mass_matrix_explicit(model, &mut data, &q).unwrap();
            assert_mat_close(&am, &ae, 1e-11, &format!("{}: CRBA vs explicit A", model.name));
            dynamics::gravity(model, &mut data, &q).unwrap();
            let ge = dynamics::gravity_explicit(model, &mut data, &q).unwrap();
            assert_close(data.dynamics.g.as_slice(), ge.as_slice(), 1e-11, &format!("{}: gravity vs explicit g", model.name));
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_ltdl_solves() {
    for (mi, model) in test_models().iter().enumerate() {
        let mut data = Data::new(model);
        let mut rng = Rng::new(40 + mi as u64);
        for (q, _, _) in states(model, 40 + mi as u64) {
            let am = mass_matrix(model, &mut data, &q);
            assert_eq!(am, am.transpose(), "{}: A not exactly symmetric", model.name);
            let eig = am.clone().symmetric_eigenvalues();
            assert!(eig.min() > 0.0, "{}: A has eigenvalue {}", model.name, eig.min());
            dynamics::factor_mass_matrix(model, &mut data).unwrap();
            for k in 0..model.nv {
                assert!(dynamics::mass_matrix_d(&data, k).unwrap() > 0.0);
            }
            // A x = y by the sparse solve
            let y = random_vec(&mut rng, model.nv, 1.0);
            let mut x = y.clone();
            dynamics::mass_matrix_solve_in_place(model, &data, &mut x).unwrap();
            assert_close((&am * dv(&x)).as_slice(), &y, 1e-11, &format!("{}: A (A⁻¹ y) = y", model.name));
            // the factors reproduce A = Lᵀ D L
            let n = model.nv;
            let h = &data.dynamics.ltdl;
            let l = DMatrix::from_fn(n, n, |i, j| if i == j { 1.0 } else if i > j { h[(i, j)] } else { 0.0 });
            let d = DMatrix::from_fn(n, n, |i, j| if i == j { h[(i, i)] } else { 0.0 });
            assert_mat_close(&(l.transpose() * &d * &l), &am, 1e-12, &format!("{}: Lᵀ D L = A", model.name));
            // L⁻ᵀ and L⁻¹ solves compose to A⁻¹
            let mut z = y.clone();
            dynamics::mass_matrix_lt_solve_in_place(model, &data, &mut z).unwrap();
            for k in 0..n {
                z[k] /= h[(k, k)];
            }
            dynamics::mass_matrix_l_solve_in_place(model, &data, &mut z).unwrap();
            assert_close(&z, &x, 1e-12, "L⁻¹ D⁻¹ L⁻ᵀ = A⁻¹");
            // inverse and matrix solve
            let mut inv = DMatrix::zeros(n, n);
            dynamics::mass_matrix_inverse(model, &data, &mut inv).unwrap();
            assert_mat_close(&(&am * &inv), &DMatrix::identity(n, n), 1e-10, &format!("{}: A A⁻¹ = 1", model.name));
            let mut xm = DMatrix::from_fn(n, 3, |_, _| rng.normal());
            let rhs = xm.clone();
            dynamics::mass_matrix_solve_matrix_in_place(model, &data, &mut xm).unwrap();
            assert_mat_close(&(&am * &xm), &rhs, 1e-10, "A (A⁻¹ X) = X");
            // a view (non-owning storage) works too
            let mut big = DMatrix::from_fn(n + 2, 2, |_, _| rng.normal());
            let orig = big.clone();
            {
                let mut view = big.view_mut((1, 0), (n, 2));
                dynamics::mass_matrix_solve_matrix_in_place(model, &data, &mut view).unwrap();
            }
            assert_mat_close(&(&am * big.rows(1, n)), &orig.rows(1, n).into_owned(), 1e-10, "solve on a view");
            assert_eq!(big.row(0), orig.row(0));
        }
    }
}

/// ∂A/∂q_k by central differences along the tangent direction of dof k.
fn fd_mass_matrix_derivative(model: &Model, data: &mut Data, q: &[f64], k: usize) -> DMatrix<f64> {
    let eps = 1e-6;
    let e = unit(model.nv, k);
    let ap = mass_matrix(model, data, &step(model, q, &e, eps));
    let am = mass_matrix(model, data, &step(model, q, &e, -eps));
    (ap - am) / (2.0 * eps)
}

#[test]
fn mass_matrix_derivatives_match_finite_differences() {
    for (mi, model) in test_models().iter().enumerate() {
        let mut data = Data::new(model);
        for (q, _, _) in states(model, 50 + mi as u64).into_iter().take(2) {
            let da = dynamics::mass_matrix_derivatives(model, &mut data, &q).unwrap();
            for k in 0..model.nv {
                let fd = fd_mass_matrix_derivative(model, &mut data, &q, k);
                let an = DMatrix::from_fn(model.nv, model.nv, |i, j| da[(k, i, j)]);
                assert_mat_close(&an, &fd, 1e-7, &format!("{}: dA/dq_{k}", model.name));
            }
        }
    }
}

fn christoffel_quadratic(b: &Tensor3, v: &[f64]) -> Vec<f64> {
    let n = b.n;
    (0..n).map(|i| (0..n).flat_map(|j| (0..n).map(move |k| (j, k))).map(|(j, k)| b[(i, j, k)] * v[j] * v[k]).sum()).collect()
}

#[test]
fn rnea_bias_equals_christoffel_forms() {
    for (mi, model) in test_models().iter().enumerate() {
        let mut data = Data::new(model);
        for (q, v, _) in states(model, 60 + mi as u64) {
            dynamics::coriolis_centrifugal(model, &mut data, &q, &v).unwrap();
            let b = data.dynamics.b.as_slice().to_vec();
            let chr = dynamics::christoffel_symbols(model, &mut data, &q).unwrap();
            let name = &model.name;
            // symmetric in j, k
            for i in 0..model.nv {
                let m = chr.matrix(i);
                assert_mat_close(&m, &m.transpose(), 1e-14, "b_ijk = b_ikj");
            }
            assert_close(&christoffel_quadratic(&chr, &v), &b, 1e-10, &format!("{name}: Σ b_ijk q̇_j q̇_k = b"));
            let c = dynamics::christoffel_c(&chr);
            let bm = dynamics::christoffel_b(&chr);
            assert_eq!(bm.shape(), (model.nv, model.nv * (model.nv - 1) / 2));
            let sq = DVector::from_iterator(model.nv, v.iter().map(|x| x * x));
            let pairs = dynamics::pair_products(&v).unwrap();
            let notes = c * sq + bm * pairs;
            assert_close(notes.as_slice(), &b, 1e-10, &format!("{name}: C[q̇²] + B[q̇q̇] = b"));
            let cm = dynamics::coriolis_matrix(model, &mut data, &q, &v).unwrap();
            assert_close((cm * dv(&v)).as_slice(), &b, 1e-10, &format!("{name}: C(q, q̇) q̇ = b"));
        }
    }
}

#[test]
fn a_dot_minus_two_c_is_skew_symmetric() {
    let (mut nonzero, mut total) = (0, 0);
    for (mi, model) in test_models().iter().enumerate() {
        let mut data = Data::new(model);
        for (q, v, _) in states(model, 70 + mi as u64).into_iter().take(3) {
            let eps = 1e-6;
            let adot = (mass_matrix(model, &mut data, &step(model, &q, &v, eps)) - mass_matrix(model, &mut data, &step(model, &q, &v, -eps))) / (2.0 * eps);
            let c = dynamics::coriolis_matrix(model, &mut data, &q, &v).unwrap();
            let n = adot - 2.0 * c;
            let sym = (&n + n.transpose()) * 0.5;
            let scale = n.amax().max(1.0);
            assert!(sym.amax() <= 1e-7 * scale, "{}: Ȧ − 2C symmetric part {:e} (scale {scale})", model.name, sym.amax());
            if n.amax() > 1e-6 {
                nonzero += 1;
            }
            total += 1;
        }
    }
    // the check has teeth: Ȧ − 2C is not zero on most states
    assert!(nonzero * 4 > total * 3, "Ȧ − 2C vanishes on {} of {total} states", total - nonzero);
}

#[test]
fn gravity_is_gradient_of_potential_energy() {
    for (mi, model) in test_models().iter().enumerate() {
        let mut data = Data::new(model);
        for (q, _, _) in states(model, 80 + mi as u64).into_iter().take(3) {
            dynamics::gravity(model, &mut data, &q).unwrap();
            let g = data.dynamics.g.as_slice().to_vec();
            let eps = 1e-6;
            let fd: Vec<f64> = (0..model.nv)
                .map(|k| {
                    let e = unit(model.nv, k);
                    let vp = dynamics::potential_energy(model, &mut data, &step(model, &q, &e, eps)).unwrap();
                    let vm = dynamics::potential_energy(model, &mut data, &step(model, &q, &e, -eps)).unwrap();
                    (vp - vm) / (2.0 * eps)
                })
                .collect();
            assert_close(&g, &fd, 1e-7, &format!("{}: g = ∂V/∂q", model.name));
        }
    }
}

#[test]
fn external_forces_enter_as_minus_jacobian_transpose() {
    for (mi, model) in test_models().iter().enumerate() {
        let mut data = Data::new(model);
        let mut rng = Rng::new(90 + mi as u64);
        for (q, v, a) in states(model, 90 + mi as u64).into_iter().take(2) {
            let fext = random_fext(model, &mut rng);
            dynamics::rnea(model, &mut data, &q, &v, &a, None).unwrap();
            let tau0 = data.dynamics.tau.clone();
            dynamics::rnea(model, &mut data, &q, &v, &a, Some(&fext)).unwrap();
            let tau1 = data.dynamics.tau.clone();
            // −Σ J_bᵀ f_b with each body's world Jacobian at its origin
            kinematics::forward_kinematics(model, &mut data, &q).unwrap();
            let mut expect = DVector::zeros(model.nv);
            let mut j = DMatrix::zeros(6, model.nv);
            for (b, f) in fext.iter().enumerate() {
                let fid = model.frame_id(&model.body_names[b]).unwrap();
                let origin = model.frames[fid].placement.inv_act_point(&Vec3::zeros());
                kinematics::frame_jacobian(model, &data, fid, &origin, Expressed::World, &mut j).unwrap();
                let r = data.kinematics.o_m_i[b].rot;
                let w = nalgebra::Vector6::from_iterator((r * f.lin).iter().chain((r * f.ang).iter()).copied());
                expect -= j.transpose() * w;
            }
            assert_close((tau1 - &tau0).as_slice(), expect.as_slice(), 1e-10, &format!("{}: fext virtual work", model.name));

            // a world force at a world point, converted by body_force_from_world
            let b = model.nbodies() - 1;
            let fid = model.frame_id(&model.body_names[b]).unwrap();
            let p_local = Vec3::new(0.1, -0.2, 0.3);
            let p_world = data.kinematics.o_m_i[b].act_point(&p_local);
            let force = Vec3::new(1.0, -2.0, 0.5);
            let mut fe = vec![Force::zero(); model.nbodies()];
            fe[b] = dynamics::body_force_from_world(model, &data, b, &p_world, &force, &Vec3::zeros()).unwrap();
            dynamics::rnea(model, &mut data, &q, &v, &a, Some(&fe)).unwrap();
            let point_in_frame = model.frames[fid].placement.inv_act_point(&p_local);
            kinematics::frame_jacobian(model, &data, fid, &point_in_frame, Expressed::World, &mut j).unwrap();
            let expect = &tau0 - j.rows(0, 3).transpose() * force;
            assert_close(data.dynamics.tau.as_slice(), expect.as_slice(), 1e-10, "force at a point");
        }
    }
}

#[test]
fn crba_and_aba_leave_forward_kinematics_consistent() {
    let model = panda_like();
    let mut data = Data::new(&model);
    let mut reference = Data::new(&model);
    let q = model.random_configuration(3);
    kinematics::forward_kinematics(&model, &mut reference, &q).unwrap();
    dynamics::crba(&model, &mut data, &q).unwrap();
    assert_eq!(data.kinematics.o_m_i, reference.kinematics.o_m_i);
    assert_eq!(data.kinematics.li_m_i, reference.kinematics.li_m_i);
    let mut data = Data::new(&model);
    dynamics::aba(&model, &mut data, &q, &vec![0.1; 7], &vec![0.0; 7], None).unwrap();
    assert_eq!(data.kinematics.o_m_i, reference.kinematics.o_m_i);
}

#[test]
fn bad_input_gets_specific_errors() {
    let model = panda_like();
    let mut data = Data::new(&model);
    let q = model.neutral();
    let v = vec![0.0; 7];
    let short = vec![0.0; 6];
    let is_shape = |e: Error, what: &str| matches!(&e, Error::Shape { what: w, .. } if w == what) || panic!("expected a shape error for {what}, got {e:?}");
    is_shape(dynamics::rnea(&model, &mut data, &short, &v, &v, None).unwrap_err(), "q");
    is_shape(dynamics::rnea(&model, &mut data, &q, &short, &v, None).unwrap_err(), "v");
    is_shape(dynamics::rnea(&model, &mut data, &q, &v, &short, None).unwrap_err(), "a");
    is_shape(dynamics::aba(&model, &mut data, &q, &v, &short, None).unwrap_err(), "tau");
    is_shape(dynamics::crba(&model, &mut data, &short).unwrap_err(), "q");
    is_shape(dynamics::gravity(&model, &mut data, &short).unwrap_err(), "q");
    is_shape(dynamics::coriolis_centrifugal(&model, &mut data, &q, &short).unwrap_err(), "v");
    is_shape(dynamics::kinetic_energy(&model, &mut data, &q, &short).unwrap_err(), "v");
    is_shape(dynamics::potential_energy(&model, &mut data, &short).unwrap_err(), "q");
    is_shape(dynamics::rnea(&model, &mut data, &q, &v, &v, Some(&[Force::zero(); 3])).unwrap_err(), "f_ext");
    is_shape(dynamics::aba(&model, &mut data, &q, &v, &v, Some(&[Force::zero(); 8])).unwrap_err(), "f_ext");

    let mut bad = q.clone();
    bad[2] = f64::NAN;
    let nonfinite = |e: Error, what: &str, idx: usize| match &e {
        Error::NonFinite { what: w, index, .. } if w == what && *index == idx => {}
        _ => panic!("expected a non-finite error for {what}[{idx}], got {e:?}"),
    };
    nonfinite(dynamics::rnea(&model, &mut data, &bad, &v, &v, None).unwrap_err(), "q", 2);
    nonfinite(dynamics::crba(&model, &mut data, &bad).unwrap_err(), "q", 2);
    nonfinite(dynamics::gravity(&model, &mut data, &bad).unwrap_err(), "q", 2);
    let mut badv = v.clone();
    badv[5] = f64::INFINITY;
    nonfinite(dynamics::rnea(&model, &mut data, &q, &badv, &v, None).unwrap_err(), "v", 5);
    nonfinite(dynamics::rnea(&model, &mut data, &q, &v, &badv, None).unwrap_err(), "a", 5);
    nonfinite(dynamics::aba(&model, &mut data, &q, &v, &badv, None).unwrap_err(), "tau", 5);
    nonfinite(dynamics::aba(&model, &mut data, &q, &badv, &v, None).unwrap_err(), "v", 5);
    let mut fe = vec![Force::zero(); model.nbodies()];
    fe[3].lin.y = f64::NEG_INFINITY;
    nonfinite(dynamics::rnea(&model, &mut data, &q, &v, &v, Some(&fe)).unwrap_err(), "f_ext", 3 * 6 + 1);
    nonfinite(dynamics::aba(&model, &mut data, &q, &v, &v, Some(&fe)).unwrap_err(), "f_ext", 3 * 6 + 1);

    // a solve before the factorization of the current A
    let mut x = vec![1.0; 7];
    let fresh = Data::new(&model);
    assert!(matches!(dynamics::mass_matrix_solve_in_place(&model, &fresh, &mut x), Err(Error::InvalidArgument { .. })));
    dynamics::crba(&model, &mut data, &q).unwrap();
    dynamics::factor_mass_matrix(&model, &mut data).unwrap();
    dynamics::crba(&model, &mut data, &q).unwrap();
    assert!(matches!(dynamics::mass_matrix_solve_in_place(&model, &data, &mut x), Err(Error::InvalidArgument { .. })), "crba invalidates the factors");
    dynamics::factor_mass_matrix(&model, &mut data).unwrap();
    is_shape(dynamics::mass_matrix_solve_in_place(&model, &data, &mut [0.0; 3]).unwrap_err(), "x");
    assert!(matches!(dynamics::mass_matrix_d(&data, 7), Err(Error::InvalidArgument { .. })));
    let mut wrong = DMatrix::zeros(6, 6);
    is_shape(dynamics::mass_matrix_inverse(&model, &data, &mut wrong).unwrap_err(), "out");
    assert!(matches!(dynamics::body_force_from_world(&model, &data, 99, &Vec3::zeros(), &Vec3::zeros(), &Vec3::zeros()), Err(Error::InvalidArgument { .. })));
}

#[test]
fn massless_subtree_on_a_joint_is_reported_singular() {
    use opspace::model::{JointKind, JointSpec, LinkSpec, ModelBuilder};
    use opspace::spatial::{Inertia, Transform};
    let mut b = ModelBuilder::new("massless_tip");
    b.link(LinkSpec::new("base", Inertia::zero()))
        .link(LinkSpec::new("l1", random_inertia(&mut Rng::new(1))))
        .link(LinkSpec::new("tip", Inertia::zero()));
    b.joint(JointSpec::new("j1", JointKind::Revolute { axis: Vec3::z() }, "base", "l1", Transform::identity()))
        .joint(JointSpec::new("j2", JointKind::Prismatic { axis: Vec3::x() }, "l1", "tip", Transform::identity()));
    let model = b.build().unwrap();
    let mut data = Data::new(&model);
    let q = model.neutral();
    dynamics::crba(&model, &mut data, &q).unwrap();
    assert!(matches!(dynamics::factor_mass_matrix(&model, &mut data), Err(Error::Singular(_))));
    assert!(matches!(dynamics::aba(&model, &mut data, &q, &[0.0; 2], &[0.0; 2], None), Err(Error::Singular(_))));
}
