//! Sine and cosine of many angles at once, for the forward pass's joint angles: two
//! angles per SSE2 instruction, before the pass, instead of two libm calls per joint in
//! it. (Session 4 tried this kernel one angle at a time, inside the pass: 24 fewer
//! instructions per joint but 1.07 of the time, its chain in the way of the pass's;
//! benchmarks/PROFILE.md §8 and §11.)

use super::F64x2;

/// `(sin x, cos x)` of two angles (one per lane) whose magnitudes are at most
/// [`FAST_RANGE`]: the kernel of [`sin_cos_each`], branch-free.
/// The argument is reduced to r ∈ [−π/4, π/4] by the nearest multiple k of π/2 in three
/// parts (Cody–Waite: k·P1 and k·P2 are exact for |k| < 2^20), then fdlibm's minimax
/// kernels (`__kernel_sin`, `__kernel_cos`, < 1 ulp on that interval), and the quadrant
/// k mod 4 swaps and signs them.
#[inline(always)]
#[allow(clippy::excessive_precision)] // fdlibm's constants, as published
fn sin_cos_pair(x: F64x2) -> (F64x2, F64x2) {
    let k = F64x2::splat;
    const TWO_OVER_PI: f64 = 6.366_197_723_675_813_824_33e-1;
    // π/2 = P1 + P2 + P3: P1 and P2 have 33 significant bits (fdlibm's pio2_1, pio2_2)
    const P1: f64 = 1.570_796_326_734_125_614_17;
    const P2: f64 = 6.077_100_506_303_965_976_60e-11;
    const P3: f64 = 2.022_266_248_795_950_631_54e-21;
    // round to nearest without SSE4.1's roundpd: 1.5·2^52 + y has no fraction bits left,
    // and the low bits of its representation are k (two's complement)
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    let t = x.mul(k(TWO_OVER_PI)).add(k(SHIFT));
    let kf = t.sub(k(SHIFT));
    let r = x.sub(kf.mul(k(P1))).sub(kf.mul(k(P2))).sub(kf.mul(k(P3)));
    let z = r.mul(r);
    // fdlibm __kernel_sin(r, 0) and __kernel_cos(r, 0)
    const S: [f64; 6] = [
        -1.666_666_666_666_663_243_48e-1,
        8.333_333_333_322_489_461_24e-3,
        -1.984_126_982_985_794_931_34e-4,
        2.755_731_370_707_006_767_89e-6,
        -2.505_076_025_340_686_341_95e-8,
        1.589_690_995_211_550_102_21e-10,
    ];
    const C: [f64; 6] = [
        4.166_666_666_666_660_190_37e-2,
        -1.388_888_888_887_410_957_49e-3,
        2.480_158_728_947_672_941_78e-5,
        -2.755_731_435_139_066_330_35e-7,
        2.087_572_321_298_174_827_90e-9,
        -1.135_964_755_778_819_482_65e-11,
    ];
    // the tails of both polynomials in Estrin's form (in powers of z²: a shorter chain than
    // Horner's, which the forward pass waits on)
    let z2 = z.mul(z);
    let lin = |a: f64, b: f64| k(a).add(z.mul(k(b)));
    let ps = lin(S[1], S[2]).add(z2.mul(lin(S[3], S[4]).add(z2.mul(k(S[5])))));
    let s = r.add(z.mul(r).mul(k(S[0]).add(z.mul(ps))));
    let pc = z.mul(lin(C[0], C[1]).add(z2.mul(lin(C[2], C[3]).add(z2.mul(lin(C[4], C[5]))))));
    let hz = k(0.5).mul(z);
    let w = k(1.0).sub(hz);
    let c = w.add(k(1.0).sub(w).sub(hz).add(z.mul(pc)));
    // quadrant k mod 4: (s, c), (c, −s), (−s, −c), (−c, s)
    let swap = t.bit0_mask(); // odd k
    let minus_s = s.xor(k(-0.0));
    let sin = swap.and_not(s).or(swap.and(c));
    let cos = swap.and_not(c).or(swap.and(minus_s));
    let sign = t.bit1_to_sign(); // k mod 4 ∈ {2, 3}: both negated
    (sin.xor(sign), cos.xor(sign))
}

/// Magnitude up to which [`sin_cos_each`] uses its own kernel; beyond it (and for NaN,
/// ±∞) it uses the standard library's.
pub const FAST_RANGE: f64 = 1.0e5;

/// `s[k], c[k] = sin x(k), cos x(k)` for k < n (the slices of length n): within 2 ulp
/// of the correctly rounded values (at the zeros of sin and cos: within 8.5e-32 per
/// multiple of π/2 in x), exact at 0. The kernel runs on two angles at a time in SIMD
/// lanes (SSE2), gathered in registers (a 16-byte load of two 8-byte stores would
/// wait for them to retire), and none of it waits on the forward pass that uses it.
#[inline(always)]
pub fn sin_cos_each(n: usize, x: impl Fn(usize) -> f64, s: &mut [f64], c: &mut [f64]) {
    let (s, c) = (&mut s[..n], &mut c[..n]);
    let mut slow = false;
    let mut k = 0;
    while k < n {
        let (x0, x1) = (x(k), if k + 1 < n { x(k + 1) } else { 0.0 });
        slow |= !(x0.abs() <= FAST_RANGE) | !(x1.abs() <= FAST_RANGE);
        let (sk, ck) = sin_cos_pair(F64x2::new(x0, x1));
        (s[k], c[k]) = (sk.lo(), ck.lo());
        if k + 1 < n {
            (s[k + 1], c[k + 1]) = (sk.hi(), ck.hi());
        }
        k += 2;
    }
    if slow {
        for k in 0..n {
            let xk = x(k);
            if !(xk.abs() <= FAST_RANGE) {
                (s[k], c[k]) = xk.sin_cos();
            }
        }
    }
}
