//! Joint-space dynamics from Python: A(q), b(q, q̇), g(q), inverse and forward
//! dynamics, Christoffel symbols, energies. Every method takes single inputs
//! or stacks (N, width), like the kinematics (see `convert.rs`).

use crate::convert::{error_of_class, input, prepare, run, run_copied, run_scalar, write_row_major};
use crate::robot::PyRobot;
use numpy::{PyArrayDyn, PyUntypedArrayMethods};
use opspace::dynamics;
use opspace::spatial::{Force, Vec3};
use opspace::Model;
use pyo3::prelude::*;

/// An optional `f_ext` argument: (nbodies, 6) or (N, nbodies, 6), each row
/// `[force (3), moment (3)]` in the body's axes at the body frame's origin.
/// Returns it flattened to (nbodies·6,) or (N, nbodies·6) for `prepare`.
fn fext_arg<'py>(model: &Model, f_ext: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let a = crate::convert::as_f64_array("f_ext", f_ext)?;
    let nb = model.nbodies();
    let shape = a.shape().to_vec();
    let ok = match shape.len() {
        2 => shape[0] == nb && shape[1] == 6,
        3 => shape[1] == nb && shape[2] == 6,
        _ => false,
    };
    if !ok {
        return Err(error_of_class(
            "ShapeError",
            format!("f_ext: expected shape ({nb}, 6) or (N, {nb}, 6) (one [force, moment] per body), got {shape:?}"),
        ));
    }
    let flat: Vec<usize> = if shape.len() == 2 { vec![nb * 6] } else { vec![shape[0], nb * 6] };
    a.into_any().call_method1("reshape", (flat,))
}

/// Unpacks one flattened f_ext item into Forces (the binding's one allocation per item).
fn forces(flat: &[f64]) -> Vec<Force> {
    flat.chunks_exact(6)
        .map(|c| Force { lin: Vec3::new(c[0], c[1], c[2]), ang: Vec3::new(c[3], c[4], c[5]) })
        .collect()
}

fn tensor_out(t: &dynamics::Tensor3, out: &mut [f64]) {
    out.copy_from_slice(&t.data);
}

#[pymethods]
impl PyRobot {
    /// Names of the moving bodies, in the order `f_ext` rows refer to (links
    /// fixed to a body are merged into it).
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.model().body_names.clone()
    }

    /// The joint-space inertia matrix A(q) (nv, nv), full and symmetric (CRBA).
    #[pyo3(signature = (q, *, out=None))]
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let nv = r.model.nv;
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run_copied(py, &r, &p, &[nv, nv], out, |m, d, i| {
            dynamics::crba(m, d, i[0])?;
            // symmetric: the column-major buffer is also the row-major one
            Ok(d.dynamics.mass_matrix.as_slice())
        })
    }

    /// A(q)⁻¹ (nv, nv), from the sparse LTDL factorization of A.
    #[pyo3(signature = (q, *, out=None))]
    fn mass_matrix_inverse<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let nv = r.model.nv;
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run(py, &r, &p, &[nv, nv], out, |m, d, i, o| {
            dynamics::crba(m, d, i[0])?;
            dynamics::factor_mass_matrix(m, d)?;
            let mut view = crate::convert::row_major_view(o, nv, nv);
            dynamics::mass_matrix_inverse(m, d, &mut view)
        })
    }

    /// The centrifugal and Coriolis vector b(q, q̇) (nv,) (RNEA with q̈ = 0, no gravity).
    #[pyo3(signature = (q, v, *, out=None))]
    fn coriolis_centrifugal<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, v: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let p = prepare(&[input("q", q, r.model.nq), input("v", v, r.model.nv)])?;
        run(py, &r, &p, &[r.model.nv], out, |m, d, i, o| {
            dynamics::coriolis_centrifugal(m, d, i[0], i[1])?;
            o.copy_from_slice(d.dynamics.b.as_slice());
            Ok(())
        })
    }

    /// The gravity vector g(q) (nv,), as in A q̈ + b + g = Γ.
    #[pyo3(name = "gravity")]
    #[pyo3(signature = (q, *, out=None))]
    fn gravity_torques<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run(py, &r, &p, &[r.model.nv], out, |m, d, i, o| {
            dynamics::gravity(m, d, i[0])?;
            o.copy_from_slice(d.dynamics.g.as_slice());
            Ok(())
        })
    }

    /// Inverse dynamics Γ = A q̈ + b + g − Σ Jᵀ f_ext (RNEA). `f_ext`: optional
    /// (nbodies, 6) external wrenches `[force, moment]` applied to the bodies
    /// (see `body_names`), in each body's axes at its frame origin.
    #[pyo3(signature = (q, v, a, f_ext=None, *, out=None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>, out: Option<&Bound<'py, PyAny>>,) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let (nq, nv) = (r.model.nq, r.model.nv);
        match f_ext {
            None => {
                let p = prepare(&[input("q", q, nq), input("v", v, nv), input("a", a, nv)])?;
                run(py, &r, &p, &[nv], out, |m, d, i, o| {
                    dynamics::rnea(m, d, i[0], i[1], i[2], None)?;
                    o.copy_from_slice(d.dynamics.tau.as_slice());
                    Ok(())
                })
            }
            Some(f) => {
                let flat = fext_arg(&r.model, f)?;
                let nb6 = r.model.nbodies() * 6;
                let p = prepare(&[input("q", q, nq), input("v", v, nv), input("a", a, nv), input("f_ext", &flat, nb6)])?;
                run(py, &r, &p, &[nv], out, |m, d, i, o| {
                    dynamics::rnea(m, d, i[0], i[1], i[2], Some(&forces(i[3])))?;
                    o.copy_from_slice(d.dynamics.tau.as_slice());
                    Ok(())
                })
            }
        }
    }

    /// Forward dynamics q̈ (nv,) with A q̈ + b + g − Σ Jᵀ f_ext = Γ (ABA);
    /// `f_ext` as for `inverse_dynamics`.
    #[pyo3(signature = (q, v, tau, f_ext=None, *, out=None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>, out: Option<&Bound<'py, PyAny>>,) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let (nq, nv) = (r.model.nq, r.model.nv);
        match f_ext {
            None => {
                let p = prepare(&[input("q", q, nq), input("v", v, nv), input("tau", tau, nv)])?;
                run(py, &r, &p, &[nv], out, |m, d, i, o| {
                    dynamics::aba(m, d, i[0], i[1], i[2], None)?;
                    o.copy_from_slice(d.dynamics.ddq.as_slice());
                    Ok(())
                })
            }
            Some(f) => {
                let flat = fext_arg(&r.model, f)?;
                let nb6 = r.model.nbodies() * 6;
                let p = prepare(&[input("q", q, nq), input("v", v, nv), input("tau", tau, nv), input("f_ext", &flat, nb6)])?;
                run(py, &r, &p, &[nv], out, |m, d, i, o| {
                    dynamics::aba(m, d, i[0], i[1], i[2], Some(&forces(i[3])))?;
                    o.copy_from_slice(d.dynamics.ddq.as_slice());
                    Ok(())
                })
            }
        }
    }

    /// The Christoffel symbols (nv, nv, nv), `[i, j, k] = b_ijk`, symmetric in
    /// j, k, with b(q, q̇)_i = Σ_jk b_ijk q̇_j q̇_k. For a floating base the
    /// derivatives are along the velocity basis and include its Lie-bracket
    /// terms (see the Rust docs of `dynamics::christoffel`).
    #[pyo3(signature = (q, *, out=None))]
    fn christoffel<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let nv = r.model.nv;
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run(py, &r, &p, &[nv, nv, nv], out, |m, d, i, o| {
            tensor_out(&dynamics::christoffel_symbols(m, d, i[0])?, o);
            Ok(())
        })
    }

    /// ∂A/∂q (nv, nv, nv), `[k, i, j] = ∂a_ij/∂q_k` (analytic; floating-base
    /// dofs along the velocity basis).
    #[pyo3(signature = (q, *, out=None))]
    fn mass_matrix_derivatives<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let nv = r.model.nv;
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run(py, &r, &p, &[nv, nv, nv], out, |m, d, i, o| {
            tensor_out(&dynamics::mass_matrix_derivatives(m, d, i[0])?, o);
            Ok(())
        })
    }

    /// The notes' C(q) (nv, nv): `C[i, j] = b_i,jj`, so that b = C(q)[q̇²] + B(q)[q̇q̇].
    #[pyo3(signature = (q, *, out=None))]
    fn christoffel_c<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let nv = r.model.nv;
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run(py, &r, &p, &[nv, nv], out, |m, d, i, o| {
            write_row_major(&dynamics::christoffel_c(&dynamics::christoffel_symbols(m, d, i[0])?), o);
            Ok(())
        })
    }

    /// The notes' B(q) (nv, nv(nv−1)/2): `B[i, (j,k)] = 2 b_i,jk` for j < k in
    /// the order (1,2), (1,3), …, (n−1,n); `[q̇q̇]` is `pair_products(v)`.
    #[pyo3(signature = (q, *, out=None))]
    fn christoffel_b<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let nv = r.model.nv;
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run(py, &r, &p, &[nv, nv * nv.saturating_sub(1) / 2], out, |m, d, i, o| {
            write_row_major(&dynamics::christoffel_b(&dynamics::christoffel_symbols(m, d, i[0])?), o);
            Ok(())
        })
    }

    /// `[q̇q̇] = (q̇_1 q̇_2, q̇_1 q̇_3, …, q̇_{n−1} q̇_n)`, the vector B(q) multiplies.
    #[pyo3(signature = (v, *, out=None))]
    fn pair_products<'py>(&self, py: Python<'py>, v: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let nv = r.model.nv;
        let p = prepare(&[input("v", v, nv)])?;
        run(py, &r, &p, &[nv * nv.saturating_sub(1) / 2], out, |_m, _d, i, o| {
            o.copy_from_slice(dynamics::pair_products(i[0])?.as_slice());
            Ok(())
        })
    }

    /// A Coriolis matrix C(q, q̇) (nv, nv) with C q̇ = b and Ȧ − 2C skew-symmetric.
    #[pyo3(signature = (q, v, *, out=None))]
    fn coriolis_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, v: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let nv = r.model.nv;
        let p = prepare(&[input("q", q, r.model.nq), input("v", v, nv)])?;
        run(py, &r, &p, &[nv, nv], out, |m, d, i, o| {
            write_row_major(&dynamics::coriolis_matrix(m, d, i[0], i[1])?, o);
            Ok(())
        })
    }

    /// The notes' explicit form A = Σ (m_i J_viᵀ J_vi + J_ωiᵀ I_i J_ωi) (reference; slower than `mass_matrix`).
    #[pyo3(signature = (q, *, out=None))]
    fn mass_matrix_explicit<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let nv = r.model.nv;
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run(py, &r, &p, &[nv, nv], out, |m, d, i, o| {
            write_row_major(&dynamics::mass_matrix_explicit(m, d, i[0])?, o);
            Ok(())
        })
    }

    /// The notes' explicit form g = −Σ J_viᵀ m_i g (reference; slower than `gravity`).
    #[pyo3(signature = (q, *, out=None))]
    fn gravity_explicit<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run(py, &r, &p, &[r.model.nv], out, |m, d, i, o| {
            o.copy_from_slice(dynamics::gravity_explicit(m, d, i[0])?.as_slice());
            Ok(())
        })
    }

    /// Kinetic energy T = ½ q̇ᵀ A q̇ (a float, or (N,) for a batch).
    #[pyo3(signature = (q, v, *, out=None))]
    fn kinetic_energy<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, v: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
        let r = self.snap();
        let p = prepare(&[input("q", q, r.model.nq), input("v", v, r.model.nv)])?;
        run_scalar(py, &r, &p, out, |m, d, i| dynamics::kinetic_energy(m, d, i[0], i[1]))
    }

    /// Potential energy of gravity V = −Σ m_i gᵀ c_i (a float, or (N,) for a batch).
    #[pyo3(signature = (q, *, out=None))]
    fn potential_energy<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
        let r = self.snap();
        let p = prepare(&[input("q", q, r.model.nq)])?;
        run_scalar(py, &r, &p, out, |m, d, i| dynamics::potential_energy(m, d, i[0]))
    }
}
