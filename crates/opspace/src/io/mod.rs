//! Loaders: URDF, DH tables, built-in models. Parser types stay inside.

pub mod models;
