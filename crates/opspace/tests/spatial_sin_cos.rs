//! `spatial::sin_cos` (the forward pass's sine and cosine) against the standard library's:
//! within 2 ulp (4e-25 at the zeros) on its fast range (dense grids, the quadrant boundaries k π/4,
//! and random arguments), the identities sin² + cos² = 1 and sin(−x) = −sin x, exact at 0,
//! and the same as `f64::sin_cos` outside the fast range (large, infinite, NaN arguments).

use opspace::spatial::sin_cos;

/// Distance in ulps of `a` from `b` (b nonzero and finite), counted at `b`'s magnitude,
/// with a floor at 2^-30 (two of its ulps: 4e-25), so that results at the zeros of sin or
/// cos are compared in absolute terms: there the error of π/2's three-part representation
/// (8.5e-32 per multiple of π/2 removed) is absolute.
fn ulps(a: f64, b: f64) -> f64 {
    let scale = b.abs().max(2f64.powi(-30));
    let ulp = f64::EPSILON * 2f64.powi(scale.log2().floor() as i32);
    (a - b).abs() / ulp
}

fn check(x: f64, worst: &mut f64) {
    let (s, c) = sin_cos(x);
    let (s0, c0) = x.sin_cos();
    let e = ulps(s, s0).max(ulps(c, c0));
    assert!(e <= 2.0, "sin_cos({x:e}) = ({s:e}, {c:e}), std ({s0:e}, {c0:e}): {e} ulp");
    *worst = worst.max(e);
    assert!((s * s + c * c - 1.0).abs() <= 4.0 * f64::EPSILON, "sin² + cos² at {x:e}");
    let (sn, cn) = sin_cos(-x);
    assert!(sn == -s && cn == c, "odd/even at {x:e}");
}

#[test]
fn agrees_with_std_on_the_fast_range() {
    let mut worst = 0.0f64;
    // dense grid over [-8π, 8π] (joint angles)
    let n = 400_000;
    for i in 0..=n {
        check(-8.0 * std::f64::consts::PI + 16.0 * std::f64::consts::PI * i as f64 / n as f64, &mut worst);
    }
    // around every quadrant boundary k π/4 up to k = 4000: the neighbouring doubles
    for k in 0..4000 {
        let b = k as f64 * std::f64::consts::FRAC_PI_4;
        let mut x = b;
        for _ in 0..8 {
            check(x, &mut worst);
            x = f64::from_bits(x.to_bits() + 1);
        }
        x = b;
        for _ in 0..8 {
            check(x, &mut worst);
            x = f64::from_bits(x.to_bits().saturating_sub(1));
        }
    }
    // random magnitudes from 1e-300 to 1e5
    let mut rng = opspace::rng::Rng::new(7);
    for _ in 0..200_000 {
        let x = 10f64.powf(rng.range(-300.0, 5.0));
        check(x, &mut worst);
    }
    assert!(worst > 0.0); // the test compares something
}

#[test]
fn exact_at_zero_and_std_outside_the_fast_range() {
    assert_eq!(sin_cos(0.0), (0.0, 1.0));
    assert_eq!(sin_cos(-0.0), (0.0, 1.0));
    for x in [1.0e5 + 1.0, -3.0e7, 1.0e300, f64::MAX] {
        let (s, c) = sin_cos(x);
        let (s0, c0) = x.sin_cos();
        assert_eq!((s.to_bits(), c.to_bits()), (s0.to_bits(), c0.to_bits()), "{x:e}");
    }
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan());
    }
}
