//! Desired internal tensions between supports: the virtual linkage of Sentis, Park &
//! Khatib (T-RO 26(3), 2010, §III), as equality rows of the wrench distribution
//! (docs/whole_body.md §4).
//!
//! The tension of the virtual link between supports a and b, with f_a, f_b the forces the
//! ground applies on the robot at their reference points p_a, p_b (a surface's frame
//! origin, a point contact's point) and e_ab = (p_b − p_a)/‖p_b − p_a‖, is
//!
//! ```text
//! t_ab = ½ (f_b − f_a) · e_ab          (> 0: the link is stretched, the ground pulls the
//!                                        supports apart — the robot pulls its feet together)
//! ```
//!
//! A pair of opposite forces along the line p_a p_b has no resultant force and no moment
//! about any point, so the tensions are internal forces: they live in the null space of
//! the map from the contact wrenches to their resultant, and the controller sets them
//! without changing any task's acceleration. With the distribution's variables
//! w = S⁻¹ (w̃_p + Z ξ) (robot-on-ground wrenches, `contact.rs`) the desired tensions are
//! the rows E ξ = e, E = A S⁻¹ Z, e = t_d − A S⁻¹ w̃_p (A: the tension rows on w). With
//! ξ = ξ_e + N_E η, ξ_e = Eᵀ (E Eᵀ)⁻¹ e (in range Eᵀ) and N_E an orthonormal basis of
//! null(E), ‖ξ‖² = ‖ξ_e‖² + ‖η‖²: the least-norm problem keeps its identity Hessian in η,
//! under the constraints C S⁻¹ Z N_E η ≤ d − C S⁻¹ (w̃_p + Z ξ_e).

use super::contact::Contact;
use crate::error::{Error, Result};
use crate::linalg::{orthonormal_complement, Hildreth, QpStatus};
use crate::spatial::{Transform, Vec3};
use nalgebra::{DMatrix, DVector};

/// A desired tension `value` (N) of the virtual link between supports `a` and `b`
/// (indices in the controller's contact list).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tension {
    pub a: usize,
    pub b: usize,
    pub value: f64,
}

/// The reference point of a support in world coordinates (where its force acts).
pub fn contact_point(c: &Contact, pose: &Transform) -> Vec3 {
    pose.act_point(&c.point)
}

/// Workspace of the tension rows (set up once; [`TensionRows::reduce`] allocates nothing).
#[derive(Clone, Debug)]
pub struct TensionRows {
    pub tensions: Vec<Tension>,
    /// The tensions of the wrenches chosen at the last call (N).
    pub measured: DVector<f64>,
    offsets: Vec<usize>,
    a: DMatrix<f64>,     // tension rows on w (nt × ms)
    et: DMatrix<f64>,    // Eᵀ (k × nt)
    gram: DMatrix<f64>,  // E Eᵀ, its Cholesky factor in place (nt × nt)
    e: DVector<f64>,     // e, then (E Eᵀ)⁻¹ e
    pub(crate) xi_e: DVector<f64>,
    pub(crate) ne: DMatrix<f64>, // N_E (k × (k − nt))
    pub(crate) cn: DMatrix<f64>, // C S⁻¹ Z N_E (r × (k − nt))
    pub(crate) dn: DVector<f64>,
    pub(crate) eta: DVector<f64>,
    pub(crate) qp: Hildreth,
    p: Vec<f64>,
    r: Vec<f64>,
}

impl TensionRows {
    /// Checks the pairs (distinct, existing supports, each pair once, finite values, at most
    /// k = m_s − 6 of them: the internal forces) and sizes the workspace for r constraint rows.
    pub fn new(contacts: &[Contact], tensions: &[Tension], r: usize) -> Result<Self> {
        let ms: usize = contacts.iter().map(|c| c.dim()).sum();
        let k = ms.saturating_sub(6);
        let nt = tensions.len();
        if nt > k {
            return Err(Error::invalid("internal_forces", format!("{nt} tensions, but the supports have only {k} internal forces (m_s − 6)")));
        }
        for (i, t) in tensions.iter().enumerate() {
            let nc = contacts.len();
            if t.a >= nc || t.b >= nc {
                return Err(Error::invalid("internal_forces", format!("tension {i}: contact index out of range ({} and {}, {nc} contacts)", t.a, t.b)));
            }
            if t.a == t.b {
                return Err(Error::invalid("internal_forces", format!("tension {i}: a tension needs two different contacts, got {} twice", t.a)));
            }
            if !t.value.is_finite() {
                return Err(Error::NonFinite { what: "internal_forces (tension)".into(), index: i, value: t.value });
            }
            if tensions[..i].iter().any(|u| (u.a, u.b) == (t.a, t.b) || (u.a, u.b) == (t.b, t.a)) {
                return Err(Error::invalid("internal_forces", format!("tension {i}: the pair ({}, {}) is given twice", t.a, t.b)));
            }
        }
        let mut offsets = Vec::with_capacity(contacts.len());
        let mut o = 0;
        for c in contacts {
            offsets.push(o);
            o += c.dim();
        }
        Ok(TensionRows {
            tensions: tensions.to_vec(),
            measured: DVector::zeros(nt),
            offsets,
            a: DMatrix::zeros(nt, ms),
            et: DMatrix::zeros(k, nt),
            gram: DMatrix::zeros(nt, nt),
            e: DVector::zeros(nt),
            xi_e: DVector::zeros(k),
            ne: DMatrix::zeros(k, k - nt),
            cn: DMatrix::zeros(r, k - nt),
            dn: DVector::zeros(r),
            eta: DVector::zeros(k - nt),
            qp: Hildreth::new(k - nt, r),
            p: vec![0.0; k],
            r: vec![0.0; nt],
        })
    }

    /// Sets the desired values (N), in the order of the tensions given at set-up.
    pub fn set_values(&mut self, values: &[f64]) -> Result<()> {
        crate::error::check_vector("internal_forces (tensions)", values, self.tensions.len())?;
        for (t, &v) in self.tensions.iter_mut().zip(values) {
            t.value = v;
        }
        Ok(())
    }

    /// The rows A on the robot-on-ground wrenches w: t_ab = ½ (w_a − w_b) · e_ab (f = −w).
    fn rows(&mut self, contacts: &[Contact], poses: &[Transform]) -> Result<()> {
        self.a.fill(0.0);
        for (row, t) in self.tensions.iter().enumerate() {
            let (pa, pb) = (contact_point(&contacts[t.a], &poses[t.a]), contact_point(&contacts[t.b], &poses[t.b]));
            let d = pb - pa;
            let len = d.norm();
            if !(len > 1e-9) {
                return Err(Error::invalid("internal_forces", format!("tension {row}: contacts {} and {} are at the same point", t.a, t.b)));
            }
            for k in 0..3 {
                self.a[(row, self.offsets[t.a] + k)] = 0.5 * d[k] / len;
                self.a[(row, self.offsets[t.b] + k)] = -0.5 * d[k] / len;
            }
        }
        Ok(())
    }

    /// The reduced problem in η: from S (weights), Z (ms × k), w̃_p and the constraints in ξ
    /// (cz: C S⁻¹ Z, dz = d − C S⁻¹ w̃_p, their first `rows` rows) it writes ξ_e, N_E and
    /// C S⁻¹ Z N_E, dz − C S⁻¹ Z ξ_e. Errors: tensions that are not independent internal
    /// forces (E Eᵀ singular).
    #[allow(clippy::too_many_arguments)]
    pub fn reduce(&mut self, contacts: &[Contact], poses: &[Transform], s: &DVector<f64>, z: &DMatrix<f64>, wp: &DVector<f64>, cz: &DMatrix<f64>, dz: &DVector<f64>, rows: usize) -> Result<()> {
        self.rows(contacts, poses)?;
        let (nt, ms, k) = (self.tensions.len(), s.len(), z.ncols());
        for t in 0..nt {
            let mut e = self.tensions[t].value;
            for i in 0..ms {
                e -= self.a[(t, i)] / s[i] * wp[i];
            }
            self.e[t] = e;
            for j in 0..k {
                self.et[(j, t)] = (0..ms).map(|i| self.a[(t, i)] / s[i] * z[(i, j)]).sum();
            }
        }
        for a in 0..nt {
            for b in 0..nt {
                self.gram[(a, b)] = (0..k).map(|j| self.et[(j, a)] * self.et[(j, b)]).sum();
            }
        }
        let thr = 1e-10 * (0..nt).map(|i| self.gram[(i, i)]).fold(0.0f64, f64::max);
        if crate::linalg::cholesky(self.gram.as_mut_slice(), nt, thr).is_err() {
            return Err(Error::Singular("internal_forces: the desired tensions are not independent internal forces of these supports".into()));
        }
        crate::linalg::chol_solve(self.gram.as_slice(), nt, self.e.as_mut_slice());
        self.xi_e.gemv(1.0, &self.et, &self.e, 0.0);
        orthonormal_complement(&self.et, self.gram.as_slice(), &mut self.p, &mut self.r, &mut self.ne);
        let kn = self.ne.ncols();
        for r in 0..rows {
            let mut dv = dz[r];
            for j in 0..k {
                dv -= cz[(r, j)] * self.xi_e[j];
            }
            self.dn[r] = dv;
            for c in 0..kn {
                self.cn[(r, c)] = (0..k).map(|j| cz[(r, j)] * self.ne[(j, c)]).sum();
            }
        }
        Ok(())
    }

    /// Solves the reduced QP and writes ξ = ξ_e + N_E η.
    pub fn solve(&mut self, rows: usize, xi: &mut DVector<f64>) -> QpStatus {
        self.eta.fill(0.0);
        let status = if self.eta.is_empty() { QpStatus { converged: true, ..Default::default() } } else { self.qp.solve(&self.cn, &self.dn, rows, &mut self.eta) };
        xi.copy_from(&self.xi_e);
        xi.gemv(1.0, &self.ne, &self.eta, 1.0);
        status
    }

    /// The tensions of the chosen wrenches w (into `measured`).
    pub fn measure(&mut self, w: &DVector<f64>) {
        self.measured.gemv(1.0, &self.a, w, 0.0);
    }
}
