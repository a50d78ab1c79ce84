//! Dense linear algebra on plain matrices (no Model, no Data): the Cholesky
//! factorization, Jacobi rotations (symmetric eigen-decomposition and the
//! one-sided SVD), generalized inverses and singular-value analysis.
//!
//! * [`dense`]: the view types [`MatRef`]/[`MatMut`], shape checks, [`gemm_small`];
//! * [`cholesky`]: G = L Lᵀ, its solves and the SPD inverse;
//! * [`eigen`]: the Jacobi rotation kernel and [`jacobi_eigen`];
//! * [`svd`]: the one-sided Jacobi SVD behind the inverses (crate-internal);
//! * [`inverse`]: pseudo-, left/right and singularity-robust inverses, projectors;
//! * [`weighted`]: the weighted inverses (W on the joint or the task space);
//! * [`singularity`]: rank, manipulability, condition number, lost directions;
//! * [`spd_treatment`]: inverses of near-singular SPD matrices (damped, truncated, blended).
//!
//! Every public item is also re-exported flat at `opspace::linalg::*`, and the
//! inverses (with their workspace and view types) at `opspace::linalg::inverse::*`.

pub mod cholesky;
pub mod dense;
pub mod eigen;
pub mod inverse;
pub mod qp;
pub mod singularity;
pub mod spd_treatment;
mod svd;
pub mod weighted;

pub use cholesky::{chol_solve, cholesky, cholesky_inverse, spd_inverse};
pub use dense::{gemm_small, MatMut, MatRef};
pub use eigen::jacobi_eigen;
pub use inverse::*;
pub use qp::{orthonormal_complement, Hildreth, QpStatus};
pub use singularity::*;
pub use spd_treatment::*;

