//! Loaders: URDF, DH tables, built-in models. Parser types stay inside.

pub mod dh;
pub mod models;
pub mod urdf;

pub use dh::{from_dh, DhConvention, DhJoint, DhOptions, DhRow};
pub use urdf::{load_urdf_file, load_urdf_str, UrdfOptions};
