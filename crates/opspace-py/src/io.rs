//! Constructors of `Robot` from URDF files or strings and DH tables.

use crate::convert::{error_of_class, matrix_arg, PyResultExt};
use crate::robot::{transform_from_matrix, PyRobot};
use opspace::io::dh::{self, DhConvention, DhOptions, DhRow};
use opspace::io::urdf::{self, UrdfOptions};
use opspace::spatial::{Inertia, Mat3, Vec3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};
use std::path::PathBuf;

fn urdf_options(floating_base: bool, package_dirs: Option<Vec<PathBuf>>, balance_inertia: bool) -> UrdfOptions {
    UrdfOptions { floating_base, package_dirs: package_dirs.unwrap_or_default(), base_dir: None, balance_inertia }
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

#[pymethods]
impl PyRobot {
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
        let m = urdf::load_urdf_file(&path, &urdf_options(floating_base, package_dirs, balance_inertia)).py()?;
        PyRobot::instantiate(cls, m)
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
        let mut o = urdf_options(floating_base, package_dirs, balance_inertia);
        o.base_dir = base_dir;
        let m = urdf::load_urdf_str(xml, &o).py()?;
        PyRobot::instantiate(cls, m)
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
        let mut table = Vec::new();
        for (i, r) in rows.try_iter()?.enumerate() {
            table.push(dh_row(&r?, i + 1)?);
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
        PyRobot::instantiate(cls, m)
    }
}
