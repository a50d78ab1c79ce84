//! `opspace.trajectory`: trajectories giving x_d, ẋ_d, ẍ_d (`Trajectory`) and
//! orientation trajectories (`OrientationTrajectory`). No algorithm lives here.

use crate::convert::*;
use numpy::{PyArray1, PyArray2};
use opspace::control::trajectory::{AxisSinusoid, Constant, ConstantOrientation, OrientationTrajectory, Quintic, Sinusoid, Slerp, Trajectory};
use opspace::spatial::Mat3;
use crate::pickle::{call_core, Call};
use pyo3::prelude::*;
use pyo3::types::{PyTuple, PyType};

#[derive(Clone)]
pub(crate) enum TrajKind {
    Quintic(Quintic),
    Constant(Constant),
    Sinusoid(Sinusoid),
}

impl TrajKind {
    pub(crate) fn boxed(&self) -> Box<dyn Trajectory> {
        match self {
            TrajKind::Quintic(q) => Box::new(q.clone()),
            TrajKind::Constant(c) => Box::new(c.clone()),
            TrajKind::Sinusoid(s) => Box::new(s.clone()),
        }
    }
    fn as_dyn(&self) -> &dyn Trajectory {
        match self {
            TrajKind::Quintic(q) => q,
            TrajKind::Constant(c) => c,
            TrajKind::Sinusoid(s) => s,
        }
    }
}

/// A trajectory giving x_d, ẋ_d, ẍ_d (positions or joint vectors). Build with
/// `opspace.trajectory.min_jerk`, `quintic`, `sinusoid` or `constant`.
#[pyclass(name = "Trajectory", module = "opspace._core", frozen)]
pub struct PyTrajectory {
    pub(crate) kind: TrajKind,
    /// The constructor call, for pickling.
    call: Call,
}

#[pymethods]
impl PyTrajectory {
    /// Dimension of x_d.
    #[getter]
    fn dim(&self) -> usize {
        self.kind.as_dyn().dim()
    }
    /// (x_d, ẋ_d, ẍ_d) at time t.
    #[allow(clippy::type_complexity)]
    fn sample<'py>(&self, py: Python<'py>, t: f64) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        opspace::error::check_finite("t", &[t]).py()?;
        let n = self.dim();
        let (mut x, mut xd, mut xdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.kind.as_dyn().sample(t, &mut x, &mut xd, &mut xdd);
        Ok((PyArray1::from_vec(py, x), PyArray1::from_vec(py, xd), PyArray1::from_vec(py, xdd)))
    }
    fn __repr__(&self) -> String {
        let k = match self.kind {
            TrajKind::Quintic(_) => "quintic",
            TrajKind::Constant(_) => "constant",
            TrajKind::Sinusoid(_) => "sinusoid",
        };
        format!("<opspace.Trajectory {k} dim={}>", self.dim())
    }
    /// Pickles the trajectory as its constructor call.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (&'static str, Py<PyTuple>))> {
        self.call.reduce(&py.get_type::<PyTrajectory>())
    }
    #[classmethod]
    fn _rebuild<'py>(cls: &Bound<'py, PyType>, function: &str, args: &Bound<'py, PyTuple>) -> PyResult<Bound<'py, PyAny>> {
        call_core(cls.py(), function, args)
    }
}

/// Minimum-jerk point-to-point trajectory from x0 to x1 over [t0, t0 + duration].
#[pyfunction]
#[pyo3(signature = (x0, x1, duration, t0=0.0))]
pub fn min_jerk(x0: &Bound<'_, PyAny>, x1: &Bound<'_, PyAny>, duration: f64, t0: f64) -> PyResult<PyTrajectory> {
    let (a, b) = (dyn_vec_arg("x0", x0)?, dyn_vec_arg("x1", x1)?);
    // the values, not the caller's arrays (which may change after)
    let call = Call::new("min_jerk", (a.clone(), b.clone(), duration, t0).into_pyobject(x0.py())?);
    Ok(PyTrajectory { kind: TrajKind::Quintic(Quintic::min_jerk(&a, &b, t0, duration).py()?), call })
}

/// Quintic with boundary positions, velocities and accelerations.
#[pyfunction]
#[pyo3(signature = (x0, v0, a0, x1, v1, a1, duration, t0=0.0))]
#[allow(clippy::too_many_arguments)]
pub fn quintic(
    x0: &Bound<'_, PyAny>,
    v0: &Bound<'_, PyAny>,
    a0: &Bound<'_, PyAny>,
    x1: &Bound<'_, PyAny>,
    v1: &Bound<'_, PyAny>,
    a1: &Bound<'_, PyAny>,
    duration: f64,
    t0: f64,
) -> PyResult<PyTrajectory> {
    let v = |n: &str, o| dyn_vec_arg(n, o);
    let q = Quintic::new(&v("x0", x0)?, &v("v0", v0)?, &v("a0", a0)?, &v("x1", x1)?, &v("v1", v1)?, &v("a1", a1)?, t0, duration).py()?;
    let call = Call::new("quintic", (x0, v0, a0, x1, v1, a1, duration, t0).into_pyobject(x0.py())?);
    Ok(PyTrajectory { kind: TrajKind::Quintic(q), call })
}

/// x_d = center + amplitude · sin(ω t + phase), `phase` one number or one per coordinate.
#[pyfunction]
#[pyo3(signature = (center, amplitude, omega, phase=None))]
pub fn sinusoid(center: &Bound<'_, PyAny>, amplitude: &Bound<'_, PyAny>, omega: f64, phase: Option<&Bound<'_, PyAny>>) -> PyResult<PyTrajectory> {
    let (c, a) = (dyn_vec_arg("center", center)?, dyn_vec_arg("amplitude", amplitude)?);
    if c.len() != a.len() {
        return Err(error_of_class("ShapeError", format!("amplitude: expected shape ({},), got ({},)", c.len(), a.len())));
    }
    let phase_arg = phase;
    let (phase, phases) = match phase {
        None => (0.0, vec![]),
        Some(p) => match p.extract::<f64>() {
            Ok(x) => (x, vec![]),
            Err(_) => {
                let ps = dyn_vec_arg("phase", p)?;
                if ps.len() != c.len() {
                    return Err(error_of_class("ShapeError", format!("phase: expected a number or shape ({},), got ({},)", c.len(), ps.len())));
                }
                opspace::error::check_finite("phase", &ps).py()?;
                (0.0, ps)
            }
        },
    };
    opspace::error::check_finite("omega", &[omega, phase]).py()?;
    let call = Call::new("sinusoid", (center, amplitude, omega, phase_arg).into_pyobject(center.py())?);
    Ok(PyTrajectory { kind: TrajKind::Sinusoid(Sinusoid { center: c, amplitude: a, omega, phase, phases }), call })
}

/// R_d(t) = Rot(axis, center + amplitude sin(ω t + phase)) r0, about a fixed world axis.
#[pyfunction]
#[pyo3(signature = (r0, axis, amplitude, omega, phase=0.0, center=0.0))]
pub fn axis_sinusoid(r0: &Bound<'_, PyAny>, axis: &Bound<'_, PyAny>, amplitude: f64, omega: f64, phase: f64, center: f64) -> PyResult<PyOrientationTrajectory> {
    let (r0_arg, axis_arg) = (r0, axis);
    let r0 = rotation_arg("r0", r0)?;
    let axis = vec3_arg("axis", axis)?;
    if !(axis.norm() > 1e-12) {
        return Err(invalid("axis_sinusoid: the axis must be non-zero".into()));
    }
    opspace::error::check_finite("axis_sinusoid", &[amplitude, omega, phase, center]).py()?;
    let call = Call::new("axis_sinusoid", (r0_arg, axis_arg, amplitude, omega, phase, center).into_pyobject(axis_arg.py())?);
    Ok(PyOrientationTrajectory { kind: OriKind::AxisSinusoid(AxisSinusoid { r0, axis: axis.normalize(), center, amplitude, omega, phase }), call })
}

/// A constant set-point.
#[pyfunction]
pub fn constant(x: &Bound<'_, PyAny>) -> PyResult<PyTrajectory> {
    let v = dyn_vec_arg("x", x)?;
    let call = Call::new("constant", (v.clone(),).into_pyobject(x.py())?);
    Ok(PyTrajectory { kind: TrajKind::Constant(Constant(v)), call })
}

#[derive(Clone, Copy)]
pub(crate) enum OriKind {
    Constant(Mat3),
    Slerp(Slerp),
    AxisSinusoid(AxisSinusoid),
}

impl OriKind {
    pub(crate) fn boxed(&self) -> Box<dyn OrientationTrajectory> {
        match *self {
            OriKind::Constant(r) => Box::new(ConstantOrientation(r)),
            OriKind::Slerp(s) => Box::new(s),
            OriKind::AxisSinusoid(s) => Box::new(s),
        }
    }
}

/// An orientation trajectory (R_d, ω_d, ω̇_d in world axes). Build with
/// `opspace.trajectory.slerp` or `constant_orientation`.
#[pyclass(name = "OrientationTrajectory", module = "opspace._core", frozen)]
pub struct PyOrientationTrajectory {
    pub(crate) kind: OriKind,
    /// The constructor call, for pickling.
    call: Call,
}

#[pymethods]
impl PyOrientationTrajectory {
    /// (R_d (3, 3), ω_d (3,), ω̇_d (3,)) at time t.
    fn sample<'py>(&self, py: Python<'py>, t: f64) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        opspace::error::check_finite("t", &[t]).py()?;
        let (r, w, a) = self.kind.boxed().sample(t);
        let rows: Vec<Vec<f64>> = (0..3).map(|i| (0..3).map(|j| r[(i, j)]).collect()).collect();
        let rr = PyArray2::from_vec2(py, &rows)?.into_any();
        Ok((rr, PyArray1::from_slice(py, w.as_slice()), PyArray1::from_slice(py, a.as_slice())))
    }
    /// Pickles the trajectory as its constructor call.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (&'static str, Py<PyTuple>))> {
        self.call.reduce(&py.get_type::<PyOrientationTrajectory>())
    }
    #[classmethod]
    fn _rebuild<'py>(cls: &Bound<'py, PyType>, function: &str, args: &Bound<'py, PyTuple>) -> PyResult<Bound<'py, PyAny>> {
        call_core(cls.py(), function, args)
    }
}

/// Slerp from R0 to R1 with the minimum-jerk time law over [t0, t0 + duration].
#[pyfunction]
#[pyo3(signature = (r0, r1, duration, t0=0.0))]
pub fn slerp(r0: &Bound<'_, PyAny>, r1: &Bound<'_, PyAny>, duration: f64, t0: f64) -> PyResult<PyOrientationTrajectory> {
    let (a, b) = (rotation_arg("r0", r0)?, rotation_arg("r1", r1)?);
    opspace::error::check_finite("t0", &[t0]).py()?;
    let call = Call::new("slerp", (r0, r1, duration, t0).into_pyobject(r0.py())?);
    Ok(PyOrientationTrajectory { kind: OriKind::Slerp(Slerp::new(&a, &b, t0, duration).py()?), call })
}

/// A fixed orientation.
#[pyfunction]
pub fn constant_orientation(r: &Bound<'_, PyAny>) -> PyResult<PyOrientationTrajectory> {
    let call = Call::new("constant_orientation", (r,).into_pyobject(r.py())?);
    Ok(PyOrientationTrajectory { kind: OriKind::Constant(rotation_arg("r", r)?), call })
}


/// Registers the classes and functions of `opspace.trajectory`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTrajectory>()?;
    m.add_class::<PyOrientationTrajectory>()?;
    for f in [
        wrap_pyfunction!(min_jerk, m)?,
        wrap_pyfunction!(quintic, m)?,
        wrap_pyfunction!(sinusoid, m)?,
        wrap_pyfunction!(constant, m)?,
        wrap_pyfunction!(slerp, m)?,
        wrap_pyfunction!(constant_orientation, m)?,
        wrap_pyfunction!(axis_sinusoid, m)?,
    ] {
        m.add_function(f)?;
    }
    Ok(())
}
