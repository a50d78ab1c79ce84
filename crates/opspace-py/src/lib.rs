//! Python bindings of opspace: conversion to and from numpy, errors to
//! exceptions, the GIL. No algorithm lives here.
//!
//! One file per Python module: `robot` (the `Robot` class, its model facts and
//! configurations), `kinematics`, `dynamics`, `task` (task coordinates,
//! Jacobians, Λ μ p J̄ N), `ik`, `io` (loaders) on `Robot`; the modules
//! `linalg`, `representations`, `trajectory`, `control`, `sim`; `defaults` (the
//! one place of the default options); `convert` (numpy arguments, errors); `batch` (the
//! one batch runner, and Ctrl-C for every long call); `pickle` (reduce to the building call).

pub mod batch;
pub mod control;
pub mod convert;
pub mod defaults;
pub mod dynamics;
pub mod ik;
pub mod io;
pub mod kinematics;
pub mod outbuf;
pub mod output;
pub mod linalg;
pub mod pickle;
pub mod representations;
pub mod robot;
pub mod sim;
pub mod task;
pub mod trajectory;
pub mod wholebody;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<robot::ModelHandle>()?;
    m.add_function(wrap_pyfunction!(robot::load_builtin, m)?)?;
    m.add_function(wrap_pyfunction!(robot::builtin_names, m)?)?;
    task::register(m)?;
    trajectory::register(m)?;
    control::register(m)?;
    sim::register(m)?;
    linalg::register(m)?;
    representations::register(m)?;
    m.add_class::<ik::PyIkResult>()?;
    defaults::register(m)?;
    m.add_function(wrap_pyfunction!(outbuf::_spare_output_bytes, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
