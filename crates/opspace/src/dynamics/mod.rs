//! Joint-space dynamics `A(q) q̈ + b(q, q̇) + g(q) = Γ`: the recursive
//! algorithms (RNEA, CRBA, ABA, a gravity-only pass), a sparse factorization of
//! A, the notes' explicit forms, Christoffel symbols, energies.
//!
//! References: R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008
//! ("RBDA"): RNEA §5.3 Table 5.1, CRBA §6.2 Table 6.2, ABA §7.3 Table 7.1,
//! LTDL factorization §6.5 Table 6.3/6.4; R. Featherstone, "Exploiting sparsity
//! in operational-space dynamics", IJRR 29(10), 2010.
//!
//! Conventions shared by every function here:
//! - Spatial vectors are Featherstone's Plücker vectors ([`Motion`] `(ω, v)`,
//!   [`Force`] `(n, f)`), see [`crate::spatial`].
//! - Gravity enters as a fictitious acceleration `−g` of the world
//!   (RBDA §5.3), `g = model.gravity`; it is read from the model at each call.
//! - The velocity basis of a floating joint is that of the model: `v = [linear,
//!   angular]` of the child body in its own axes. Derivatives "∂/∂q_k" of a
//!   floating joint's coordinates are taken along these tangent directions
//!   (`q ⊕ ε e_k`, see [`crate::Model::integrate`]); see [`christoffel`](mod@christoffel).
//! - External forces are given per body (one [`Force`] per moving body, index
//!   = body index), **in body axes at the body frame's origin** (the frame of
//!   the joint that carries the body, as `data.o_m_i(i)` places it), and are
//!   forces applied *to* the body by the environment (so they enter the
//!   equations as `Γ = A q̈ + b + g − Σ J_iᵀ f_i`). This is Pinocchio's `fext`
//!   convention. [`body_force_from_world`] converts a world wrench.
//! - Every function checks its inputs (shape, finiteness) and returns a
//!   specific [`crate::Error`]; once the workspace is built none of the
//!   recursive algorithms or the factorization allocates.

mod aba;
pub mod christoffel;
mod crba;
mod energy;
mod explicit;
mod inertia;
mod ltdl;
mod rnea;

pub use aba::aba;
pub use christoffel::{christoffel_b, christoffel_c, christoffel_symbols, coriolis_matrix, mass_matrix_derivatives, pair_products, Tensor3};
pub use crba::crba;
pub(crate) use crba::crba_at_poses;
pub(crate) use rnea::bias_at_poses;
pub use energy::{kinetic_energy, potential_energy};
pub use explicit::{com_jacobian, gravity_explicit, mass_matrix_explicit};
pub use ltdl::{
    factor_mass_matrix, mass_matrix_d, mass_matrix_factor, mass_matrix_inverse, mass_matrix_l_solve_in_place,
    mass_matrix_lt_solve_in_place, mass_matrix_solve_in_place, mass_matrix_solve_matrix_in_place, AFactor, Ltdl,
};
pub use inertia::OriginInertia;
pub(crate) use inertia::world_inertia;
pub use rnea::{bias_forces, coriolis_centrifugal, gravity, rnea};

use crate::error::{check_finite, Error, Result};
use crate::kinematics::KinematicsData;
use crate::model::Model;
use crate::spatial::{Force, Motion, Vec3};
use nalgebra::{DMatrix, DVector, Matrix6};

/// Checks that `data` was built for `model` (a mismatch is an error, not a panic).
#[inline]
pub(crate) fn check_data(model: &Model, data: &impl DynamicsWorkspace) -> Result<()> {
    let (data, dd) = data.parts();
    let nb = model.nbodies();
    // Data::new sizes every field from the model; these tell a Data built for another model.
    let ok = data.b_m_i.len() == nb && data.li_m_i.len() == nb && dd.f.len() == nb && dd.mass_matrix.nrows() == model.nv;
    if ok {
        Ok(())
    } else {
        Err(Error::invalid("data", format!("this Data was not built for model '{}' (nv = {}, {nb} bodies)", model.name, model.nv)))
    }
}

/// The parts of a workspace the dynamics functions use, borrowed split by field: the
/// kinematics part (read, and written as forward kinematics writes it by the recursions
/// whose first pass is FK) and the dynamics part. The dynamics functions take any
/// `impl DynamicsWorkspace`; the composite workspace `Data` (above the task layer)
/// implements it, so this layer names nothing above it.
pub trait DynamicsWorkspace: AsRef<KinematicsData> + AsMut<KinematicsData> {
    /// The kinematics and dynamics parts, shared.
    fn parts(&self) -> (&KinematicsData, &DynamicsData);
    /// The kinematics and dynamics parts, each borrowed mutably (disjoint fields).
    fn parts_mut(&mut self) -> (&mut KinematicsData, &mut DynamicsData);
}

/// Workspace of the dynamics algorithms, preallocated with the composite `Data`.
/// Outputs are the public fields named in each function's doc comment; the
/// others are intermediate quantities, documented for inspection.
#[derive(Clone, Debug)]
pub struct DynamicsData {
    /// RNEA: body velocities, body axes.
    pub v: Vec<Motion>,
    /// RNEA: body accelerations (with the fictitious `−g`), body axes.
    pub a: Vec<Motion>,
    /// RNEA: forces transmitted across each joint, body axes.
    pub f: Vec<Force>,
    /// CRBA / ABA: motion subspace columns (one per dof), world axes at the origin of B.
    pub s: Vec<Motion>,
    /// CRBA: composite inertia of the subtree of each body, world axes at the origin of B.
    pub ic: Vec<OriginInertia>,
    /// ABA: velocity-product accelerations `c_i = v_i × S_i q̇_i`, world.
    pub c: Vec<Motion>,
    /// ABA: articulated-body inertias, world, `[angular; linear]` order.
    pub ia: Vec<Matrix6<f64>>,
    /// ABA: articulated bias forces, world.
    pub pa: Vec<Force>,
    /// ABA: `U = I^A S`, one per dof.
    pub u_col: Vec<Force>,
    /// ABA: `D⁻¹ = (Sᵀ I^A S)⁻¹` per body (top-left `nv × nv` block used).
    pub d_inv: Vec<Matrix6<f64>>,
    /// ABA: `u = τ − Sᵀ p^A`, one per dof.
    pub u: Vec<f64>,
    /// ABA: body accelerations `a_i` (q̈ included, with the fictitious `−g`), world axes
    /// at the origin of B. (Not `KinematicsData::oa`, the bias acceleration at q̈ = 0 without
    /// gravity, written by forward kinematics with velocity.)
    pub a_world: Vec<Motion>,
    /// Output of [`rnea`]: Γ.
    pub tau: DVector<f64>,
    /// Output of [`coriolis_centrifugal`] and [`bias_forces`]: b(q, q̇) (the one copy of b).
    pub b: DVector<f64>,
    /// Output of [`gravity`] and [`bias_forces`]: g(q) (the one copy of g).
    pub g: DVector<f64>,
    /// Output of [`aba`]: q̈.
    pub ddq: DVector<f64>,
    /// Output of [`crba`]: A(q), full and symmetric.
    pub mass_matrix: DMatrix<f64>,
    /// Output of [`factor_mass_matrix`]: the LTDL factors of A in place
    /// (`D` on the diagonal, `L` strictly below it; the upper part is unused).
    pub ltdl: DMatrix<f64>,
    /// Whether `ltdl` holds the factors of the current `mass_matrix`
    /// (cleared by [`crba`], set by [`factor_mass_matrix`]).
    pub factorized: bool,
}

impl DynamicsData {
    pub fn new(model: &Model) -> Self {
        let nb = model.nbodies();
        let nv = model.nv;
        DynamicsData {
            v: vec![Motion::zero(); nb],
            a: vec![Motion::zero(); nb],
            f: vec![Force::zero(); nb],
            s: vec![Motion::zero(); nv],
            ic: vec![OriginInertia::zero(); nb],
            c: vec![Motion::zero(); nb],
            ia: vec![Matrix6::zeros(); nb],
            pa: vec![Force::zero(); nb],
            u_col: vec![Force::zero(); nv],
            d_inv: vec![Matrix6::zeros(); nb],
            u: vec![0.0; nv],
            a_world: vec![Motion::zero(); nb],
            tau: DVector::zeros(nv),
            b: DVector::zeros(nv),
            g: DVector::zeros(nv),
            ddq: DVector::zeros(nv),
            mass_matrix: DMatrix::zeros(nv, nv),
            ltdl: DMatrix::zeros(nv, nv),
            factorized: false,
        }
    }
}

impl Default for DynamicsData {
    fn default() -> Self {
        DynamicsData {
            v: Vec::new(),
            a: Vec::new(),
            f: Vec::new(),
            s: Vec::new(),
            ic: Vec::new(),
            c: Vec::new(),
            ia: Vec::new(),
            pa: Vec::new(),
            u_col: Vec::new(),
            d_inv: Vec::new(),
            u: Vec::new(),
            a_world: Vec::new(),
            tau: DVector::zeros(0),
            b: DVector::zeros(0),
            g: DVector::zeros(0),
            ddq: DVector::zeros(0),
            mass_matrix: DMatrix::zeros(0, 0),
            ltdl: DMatrix::zeros(0, 0),
            factorized: false,
        }
    }
}

/// Converts a wrench given in world axes — a force `force` applied at the
/// world point `point` plus a pure moment `moment` — into the body-axes,
/// body-origin [`Force`] the dynamics functions take for body `body`.
///
/// Needs the world pose of the body, `data.o_m_i(body)`
/// ([`crate::kinematics::forward_kinematics`], [`crba`] or [`aba`] write it).
pub fn body_force_from_world(model: &Model, data: &impl AsRef<KinematicsData>, body: usize, point: &Vec3, force: &Vec3, moment: &Vec3) -> Result<Force> {
    if body >= model.nbodies() {
        return Err(Error::invalid("body", format!("index {body} out of range (the model has {} bodies)", model.nbodies())));
    }
    check_finite("point", point.as_slice())?;
    check_finite("force", force.as_slice())?;
    check_finite("moment", moment.as_slice())?;
    // the wrench at the body origin, world axes (the lever arm from the body origin,
    // not from the world origin: no round-off from the distance to the world origin),
    // then in body axes
    let o = data.as_ref().o_m_i(body);
    let n = moment + (point - o.trans).cross(force);
    Ok(Force { ang: o.rot.tr_mul(&n), lin: o.rot.tr_mul(force) })
}

/// Checks an optional external-force array: one finite [`Force`] per body.
#[inline]
pub(crate) fn check_fext(model: &Model, f_ext: Option<&[Force]>) -> Result<()> {
    if let Some(f) = f_ext {
        if f.len() != model.nbodies() {
            return Err(Error::shape("f_ext", format!("({}, 6)", model.nbodies()), format!("({}, 6)", f.len())));
        }
        for (i, fi) in f.iter().enumerate() {
            // (x · 0 is NaN iff x is not finite)
            let s = (fi.ang * 0.0).sum() + (fi.lin * 0.0).sum();
            if s != 0.0 {
                // indices in the [linear; angular] order of the Python rows
                let vals = [fi.lin.x, fi.lin.y, fi.lin.z, fi.ang.x, fi.ang.y, fi.ang.z];
                if let Some((k, &value)) = vals.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    return Err(Error::NonFinite { what: "f_ext".into(), index: 6 * i + k, value });
                }
            }
        }
    }
    Ok(())
}
