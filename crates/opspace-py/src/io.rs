//! Constructors of `Robot` from URDF files or strings and DH tables.

use crate::convert::{error_of_class, matrix_arg, PyResultExt};
use crate::robot::{transform_from_matrix, PyRobot};
use opspace::io::dh::{self, DhConvention, DhOptions, DhRow};
use opspace::io::urdf::{self, UrdfOptions};
use opspace::model::{FrameSpec, Geometry, JointKind, JointSpec, LinkSpec, ModelBuilder, Visual};
use opspace::spatial::{Inertia, Mat3, Transform, Vec3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple, PyType};
use std::path::PathBuf;

fn urdf_options(floating_base: bool, package_dirs: Option<Vec<PathBuf>>, balance_inertia: bool) -> UrdfOptions {
    UrdfOptions { floating_base, package_dirs: package_dirs.unwrap_or_default(), base_dir: None, balance_inertia }
}

/// The keyword arguments of `from_urdf_string` that rebuild a URDF robot (pickling).
fn urdf_kwargs<'py>(py: Python<'py>, floating_base: bool, package_dirs: Option<Vec<PathBuf>>, base_dir: Option<PathBuf>, balance_inertia: bool) -> PyResult<Bound<'py, PyDict>> {
    let k = PyDict::new(py);
    k.set_item("floating_base", floating_base)?;
    k.set_item("package_dirs", package_dirs)?;
    k.set_item("base_dir", base_dir)?;
    k.set_item("balance_inertia", balance_inertia)?;
    Ok(k)
}

fn num(d: &Bound<'_, PyDict>, key: &str, default: f64) -> PyResult<f64> {
    match d.get_item(key)? {
        Some(v) => v.extract::<f64>(),
        None => Ok(default),
    }
}

fn dh_row(row: &Bound<'_, PyAny>, i: usize) -> PyResult<DhRow> {
    let bad = |m: String| error_of_class("ModelError", format!("DH table row {i}: {m}"));
    if let Ok(d) = row.cast::<PyDict>() {
        for k in d.keys() {
            let k: String = k.extract()?;
            if !["type", "a", "alpha", "d", "theta", "lower", "upper", "velocity", "effort", "mass", "com", "inertia"].contains(&k.as_str()) {
                return Err(bad(format!("unknown key '{k}'")));
            }
        }
        let kind: String = match d.get_item("type")? {
            Some(t) => t.extract()?,
            None => "revolute".into(),
        };
        let (a, alpha, dd, theta) = (num(d, "a", 0.0)?, num(d, "alpha", 0.0)?, num(d, "d", 0.0)?, num(d, "theta", 0.0)?);
        let mut r = match kind.as_str() {
            "revolute" => DhRow::revolute(a, alpha, dd, theta),
            "prismatic" => DhRow::prismatic(a, alpha, dd, theta),
            other => return Err(bad(format!("type '{other}' is neither 'revolute' nor 'prismatic'"))),
        };
        r = r.with_limits(num(d, "lower", f64::NEG_INFINITY)?, num(d, "upper", f64::INFINITY)?);
        r = r.with_velocity_effort(num(d, "velocity", f64::INFINITY)?, num(d, "effort", f64::INFINITY)?);
        if let Some(m) = d.get_item("mass")? {
            let m: f64 = m.extract()?;
            let com: [f64; 3] = match d.get_item("com")? {
                Some(c) => c.extract()?,
                None => [0.0; 3],
            };
            let i: Mat3 = match d.get_item("inertia")? {
                Some(x) => {
                    if let Ok(six) = x.extract::<[f64; 6]>() {
                        let [xx, yy, zz, xy, yz, xz] = six;
                        Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
                    } else {
                        let m3 = matrix_arg("inertia", &x, Some(3), Some(3))?;
                        Mat3::from_iterator(m3.iter().copied())
                    }
                }
                None => Mat3::zeros(),
            };
            r = r.with_inertia(Inertia::new(m, Vec3::from(com), i));
        }
        return Ok(r);
    }
    let v: Vec<f64> = row.extract().map_err(|_| bad("expected a dict or a sequence [a, alpha, d, theta]".into()))?;
    if v.len() != 4 {
        return Err(bad(format!("expected 4 numbers [a, alpha, d, theta], got {}", v.len())));
    }
    Ok(DhRow::revolute(v[0], v[1], v[2], v[3]))
}

fn item<'py>(d: &Bound<'py, PyDict>, key: &str, what: &str) -> PyResult<Bound<'py, PyAny>> {
    d.get_item(key)?.ok_or_else(|| error_of_class("ModelError", format!("{what}: '{key}' is required")))
}

fn f64_item(d: &Bound<'_, PyDict>, key: &str, what: &str, default: f64) -> PyResult<f64> {
    match d.get_item(key)? {
        Some(v) => v.extract::<f64>().map_err(|_| error_of_class("ModelError", format!("{what}: '{key}' must be a number"))),
        None => Ok(default),
    }
}

fn pose_item(d: &Bound<'_, PyDict>, key: &str, what: &str) -> PyResult<Transform> {
    match d.get_item(key)? {
        Some(x) => transform_from_matrix(&format!("{what} {key}"), &matrix_arg(key, &x, Some(4), Some(4))?),
        None => Ok(Transform::identity()),
    }
}

fn visual_of(v: &Bound<'_, PyDict>, what: &str) -> PyResult<Visual> {
    let kind: String = item(v, "type", what)?.extract()?;
    let geometry = match kind.as_str() {
        "box" => Geometry::Box { size: item(v, "size", what)?.extract()? },
        "sphere" => Geometry::Sphere { radius: item(v, "radius", what)?.extract()? },
        "cylinder" => Geometry::Cylinder { radius: item(v, "radius", what)?.extract()?, length: item(v, "length", what)?.extract()? },
        "mesh" => Geometry::Mesh {
            filename: item(v, "filename", what)?.extract()?,
            path: v.get_item("path")?.map(|p| p.extract()).transpose()?,
            scale: v.get_item("scale")?.map(|p| p.extract()).transpose()?.unwrap_or([1.0; 3]),
        },
        other => return Err(error_of_class("ModelError", format!("{what}: visual type '{other}' is none of box, sphere, cylinder, mesh"))),
    };
    let rgba: Option<[f64; 4]> = v.get_item("rgba")?.map(|c| c.extract()).transpose()?;
    Ok(Visual { frame: 0, origin: pose_item(v, "origin", what)?, geometry, rgba })
}

/// A [`ModelBuilder`] from a description dict (see `Robot._from_description`).
fn builder_of(d: &Bound<'_, PyDict>) -> PyResult<ModelBuilder> {
    let mut b = ModelBuilder::new(item(d, "name", "description")?.extract::<String>()?);
    for l in item(d, "links", "description")?.try_iter()? {
        let l = l?;
        let l = l.cast::<PyDict>()?;
        let name: String = item(l, "name", "link")?.extract()?;
        let what = format!("link '{name}'");
        let i = matrix_arg("inertia", &item(l, "inertia", &what)?, Some(3), Some(3))?;
        let com: [f64; 3] = item(l, "com", &what)?.extract()?;
        let mut spec = LinkSpec::new(name, Inertia::new(f64_item(l, "mass", &what, 0.0)?, Vec3::from(com), Mat3::from_iterator(i.iter().copied())));
        if let Some(vs) = l.get_item("visuals")? {
            for v in vs.try_iter()? {
                spec.visuals.push(visual_of(v?.cast::<PyDict>()?, &what)?);
            }
        }
        b.link(spec);
    }
    for j in item(d, "joints", "description")?.try_iter()? {
        let j = j?;
        let j = j.cast::<PyDict>()?;
        let name: String = item(j, "name", "joint")?.extract()?;
        let what = format!("joint '{name}'");
        let kind_name: String = item(j, "kind", &what)?.extract()?;
        let axis: [f64; 3] = match j.get_item("axis")? {
            Some(a) => a.extract()?,
            None => [1.0, 0.0, 0.0],
        };
        let kind = JointKind::from_name(&kind_name, Vec3::from(axis))
            .ok_or_else(|| error_of_class("ModelError", format!("{what}: kind '{kind_name}' is unknown")))?;
        let mut spec = JointSpec::new(name.clone(), kind, item(j, "parent", &what)?.extract::<String>()?, item(j, "child", &what)?.extract::<String>()?, pose_item(j, "origin", &what)?);
        spec.lower = f64_item(j, "lower", &what, f64::NEG_INFINITY)?;
        spec.upper = f64_item(j, "upper", &what, f64::INFINITY)?;
        spec.velocity = f64_item(j, "velocity", &what, f64::INFINITY)?;
        spec.effort = f64_item(j, "effort", &what, f64::INFINITY)?;
        spec.armature = f64_item(j, "armature", &what, 0.0)?;
        spec.damping = f64_item(j, "damping", &what, 0.0)?;
        spec.friction_loss = f64_item(j, "frictionloss", &what, 0.0)?;
        b.joint(spec);
    }
    if let Some(fs) = d.get_item("frames")? {
        for f in fs.try_iter()? {
            let f = f?;
            let f = f.cast::<PyDict>()?;
            let name: String = item(f, "name", "frame")?.extract()?;
            let what = format!("frame '{name}'");
            b.frames.push(FrameSpec { name, parent_frame: item(f, "link", &what)?.extract()?, placement: pose_item(f, "placement", &what)? });
        }
    }
    if let Some(g) = d.get_item("gravity")? {
        b.gravity = Vec3::from(g.extract::<[f64; 3]>()?);
    }
    b.floating_base = d.get_item("floating_base")?.map(|x| x.extract()).transpose()?.unwrap_or(false);
    b.source = d.get_item("source")?.map(|x| x.extract()).transpose()?.unwrap_or_else(|| "description".to_string());
    Ok(b)
}

#[pymethods]
impl PyRobot {
    /// Builds a robot from a description dict (what `opspace.mjcf.describe` returns):
    /// `name`; `links` (dicts: name, mass, com (3), inertia (3x3 about the com, link
    /// axes), optional visuals); `joints` (dicts: name, kind "revolute" / "continuous" /
    /// "prismatic" / "fixed" / "ball", parent, child, origin (4x4), axis, lower, upper,
    /// velocity, effort, armature, damping, frictionloss); `frames` (dicts: name, link,
    /// placement 4x4); `gravity`; `floating_base`; `source`. Joints keep their order.
    #[classmethod]
    fn _from_description<'py>(cls: &Bound<'py, PyType>, description: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyAny>> {
        let m = builder_of(description)?.build().py()?;
        PyRobot::instantiate_from(cls, m, "_from_description", PyTuple::new(cls.py(), [description.copy()?])?, None)
    }

    /// Loads a URDF file. `package_dirs`: folders searched for `package://`
    /// meshes. `balance_inertia`: replace non-physical link inertias by the
    /// isotropic inertia of the same trace instead of refusing the file.
    #[classmethod]
    #[pyo3(signature = (path, floating_base=false, package_dirs=None, balance_inertia=false))]
    fn from_urdf<'py>(
        cls: &Bound<'py, PyType>,
        path: PathBuf,
        floating_base: bool,
        package_dirs: Option<Vec<PathBuf>>,
        balance_inertia: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let m = urdf::load_urdf_file(&path, &urdf_options(floating_base, package_dirs.clone(), balance_inertia)).py()?;
        // pickled as the document (the file may be gone or changed where it is unpickled)
        let xml = std::fs::read_to_string(&path).map_err(|e| error_of_class("FileError", format!("{}: {e}", path.display())))?;
        let dir = std::fs::canonicalize(&path).unwrap_or(path.clone()).parent().map(PathBuf::from);
        let kwargs = urdf_kwargs(cls.py(), floating_base, package_dirs, dir, balance_inertia)?;
        PyRobot::instantiate_from(cls, m, "from_urdf_string", PyTuple::new(cls.py(), [xml])?, Some(kwargs))
    }

    /// Loads a URDF document from a string; `base_dir` resolves relative mesh names.
    #[classmethod]
    #[pyo3(signature = (xml, floating_base=false, package_dirs=None, base_dir=None, balance_inertia=false))]
    fn from_urdf_string<'py>(
        cls: &Bound<'py, PyType>,
        xml: &str,
        floating_base: bool,
        package_dirs: Option<Vec<PathBuf>>,
        base_dir: Option<PathBuf>,
        balance_inertia: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut o = urdf_options(floating_base, package_dirs.clone(), balance_inertia);
        o.base_dir = base_dir.clone();
        let m = urdf::load_urdf_str(xml, &o).py()?;
        let kwargs = urdf_kwargs(cls.py(), floating_base, package_dirs, base_dir, balance_inertia)?;
        PyRobot::instantiate_from(cls, m, "from_urdf_string", PyTuple::new(cls.py(), [xml])?, Some(kwargs))
    }

    /// Builds a robot from a DH table. Each row is a dict with keys `type`
    /// ("revolute" or "prismatic"), `a`, `alpha`, `d`, `theta`, optional `lower`,
    /// `upper`, `velocity`, `effort`, `mass`, `com` (3, in the DH link frame) and
    /// `inertia` (3x3 or [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] about the com), or a
    /// sequence [a, alpha, d, theta] (a revolute row). `convention` is
    /// "standard" (Rz(θ) Tz(d) Tx(a) Rx(α)) or "modified" (Craig). Links are
    /// "base", "link1".., the tool frame "ee" (at `tool`, a 4x4 in the last DH frame).
    #[classmethod]
    #[pyo3(signature = (rows, convention="standard", name="dh_robot", base=None, tool=None, gravity=None))]
    fn from_dh<'py>(
        cls: &Bound<'py, PyType>,
        rows: &Bound<'py, PyAny>,
        convention: &str,
        name: &str,
        base: Option<&Bound<'py, PyAny>>,
        tool: Option<&Bound<'py, PyAny>>,
        gravity: Option<[f64; 3]>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let conv = match convention {
            "standard" => DhConvention::Standard,
            "modified" => DhConvention::Modified,
            other => {
                return Err(error_of_class(
                    "InvalidArgumentError",
                    format!("convention: '{other}' is neither 'standard' nor 'modified'"),
                ))
            }
        };
        let (mut table, kept) = (Vec::new(), PyList::empty(cls.py()));
        for (i, r) in rows.try_iter()?.enumerate() {
            let r = r?;
            table.push(dh_row(&r, i + 1)?);
            kept.append(r)?;
        }
        let mut o = DhOptions::default();
        if let Some(b) = base {
            o.base = transform_from_matrix("base", &matrix_arg("base", b, Some(4), Some(4))?)?;
        }
        if let Some(t) = tool {
            o.tool = transform_from_matrix("tool", &matrix_arg("tool", t, Some(4), Some(4))?)?;
        }
        if let Some(g) = gravity {
            o.gravity = Vec3::from(g);
        }
        let m = dh::from_dh(name, &table, conv, &o).py()?;
        let args = (kept, convention, name, base, tool, gravity).into_pyobject(cls.py())?;
        PyRobot::instantiate_from(cls, m, "from_dh", args, None)
    }
}
