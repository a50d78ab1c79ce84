//! Inverse kinematics: find q with the frame at a target pose, position or orientation
//! (or some rows of it), within the joint limits.
//!
//! * [`options`]: the target ([`IkTarget`]), the rows and weights of the task, the
//!   options ([`IkOptions`]) and the results ([`IkReport`], [`IkResult`]).
//! * [`step`]: one Levenberg–Marquardt step, J̃ᵀ(J̃J̃ᵀ + μI)⁻¹ẽ with the error-dependent
//!   damping μ = λE + β‖ẽ‖ (Sugihara, "Solvability-unconcerned inverse kinematics by the
//!   Levenberg–Marquardt method", IEEE T-RO 27(5):984–991, 2011; the linear term after
//!   Fan & Yuan, Computing 74:23–39, 2005), the joint limits inside the step (clamping
//!   with re-projection), a nullspace secondary objective, and a backtracking line search.
//!   The other inverses of `linalg` (pseudo-inverse, weighted, adaptive damping) can serve
//!   instead ([`IkMethod`]).
//! * [`driver`]: runs from a seed (by default the middle of the joint ranges), random
//!   restarts within a time budget or a restart count, the best configuration kept, and
//!   `out_of_reach` only where established (the target beyond the arm's reach, [`reach`]).
//! * [`clock`]: the clock of the time budget (the thread's CPU time by default, or the
//!   wall clock).
//! * [`batch`]: many targets in parallel (rayon), allocation-free after set-up.
//!
//! [`solve_into`] allocates nothing (all buffers are in [`IkWorkspace`]).

pub mod batch;
pub mod clock;
pub mod driver;
pub mod options;
pub mod step;

pub use batch::{solve_batch, IkBatch};
pub use clock::{thread_cpu_time, BudgetClock};
pub use driver::{inverse_kinematics, middle_configuration, middle_configuration_into, reach, solve_into};
pub use options::{IkMethod, IkOptions, IkReport, IkResult, IkStatus, IkTarget};
pub use step::IkWorkspace;
