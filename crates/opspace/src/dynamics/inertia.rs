//! The inertia of a rigid body (or of a set of them) about the origin of its frame of
//! expression, by its ten parameters (RBDA §2.13), and the world inertia of a body that
//! CRBA and ABA form from its pose.

use crate::spatial::{F64x2, Force, Inertia, Motion, Sym3, Transform, Vec3};
use nalgebra::Matrix6;

/// Rigid-body inertia about the origin of its frame of expression (RBDA §2.13):
/// mass `m`, first moment `h = m c` and the rotational inertia `ibar` about the origin
/// (symmetric: its six distinct entries), ten numbers. Sums of inertias in one frame are
/// plain sums of the parameters, which is what the composite (CRBA) and articulated (ABA)
/// recursions need.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct OriginInertia {
    pub m: f64,
    pub h: Vec3,
    pub ibar: Sym3,
}

const _: () = assert!(std::mem::size_of::<OriginInertia>() == 80 && std::mem::align_of::<OriginInertia>() == 8);

impl OriginInertia {
    #[inline]
    pub fn zero() -> Self {
        OriginInertia { m: 0.0, h: Vec3::zeros(), ibar: Sym3::zero() }
    }

    /// From mass, centre of mass and inertia about the centre of mass:
    /// `Ī = I_c − m [c]×²` (the lower triangle of `I_c` is read).
    #[inline]
    pub fn from_inertia(i: &Inertia) -> Self {
        let c = i.com;
        let m = i.mass;
        // −[c]×² = |c|² 1 − c cᵀ
        let cc = c.dot(&c);
        let mut ibar = i.inertia_com - c * c.transpose() * m;
        for k in 0..3 {
            ibar[(k, k)] += m * cc;
        }
        OriginInertia { m, h: c * m, ibar: Sym3::from_lower(&ibar) }
    }

    /// Momentum `I V = (Ī ω + h × v, m v − h × ω)`.
    #[inline(always)]
    pub fn apply(&self, v: &Motion) -> Force {
        Force { ang: self.ibar.mul_vec(&v.ang) + self.h.cross(&v.lin), lin: v.lin * self.m - self.h.cross(&v.ang) }
    }

    /// [`OriginInertia::apply`] as the lane pairs of the force `[n; f]` ([`crate::spatial::pairs`]),
    /// formed in pairs (CRBA's `F = I^c S`, whose products with the columns of S are paired):
    /// the same value to round-off (other orders of the sums).
    #[inline(always)]
    pub(crate) fn apply_pairs(&self, v: &Motion) -> [F64x2; 3] {
        let (ld, sp) = (F64x2::load, F64x2::splat);
        let p = self.as_array(); // [m, hx, hy, hz, xx, yy, zz, xy, xz, yz]
        let v = v.as_array(); // [wx, wy, wz, vx, vy, vz]
        let (s01, s23, s45) = (ld(&v[0..2]), ld(&v[2..4]), ld(&v[4..6]));
        // (the five aligned pairs only, as a composite sum stores them: a load across two of
        // those stores cannot be forwarded from them and waits for both to reach the cache)
        let (m_hx, hyz, ixxyy, izzxy, ixzyz) = (ld(&p[0..2]), ld(&p[2..4]), ld(&p[4..6]), ld(&p[6..8]), ld(&p[8..10]));
        let (hxy, hzx) = (F64x2::hi_lo(m_hx, hyz), F64x2::hi_hi(hyz, m_hx));
        // (nx, ny) = (xx, yy)(wx, wy) + xy (wy, wx) + (xz, yz) wz + (hy, hz)(vz, vx) − (hz, hx)(vy, vz)
        let f01 = ixxyy
            .mul(s01)
            .add(sp(p[7]).mul(s01.swap()))
            .add(ixzyz.mul(F64x2::lo_lo(s23, s23)))
            .add(hyz.mul(F64x2::hi_hi(s45, s23)))
            .sub(hzx.mul(s45));
        // (nz, fx) = (zz, m)(wz, vx) + (hx, hz)(vy, wy) − hy (vx, wz) + (xz wx + yz wy, 0)
        let t = ixzyz.mul(s01);
        let f23 = F64x2::lo_lo(izzxy, m_hx)
            .mul(s23)
            .add(F64x2::lo_hi(hxy, hyz).mul(F64x2::lo_hi(s45, s01)))
            .sub(sp(p[2]).mul(s23.swap()))
            .add_lo(t.add_lo(t.swap()));
        // (fy, fz) = m (vy, vz) − (hz, hx)(wx, wy) + (hx, hy)(wz, wx)
        let f45 = sp(p[0]).mul(s45).sub(hzx.mul(s01)).add(hxy.mul(F64x2::lo_lo(s23, s01)));
        [f01, f23, f45]
    }

    /// The ten numbers `[m, h, ibar]` (`repr(C)`: a f64, a Vec3, a Sym3).
    #[inline(always)]
    fn as_array(&self) -> &[f64; 10] {
        // SAFETY: repr(C) of m: f64, h: Vector3<f64> (repr(C) [f64; 3]) and ibar: Sym3
        // (repr(C) [f64; 6]): ten contiguous f64, 80 bytes, alignment 8 (asserted below).
        unsafe { &*(self as *const OriginInertia as *const [f64; 10]) }
    }

    /// The same inertia expressed in frame A, given `x = aMb` (self in B):
    /// `h' = R h + m p`, `Ī' = R Ī Rᵀ − [p]×[Rh]× − [Rh]×[p]× − m [p]×²`.
    #[inline]
    pub fn transformed(&self, x: &Transform) -> Self {
        let r = &x.rot;
        let p = &x.trans;
        let hr = r * self.h;
        let rir = r * self.ibar.to_mat3() * r.transpose();
        // [a]×[b]× = b aᵀ − (a·b) 1, so −([p]×[h]× + [h]×[p]× + m[p]×²)
        //   = −(h pᵀ + p hᵀ + m p pᵀ) + (2 h·p + m |p|²) 1.
        let hp = hr + p * (0.5 * self.m);
        let mut ibar = rir - (hp * p.transpose() + p * hp.transpose());
        let s = 2.0 * hr.dot(p) + self.m * p.dot(p);
        for k in 0..3 {
            ibar[(k, k)] += s;
        }
        OriginInertia { m: self.m, h: hr + p * self.m, ibar: Sym3::from_lower(&ibar) }
    }

    /// `self += o`: the inertia of both bodies (same frame of expression).
    #[inline(always)]
    pub fn add_assign(&mut self, o: &OriginInertia) {
        self.m += o.m;
        self.h += o.h;
        self.ibar.add_assign(&o.ibar);
    }

    /// The 6×6 matrix in `[angular; linear]` order (as [`Inertia::matrix`]).
    #[inline]
    pub fn matrix(&self) -> Matrix6<f64> {
        let hx = crate::spatial::skew(&self.h);
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.ibar.to_mat3());
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-hx));
        for k in 3..6 {
            out[(k, k)] = self.m;
        }
        out
    }
}

/// The inertia of a body (`i`, in body coordinates) in world coordinates,
/// given the body's world pose `x`: `h = m c_w`, `Ī = R I_c Rᵀ + m (|c_w|² 1 − c_w c_wᵀ)`
/// with `c_w = R c + p`. The congruence `R I_c Rᵀ` computes only its six distinct entries
/// (the lower triangle of `I_c` is read), in lane pairs ([`F64x2`]): rows (0, 1) and (1, 2)
/// of the columns of R are each one load.
#[inline(always)]
pub(crate) fn world_inertia(i: &Inertia, x: &Transform) -> OriginInertia {
    let [r0, r1, r2] = &x.rot.data.0; // the columns of R
    let ic = &i.inertia_com.data.0; // by columns: (row k, column j) is ic[j][k]
    let (m, cb, t) = (i.mass, &i.com, &x.trans);
    let (ld, sp) = (F64x2::load, F64x2::splat);
    // rows (0, 1) ("a") and (1, 2) ("b") of the columns
    let (r0a, r0b, r1a, r1b, r2a, r2b) = (ld(&r0[0..2]), ld(&r0[1..3]), ld(&r1[0..2]), ld(&r1[1..3]), ld(&r2[0..2]), ld(&r2[1..3]));
    // c_w = R c + p: rows (0, 1), and row 2
    let ca = r0a.mul(sp(cb.x)).add(r1a.mul(sp(cb.y))).add(r2a.mul(sp(cb.z))).add(ld(&t.as_slice()[0..2]));
    let cz = r0[2] * cb.x + r1[2] * cb.y + r2[2] * cb.z + t.z;
    // R I_c Rᵀ = zz 1 + R M Rᵀ with M = I_c − zz 1 (M_zz = 0) = L + Lᵀ, L lower triangular
    // with a zero last column; so R M Rᵀ = P + Pᵀ, P = Q [r_0 r_1]ᵀ with the 3 × 2 product
    // Q = R L = [q0 q1] (64 flops for the six entries instead of 75):
    // q0 = r0 l00 + r1 l10 + r2 l20, q1 = r1 l11 + r2 l21, P_ab = q0_a r0_b + q1_a r1_b.
    let zz = ic[2][2];
    let (l00, l11, l10, l20, l21) = (0.5 * (ic[0][0] - zz), 0.5 * (ic[1][1] - zz), ic[0][1], ic[0][2], ic[1][2]);
    let (s00, s10, s20, s11, s21) = (sp(l00), sp(l10), sp(l20), sp(l11), sp(l21));
    let q0a = r0a.mul(s00).add(r1a.mul(s10)).add(r2a.mul(s20));
    let q0b = r0b.mul(s00).add(r1b.mul(s10)).add(r2b.mul(s20));
    let q1a = r1a.mul(s11).add(r2a.mul(s21));
    let q1b = r1b.mul(s11).add(r2b.mul(s21));
    // (P00, P11), (P11, P22); (P01, P02) + (P10, P20); P12 + P21
    let d01 = q0a.mul(r0a).add(q1a.mul(r1a));
    let d12 = q0b.mul(r0b).add(q1b.mul(r1b));
    let e0102 = sp(q0a.lo()).mul(r0b).add(sp(q1a.lo()).mul(r1b)).add(q0b.mul(sp(r0[0])).add(q1b.mul(sp(r1[0]))));
    let e12 = q0b.mul(r0b.swap()).add(q1b.mul(r1b.swap())).sum();
    // + m (|c|² 1 − c cᵀ): diagonal (x, y) += (m cy² + m cz², m cx² + m cz²), z += m cx² + m cy²
    let mca = ca.mul(sp(m));
    let mcz = m * cz;
    let sq = mca.mul(ca); // (m cx², m cy²)
    let (pz, zz2) = (mcz * cz, sp(zz));
    let dxy = d01.add(d01).add(zz2).add(sq.swap().add(sp(pz)));
    let izz = (2.0 * d12.hi() + zz) + (sq.lo() + sq.hi());
    let c12 = F64x2::new(ca.hi(), cz);
    let oxy = e0102.sub(sp(mca.lo()).mul(c12)); // (xy, xz) − m cx (cy, cz)
    let iyz = e12 - mca.hi() * cz;
    OriginInertia { m, h: Vec3::new(mca.lo(), mca.hi(), mcz), ibar: Sym3::new(dxy.lo(), dxy.hi(), izz, oxy.lo(), oxy.hi(), iyz) }
}

#[cfg(test)]
mod tests {
    //! The ten-parameter form against the 6 × 6 matrices of [`Inertia`] (the textbook forms:
    //! `Inertia::matrix`, the spatial transform `X* I X⁻¹`, the parallel-axis sum) on random
    //! inertias, a point mass, a zero mass and a massless rotor.
    use super::*;
    use crate::spatial::{axis_angle, Mat3};
    use nalgebra::Matrix6;

    /// A small deterministic generator (xorshift), uniform in [-1, 1).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
        fn vec3(&mut self, s: f64) -> Vec3 {
            Vec3::new(self.next() * s, self.next() * s, self.next() * s)
        }
        /// A random physical inertia: mass, centre of mass, an SPD rotational inertia
        /// (R diag(d) Rᵀ with d satisfying the triangle inequality).
        fn inertia(&mut self) -> Inertia {
            let r = axis_angle(&self.vec3(1.0).normalize(), 3.0 * self.next());
            let (a, b) = (0.1 + self.next().abs(), 0.1 + self.next().abs());
            let d = Vec3::new(a, b, (a + b) * (0.5 + 0.4 * self.next()));
            Inertia::new(0.1 + 5.0 * self.next().abs(), self.vec3(0.3), r * Mat3::from_diagonal(&d) * r.transpose())
        }
        fn pose(&mut self) -> Transform {
            Transform::new(axis_angle(&self.vec3(1.0).normalize(), 3.1 * self.next()), self.vec3(2.0))
        }
    }

    /// The samples: random inertias, then a point mass (I_c = 0), a zero mass with a
    /// rotational inertia (a rotor: only Ī), and the zero inertia.
    fn samples(rng: &mut Rng) -> Vec<Inertia> {
        let mut v: Vec<Inertia> = (0..40).map(|_| rng.inertia()).collect();
        v.push(Inertia::new(2.5, Vec3::new(0.1, -0.4, 0.25), Mat3::zeros()));
        v.push(Inertia::new(0.0, Vec3::new(0.3, 0.2, -0.1), Mat3::from_diagonal(&Vec3::new(0.01, 0.02, 0.025))));
        v.push(Inertia::zero());
        v
    }

    /// `X*` (forces, B to A) and `X⁻¹` (motions, A to B) as 6 × 6 matrices, `[angular; linear]`.
    fn force_and_inverse_motion(x: &Transform) -> (Matrix6<f64>, Matrix6<f64>) {
        let (mut xf, mut xmi) = (Matrix6::zeros(), Matrix6::zeros());
        for k in 0..6 {
            let mut e = [0.0; 6];
            e[k] = 1.0;
            let f = x.act_force(&Force::new(Vec3::new(e[0], e[1], e[2]), Vec3::new(e[3], e[4], e[5])));
            let m = x.inv_act_motion(&Motion::new(Vec3::new(e[0], e[1], e[2]), Vec3::new(e[3], e[4], e[5])));
            xf.set_column(k, &nalgebra::Vector6::new(f.ang.x, f.ang.y, f.ang.z, f.lin.x, f.lin.y, f.lin.z));
            xmi.set_column(k, &nalgebra::Vector6::new(m.ang.x, m.ang.y, m.ang.z, m.lin.x, m.lin.y, m.lin.z));
        }
        (xf, xmi)
    }

    fn assert_close(a: &Matrix6<f64>, b: &Matrix6<f64>, tol: f64, what: &str) {
        let scale = b.abs().max().max(1.0);
        let err = (a - b).abs().max();
        assert!(err <= tol * scale, "{what}: off by {err:e} (scale {scale:e})\n{a}\n{b}");
    }

    #[test]
    fn sym3_matches_the_full_matrix() {
        let mut rng = Rng(0x9e3779b97f4a7c15);
        for _ in 0..20 {
            let a = rng.inertia().inertia_com;
            let s = Sym3::from_lower(&a);
            assert_eq!(s.to_mat3(), a.lower_triangle() + a.lower_triangle().transpose() - Mat3::from_diagonal(&a.diagonal()));
            let w = rng.vec3(1.0);
            assert!((s.mul_vec(&w) - a * w).norm() <= 1e-15 * a.norm() * w.norm());
            let b = Sym3::from_lower(&rng.inertia().inertia_com);
            let mut sum = s;
            sum.add_assign(&b);
            assert_eq!(sum.to_mat3(), s.to_mat3() + b.to_mat3());
        }
    }

    #[test]
    fn ten_parameters_match_the_six_by_six_form() {
        let mut rng = Rng(0x2545f4914f6cdd1d);
        for i in samples(&mut rng) {
            let o = OriginInertia::from_inertia(&i);
            assert_close(&o.matrix(), &i.matrix(), 1e-15, "from_inertia");
            let v = Motion::new(rng.vec3(1.0), rng.vec3(1.0));
            let (h, h6) = (o.apply(&v), i.matrix() * nalgebra::Vector6::new(v.ang.x, v.ang.y, v.ang.z, v.lin.x, v.lin.y, v.lin.z));
            let h_ = nalgebra::Vector6::new(h.ang.x, h.ang.y, h.ang.z, h.lin.x, h.lin.y, h.lin.z);
            assert!((h_ - h6).abs().max() <= 1e-14 * (1.0 + h6.abs().max()), "apply: {h_} vs {h6}");
        }
    }

    #[test]
    fn paired_forms_match_the_plain_ones() {
        // apply_pairs (CRBA's F = I^c S) and dot_pairs (its S_dᵀ F) against apply and dot
        use crate::spatial::{dot_pairs, force_of_pairs, pairs};
        let mut rng = Rng(0x94d049bb133111eb);
        for i in samples(&mut rng) {
            let o = world_inertia(&i, &rng.pose());
            for _ in 0..5 {
                let v = Motion::new(rng.vec3(1.0), rng.vec3(1.0));
                let (f, fp) = (o.apply(&v), o.apply_pairs(&v));
                let g = force_of_pairs(&fp);
                let scale = 1.0 + f.ang.norm() + f.lin.norm();
                assert!((g.ang - f.ang).norm() + (g.lin - f.lin).norm() <= 1e-14 * scale, "apply_pairs: {g:?} vs {f:?}");
                let s = Motion::new(rng.vec3(1.0), rng.vec3(1.0));
                assert!((dot_pairs(&pairs(s.as_array()), &fp) - s.dot(&f)).abs() <= 1e-14 * scale, "dot_pairs");
            }
        }
    }

    #[test]
    fn world_inertia_is_the_spatial_transform() {
        // I_A = X* I_B X⁻¹, with X = aMb; world_inertia and OriginInertia::transformed both
        let mut rng = Rng(0xd1b54a32d192ed03);
        for i in samples(&mut rng) {
            for _ in 0..5 {
                let x = rng.pose();
                let (xf, xmi) = force_and_inverse_motion(&x);
                let expect = xf * i.matrix() * xmi;
                assert_close(&world_inertia(&i, &x).matrix(), &expect, 1e-14, "world_inertia");
                assert_close(&OriginInertia::from_inertia(&i).transformed(&x).matrix(), &expect, 1e-14, "transformed");
                assert_close(&OriginInertia::from_inertia(&i.transformed(&x)).matrix(), &expect, 1e-14, "Inertia::transformed");
            }
        }
        // the identity pose and a pure translation: the same body
        let i = rng.inertia();
        assert_close(&world_inertia(&i, &Transform::identity()).matrix(), &i.matrix(), 1e-15, "identity pose");
    }

    #[test]
    fn composition_is_the_parallel_axis_sum() {
        // sums of the ten parameters (CRBA's composite) = the 6 × 6 sum = Inertia::add
        // (parallel-axis theorem about the common centre of mass), in any frame
        let mut rng = Rng(0xbf58476d1ce4e5b9);
        let s = samples(&mut rng);
        for (k, a) in s.iter().enumerate() {
            let b = &s[(k * 7 + 3) % s.len()];
            let x = rng.pose();
            let (wa, wb) = (world_inertia(a, &x), world_inertia(b, &x));
            let mut sum = wa;
            sum.add_assign(&wb);
            assert_close(&sum.matrix(), &(wa.matrix() + wb.matrix()), 1e-15, "sum");
            let both = a.add(b);
            assert_close(&sum.matrix(), &world_inertia(&both, &x).matrix(), 1e-13, "parallel-axis sum");
            assert_eq!(sum.m, a.mass + b.mass);
        }
    }
}
