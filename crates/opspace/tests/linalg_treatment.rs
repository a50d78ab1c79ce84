//! The relative singularity treatments of an SPD matrix (`linalg::treated_spd_inverse`):
//! invariance under a change of units per group, of overall scale and of axes inside a
//! group (what makes the thresholds relative to the task's scale), the plain inverse away
//! from singularities, the reported directions, and the blend weight's smoothness.

use nalgebra::{DMatrix, DVector};
use opspace::linalg::{blend_weight, treated_spd_apply, treated_spd_inverse, SpdTreatment, SpdTreatmentWork};
use opspace::rng::Rng;

const GROUPS: [u8; 6] = [0, 0, 0, 1, 1, 1];

fn treatments() -> [SpdTreatment; 3] {
    [
        SpdTreatment::Blended { lower: 1e-4, upper: 1e-3 },
        SpdTreatment::Damped { threshold: 1e-3, k: 1e-3 },
        SpdTreatment::Truncated { threshold: 1e-3 },
    ]
}

/// A 6 × 6 SPD matrix with eigenvalues spread from 1 down to `smallest` (random axes).
fn spd_with_spectrum(rng: &mut Rng, smallest: f64) -> DMatrix<f64> {
    let g = DMatrix::from_fn(6, 6, |_, _| rng.normal());
    let q = g.qr().q();
    let d = DVector::from_fn(6, |i, _| smallest.powf(i as f64 / 5.0));
    &q * DMatrix::from_diagonal(&d) * q.transpose()
}

fn treat(m: &DMatrix<f64>, t: SpdTreatment) -> (DMatrix<f64>, opspace::linalg::SpdTreatmentReport, SpdTreatmentWork) {
    let mut ws = SpdTreatmentWork::new(m.nrows());
    let mut out = DMatrix::zeros(m.nrows(), m.nrows());
    let r = treated_spd_inverse(m, None, &GROUPS, t, &mut ws, &mut out).unwrap();
    (out, r, ws)
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max() / b.abs().max().max(1e-300)
}

#[test]
fn units_scale_and_axes_change_nothing() {
    let mut rng = Rng::new(3);
    for case in 0..30 {
        let smallest = 10f64.powf(-(case % 10) as f64 - 1.0); // 1e-1 ... 1e-10
        let m = spd_with_spectrum(&mut rng, smallest);
        // rotations inside each group and a change of units of the angular group (c) and of all (γ)
        let r3 = |rng: &mut Rng| DMatrix::from_fn(3, 3, |_, _| rng.normal()).qr().q();
        let mut rot = DMatrix::zeros(6, 6);
        rot.view_mut((0, 0), (3, 3)).copy_from(&r3(&mut rng));
        rot.view_mut((3, 3), (3, 3)).copy_from(&r3(&mut rng));
        let (c, gamma) = (10f64.powf(3.0 * rng.normal()), 10f64.powf(2.0 * rng.normal()));
        let d = DMatrix::from_diagonal(&DVector::from_fn(6, |i, _| if i < 3 { 1.0 } else { c }));
        let changed = (&d * &rot * &m * rot.transpose() * &d) * gamma;
        for t in treatments() {
            let (x, r, ws) = treat(&m, t);
            let (y, r2, ws2) = treat(&changed, t);
            // (γ D R M Rᵀ D)⁻¹ = D⁻¹ R M⁻¹ Rᵀ D⁻¹ / γ
            let di = d.clone().try_inverse().unwrap();
            let expect = &di * &rot * &x * rot.transpose() * &di / gamma;
            assert!(rel(&y, &expect) < 1e-8, "case {case} {t:?}: {}", rel(&y, &expect));
            assert_eq!((r.applied, r.singular, r.dropped), (r2.applied, r2.singular, r2.dropped), "case {case} {t:?}");
            for i in 0..r.singular {
                // eigenvalues are accurate to ε·μ_max in absolute terms
                assert!((ws.ratios[i] - ws2.ratios[i]).abs() <= 1e-7 * ws.ratios[i] + 1e-13, "ratios {} {}", ws.ratios[i], ws2.ratios[i]);
                assert!((ws.weights[i] - ws2.weights[i]).abs() < 1e-8, "weights");
            }
        }
    }
}

#[test]
fn away_from_singularities_the_inverse_is_exact_and_singular_directions_are_named() {
    let mut rng = Rng::new(7);
    for _ in 0..10 {
        let m = spd_with_spectrum(&mut rng, 0.05);
        let exact = m.clone().try_inverse().unwrap();
        for t in treatments() {
            let (x, r, _) = treat(&m, t);
            assert!(!r.applied && r.singular == 0 && r.dropped == 0, "{t:?}");
            assert!(rel(&x, &exact) < 1e-12);
        }
    }
    // an exactly singular direction u (M u = 0): reported first, with ratio ~0 and weight 0
    // (blend, truncation), and the treated inverse X is a reflexive generalized inverse of M
    // (M X M = M, X M X = X: it inverts M on everything but the lost direction)
    let m0 = spd_with_spectrum(&mut rng, 0.1);
    let u = DVector::from_fn(6, |_, _| rng.normal()).normalize();
    let p = DMatrix::identity(6, 6) - &u * u.transpose();
    let m = &p * m0 * &p;
    for t in treatments() {
        let (x, r, ws) = treat(&m, t);
        assert!(r.applied && r.singular == 1, "{t:?} {r:?}");
        let d = ws.directions.column(0);
        assert!((d.dot(&u).abs() - 1.0).abs() < 1e-9, "{t:?}: the lost direction is u");
        if !matches!(t, SpdTreatment::Damped { .. }) {
            assert_eq!(r.dropped, 1);
            assert!(rel(&(&m * &x * &m), &m) < 1e-9, "{t:?}: M X M = M");
            assert!(rel(&(&x * &m * &x), &x) < 1e-9, "{t:?}: X M X = X");
        } else {
            assert!(x.norm().is_finite() && ws.weights[0] < 1e-12);
        }
    }
}

#[test]
fn the_blend_weight_is_continuous_with_its_slope() {
    let (lo, hi) = (1e-4, 1e-3);
    assert_eq!(blend_weight(lo, lo, hi), 0.0);
    assert_eq!(blend_weight(hi, lo, hi), 1.0);
    assert_eq!(blend_weight(0.0, lo, hi), 0.0);
    // the slope in ln r vanishes at both ends (C¹) and is positive inside
    let slope = |r: f64| {
        let h = 1e-7;
        (blend_weight(r * (1.0 + h), lo, hi) - blend_weight(r * (1.0 - h), lo, hi)) / (2.0 * h)
    };
    assert!(slope(lo * 1.0001) < 1e-3 && slope(hi * 0.9999) < 1e-3);
    let mut prev = 0.0;
    for k in 1..100 {
        let r = lo * (hi / lo).powf(k as f64 / 100.0);
        let w = blend_weight(r, lo, hi);
        assert!(w > prev && slope(r) > 0.0);
        prev = w;
    }
    for bad in [SpdTreatment::Blended { lower: 1e-3, upper: 1e-4 }, SpdTreatment::Blended { lower: 0.0, upper: 1e-3 }, SpdTreatment::Damped { threshold: 1e-3, k: 0.0 }, SpdTreatment::Truncated { threshold: f64::NAN }] {
        assert!(bad.validate().is_err(), "{bad:?}");
    }
}

/// `treated_spd_apply` (the control tick's Λ·x without Λ in the regular case) gives the
/// treated inverse of `treated_spd_inverse` times x, the same report and the same reported
/// directions, on both sides of the thresholds (6-D with unit groups, 3-D, and a size
/// without a fixed-size kernel), for every treatment and for a reference scale.
#[test]
fn applying_the_treated_inverse_is_the_treated_inverse_times_the_vector() {
    let mut rng = Rng::new(21);
    let (mut regular, mut treated) = (0, 0);
    for case in 0..120 {
        let m = [6, 3, 5][case % 3];
        let smallest = 10f64.powf(-6.0 * rng.uniform());
        let g = DMatrix::from_fn(m, m, |_, _| rng.normal());
        let q = g.qr().q();
        let d = DVector::from_fn(m, |i, _| smallest.powf(i as f64 / (m - 1) as f64));
        let units = DMatrix::from_diagonal(&DVector::from_fn(m, |i, _| if i < m / 2 { 0.3 } else { 20.0 }));
        let a = &units * (&q * DMatrix::from_diagonal(&d) * q.transpose()) * &units;
        let groups: Vec<u8> = (0..m).map(|i| u8::from(i >= m / 2)).collect();
        let reference: Vec<f64> = (0..m).map(|i| a[(i, i)] * (1.0 + rng.uniform())).collect();
        for t in treatments() {
            for r in [None, Some(reference.as_slice())] {
                let (mut ws1, mut inv) = (SpdTreatmentWork::new(m), DMatrix::zeros(m, m));
                let rep1 = treated_spd_inverse(&a, r, &groups, t, &mut ws1, &mut inv).unwrap();
                let x0 = DVector::from_fn(m, |_, _| rng.normal());
                let (mut ws2, mut scratch) = (SpdTreatmentWork::new(m), DMatrix::zeros(m, m));
                let mut x = x0.clone();
                let rep2 = treated_spd_apply(&a, r, &groups, t, &mut ws2, &mut scratch, x.as_mut_slice()).unwrap();
                assert_eq!(rep1, rep2, "case {case} {t:?}");
                let want = &inv * &x0;
                let err = (&x - &want).abs().max() / want.abs().max();
                assert!(err < 1e-9, "case {case} m {m} {t:?}: Λx differs by {err:e} ({rep1:?})");
                assert_eq!(ws1.directions, ws2.directions);
                assert_eq!(ws1.ratios, ws2.ratios);
                assert_eq!(ws1.weights, ws2.weights);
                if rep1.min_ratio.is_none() { regular += 1 } else { treated += 1 }
            }
        }
    }
    assert!(regular > 100 && treated > 100, "regular {regular}, eigen path {treated}");
    // a vector of the wrong length is a shape error
    let mut ws = SpdTreatmentWork::new(6);
    let (a, mut scratch) = (DMatrix::<f64>::identity(6, 6), DMatrix::zeros(6, 6));
    assert!(treated_spd_apply(&a, None, &GROUPS, treatments()[0], &mut ws, &mut scratch, &mut [0.0; 5]).is_err());
}
