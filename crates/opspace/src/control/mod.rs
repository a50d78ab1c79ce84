//! Controllers of the notes: functions of (model, state, time) to torques.

pub mod orientation;
pub mod trajectory;
