//! Simulation: integrators, environment contact, logs.
