//! Supports of a whole-body controller and the distribution of the contact wrenches
//! (docs/whole_body.md §1, §4).
//!
//! A [`Contact`] is a robot frame held by the ground: a **point** (3 rows: the linear rows
//! of the frame's Jacobian at `point`) or a **surface** (6 rows: the frame's full Jacobian
//! at its origin; the frame's z axis is the ground normal, its x–y the sole's axes).
//!
//! **Distribution.** The motion torque τ (n, as if every dof were actuated) fixes the
//! motion; the actuator torques Γ = τ_j + J_{s,j}ᵀ λ with J_{s,b}ᵀ λ = −τ_b (base rows zero)
//! all give N_sᵀUᵀΓ = N_sᵀτ — the same motion — and the reaction wrenches f_s(τ) + λ
//! (`support::reaction_forces`). So the robot-on-ground wrenches w satisfy the six
//! equations J_{s,b}ᵀ w = J_{s,b}ᵀ f_s(τ) − τ_b (the resultant), and the m_s − 6 others
//! are the internal forces. [`Distribution::solve`] picks the w of least ‖S w‖ (S: 1 on
//! forces, 1/ℓ_i on the moments of contact i, ℓ_i = ℓ × its share of the load at the last
//! call) whose ground forces keep f_n ≥ f_min, inside the inscribed friction pyramid
//! |f·t_k| ≤ margin · μ/√2 · f_n and, for surfaces with a size, the centre of pressure
//! within cop_margin of the sole: with w̃ = S w = w̃_p + Z ξ (w̃_p the least-norm particular
//! solution, Z an orthonormal basis of the internal forces) this is the QP
//! min ½‖ξ‖² s.t. C S⁻¹ Z ξ ≤ d − C S⁻¹ w̃_p, solved by [`crate::linalg::Hildreth`].

use crate::error::{Error, Result};
use super::tension::{Tension, TensionRows};
use crate::linalg::{orthonormal_complement, Hildreth, QpStatus};
use crate::model::Model;
use crate::spatial::{Transform, Vec3};
use nalgebra::{DMatrix, DVector};

/// The kind of a support.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactKind {
    Point,
    /// A flat foot; `size`: the sole's half-lengths (x, y) about the frame origin, for the
    /// centre-of-pressure constraint (None: no such constraint).
    Surface { size: Option<(f64, f64)> },
}

/// Defaults of a support (the `opspace.control.Contact` defaults, through
/// `opspace._core.defaults()`): Coulomb μ, and no contact stabilization.
pub const DEFAULT_FRICTION: f64 = 0.7;
pub const DEFAULT_KP: f64 = 0.0;
pub const DEFAULT_KV: f64 = 0.0;

/// A support of the robot on the ground.
#[derive(Clone, Debug)]
pub struct Contact {
    pub frame: usize,
    pub kind: ContactKind,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// The contact point in frame coordinates (point contacts).
    pub point: Vec3,
    /// The ground normal (world) for a point contact; a surface's is its frame's z.
    pub normal: Vec3,
    /// Contact stabilization gains: J_s q̈ + J̇_s q̇ = −k_v J_s q̇ − k_p e_s (e_s: drift of the
    /// contact from where it was at the first call; as TSID's contact tasks). 0: none.
    pub kp: f64,
    pub kv: f64,
}

impl Contact {
    pub fn new(model: &Model, frame: &str, kind: ContactKind, friction: f64, point: Option<Vec3>) -> Result<Self> {
        let frame = model.frame_id(frame)?;
        if !(friction > 0.0 && friction.is_finite()) {
            return Err(Error::invalid("friction", format!("must be finite and positive, got {friction}")));
        }
        if let ContactKind::Surface { size: Some((lx, ly)) } = kind {
            if !(lx > 0.0 && ly > 0.0 && lx.is_finite() && ly.is_finite()) {
                return Err(Error::invalid("contact size", format!("half-lengths must be finite and positive, got ({lx}, {ly})")));
            }
        }
        let point = point.unwrap_or_else(Vec3::zeros);
        if !point.iter().all(|x| x.is_finite()) {
            return Err(Error::invalid("contact point", "must be finite"));
        }
        if matches!(kind, ContactKind::Surface { .. }) && point != Vec3::zeros() {
            return Err(Error::invalid("contact point", "a surface contact acts at its frame's origin (move the frame instead)"));
        }
        Ok(Contact { frame, kind, friction, point, normal: Vec3::z(), kp: DEFAULT_KP, kv: DEFAULT_KV })
    }

    /// Rows of this support in J_s: 3 (point) or 6 (surface).
    pub fn dim(&self) -> usize {
        match self.kind {
            ContactKind::Point => 3,
            ContactKind::Surface { .. } => 6,
        }
    }

    /// Constraint rows on this contact's robot-on-ground wrench.
    pub fn n_constraints(&self) -> usize {
        match self.kind {
            ContactKind::Point | ContactKind::Surface { size: None } => 5,
            ContactKind::Surface { size: Some(_) } => 9,
        }
    }
}

/// Margins of the distribution's constraints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margins {
    /// f_n ≥ this fraction of an even share of the weight, M |g| / n_contacts.
    pub min_normal_fraction: f64,
    /// |f·t_k| ≤ friction · μ/√2 · f_n (0.7: at 0.9 a corner of the unloaded Talos foot slid during the push).
    pub friction: f64,
    /// |CoP_x| ≤ cop · l_x, |CoP_y| ≤ cop · l_y.
    pub cop: f64,
    /// ℓ (m): a moment weighs like a force at this lever (scaled by the contact's load share).
    pub moment_length: f64,
}

impl Margins {
    /// Each margin finite; friction and cop in (0, 1]; moment_length > 0.
    pub fn validate(&self) -> Result<()> {
        let bad = |w: &str, v: f64, m: &str| Err(Error::invalid(w, format!("{m}, got {v}")));
        if !self.min_normal_fraction.is_finite() || self.min_normal_fraction < 0.0 {
            return bad("min_normal_fraction", self.min_normal_fraction, "must be finite and non-negative");
        }
        for (w, x) in [("friction margin", self.friction), ("cop margin", self.cop)] {
            if !(x > 0.0 && x <= 1.0) {
                return bad(w, x, "must be in (0, 1]");
            }
        }
        if !(self.moment_length > 0.0 && self.moment_length.is_finite()) {
            return bad("moment_length", self.moment_length, "must be finite and positive");
        }
        Ok(())
    }
}

impl Default for Margins {
    fn default() -> Self {
        Margins { min_normal_fraction: 0.1, friction: 0.7, cop: 0.7, moment_length: 0.05 }
    }
}

/// Workspace of the wrench distribution.
#[derive(Clone, Debug)]
pub struct Distribution {
    pub ms: usize,
    pub margins: Margins,
    /// S (m_s), the weights of the last call.
    pub s: DVector<f64>,
    /// The normal ground force of each contact at the last call (for the load shares).
    pub normal: Vec<f64>,
    /// The QP's report at the last call.
    pub status: QpStatus,
    /// Desired internal tensions (virtual linkage; `tension.rs`), if any.
    pub tensions: Option<TensionRows>,
    b: DMatrix<f64>,    // S⁻¹ J_{s,b} (ms × 6)
    btb: DMatrix<f64>,  // BᵀB (6 × 6), its Cholesky in place
    p: Vec<f64>,        // a column of I − B(BᵀB)⁻¹Bᵀ (ms)
    z: DMatrix<f64>,    // orthonormal internal basis (ms × k)
    c: DMatrix<f64>,    // constraint rows on w (r × ms)
    d: DVector<f64>,
    cz: DMatrix<f64>,   // C S⁻¹ Z (r × k)
    dz: DVector<f64>,
    wp: DVector<f64>,   // w̃_p
    r6: DVector<f64>,
    xi: DVector<f64>,
    qp: Hildreth,
}

impl Distribution {
    pub fn new(contacts: &[Contact]) -> Self {
        let ms: usize = contacts.iter().map(|c| c.dim()).sum();
        let r: usize = contacts.iter().map(|c| c.n_constraints()).sum();
        let k = ms.saturating_sub(6);
        Distribution {
            ms,
            margins: Margins::default(),
            s: DVector::from_element(ms, 1.0),
            normal: vec![0.0; contacts.len()],
            status: QpStatus::default(),
            tensions: None,
            b: DMatrix::zeros(ms, 6),
            btb: DMatrix::zeros(6, 6),
            p: vec![0.0; ms],
            z: DMatrix::zeros(ms, k),
            c: DMatrix::zeros(r, ms),
            d: DVector::zeros(r),
            cz: DMatrix::zeros(r, k),
            dz: DVector::zeros(r),
            wp: DVector::zeros(ms),
            r6: DVector::zeros(6),
            xi: DVector::zeros(k),
            qp: Hildreth::new(k, r),
        }
    }

    /// The constraint rows C w ≤ d on the robot-on-ground wrenches w (C = −C_ground).
    fn constraints(&mut self, contacts: &[Contact], poses: &[Transform], weight: f64) {
        self.c.fill(0.0);
        let f_min = self.margins.min_normal_fraction * weight / contacts.len() as f64;
        let (mut row, mut o) = (0, 0);
        for (ct, x) in contacts.iter().zip(poses) {
            let r = &x.rot;
            let (n, t1, t2) = match ct.kind {
                ContactKind::Point => {
                    let n = ct.normal.normalize();
                    let a = if n.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() };
                    let t1 = (a - n * n.dot(&a)).normalize();
                    (n, t1, n.cross(&t1))
                }
                ContactKind::Surface { .. } => (r.column(2).into_owned(), r.column(0).into_owned(), r.column(1).into_owned()),
            };
            let mu = self.margins.friction * ct.friction / std::f64::consts::SQRT_2;
            // ground force f_g = −w: rows written as a_fᵀ f_g + a_mᵀ m_g ≤ rhs, stored negated
            let put = |row: usize, af: Vec3, am: Option<Vec3>, rhs: f64, c: &mut DMatrix<f64>, d: &mut DVector<f64>| {
                for k in 0..3 {
                    c[(row, o + k)] = -af[k];
                    if let Some(am) = am {
                        c[(row, o + 3 + k)] = -am[k];
                    }
                }
                d[row] = rhs;
            };
            put(row, -n, None, -f_min, &mut self.c, &mut self.d);
            row += 1;
            for t in [t1, t2] {
                for sgn in [1.0, -1.0] {
                    put(row, t * sgn - n * mu, None, 0.0, &mut self.c, &mut self.d);
                    row += 1;
                }
            }
            if let ContactKind::Surface { size: Some((lx, ly)) } = ct.kind {
                let (lx, ly) = (lx * self.margins.cop, ly * self.margins.cop);
                for sgn in [1.0, -1.0] {
                    put(row, -n * lx, Some(t2 * sgn), 0.0, &mut self.c, &mut self.d); // |m·t2| ≤ lx f_n
                    row += 1;
                    put(row, -n * ly, Some(t1 * sgn), 0.0, &mut self.c, &mut self.d); // |m·t1| ≤ ly f_n
                    row += 1;
                }
            }
            o += ct.dim();
        }
    }

    /// S: 1 on forces; on the moments of contact i, 1/(ℓ · share_i) with share_i its
    /// normal force at the last call over the mean (at least the minimum-normal fraction).
    fn weights(&mut self, contacts: &[Contact]) {
        // weights: moments against the contact's share of the load at the last call
        let mean = self.normal.iter().sum::<f64>() / self.normal.len() as f64;
        let mut o = 0;
        for (i, ct) in contacts.iter().enumerate() {
            for k in 0..ct.dim() {
                self.s[o + k] = if k < 3 {
                    1.0
                } else {
                    let share = if mean > 0.0 { (self.normal[i] / mean).max(self.margins.min_normal_fraction) } else { 1.0 };
                    1.0 / (self.margins.moment_length * share)
                };
            }
            o += ct.dim();
        }
    }

    /// The constraints in ξ: C S⁻¹ Z ξ ≤ d − C S⁻¹ w̃_p (into cz, dz); returns their number.
    fn constraints_in_xi(&mut self) -> usize {
        let (ms, k, rows) = (self.ms, self.z.ncols(), self.c.nrows());
        for r in 0..rows {
            let mut s = self.d[r];
            for i in 0..ms {
                s -= self.c[(r, i)] / self.s[i] * self.wp[i];
            }
            self.dz[r] = s;
            for j in 0..k {
                let mut a = 0.0;
                for i in 0..ms {
                    a += self.c[(r, i)] / self.s[i] * self.z[(i, j)];
                }
                self.cz[(r, j)] = a;
            }
        }
        rows
    }

    /// Sets desired internal tensions (between contacts, by index; `tension.rs`); an empty
    /// list removes them. Set-up: sizes the tension workspace.
    pub fn set_tensions(&mut self, contacts: &[Contact], tensions: &[Tension]) -> Result<()> {
        let r: usize = contacts.iter().map(|c| c.n_constraints()).sum();
        self.tensions = if tensions.is_empty() { None } else { Some(TensionRows::new(contacts, tensions, r)?) };
        Ok(())
    }

    /// Chooses the robot-on-ground wrenches `w` (m_s) given the base columns `jsb` of J_s
    /// (m_s × 6 view as a matrix), the reaction forces `f0` of the motion torque and its
    /// base rows `tau_b` (6); `poses`: each contact frame's world pose; `weight` = M|g|.
    /// Writes `w`. Errors: supports that do not hold the base (J_{s,b} rank < 6), desired
    /// tensions that are not independent internal forces.
    pub fn solve(
        &mut self,
        contacts: &[Contact],
        poses: &[Transform],
        weight: f64,
        jsb: &DMatrix<f64>,
        f0: &DVector<f64>,
        tau_b: &[f64],
        w: &mut DVector<f64>,
    ) -> Result<()> {
        let ms = self.ms;
        self.weights(contacts);
        // B = S⁻¹ J_{s,b}; r = J_{s,b}ᵀ f0 − τ_b; w̃_p = B (BᵀB)⁻¹ r
        for i in 0..ms {
            for j in 0..6 {
                self.b[(i, j)] = jsb[(i, j)] / self.s[i];
            }
        }
        for j in 0..6 {
            let mut s = -tau_b[j];
            for i in 0..ms {
                s += jsb[(i, j)] * f0[i];
            }
            self.r6[j] = s;
        }
        for a in 0..6 {
            for c in 0..6 {
                self.btb[(a, c)] = (0..ms).map(|i| self.b[(i, a)] * self.b[(i, c)]).sum();
            }
        }
        let thr = 1e-12 * (0..6).map(|i| self.btb[(i, i)]).fold(0.0f64, f64::max);
        if crate::linalg::cholesky(self.btb.as_mut_slice(), 6, thr).is_err() {
            return Err(Error::Singular("the supports do not hold the floating base (their base columns have rank < 6)".into()));
        }
        crate::linalg::chol_solve(self.btb.as_slice(), 6, self.r6.as_mut_slice());
        self.wp.gemv(1.0, &self.b, &self.r6, 0.0);
        // Z: the internal directions, the orthogonal complement of range(B)
        orthonormal_complement(&self.b, self.btb.as_slice(), &mut self.p, self.r6.as_mut_slice(), &mut self.z);
        let k = self.z.ncols();
        self.constraints(contacts, poses, weight);
        let rows = self.constraints_in_xi();
        self.xi.fill(0.0);
        self.status = if let Some(tr) = self.tensions.as_mut() {
            // the desired tensions as equality rows: ξ = ξ_e + N_E η (tension.rs)
            tr.reduce(contacts, poses, &self.s, &self.z, &self.wp, &self.cz, &self.dz, rows)?;
            tr.solve(rows, &mut self.xi)
        } else if k > 0 {
            self.qp.solve(&self.cz, &self.dz, rows, &mut self.xi)
        } else {
            QpStatus { converged: true, ..Default::default() }
        };
        // w = S⁻¹ (w̃_p + Z ξ)
        w.copy_from(&self.wp);
        w.gemv(1.0, &self.z, &self.xi, 1.0);
        for i in 0..ms {
            w[i] /= self.s[i];
        }
        // remember each contact's ground normal force (= −w·n)
        let mut o = 0;
        for (i, (ct, x)) in contacts.iter().zip(poses).enumerate() {
            let n = match ct.kind {
                ContactKind::Point => ct.normal.normalize(),
                ContactKind::Surface { .. } => x.rot.column(2).into_owned(),
            };
            self.normal[i] = -(w[o] * n[0] + w[o + 1] * n[1] + w[o + 2] * n[2]);
            o += ct.dim();
        }
        if let Some(tr) = self.tensions.as_mut() {
            tr.measure(w);
        }
        Ok(())
    }
}

/// The stacked support Jacobian J_s (m_s × nv, world axes; a point contact's 3 linear rows
/// at its point, a surface's 6 rows at its frame origin) and J̇_s q̇ (m_s) of `contacts`,
/// and each contact frame's world pose. Needs forward kinematics with velocity.
/// `j6` (6 × nv) is scratch.
pub fn support_jacobian(
    model: &Model,
    data: &crate::Data,
    contacts: &[Contact],
    j6: &mut DMatrix<f64>,
    js: &mut DMatrix<f64>,
    hs: &mut DVector<f64>,
    poses: &mut [Transform],
) -> Result<()> {
    use crate::kinematics::{self, Expressed};
    let ms: usize = contacts.iter().map(|c| c.dim()).sum();
    if js.nrows() != ms || js.ncols() != model.nv || hs.len() != ms || poses.len() != contacts.len() {
        return Err(Error::shape("support Jacobian", format!("({ms}, {})", model.nv), format!("({}, {})", js.nrows(), js.ncols())));
    }
    let mut o = 0;
    for (k, c) in contacts.iter().enumerate() {
        kinematics::frame_jacobian(model, data, c.frame, &c.point, Expressed::World, j6)?;
        let h = kinematics::frame_jacobian_dot_times_v(model, data, c.frame, &c.point, Expressed::World)?;
        poses[k] = kinematics::frame_pose(model, data, c.frame)?;
        for r in 0..c.dim() {
            js.row_mut(o + r).copy_from(&j6.row(r));
            hs[o + r] = h[r];
        }
        o += c.dim();
    }
    Ok(())
}
