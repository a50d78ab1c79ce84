//! Controllers of the notes: functions of (model, state, time) to torques.
