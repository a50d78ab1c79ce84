//! # opspace
//!
//! Kinematics, dynamics and control of robots in the operational-space
//! framework (Khatib 1987). The data flow is fixed (see `DESIGN.md`):
//!
//! ```text
//! URDF / DH / built-in ──io──▶ Model (immutable) ──▶ Data (workspace, one per thread)
//! kinematics ─▶ dynamics ─▶ task ─▶ control ─▶ τ ─▶ sim
//! ```
//!
//! ```
//! use opspace::{io, kinematics::{self, Expressed}, Data};
//! let model = io::models::load("planar_2r").unwrap();
//! let mut data = Data::new(&model);
//! let q = model.neutral();
//! kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
//! let ee = model.frame_id("ee").unwrap();
//! let mut j = nalgebra::DMatrix::zeros(6, model.nv);
//! kinematics::frame_jacobian(&model, &data, ee, &nalgebra::Vector3::zeros(), Expressed::World, &mut j).unwrap();
//! assert_eq!(j.ncols(), 2);
//! ```

pub mod cancel;
pub mod control;
pub mod data;
pub mod dynamics;
pub mod error;
pub mod io;
pub mod kinematics;
pub mod model;
pub mod ik;
pub mod linalg;
pub mod task;
pub mod rng;
pub mod sim;
pub mod spatial;

pub use data::Data;
pub use error::{Error, Result};
pub use model::{Model, ModelBuilder};
