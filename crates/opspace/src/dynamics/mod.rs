//! Joint-space dynamics: A(q), b(q, q̇), g(q); RNEA, CRBA, ABA; the notes'
//! explicit forms and Christoffel symbols; energies.

use crate::model::Model;

/// Workspace of the dynamics algorithms (preallocated by [`crate::Data::new`]).
#[derive(Clone, Debug, Default)]
pub struct DynamicsData {}

impl DynamicsData {
    pub fn new(_model: &Model) -> Self {
        DynamicsData {}
    }
}
