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
//!
//! A position, a pose, some rows of a pose, a weighted task and a posture in the
//! nullspace (docs/inverse_kinematics.md; this example runs as a doctest):
//!
//! ```
//! use opspace::ik::{inverse_kinematics, IkOptions, IkStatus, IkTarget};
//! use opspace::kinematics::{forward_kinematics, frame_pose};
//! use opspace::spatial::Vec3;
//! let model = opspace::io::models::load("panda").unwrap();
//! let mut data = opspace::Data::new(&model);
//! let ee = model.frame_id("ee").unwrap();
//! let pose_at = |data: &mut opspace::Data, q: &[f64]| {
//!     forward_kinematics(&model, data, q).unwrap();
//!     frame_pose(&model, data, ee).unwrap()
//! };
//! // a position, from the middle of the joint ranges (q0 = None), default budget 5 ms CPU
//! let p = Vec3::new(0.5, 0.0, 0.5);
//! let r = inverse_kinematics(&model, &mut data, ee, &IkTarget::Position(p), None, &IkOptions::default()).unwrap();
//! println!("{}", r.report); // IK succeeded: converged (residual ... m, ... rad; 4 iterations, 0 restarts, ... ms, ... ms CPU)
//! assert!(r.success && (pose_at(&mut data, &r.q).trans - p).norm() <= 1e-9);
//! // a pose reached at a random configuration
//! let mut rng = opspace::rng::Rng::new(2);
//! let t = pose_at(&mut data, &model.random_configuration_with(&mut rng));
//! let r = inverse_kinematics(&model, &mut data, ee, &IkTarget::Pose(t), None, &IkOptions::default()).unwrap();
//! assert!(r.success && r.position_residual <= 1e-9 && r.rotation_residual <= 1e-9);
//! // rows x, y of the position and the rotation about world z (e = [e_p; e_r], world axes)
//! let rows = IkOptions { rows: Some([true, true, false, false, false, true]), ..IkOptions::default() };
//! let r = inverse_kinematics(&model, &mut data, ee, &IkTarget::Pose(t), None, &rows).unwrap();
//! assert!(r.success && (pose_at(&mut data, &r.q).trans - t.trans).xy().norm() <= 1e-9);
//! // a weighted task beyond the reach: W_E = diag(weights) (1/m², 1/rad²) sets the compromise
//! let mut far = t;
//! far.trans = Vec3::new(1.0, 0.3, 0.6);
//! let w = |wp: f64, wr: f64| IkOptions { weights: [wp, wp, wp, wr, wr, wr], ..IkOptions::default() };
//! let a = inverse_kinematics(&model, &mut data, ee, &IkTarget::Pose(far), None, &w(100.0, 1.0)).unwrap();
//! let b = inverse_kinematics(&model, &mut data, ee, &IkTarget::Pose(far), None, &w(1.0, 100.0)).unwrap();
//! assert_eq!(a.reason, IkStatus::OutOfReach);
//! assert!(a.position_residual < b.position_residual && b.rotation_residual < a.rotation_residual);
//! // a posture in the nullspace: the same pose, closer to q_rest
//! let q_rest = vec![0.0, -0.3, 0.0, -2.0, 0.0, 2.0, 0.8];
//! let plain = inverse_kinematics(&model, &mut data, ee, &IkTarget::Pose(t), Some(&q_rest), &IkOptions::default()).unwrap();
//! let post = IkOptions { q_rest: Some(q_rest.clone()), posture_gain: 0.2, max_iterations: 500, ..IkOptions::default() };
//! let post = inverse_kinematics(&model, &mut data, ee, &IkTarget::Pose(t), Some(&q_rest), &post).unwrap();
//! let dist = |q: &[f64]| q.iter().zip(&q_rest).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
//! assert!(post.success && dist(&post.q) <= dist(&plain.q) + 1e-9);
//! ```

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
