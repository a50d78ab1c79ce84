//! Tests of the treated inverses ([`super::treated_spd_inverse`], [`super::treated_spd_apply`])
//! and of the regular case's proofs.

use super::*;
use crate::rng::Rng;

const GROUPS: [u8; 6] = [0, 0, 0, 1, 1, 1];
const TREATMENTS: [SpdTreatment; 3] = [
    SpdTreatment::Blended { lower: 1e-4, upper: 1e-3 },
    SpdTreatment::Damped { threshold: 1e-3, k: 1e-3 },
    SpdTreatment::Truncated { threshold: 1e-3 },
];

/// Q diag(d) Qᵀ with random orthogonal Q.
fn with_spectrum(rng: &mut Rng, d: &[f64]) -> DMatrix<f64> {
    let m = d.len();
    let q = DMatrix::from_fn(m, m, |_, _| rng.normal()).qr().q();
    &q * DMatrix::from_diagonal(&DVector::from_column_slice(d)) * q.transpose()
}

/// The eigen path on the same equilibrated C as `treated_spd_inverse` (which leaves
/// `ws.c` and `ws.scale` as they were when it returns).
fn full_path(t: SpdTreatment, ws: &mut SpdTreatmentWork) -> (DMatrix<f64>, SpdTreatmentReport) {
    let m = ws.c.nrows();
    let mut out = DMatrix::zeros(m, m);
    let r = treat_by_eigen(t, ws, &mut out).unwrap();
    (out, r)
}

#[test]
fn quick_path_equals_full_path_where_it_is_taken() {
    let mut rng = Rng::new(11);
    let mut quick = 0;
    for case in 0..400 {
        // smallest ratio from 1 down to 10⁻⁴ (both sides of the threshold), unequal groups
        let smallest = 10f64.powf(-4.0 * (case as f64 / 400.0));
        let d: Vec<f64> = (0..6).map(|i| if i == 0 { 1.0 } else if i == 5 { smallest } else { smallest.powf(rng.uniform()) }).collect();
        let mut m = with_spectrum(&mut rng, &d);
        let g = DMatrix::from_diagonal(&DVector::from_fn(6, |i, _| if i < 3 { 1.0 } else { 30.0 }));
        m = &g * m * &g;
        for t in TREATMENTS {
            let mut ws = SpdTreatmentWork::new(6);
            let mut out = DMatrix::zeros(6, 6);
            let r = treated_spd_inverse(&m, None, &GROUPS, t, &mut ws, &mut out).unwrap();
            if r.min_ratio.is_some() {
                continue; // the eigen path ran
            }
            quick += 1;
            let (full, rf) = full_path(t, &mut ws);
            assert!(!rf.applied && rf.singular == 0 && rf.dropped == 0, "case {case} {t:?}: the quick path skipped a treatment ({rf:?})");
            assert!(rf.min_ratio.unwrap() >= t.engages_below());
            let err = (&out - &full).abs().max() / full.abs().max();
            assert!(err < 1e-10, "case {case} {t:?}: quick and full paths differ by {err:e}");
        }
    }
    assert!(quick > 300, "the quick path ran on only {quick} of 1200 cases");
}

#[test]
fn every_size_takes_the_quick_path_only_where_no_treatment_engages() {
    // 3 × 3 (a position task: the fixed-size kernels), 4 and 5 (the general kernels), 6
    let mut rng = Rng::new(17);
    for m in 3..=6 {
        let (mut quick, mut full) = (0, 0);
        for case in 0..300 {
            let smallest = 10f64.powf(-5.0 * (case as f64 / 300.0));
            let d: Vec<f64> = (0..m).map(|i| if i == 0 { 1.0 } else if i == m - 1 { smallest } else { smallest.powf(rng.uniform()) }).collect();
            let a = with_spectrum(&mut rng, &d) * 10f64.powf(2.0 * rng.normal());
            for t in TREATMENTS {
                let mut ws = SpdTreatmentWork::new(m);
                let mut out = DMatrix::zeros(m, m);
                let r = treated_spd_inverse(&a, None, &[], t, &mut ws, &mut out).unwrap();
                if r.min_ratio.is_some() && m != 3 && m != 6 {
                    full += 1;
                    continue; // (Jacobi, for these sizes, destroyed C: no reference from it)
                }
                // the eigen path on the same C (which QL and the quick path leave): the reference
                let (reference, rf) = full_path(t, &mut ws);
                let err = (&out - &reference).abs().max() / reference.abs().max();
                if r.min_ratio.is_none() {
                    quick += 1;
                    assert!(!rf.applied && rf.min_ratio.unwrap() >= t.engages_below(), "m {m} case {case} {t:?}: {rf:?}");
                    assert!(err < 1e-9, "m {m} case {case} {t:?}: {err:e}");
                } else {
                    full += 1;
                    assert_eq!(r, rf, "m {m} case {case} {t:?}");
                    assert!(err == 0.0, "m {m} case {case} {t:?}: {err:e}");
                }
            }
        }
        assert!(quick > 300 && full > 200, "m {m}: {quick} quick, {full} full");
    }
}

#[test]
fn near_the_threshold_the_full_path_runs() {
    let mut rng = Rng::new(12);
    for t in TREATMENTS {
        let tau = t.engages_below();
        // one group: the equilibrated C has trace m, so μ_max ≥ 1 and r_i = d_i / d_max
        for below in [0.5, 0.99, 1.0 - 1e-6] {
            // the tightest case for the bounds: one large and one small eigenvalue dominate C and C⁻¹
            for d in [vec![1.0, 0.3, 0.3, 0.3, 0.3, below * tau], vec![1.0, 1e-2, 1e-2, 1e-2, 2e-3, below * tau], vec![1.0, 1.0, 1.0, 1.0, 1.0, below * tau]] {
                let m = with_spectrum(&mut rng, &d) * 7.0;
                let mut ws = SpdTreatmentWork::new(6);
                let mut out = DMatrix::zeros(6, 6);
                let r = treated_spd_inverse(&m, None, &[], t, &mut ws, &mut out).unwrap();
                let rmin = r.min_ratio.expect("the quick path was taken below the threshold");
                assert!((rmin / (below * tau) - 1.0).abs() < 1e-6, "{t:?} {d:?}: ratio {rmin:e}");
                assert!(r.applied && r.singular == 1, "{t:?} {d:?}: {r:?}");
            }
        }
        // just above the threshold with a C and C⁻¹ each dominated by one eigenvalue the
        // quick path proves it (the bound is tight there), and the result is the plain inverse
        let d = [1.0, 0.02, 0.02, 0.02, 0.02, 1.5 * tau];
        let m = with_spectrum(&mut rng, &d);
        let mut ws = SpdTreatmentWork::new(6);
        let mut out = DMatrix::zeros(6, 6);
        let r = treated_spd_inverse(&m, None, &[], t, &mut ws, &mut out).unwrap();
        assert_eq!(r.min_ratio, None, "{t:?}: the quick path should prove a ratio of 1.5 τ");
        let plain = m.clone().try_inverse().unwrap();
        assert!((&out - &plain).abs().max() < 1e-9 * plain.abs().max());
    }
}

#[test]
fn the_bound_is_above_the_spectral_radius() {
    let mut rng = Rng::new(13);
    for _ in 0..200 {
        let d: Vec<f64> = (0..6).map(|_| 6.0 * rng.uniform() - 3.0).collect();
        let x = with_spectrum(&mut rng, &d);
        let rho = d.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let b = spectral_radius_bound(x.as_slice(), 6);
        assert!(b >= rho * (1.0 - 1e-12) && b <= rho * 6f64.sqrt() * (1.0 + 1e-12), "bound {b} for ρ {rho}");
        let b2 = squared_spectral_bound(x.as_slice(), 6);
        assert!(b2 >= rho * (1.0 - 1e-12) && b2 <= rho * 6f64.sqrt().sqrt() * (1.0 + 1e-12), "bound {b2} for ρ {rho}");
    }
}

#[test]
fn the_frame_task_scales_are_those_of_the_general_layouts() {
    let mut rng = Rng::new(15);
    for case in 0..200 {
        let mut diag: Vec<f64> = (0..6).map(|_| 10f64.powf(3.0 * rng.normal())).collect();
        if case % 10 == 0 {
            diag[3..].fill(0.0); // a zero group
        }
        let (mut a, mut b, mut c) = (DVector::zeros(6), DVector::zeros(6), DVector::zeros(6));
        unit_scales(&diag, &GROUPS, &mut a);
        unit_scales(&diag, &[1, 1, 1, 2, 2, 2], &mut b); // (the runs)
        unit_scales(&diag, &[0, 0, 0, 1, 1, 1, 7], &mut c); // (a longer group list)
        assert_eq!(a, b, "case {case}");
        assert_eq!(a, c, "case {case}");
        let (mut d, mut e) = (DVector::zeros(6), DVector::zeros(6));
        let perm = [3, 0, 4, 1, 5, 2];
        let pdiag: Vec<f64> = perm.iter().map(|&i| diag[i]).collect();
        unit_scales(&pdiag, &[1, 0, 1, 0, 1, 0], &mut d); // (interleaved: the general case)
        for (k, &i) in perm.iter().enumerate() {
            e[k] = a[i];
        }
        assert_eq!(d, e, "case {case}");
    }
}

#[test]
fn the_inverse_factor_norm_is_the_trace_of_the_inverse() {
    let mut rng = Rng::new(16);
    for e in 0..12 {
        let d: Vec<f64> = (0..6).map(|i| if i == 5 { 10f64.powi(-e) } else { 0.2 + rng.uniform() }).collect();
        let c = with_spectrum(&mut rng, &d);
        let l = c.clone().cholesky().unwrap().l();
        let mut g = [[0.0f64; 6]; 6];
        for (col, gc) in g.iter_mut().enumerate() {
            for (r, x) in gc.iter_mut().enumerate() {
                // (garbage above the diagonal: not read)
                *x = if r >= col { l[(r, col)] } else { 1e300 };
            }
        }
        let exact: f64 = d.iter().map(|x| 1.0 / x).sum();
        let t = inverse_frobenius2(&g);
        assert!((t / exact - 1.0).abs() < 1e-13 * 10f64.powi(e), "1e-{e}: {t} for {exact}");
    }
}

#[test]
fn the_second_bound_proves_what_the_first_misses() {
    let mut rng = Rng::new(14);
    for t in TREATMENTS {
        let tau = t.engages_below();
        let mut proved = 0;
        for case in 0..40 {
            // two or three comparable large eigenvalues: ‖C‖_F and ‖C‖_∞ are well above μ_max,
            // (Σ μ⁴)^{1/4} is not; every ratio at 1.15 to 1.4 τ
            let above = 1.15 + 0.25 * (case as f64 / 40.0);
            let d = [2.4, 1.8 + 0.6 * rng.uniform(), 1.0 + 0.5 * rng.uniform(), 0.6, 0.3 * rng.uniform() + 0.1, above * tau * 2.4];
            let m = with_spectrum(&mut rng, &d) * 3.0;
            let c = &m * (6.0 / m.trace()); // C (one group: S M S = M / mean of its diagonal)
            let (rho, first, second) = (2.4 * 6.0 / d.iter().sum::<f64>(), spectral_radius_bound(c.as_slice(), 6), squared_spectral_bound(c.as_slice(), 6));
            if first * 1.02 < above * rho || second * 1.02 >= above * rho {
                continue; // (the first bound proves it, or neither does: the other tests)
            }
            proved += 1;
            let mut ws = SpdTreatmentWork::new(6);
            let mut out = DMatrix::zeros(6, 6);
            let r = treated_spd_inverse(&m, None, &[], t, &mut ws, &mut out).unwrap();
            assert_eq!(r, SpdTreatmentReport::default(), "{t:?} case {case}: not proved regular");
            let plain = m.clone().try_inverse().unwrap();
            assert!((&out - &plain).abs().max() < 1e-10 * plain.abs().max());
            // the eigen path on the same C treats nothing and gives the same inverse
            let (full, rf) = full_path(t, &mut ws);
            assert!(!rf.applied && rf.min_ratio.unwrap() >= tau, "{t:?} case {case}: {rf:?}");
            assert!((&out - &full).abs().max() < 1e-10 * full.abs().max());
        }
        assert!(proved > 20, "{t:?}: the second bound proved only {proved} of 40 the first misses");
    }
}

/// The treatment's parameters and the shapes are checked on every call (inline: a few
/// compares); each refusal is a typed error that names the parameter, from
/// `SpdTreatment::validate`, `treated_spd_inverse` and `treated_spd_apply` alike, and nothing
/// is written.
#[test]
fn bad_parameters_and_shapes_are_refused_with_typed_errors() {
    let (inf, nan) = (f64::INFINITY, f64::NAN);
    let mut cases: Vec<(SpdTreatment, &str)> = Vec::new();
    for x in [-1e-3, nan, inf, -inf] {
        cases.push((SpdTreatment::Damped { threshold: x, k: 1e-3 }, "damping threshold"));
    }
    for x in [-1e-3, -0.0, 0.0, nan, inf, -inf] {
        cases.push((SpdTreatment::Blended { lower: x, upper: 1e-3 }, "blend lower"));
    }
    for x in [0.0, -1e-3, nan, inf, -inf] {
        cases.push((SpdTreatment::Damped { threshold: 1e-3, k: x }, "damping k"));
        cases.push((SpdTreatment::Truncated { threshold: x }, "truncation threshold"));
    }
    for x in [1e-4, 1e-5, nan, inf] {
        cases.push((SpdTreatment::Blended { lower: 1e-4, upper: x }, "blend threshold (upper)"));
    }
    cases.push((SpdTreatment::Damped { threshold: nan, k: nan }, "damping threshold")); // the first one
    let mut rng = Rng::new(41);
    let a = with_spectrum(&mut rng, &[1.0, 0.5, 0.2, 1e-2, 3.0, 2.0]);
    let mut ws = SpdTreatmentWork::new(6);
    for (t, what) in cases {
        let (mut out, mut x) = (DMatrix::from_element(6, 6, 7.0), vec![7.0; 6]);
        for r in [t.validate(), treated_spd_inverse(&a, None, &GROUPS, t, &mut ws, &mut out).map(|_| ()), treated_spd_apply(&a, None, &GROUPS, t, &mut ws, &mut out, &mut x).map(|_| ())] {
            match r {
                Err(Error::InvalidArgument { what: w, message }) => {
                    assert_eq!(w, what, "{t:?}");
                    assert!(message.contains("must be finite") && message.contains("got"), "{t:?}: {message}");
                    if what == "blend threshold (upper)" {
                        assert!(message.contains("above lower = 0.0001"), "{message}");
                    }
                }
                other => panic!("{t:?}: {other:?}"),
            }
        }
        assert!(out.iter().chain(&x).all(|&v| v == 7.0), "{t:?}: a refused call wrote");
    }
    // the edges that are accepted
    for t in [SpdTreatment::Damped { threshold: 0.0, k: f64::MIN_POSITIVE }, SpdTreatment::Damped { threshold: -0.0, k: f64::MAX }, SpdTreatment::Truncated { threshold: f64::MAX }, SpdTreatment::Blended { lower: 1e-300, upper: 2e-300 }] {
        t.validate().unwrap();
    }
    // shapes: M, out, the workspace, the reference, the vector
    let t = TREATMENTS[0];
    let (a5, mut out6, mut out5) = (DMatrix::identity(5, 5), DMatrix::zeros(6, 6), DMatrix::zeros(5, 5));
    let shape = |r: Result<SpdTreatmentReport>| matches!(r, Err(Error::Shape { what, .. }) if what == "treated inverse");
    assert!(shape(treated_spd_inverse(&DMatrix::identity(6, 5), None, &GROUPS, t, &mut ws, &mut out6)));
    assert!(shape(treated_spd_inverse(&a, None, &GROUPS, t, &mut ws, &mut out5)));
    assert!(shape(treated_spd_inverse(&a5, None, &GROUPS, t, &mut ws, &mut out5)));
    assert!(shape(treated_spd_inverse(&a, Some(&[1.0; 5]), &GROUPS, t, &mut ws, &mut out6)));
    assert!(shape(treated_spd_apply(&a, None, &GROUPS, t, &mut ws, &mut out6, &mut [1.0; 5])));
    assert!(shape(treated_spd_apply(&a, Some(&[1.0; 7]), &GROUPS, t, &mut ws, &mut out6, &mut [1.0; 6])));
    assert!(treated_spd_apply(&a, Some(&[1.0; 6]), &GROUPS, t, &mut ws, &mut out6, &mut [1.0; 6]).is_ok());
}
