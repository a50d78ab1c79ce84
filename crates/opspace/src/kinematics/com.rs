//! Centre of mass, its Jacobian and J̇q̇, and the centroidal momentum
//! (Orin, Goswami & Lee, "Centroidal dynamics of a humanoid robot", Auton. Robots 35, 2013).
//!
//! One backward pass over the tree accumulates the **composite** (subtree) inertias in
//! world axes, `I^C_i = I_i + Σ_{children j} I^C_j` (as the CRBA does in body axes), with
//! I_i the world inertia of body i (mass m_i at world point c_i). Then, with M the total
//! mass and, for each dof, its world spatial column S = (ω, v_O) at the world origin:
//!
//! ```text
//! c          = Σ m_i c_i / M = I^C_root.com
//! J_c[:, k]  = (m^C v_O + ω × m^C c^C) / M      (m^C, c^C of the subtree of the dof's body:
//!                                                 the velocity of that subtree's centre of mass)
//! J̇_c q̇     = Σ m_i a_i / M,   a_i = a_O + α × c_i + ω_i × (v_O + ω_i × c_i)
//!              (classical acceleration of c_i at q̈ = 0 from the body's spatial bias (α, a_O))
//! h_G        = [M ċ; Σ I_i ω_i + m_i (c_i − c) × ċ_i]        (linear; angular about c)
//! A_G[:, k]  = the momentum I^C S of the column, its moment shifted from the origin to c
//! ```
//!
//! Rows of J_c, A_G, h_G follow the library's `[linear; angular]` order. Only bodies count:
//! fixed joints' inertias are merged into their moving parent (DESIGN.md), so the total
//! mass is the model's.

use super::KinematicsData;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::spatial::{Inertia, Motion, Vec3};
use nalgebra::{Dyn, Matrix, StorageMut};

/// Workspace of the centre-of-mass functions (in [`KinematicsData`]).
#[derive(Clone, Debug)]
pub struct ComData {
    /// Composite (subtree) inertia of each body, world axes; written by [`center_of_mass`].
    pub composite: Vec<Inertia>,
    /// Centre of mass of the whole robot (world); written by [`center_of_mass`].
    pub com: Vec3,
}

impl ComData {
    pub fn new(model: &Model) -> Self {
        ComData { composite: vec![Inertia::zero(); model.nbodies()], com: Vec3::zeros() }
    }
}

/// The centre of mass c (world). Needs [`super::forward_kinematics`]; writes
/// `data.com` (composites and c).
pub fn center_of_mass(model: &Model, data: &mut impl AsMut<KinematicsData>) -> Result<Vec3> {
    let data = data.as_mut();
    let nb = model.nbodies();
    for i in 0..nb {
        data.com.composite[i] = model.inertias[i].transformed(&data.o_m_i[i]);
    }
    // children after parents (parent[i] < i): one backward sweep
    let mut total = Inertia::zero();
    for i in (0..nb).rev() {
        let ci = data.com.composite[i];
        match model.parent[i] {
            Some(p) => data.com.composite[p] = data.com.composite[p].add(&ci),
            None => total = total.add(&ci),
        }
    }
    if !(total.mass > 0.0) {
        return Err(Error::invalid("centre of mass", "the model has no mass"));
    }
    data.com.com = total.com;
    Ok(total.com)
}

fn check_rows<S: StorageMut<f64, Dyn, Dyn>>(model: &Model, rows: usize, out: &Matrix<f64, Dyn, Dyn, S>, what: &str) -> Result<()> {
    if out.nrows() != rows || out.ncols() != model.nv {
        return Err(Error::shape(what, format!("({rows}, {})", model.nv), format!("({}, {})", out.nrows(), out.ncols())));
    }
    Ok(())
}

/// J_c (3 × nv, world axes). Needs [`center_of_mass`] at the same q. Writes all of `out`.
pub fn com_jacobian<S: StorageMut<f64, Dyn, Dyn>>(model: &Model, data: &impl AsRef<KinematicsData>, out: &mut Matrix<f64, Dyn, Dyn, S>) -> Result<()> {
    let data = data.as_ref();
    check_rows(model, 3, out, "com jacobian output")?;
    let m_tot = model.total_mass;
    for i in 0..model.nbodies() {
        let ic = &data.com.composite[i];
        let (m, mc) = (ic.mass, ic.com * ic.mass);
        model.joints[i].for_each_world_column(&data.o_m_i[i], |k, s: Motion| {
            let col = (s.lin * m + s.ang.cross(&mc)) / m_tot;
            for r in 0..3 {
                out[(r, k)] = col[r];
            }
        });
    }
    Ok(())
}

/// J̇_c q̇ (world). Needs [`super::forward_kinematics_with_velocity`] (velocities and bias
/// accelerations) and [`center_of_mass`].
pub fn com_jacobian_dot_times_v(model: &Model, data: &impl AsRef<KinematicsData>) -> Vec3 {
    let data = data.as_ref();
    let mut acc = Vec3::zeros();
    for i in 0..model.nbodies() {
        let m = model.inertias[i].mass;
        if m == 0.0 {
            continue;
        }
        let c = data.o_m_i[i].act_point(&model.inertias[i].com);
        let (v, a) = (&data.ov[i], &data.oa[i]);
        acc += (a.point_velocity(&c) + v.ang.cross(&v.point_velocity(&c))) * m;
    }
    acc / model.total_mass
}

/// The centroidal momentum h_G = [M ċ; k_G] (linear; angular about c). Needs
/// [`super::forward_kinematics_with_velocity`] and [`center_of_mass`].
pub fn centroidal_momentum(model: &Model, data: &impl AsRef<KinematicsData>) -> (Vec3, Vec3) {
    let data = data.as_ref();
    let c = data.com.com;
    let (mut lin, mut ang) = (Vec3::zeros(), Vec3::zeros());
    for i in 0..model.nbodies() {
        let iw = model.inertias[i].transformed(&data.o_m_i[i]);
        let v = &data.ov[i];
        let cd = v.point_velocity(&iw.com);
        lin += cd * iw.mass;
        ang += iw.inertia_com * v.ang + (iw.com - c).cross(&cd) * iw.mass;
    }
    (lin, ang)
}

/// The centroidal momentum matrix A_G (6 × nv, rows [linear; angular about c]) with
/// h_G = A_G q̇. Needs [`center_of_mass`]. Writes all of `out`.
pub fn centroidal_momentum_matrix<S: StorageMut<f64, Dyn, Dyn>>(model: &Model, data: &impl AsRef<KinematicsData>, out: &mut Matrix<f64, Dyn, Dyn, S>) -> Result<()> {
    let data = data.as_ref();
    check_rows(model, 6, out, "centroidal momentum matrix output")?;
    let c = data.com.com;
    for i in 0..model.nbodies() {
        let ic = data.com.composite[i];
        model.joints[i].for_each_world_column(&data.o_m_i[i], |k, s: Motion| {
            let h = ic.apply(&s); // momentum at the world origin: (moment about O, linear)
            let k_g = h.ang - c.cross(&h.lin);
            for r in 0..3 {
                out[(r, k)] = h.lin[r];
                out[(r + 3, k)] = k_g[r];
            }
        });
    }
    Ok(())
}
