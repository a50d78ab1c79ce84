//! The `Robot` class: construction, model facts and configurations (kinematics in `kinematics.rs`).

use crate::output::{GilCell, OutputCache, OutputOwner};
use crate::convert::{error_of_class, frame_arg, input, matrix_arg, prepare, run, vec_arg, Count, PyResultExt, Seed, UInt};
use crate::pickle::Recipe;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use opspace::model::{FrameKind, Geometry};
use opspace::spatial::{Transform, Vec3};
use opspace::{Data, Model};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple, PyType};
use std::sync::{Arc, Mutex, MutexGuard};

/// An opaque handle that carries a built model into `Robot.__new__`.
#[pyclass(module = "opspace._core", frozen)]
pub struct ModelHandle(pub Arc<Model>);

/// A robot model with its workspaces. Build one with `Robot.from_urdf`,
/// `Robot.from_urdf_string`, `Robot.from_dh` or `opspace.models.load`.
///
/// Safe to share between threads: the model is immutable (an `Arc`, replaced whole by
/// `add_frame` and the `armature` setter; every call works on the snapshot it took at
/// its start) and each call takes a workspace: the robot's own one when it is free
/// (the single-threaded case, no allocation), else one from a small pool of spares.
/// A batch makes its own workspaces and holds no lock while it runs.
#[pyclass(name = "Robot", module = "opspace._core", subclass, frozen)]
pub struct PyRobot {
    state: GilCell<State>,
    work: Mutex<Workspace>,
    spare: Mutex<Vec<Workspace>>,
    /// How the robot was built, for pickling (`__reduce__`).
    pub(crate) recipe: Mutex<Option<Recipe>>,
}

/// What only calls holding the GIL read or write: the current model, the last
/// frame name looked up (a reference to the str object, so identity is a safe key;
/// repeated calls with the same name skip the hash lookup) and the outputs of single
/// calls kept for reuse.
struct State {
    model: Arc<Model>,
    frame: Option<(Py<PyString>, usize)>,
    outputs: OutputCache,
}

/// A workspace and the model it was made for.
struct Workspace {
    model: Arc<Model>,
    data: Data,
}

impl Workspace {
    fn new(model: &Arc<Model>) -> Self {
        Workspace { model: model.clone(), data: Data::new(model) }
    }
    /// The data, remade if the model was replaced since.
    fn fit(&mut self, model: &Arc<Model>) -> &mut Data {
        if !Arc::ptr_eq(&self.model, model) {
            *self = Workspace::new(model);
        }
        &mut self.data
    }
}

/// Spare workspaces kept for calls that find the robot's own one taken.
const SPARES: usize = 4;

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// A call's view of a robot: the model snapshot taken at the call's start.
pub struct Snap<'a> {
    pub model: Arc<Model>,
    robot: &'a PyRobot,
}

impl Snap<'_> {
    /// Resolves a frame argument (name or index), with the robot's last-name cache.
    pub fn frame(&self, frame: &Bound<'_, PyAny>) -> PyResult<usize> {
        let py = frame.py();
        let model = &self.model;
        let cached = self.robot.state.with(py, |s| match &s.frame {
            Some((name, id)) if frame.is(name.bind(py)) && Arc::ptr_eq(&s.model, model) => Some(*id),
            _ => None,
        });
        if let Some(id) = cached {
            return Ok(id);
        }
        let id = frame_arg(model, frame)?; // (may run Python code: outside the cell)
        if let Ok(name) = frame.cast::<PyString>() {
            let name = name.clone().unbind();
            self.robot.state.with(py, |s| {
                if Arc::ptr_eq(&s.model, model) {
                    s.frame = Some((name, id));
                }
            });
        }
        Ok(id)
    }
    /// Runs `f` on a workspace for this model: the robot's own one if no other call
    /// holds it (never waits), else a spare one.
    pub fn with_data<R>(&self, f: impl FnOnce(&mut Data) -> R) -> R {
        match self.robot.work.try_lock() {
            Ok(mut w) => f(w.fit(&self.model)),
            Err(std::sync::TryLockError::Poisoned(e)) => f(e.into_inner().fit(&self.model)),
            Err(std::sync::TryLockError::WouldBlock) => {
                let mut w = lock(&self.robot.spare).pop().unwrap_or_else(|| Workspace::new(&self.model));
                let r = f(w.fit(&self.model));
                let mut spare = lock(&self.robot.spare);
                if spare.len() < SPARES {
                    spare.push(w);
                }
                r
            }
        }
    }
}

/// The robot's cache of single-call outputs.
impl OutputOwner for Snap<'_> {
    fn outputs<R>(&self, py: Python<'_>, f: impl FnOnce(&mut OutputCache) -> R) -> R {
        self.robot.state.with(py, |s| f(&mut s.outputs))
    }
}

impl PyRobot {
    /// The model snapshot of a call (the GIL is held: every caller is a Python call).
    pub fn snap(&self) -> Snap<'_> {
        Snap { model: self.model(), robot: self }
    }
    /// The current model.
    pub fn model(&self) -> Arc<Model> {
        Python::attach(|py| self.state.with(py, |s| s.model.clone()))
    }
    /// `f` of the current model, without a snapshot (`f` must not run Python code).
    fn with_current<R>(&self, f: impl FnOnce(&Model) -> R) -> R {
        Python::attach(|py| self.state.with(py, |s| f(&s.model)))
    }
    fn with_model(model: Arc<Model>) -> Self {
        PyRobot {
            work: Mutex::new(Workspace::new(&model)),
            spare: Mutex::new(Vec::new()),
            state: GilCell::new(State { model, frame: None, outputs: OutputCache::default() }),
            recipe: Mutex::new(None),
        }
    }
    pub fn from_model(model: Model) -> Self {
        Self::with_model(Arc::new(model))
    }
    /// Instantiates `cls` (Robot or a Python subclass) around a model.
    pub fn instantiate<'py>(cls: &Bound<'py, PyType>, model: Model) -> PyResult<Bound<'py, PyAny>> {
        let py = cls.py();
        if !model.inertia_warnings.is_empty() {
            let category = py.import("opspace._errors")?.getattr("ModelWarning")?;
            let msg = format!(
                "{}: the rotational inertias of {} violate the triangle inequality (positive semi-definite: loaded as written; \
                 balance_inertia=True replaces them by tr(I)/3)",
                model.name,
                model.inertia_warnings.iter().map(|l| format!("'{l}'")).collect::<Vec<_>>().join(", ")
            );
            PyErr::warn(py, &category, &std::ffi::CString::new(msg).unwrap_or_default(), 2)?;
        }
        let h = Py::new(py, ModelHandle(Arc::new(model)))?;
        cls.call1((h,))
    }
    /// [`PyRobot::instantiate`], remembering how the robot was built: `cls.<method>(*args, **kwargs)`.
    pub fn instantiate_from<'py>(cls: &Bound<'py, PyType>, model: Model, method: &'static str, args: Bound<'py, PyTuple>, kwargs: Option<Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        let r = Self::instantiate(cls, model)?;
        if let Ok(robot) = r.cast::<PyRobot>() {
            *lock(&robot.get().recipe) = Some(Recipe { cls: cls.clone().unbind(), method, args: args.unbind(), kwargs: kwargs.map(|k| k.unbind()), armature: None, frames: Vec::new() });
        }
        Ok(r)
    }
    /// A robot of the same model and recipe (what a controller keeps of the robot it was built from).
    pub fn snapshot(&self, py: Python<'_>) -> PyResult<Py<PyRobot>> {
        let r = PyRobot::with_model(self.model());
        *lock(&r.recipe) = lock(&self.recipe).as_ref().map(|x| x.clone_ref(py));
        Py::new(py, r)
    }
    /// Replaces the model (the workspaces follow on their next use).
    fn set_model(&self, m: Model) {
        let old = Python::attach(|py| {
            self.state.with(py, |s| {
                s.frame = None;
                std::mem::replace(&mut s.model, Arc::new(m))
            })
        });
        drop(old); // (outside the cell)
    }
}

pub(crate) fn point_arg(point: Option<&Bound<'_, PyAny>>) -> PyResult<Vec3> {
    Ok(match point {
        Some(p) => {
            let a = vec_arg::<3>("point", p)?;
            Vec3::new(a[0], a[1], a[2])
        }
        None => Vec3::zeros(),
    })
}

pub fn transform_to_slice(x: &Transform, out: &mut [f64]) {
    let h = x.to_homogeneous();
    for i in 0..4 {
        for j in 0..4 {
            out[i * 4 + j] = h[(i, j)];
        }
    }
}

pub fn transform_from_matrix(name: &str, m: &nalgebra::DMatrix<f64>) -> PyResult<Transform> {
    let rot = m.fixed_view::<3, 3>(0, 0).into_owned();
    let trans = m.fixed_view::<3, 1>(0, 3).into_owned();
    if (rot.transpose() * rot - nalgebra::Matrix3::identity()).amax() > 1e-6 || rot.determinant() < 0.0 {
        return Err(error_of_class("InvalidArgumentError", format!("{name}: the rotation part is not a rotation matrix")));
    }
    Ok(Transform::new(rot, trans))
}

#[pymethods]
impl PyRobot {
    #[new]
    fn new(handle: &Bound<'_, PyAny>) -> PyResult<Self> {
        match handle.cast::<ModelHandle>() {
            Ok(h) => Ok(PyRobot::with_model(h.get().0.clone())),
            Err(_) => Err(pyo3::exceptions::PyTypeError::new_err(
                "build a Robot with Robot.from_urdf(path), Robot.from_urdf_string(xml), Robot.from_dh(rows) or opspace.models.load(name)",
            )),
        }
    }

    /// Name of the robot.
    #[getter]
    fn name(&self) -> String {
        self.model().name.clone()
    }
    /// Size of the configuration vector q.
    #[getter]
    fn nq(&self) -> usize {
        self.with_current(|m| m.nq)
    }
    /// Size of the velocity vector v (degrees of freedom).
    #[getter]
    fn nv(&self) -> usize {
        self.with_current(|m| m.nv)
    }
    /// Whether the robot has a floating base (q[0:7] = position, scalar-first quaternion).
    #[getter]
    fn floating_base(&self) -> bool {
        self.with_current(|m| m.floating_base)
    }
    /// The joints that have coordinates, in q order (a floating base first).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model().joint_names()
    }
    /// Every frame: URDF links, joints, user frames.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model().frame_names()
    }
    /// Names of the link frames only.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.model().frames.iter().filter(|f| f.kind == FrameKind::Link).map(|f| f.name.clone()).collect()
    }
    /// Sum of the masses of all links (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.with_current(|m| m.total_mass)
    }
    /// Gravity in the world frame (m/s²). (`gravity(q)` is the gravity vector g(q) of the dynamics.)
    #[getter(gravity_vector)]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.model().gravity.as_slice())
    }
    /// Lower position limits (nq); -inf where unbounded.
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.model().lower)
    }
    /// Upper position limits (nq); +inf where unbounded.
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.model().upper)
    }
    /// Velocity limits (nv); inf where none.
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.model().velocity_limit)
    }
    /// Effort (torque or force) limits (nv); inf where none.
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.model().effort_limit)
    }
    /// Rotor inertia per dof (nv), added to the diagonal of A (CRBA), to the
    /// articulated inertias (ABA) and to Γ (RNEA); settable (finite, ≥ 0).
    #[getter]
    fn armature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.model().armature)
    }
    #[setter]
    fn set_armature(&self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let a = crate::convert::dyn_vec_arg("armature", value)?;
        let model = self.model();
        if a.len() != model.nv {
            return Err(error_of_class("ShapeError", format!("armature: expected shape ({},), got ({},)", model.nv, a.len())));
        }
        if let Some((k, x)) = a.iter().enumerate().find(|(_, x)| !(x.is_finite() && **x >= 0.0)) {
            return Err(error_of_class("InvalidArgumentError", format!("armature[{k}] = {x}: must be finite and ≥ 0")));
        }
        let mut m = (*model).clone();
        m.armature = a.clone();
        self.set_model(m);
        if let Some(r) = lock(&self.recipe).as_mut() {
            r.armature = Some(a);
        }
        Ok(())
    }
    /// Viscous joint damping per dof (nv), as the description gives it; not part of A, b, g.
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.model().damping)
    }
    /// Coulomb friction loss per dof (nv), as the description gives it; not part of A, b, g.
    #[getter]
    fn friction_loss<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.model().friction_loss)
    }
    /// Masses of the bodies (after merging fixed links), in joint order.
    #[getter]
    fn body_masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let m: Vec<f64> = self.model().inertias.iter().map(|i| i.mass).collect();
        PyArray1::from_vec(py, m)
    }
    /// Parent frame name of each frame's body ("world" for frames fixed to the world),
    /// and the frame kind: list of (name, kind, body link name).
    #[getter]
    fn frames<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        let model = self.model();
        for f in &model.frames {
            let kind = match f.kind {
                FrameKind::Link => "link",
                FrameKind::Joint => "joint",
                FrameKind::User => "user",
            };
            let body = f.body.map_or("world".to_string(), |b| model.body_names[b].clone());
            list.append((f.name.clone(), kind, body))?;
        }
        Ok(list)
    }
    /// Parent body of each joint's body: list of (joint, kind, parent link, child link).
    #[getter]
    fn tree<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        let model = self.model();
        for (i, j) in model.joints.iter().enumerate() {
            let parent = model.parent[i].map_or("world".to_string(), |p| model.body_names[p].clone());
            list.append((j.name.clone(), j.kind.name(), parent, model.body_names[i].clone()))?;
        }
        Ok(list)
    }
    /// Visual elements for viewers: dicts with frame, origin (4x4 in that frame),
    /// type (box, cylinder, sphere, mesh) and its parameters, rgba.
    #[getter]
    fn visuals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        let model = self.model();
        for v in &model.visuals {
            let d = PyDict::new(py);
            d.set_item("frame", model.frames[v.frame].name.clone())?;
            let mut o = [0.0; 16];
            transform_to_slice(&v.origin, &mut o);
            let arr = PyArray1::from_slice(py, &o).reshape([4, 4])?;
            d.set_item("origin", arr)?;
            match &v.geometry {
                Geometry::Box { size } => {
                    d.set_item("type", "box")?;
                    d.set_item("size", size.to_vec())?;
                }
                Geometry::Cylinder { radius, length } => {
                    d.set_item("type", "cylinder")?;
                    d.set_item("radius", *radius)?;
                    d.set_item("length", *length)?;
                }
                Geometry::Sphere { radius } => {
                    d.set_item("type", "sphere")?;
                    d.set_item("radius", *radius)?;
                }
                Geometry::Mesh { filename, path, scale } => {
                    d.set_item("type", "mesh")?;
                    d.set_item("filename", filename.clone())?;
                    d.set_item("path", path.clone())?;
                    d.set_item("scale", scale.to_vec())?;
                }
            }
            d.set_item("rgba", v.rgba.map(|c| c.to_vec()))?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// A readable summary of the model.
    fn summary(&self) -> String {
        self.model().summary()
    }
    fn __str__(&self) -> String {
        self.model().summary()
    }
    fn __repr__(&self) -> String {
        let m = self.model();
        format!("<opspace.Robot '{}' nq={} nv={} frames={}>", m.name, m.nq, m.nv, m.frames.len())
    }

    /// Adds a frame `name` attached to `parent` (a frame name) at `placement` (4x4,
    /// default identity) in the parent frame. Returns its index.
    #[pyo3(signature = (name, parent, placement=None))]
    fn add_frame(&self, name: &str, parent: &str, placement: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
        let x = match placement {
            Some(p) => transform_from_matrix("placement", &matrix_arg("placement", p, Some(4), Some(4))?)?,
            None => Transform::identity(),
        };
        let mut m = (*self.model()).clone();
        let id = m.add_frame(name, parent, x).py()?;
        self.set_model(m);
        if let Some(r) = lock(&self.recipe).as_mut() {
            let mut h = [0.0; 16];
            transform_to_slice(&x, &mut h);
            r.frames.push((name.to_string(), parent.to_string(), h));
        }
        Ok(id)
    }

    /// The neutral configuration (zeros clamped into limits; identity base pose).
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model().neutral())
    }

    /// A configuration drawn uniformly within the limits, reproducible by `seed`.
    /// With `n`, an (n, nq) array of n configurations.
    #[pyo3(signature = (seed=UInt::new(0), n=None), text_signature = "($self, seed=0, n=None)")]
    fn random_configuration<'py>(&self, py: Python<'py>, seed: UInt<Seed>, n: Option<UInt<Count>>) -> PyResult<Bound<'py, PyAny>> {
        let seed = seed.0;
        match n.map(|n| n.get()) {
            None => Ok(PyArray1::from_vec(py, self.model().random_configuration(seed)).into_any()),
            Some(n) => {
                let model = self.model();
                let mut rng = opspace::rng::Rng::new(seed);
                let mut all = Vec::new();
                let len = n.checked_mul(model.nq).filter(|&l| l <= isize::MAX as usize / 8);
                len.and_then(|l| all.try_reserve_exact(l).ok()).ok_or_else(|| {
                    pyo3::exceptions::PyMemoryError::new_err(format!("random_configuration: n = {n} configurations of {} numbers do not fit in memory", model.nq))
                })?;
                for _ in 0..n {
                    all.extend(model.random_configuration_with(&mut rng));
                }
                Ok(PyArray1::from_vec(py, all).reshape([n, model.nq])?.into_any())
            }
        }
    }

    /// `q ⊕ v·dt` on the configuration manifold (quaternion-aware). Batchable;
    /// `out`: an array of the result's shape to write it into.
    #[pyo3(signature = (q, v, dt=1.0, *, out=None))]
    fn integrate<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, v: &Bound<'py, PyAny>, dt: f64, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        opspace::error::check_finite("dt", &[dt]).py()?;
        let r = self.snap();
        let p = prepare(&[input("q", q, r.model.nq), input("v", v, r.model.nv)])?;
        run(py, &r, &p, &[r.model.nq], out, |m, _d, i, o| m.integrate(i[0], i[1], dt, o))
    }

    /// The velocity v with `integrate(q0, v, 1) == q1`. Batchable (`out` as for `integrate`).
    #[pyo3(signature = (q0, q1, *, out=None))]
    fn difference<'py>(&self, py: Python<'py>, q0: &Bound<'py, PyAny>, q1: &Bound<'py, PyAny>, out: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = self.snap();
        let p = prepare(&[input("q0", q0, r.model.nq), input("q1", q1, r.model.nq)])?;
        run(py, &r, &p, &[r.model.nv], out, |m, _d, i, o| m.difference(i[0], i[1], o))
    }

    /// Index of a frame by name.
    fn frame_index(&self, name: &str) -> PyResult<usize> {
        self.model().frame_id(name).py()
    }
}

/// Built-in model constructor used by `opspace.models.load`.
#[pyfunction]
pub fn load_builtin<'py>(cls: &Bound<'py, PyType>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let m = opspace::io::models::load(name).py()?;
    PyRobot::instantiate_from(cls, m, "_from_builtin", PyTuple::new(cls.py(), [name])?, None)
}

/// Names of the built-in models.
#[pyfunction]
pub fn builtin_names() -> Vec<&'static str> {
    opspace::io::models::NAMES.to_vec()
}
