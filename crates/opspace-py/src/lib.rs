//! Python bindings of opspace: conversion to and from numpy, errors to
//! exceptions, the GIL. No algorithm lives here.

pub mod control;
pub mod convert;
pub mod dynamics;
pub mod ik;
pub mod io;
pub mod robot;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<robot::ModelHandle>()?;
    m.add_function(wrap_pyfunction!(robot::load_builtin, m)?)?;
    m.add_function(wrap_pyfunction!(robot::builtin_names, m)?)?;
    control::register(m)?;
    ik::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
