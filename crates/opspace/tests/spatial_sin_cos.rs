//! `spatial::sin_cos_each` (the forward pass's sines and cosines, two angles per SIMD
//! instruction) against the standard library's: within 2 ulp (4e-25 at the zeros) on its
//! fast range (dense grids, the quadrant boundaries k π/4, random magnitudes), the
//! identities sin² + cos² = 1 and sin(−x) = −sin x, exact at 0, the same as
//! `f64::sin_cos` outside the fast range (large, infinite, NaN arguments), and the same
//! value for an angle whatever its neighbour in the lane pair and the batch's length.

use opspace::spatial::{sin_cos_each, FAST_RANGE};

/// Distance in ulps of `a` from `b` (b finite), counted at `b`'s magnitude, with a floor
/// at 2^-30 (two of its ulps: 4e-25), so that results at the zeros of sin or cos are
/// compared in absolute terms: there the error of π/2's three-part representation
/// (8.5e-32 per multiple of π/2 removed) is absolute.
fn ulps(a: f64, b: f64) -> f64 {
    let scale = b.abs().max(2f64.powi(-30));
    let ulp = f64::EPSILON * 2f64.powi(scale.log2().floor() as i32);
    (a - b).abs() / ulp
}

/// `sin_cos_each` of a batch.
fn each(x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (mut s, mut c) = (vec![f64::NAN; x.len()], vec![f64::NAN; x.len()]);
    sin_cos_each(x.len(), |k| x[k], &mut s, &mut c);
    (s, c)
}

/// Checks a batch against the standard library; returns the worst error in ulps.
fn check(x: &[f64]) -> f64 {
    let (s, c) = each(x);
    let neg: Vec<f64> = x.iter().map(|v| -v).collect();
    let (sn, cn) = each(&neg);
    let mut worst = 0.0f64;
    for k in 0..x.len() {
        let (s0, c0) = x[k].sin_cos();
        let e = ulps(s[k], s0).max(ulps(c[k], c0));
        assert!(e <= 2.0, "sin_cos({:e}) = ({:e}, {:e}), std ({s0:e}, {c0:e}): {e} ulp", x[k], s[k], c[k]);
        assert!((s[k] * s[k] + c[k] * c[k] - 1.0).abs() <= 4.0 * f64::EPSILON, "sin² + cos² at {:e}", x[k]);
        assert!(sn[k] == -s[k] && cn[k] == c[k], "odd/even at {:e}", x[k]);
        worst = worst.max(e);
    }
    worst
}

#[test]
fn agrees_with_std_on_the_fast_range() {
    let mut worst = 0.0f64;
    // dense grid over [-8π, 8π] (joint angles), in batches of 7 (odd: the last lane pair
    // has one angle)
    let n = 400_000;
    let grid: Vec<f64> = (0..=n).map(|i| -8.0 * std::f64::consts::PI + 16.0 * std::f64::consts::PI * i as f64 / n as f64).collect();
    for b in grid.chunks(7) {
        worst = worst.max(check(b));
    }
    // around every quadrant boundary k π/4 up to k = 4000: the neighbouring doubles
    let mut near = Vec::new();
    for k in 0..4000 {
        let b = k as f64 * std::f64::consts::FRAC_PI_4;
        let (mut up, mut down) = (b, b);
        for _ in 0..8 {
            near.push(up);
            near.push(down);
            up = f64::from_bits(up.to_bits() + 1);
            down = f64::from_bits(down.to_bits().saturating_sub(1));
        }
    }
    for b in near.chunks(16) {
        worst = worst.max(check(b));
    }
    // random magnitudes from 1e-300 to the end of the fast range
    let mut rng = opspace::rng::Rng::new(7);
    let random: Vec<f64> = (0..200_000).map(|_| 10f64.powf(rng.range(-300.0, FAST_RANGE.log10()))).collect();
    for b in random.chunks(9) {
        worst = worst.max(check(b));
    }
    assert!(worst > 0.0); // the test compares something
}

#[test]
fn exact_at_zero_and_std_outside_the_fast_range() {
    assert_eq!(each(&[0.0, -0.0, 0.0]), (vec![0.0, 0.0, 0.0], vec![1.0, 1.0, 1.0]));
    // beyond the fast range, beside angles inside it, in either lane
    let x = [FAST_RANGE * (1.0 + f64::EPSILON), 0.5, -3.0e7, 1.0e300, 0.25, f64::MAX, -1.0];
    let (s, c) = each(&x);
    for k in 0..x.len() {
        let (s0, c0) = x[k].sin_cos();
        if x[k].abs() > FAST_RANGE {
            assert_eq!((s[k].to_bits(), c[k].to_bits()), (s0.to_bits(), c0.to_bits()), "{:e}", x[k]);
        } else {
            assert!(ulps(s[k], s0) <= 2.0 && ulps(c[k], c0) <= 2.0, "{:e}", x[k]);
        }
    }
    let (s, c) = each(&[f64::NAN, 1.0, f64::INFINITY, f64::NEG_INFINITY]);
    for k in [0, 2, 3] {
        assert!(s[k].is_nan() && c[k].is_nan());
    }
    // the finite angle between them has its value alone
    let (s1, c1) = each(&[1.0]);
    assert_eq!((s[1], c[1]), (s1[0], c1[0]));
}

#[test]
fn an_angle_has_one_value_whatever_its_lane_and_batch() {
    let mut rng = opspace::rng::Rng::new(11);
    let x: Vec<f64> = (0..33).map(|_| rng.range(-10.0, 10.0)).collect();
    let (s_all, c_all) = each(&x);
    for len in 1..x.len() {
        for start in 0..(x.len() - len) {
            let (s, c) = each(&x[start..start + len]);
            for k in 0..len {
                assert_eq!((s[k].to_bits(), c[k].to_bits()), (s_all[start + k].to_bits(), c_all[start + k].to_bits()));
            }
        }
    }
    assert!(each(&[]).0.is_empty());
}
