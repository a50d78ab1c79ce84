//! Two f64 lanes (SSE2 on x86-64, two scalars elsewhere) and spatial vectors as lane pairs:
//! for the few kernels whose products the compiler does not pair by itself.

use super::{Force, Vec3};

/// Two f64 lanes for the few kernels whose products the compiler does not pair by itself
/// (CRBA's `Sᵀ F`, the world inertia): SSE2 on x86-64 (part of its baseline: no run-time
/// dispatch), two scalars elsewhere. The same operations lane by lane on both.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F64x2(#[cfg(target_arch = "x86_64")] std::arch::x86_64::__m128d, #[cfg(not(target_arch = "x86_64"))] [f64; 2]);

#[cfg(target_arch = "x86_64")]
mod lanes_x86 {
    // SAFETY (every `unsafe` below): the SSE2 intrinsics are in every x86-64 target (its
    // baseline), and the one load and the one store read and write two f64 of a slice
    // checked to hold them.
    use super::F64x2;
    use std::arch::x86_64::*;
    impl F64x2 {
        #[inline(always)]
        pub(crate) fn load(p: &[f64]) -> Self {
            assert!(p.len() >= 2);
            F64x2(unsafe { _mm_loadu_pd(p.as_ptr()) })
        }
        /// `(lo, hi)`.
        #[inline(always)]
        pub(crate) fn new(lo: f64, hi: f64) -> Self {
            F64x2(unsafe { _mm_set_pd(hi, lo) })
        }
        /// Writes the two lanes to `p[0]`, `p[1]` as one 16-byte store.
        #[inline(always)]
        pub(crate) fn store(self, p: &mut [f64]) {
            assert!(p.len() >= 2);
            unsafe { _mm_storeu_pd(p.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        pub(crate) fn splat(x: f64) -> Self {
            F64x2(unsafe { _mm_set1_pd(x) })
        }
        #[inline(always)]
        pub(crate) fn mul(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_mul_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub(crate) fn add(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_add_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub(crate) fn sub(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_sub_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub(crate) fn lo(self) -> f64 {
            unsafe { _mm_cvtsd_f64(self.0) }
        }
        #[inline(always)]
        pub(crate) fn hi(self) -> f64 {
            unsafe { _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)) }
        }
        /// `(hi, lo)`.
        #[inline(always)]
        pub(crate) fn swap(self) -> F64x2 {
            F64x2(unsafe { _mm_shuffle_pd::<1>(self.0, self.0) })
        }
        /// lo + hi.
        #[inline(always)]
        pub(crate) fn sum(self) -> f64 {
            unsafe { _mm_cvtsd_f64(_mm_add_sd(self.0, _mm_unpackhi_pd(self.0, self.0))) }
        }
        /// `(self.lo + o.lo, self.hi)`.
        #[inline(always)]
        pub(crate) fn add_lo(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_add_sd(self.0, o.0) })
        }
        /// `(a.lo, b.lo)`.
        #[inline(always)]
        pub(crate) fn lo_lo(a: F64x2, b: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_unpacklo_pd(a.0, b.0) })
        }
        /// `(a.hi, b.hi)`.
        #[inline(always)]
        pub(crate) fn hi_hi(a: F64x2, b: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_unpackhi_pd(a.0, b.0) })
        }
        /// `(a.lo, b.hi)`.
        #[inline(always)]
        pub(crate) fn lo_hi(a: F64x2, b: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_shuffle_pd::<2>(a.0, b.0) })
        }
        /// `(a.hi, b.lo)`.
        #[inline(always)]
        pub(crate) fn hi_lo(a: F64x2, b: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_shuffle_pd::<1>(a.0, b.0) })
        }
        /// The bits of `self` and `o`, lane by lane.
        #[inline(always)]
        pub(crate) fn and(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_and_pd(self.0, o.0) })
        }
        /// The bits of `o` where `self`'s are clear, lane by lane.
        #[inline(always)]
        pub(crate) fn and_not(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_andnot_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub(crate) fn or(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_or_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub(crate) fn xor(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_xor_pd(self.0, o.0) })
        }
        /// All 64 bits set in the lanes whose bit 0 is set, clear in the others.
        #[inline(always)]
        pub(crate) fn bit0_mask(self) -> F64x2 {
            // bit 0 to bit 63, spread over the high 32 bits, the high half copied to the low
            F64x2(unsafe { _mm_castsi128_pd(_mm_shuffle_epi32::<0b11_11_01_01>(_mm_srai_epi32::<31>(_mm_slli_epi64::<63>(_mm_castpd_si128(self.0))))) })
        }
        /// Bit 1 of each lane moved to bit 63 (the sign), every other bit clear.
        #[inline(always)]
        pub(crate) fn bit1_to_sign(self) -> F64x2 {
            F64x2(unsafe { _mm_castsi128_pd(_mm_slli_epi64::<63>(_mm_srli_epi64::<1>(_mm_castpd_si128(self.0)))) })
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl F64x2 {
    #[inline(always)]
    pub(crate) fn load(p: &[f64]) -> Self {
        F64x2([p[0], p[1]])
    }
    #[inline(always)]
    pub(crate) fn new(lo: f64, hi: f64) -> Self {
        F64x2([lo, hi])
    }
    #[inline(always)]
    pub(crate) fn store(self, p: &mut [f64]) {
        p[..2].copy_from_slice(&self.0);
    }
    #[inline(always)]
    pub(crate) fn splat(x: f64) -> Self {
        F64x2([x, x])
    }
    #[inline(always)]
    pub(crate) fn mul(self, o: F64x2) -> F64x2 {
        F64x2([self.0[0] * o.0[0], self.0[1] * o.0[1]])
    }
    #[inline(always)]
    pub(crate) fn add(self, o: F64x2) -> F64x2 {
        F64x2([self.0[0] + o.0[0], self.0[1] + o.0[1]])
    }
    #[inline(always)]
    pub(crate) fn sub(self, o: F64x2) -> F64x2 {
        F64x2([self.0[0] - o.0[0], self.0[1] - o.0[1]])
    }
    #[inline(always)]
    pub(crate) fn lo(self) -> f64 {
        self.0[0]
    }
    #[inline(always)]
    pub(crate) fn hi(self) -> f64 {
        self.0[1]
    }
    #[inline(always)]
    pub(crate) fn swap(self) -> F64x2 {
        F64x2([self.0[1], self.0[0]])
    }
    #[inline(always)]
    pub(crate) fn sum(self) -> f64 {
        self.0[0] + self.0[1]
    }
    #[inline(always)]
    pub(crate) fn add_lo(self, o: F64x2) -> F64x2 {
        F64x2([self.0[0] + o.0[0], self.0[1]])
    }
    #[inline(always)]
    pub(crate) fn lo_lo(a: F64x2, b: F64x2) -> F64x2 {
        F64x2([a.0[0], b.0[0]])
    }
    #[inline(always)]
    pub(crate) fn hi_hi(a: F64x2, b: F64x2) -> F64x2 {
        F64x2([a.0[1], b.0[1]])
    }
    #[inline(always)]
    pub(crate) fn lo_hi(a: F64x2, b: F64x2) -> F64x2 {
        F64x2([a.0[0], b.0[1]])
    }
    #[inline(always)]
    pub(crate) fn hi_lo(a: F64x2, b: F64x2) -> F64x2 {
        F64x2([a.0[1], b.0[0]])
    }
    #[inline(always)]
    fn bits(self, o: F64x2, f: impl Fn(u64, u64) -> u64) -> F64x2 {
        F64x2([f64::from_bits(f(self.0[0].to_bits(), o.0[0].to_bits())), f64::from_bits(f(self.0[1].to_bits(), o.0[1].to_bits()))])
    }
    #[inline(always)]
    pub(crate) fn and(self, o: F64x2) -> F64x2 {
        self.bits(o, |a, b| a & b)
    }
    #[inline(always)]
    pub(crate) fn and_not(self, o: F64x2) -> F64x2 {
        self.bits(o, |a, b| !a & b)
    }
    #[inline(always)]
    pub(crate) fn or(self, o: F64x2) -> F64x2 {
        self.bits(o, |a, b| a | b)
    }
    #[inline(always)]
    pub(crate) fn xor(self, o: F64x2) -> F64x2 {
        self.bits(o, |a, b| a ^ b)
    }
    #[inline(always)]
    pub(crate) fn bit0_mask(self) -> F64x2 {
        self.bits(self, |a, _| 0u64.wrapping_sub(a & 1))
    }
    #[inline(always)]
    pub(crate) fn bit1_to_sign(self) -> F64x2 {
        self.bits(self, |a, _| (a & 2) << 62)
    }
}

/// A 3-vector (a column of a rotation, a translation) as the lane pair (x, y) and the
/// scalar z: the pieces in which the forward pass loads its parent's pose and stores the
/// body's, the same pieces both ways. (Left to itself, the compiler pairs the twelve
/// numbers of a pose differently in different code; a 16-byte load that spans two
/// stores cannot take its data from them and waits until both have retired, a stall on
/// every joint of a chain.)
#[derive(Clone, Copy, Debug)]
pub(crate) struct Col3(F64x2, f64);

impl Col3 {
    #[inline(always)]
    pub(crate) fn load(v: &[f64; 3]) -> Col3 {
        Col3(F64x2::load(&v[..2]), v[2])
    }
    #[inline(always)]
    pub(crate) fn store(self, v: &mut [f64; 3]) {
        self.0.store(&mut v[..2]);
        v[2] = self.1;
    }
    #[inline(always)]
    pub(crate) fn array(self) -> [f64; 3] {
        [self.0.lo(), self.0.hi(), self.1]
    }
    /// `k · self`.
    #[inline(always)]
    pub(crate) fn scale(self, k: f64) -> Col3 {
        Col3(self.0.mul(F64x2::splat(k)), self.1 * k)
    }
    #[inline(always)]
    pub(crate) fn add(self, o: Col3) -> Col3 {
        Col3(self.0.add(o.0), self.1 + o.1)
    }
    #[inline(always)]
    pub(crate) fn sub(self, o: Col3) -> Col3 {
        Col3(self.0.sub(o.0), self.1 - o.1)
    }
}

/// A spatial vector's six numbers as three lane pairs `(0, 1)`, `(2, 3)`, `(4, 5)`.
#[inline(always)]
pub(crate) fn pairs(a: &[f64; 6]) -> [F64x2; 3] {
    [F64x2::load(&a[0..2]), F64x2::load(&a[2..4]), F64x2::load(&a[4..6])]
}

/// The force whose lane pairs ([`pairs`]) are `p`.
#[inline(always)]
pub(crate) fn force_of_pairs(p: &[F64x2; 3]) -> Force {
    Force { ang: Vec3::new(p[0].lo(), p[0].hi(), p[1].lo()), lin: Vec3::new(p[1].hi(), p[2].lo(), p[2].hi()) }
}

/// `a · b` of two spatial vectors given as lane pairs ([`pairs`]): the lanes summed
/// `(a₀b₀ + a₂b₂ + a₄b₄) + (a₁b₁ + a₃b₃ + a₅b₅)` (the value of [`super::Motion::dot`] to round-off).
#[inline(always)]
pub(crate) fn dot_pairs(a: &[F64x2; 3], b: &[F64x2; 3]) -> f64 {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2])).sum()
}
