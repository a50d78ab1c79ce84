//! Pickling (`multiprocessing` with "spawn", `copy.deepcopy`): a Robot, Trajectory or
//! Controller reduces to how it was built, not to its memory. A robot records its
//! constructor call (the URDF text, the DH rows, the description dict, the built-in
//! name) and the edits made since (`add_frame`, `armature`); a trajectory or
//! controller records the function of `opspace._core` that built it and its
//! arguments (a controller's robot as it was at the time). Unpickling calls them again.

use crate::robot::PyRobot;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple, PyType};

/// How a robot was built: `cls.<method>(*args, **kwargs)`, then the edits.
pub struct Recipe {
    pub cls: Py<PyType>,
    pub method: &'static str,
    pub args: Py<PyTuple>,
    pub kwargs: Option<Py<PyDict>>,
    /// The armature set since (replaces the built one).
    pub armature: Option<Vec<f64>>,
    /// Frames added since, in order: (name, parent, placement row-major 4×4).
    pub frames: Vec<(String, String, [f64; 16])>,
}

impl Recipe {
    pub fn clone_ref(&self, py: Python<'_>) -> Recipe {
        Recipe {
            cls: self.cls.clone_ref(py),
            method: self.method,
            args: self.args.clone_ref(py),
            kwargs: self.kwargs.as_ref().map(|k| k.clone_ref(py)),
            armature: self.armature.clone(),
            frames: self.frames.clone(),
        }
    }
}

/// How a trajectory or controller was built: `opspace._core.<function>(*args)`.
pub struct Call {
    pub function: &'static str,
    pub args: Py<PyTuple>,
}

impl Call {
    pub fn new(function: &'static str, args: Bound<'_, PyTuple>) -> Self {
        Call { function, args: args.unbind() }
    }
    /// `(cls._rebuild, (function, args))` for `__reduce__`.
    pub fn reduce<'py>(&self, cls: &Bound<'py, PyType>) -> PyResult<(Bound<'py, PyAny>, (&'static str, Py<PyTuple>))> {
        Ok((cls.getattr("_rebuild")?, (self.function, self.args.clone_ref(cls.py()))))
    }
}

/// `opspace._core.<function>(*args)` (the `_rebuild` of trajectories and controllers).
pub fn call_core<'py>(py: Python<'py>, function: &str, args: &Bound<'py, PyTuple>) -> PyResult<Bound<'py, PyAny>> {
    py.import("opspace._core")?.getattr(function)?.call1(args)
}

fn not_picklable(what: &str) -> PyErr {
    pyo3::exceptions::PyTypeError::new_err(format!("cannot pickle this {what}: it was not built by an opspace constructor"))
}

#[pymethods]
impl PyRobot {
    /// Pickles the robot as its constructor call and the edits made since.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let guard = slf.get().recipe.lock().unwrap_or_else(|e| e.into_inner());
        let r = guard.as_ref().ok_or_else(|| not_picklable("Robot"))?;
        let kwargs = r.kwargs.as_ref().map_or_else(|| PyDict::new(py), |k| k.bind(py).clone());
        let frames: Vec<(String, String, Vec<f64>)> = r.frames.iter().map(|(n, p, h)| (n.clone(), p.clone(), h.to_vec())).collect();
        let args = (r.cls.clone_ref(py), r.method, r.args.clone_ref(py), kwargs, r.armature.clone(), frames).into_pyobject(py)?;
        Ok((py.get_type::<PyRobot>().getattr("_rebuild")?, args))
    }

    /// Unpickles a robot: `owner.<method>(*args, **kwargs)`, then the edits.
    #[classmethod]
    #[allow(clippy::too_many_arguments)]
    fn _rebuild<'py>(
        _cls: &Bound<'py, PyType>,
        owner: &Bound<'py, PyType>,
        method: &str,
        args: &Bound<'py, PyTuple>,
        kwargs: &Bound<'py, PyDict>,
        armature: Option<Vec<f64>>,
        frames: Vec<(String, String, Vec<f64>)>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = owner.py();
        let r = owner.getattr(method)?.call(args, Some(kwargs))?;
        for (name, parent, h) in frames {
            r.call_method1("add_frame", (name, parent, PyArray1::from_vec(py, h).reshape([4, 4])?))?;
        }
        if let Some(a) = armature {
            r.setattr("armature", PyArray1::from_vec(py, a))?;
        }
        Ok(r)
    }

    /// A built-in model (what `opspace.models.load` builds), as an instance of `cls`.
    #[classmethod]
    fn _from_builtin<'py>(cls: &Bound<'py, PyType>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        crate::robot::load_builtin(cls, name)
    }
}

/// `__reduce__` of an object built by a recorded [`Call`] (None: not picklable).
pub fn reduce_call<'py>(cls: &Bound<'py, PyType>, call: Option<&Call>, what: &str) -> PyResult<(Bound<'py, PyAny>, (&'static str, Py<PyTuple>))> {
    call.ok_or_else(|| not_picklable(what))?.reduce(cls)
}
