"""Type stubs of the compiled extension opspace._core (crates/opspace-py).

Array arguments accept anything numpy converts to float64 (lists, arrays).
Methods that take ``q`` are batchable: ``q`` of shape (N, nq) (and ``v`` of
shape (N, nv) where taken) returns the results stacked on a leading axis N.
"""

from os import PathLike
from types import ModuleType
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Type, TypeVar, Union, final

from typing_extensions import disjoint_base

import numpy as np
import numpy.typing as npt

import opspace.control
import opspace.sim


_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike
_Frame = Union[str, int]
#: "world": the frame origin's motion in world axes (Pinocchio's LOCAL_WORLD_ALIGNED); "local": in the frame's axes (LOCAL)
_Expressed = Literal["world", "local"]
_Path = Union[str, "PathLike[str]"]
_R = TypeVar("_R", bound="Robot")

__version__: str
# the submodules; their functions are typed in opspace/linalg.pyi and opspace/representations.pyi
# (opspace.linalg re-exports _core.linalg; opspace.representations re-exports _core.representations,
# with task_coordinates_of renamed task_coordinates)
linalg: ModuleType
representations: ModuleType
__all__ = [
    "Controller",
    "IkResult",
    "ModelHandle",
    "OpspaceDynamics",
    "OrientationTrajectory",
    "Robot",
    "SimLog",
    "Trajectory",
    "WholeBodyController",
    "__version__",
    "axis_sinusoid",
    "builtin_names",
    "computed_torque",
    "constant",
    "constant_orientation",
    "defaults",
    "joint_pd",
    "linalg",
    "load_builtin",
    "min_jerk",
    "opspace_controller",
    "quintic",
    "representations",
    "simulate",
    "sinusoid",
    "slerp",
    "task_pd",
    "whole_body_controller",
]

@final
class ModelHandle:
    """An opaque handle that carries a built model into ``Robot.__new__``."""

@disjoint_base
class Robot:
    """A robot model with its workspace (see ``opspace.Robot``)."""

    def __new__(cls, handle: ModelHandle) -> "Robot":
        """Internal: use Robot.from_urdf, from_urdf_string, from_dh or opspace.models.load."""
    # ---- construction (io.rs)
    @classmethod
    def from_urdf(
        cls: Type[_R], path: _Path, floating_base: bool = False, package_dirs: Optional[Sequence[_Path]] = None, balance_inertia: bool = False
    ) -> _R:
        """Loads a URDF file (``package_dirs``: folders for ``package://`` meshes)."""
    @classmethod
    def from_urdf_string(
        cls: Type[_R],
        xml: str,
        floating_base: bool = False,
        package_dirs: Optional[Sequence[_Path]] = None,
        base_dir: Optional[_Path] = None,
        balance_inertia: bool = False,
    ) -> _R:
        """Loads a URDF document from a string; ``base_dir`` resolves relative mesh names."""
    @classmethod
    def from_dh(
        cls: Type[_R],
        rows: Sequence[Union[Dict[str, Any], Sequence[float]]],
        convention: str = "standard",
        name: str = "dh_robot",
        base: Optional[_ArrayLike] = None,
        tool: Optional[_ArrayLike] = None,
        gravity: Optional[Sequence[float]] = None,
    ) -> _R:
        """Builds a robot from a DH table ("standard" or "modified" convention); the tool frame is "ee"."""
    # ---- model facts (robot.rs)
    @property
    def name(self) -> str:
        """Name of the robot."""
    @property
    def nq(self) -> int:
        """Size of the configuration vector q."""
    @property
    def nv(self) -> int:
        """Size of the velocity vector v (degrees of freedom)."""
    @property
    def floating_base(self) -> bool:
        """Whether the robot has a floating base (q[0:7] = position, scalar-first quaternion)."""
    @property
    def joint_names(self) -> List[str]:
        """The joints that have coordinates, in q order (a floating base first)."""
    @property
    def frame_names(self) -> List[str]:
        """Every frame: URDF links, joints, user frames."""
    @property
    def link_names(self) -> List[str]:
        """Names of the link frames only."""
    @property
    def total_mass(self) -> float:
        """Sum of the masses of all links (kg)."""
    @property
    def gravity_vector(self) -> _Array:
        """Gravity in the world frame (m/s²), (3,)."""
    @property
    def lower_limits(self) -> _Array:
        """Lower position limits (nq,); -inf where unbounded."""
    @property
    def upper_limits(self) -> _Array:
        """Upper position limits (nq,); +inf where unbounded."""
    @property
    def velocity_limits(self) -> _Array:
        """Velocity limits (nv,); inf where none."""
    @property
    def effort_limits(self) -> _Array:
        """Effort (torque or force) limits (nv,); inf where none."""
    @property
    def armature(self) -> _Array:
        """Rotor inertia per dof (nv), on the diagonal of A; settable (finite, ≥ 0; assign an (nv,) array)."""
    @property
    def damping(self) -> _Array:
        """Viscous joint damping per dof (nv), as the description gives it."""
    @property
    def friction_loss(self) -> _Array:
        """Coulomb friction loss per dof (nv), as the description gives it."""
    @classmethod
    def _from_description(cls: Type[_R], description: Dict[str, Any]) -> _R:
        """Builds a robot from a description dict (see opspace.mjcf.describe)."""
    @property
    def body_masses(self) -> _Array:
        """Masses of the bodies (after merging fixed links), in joint order."""
    @property
    def body_names(self) -> List[str]:
        """Names of the moving bodies, in the order ``f_ext`` rows refer to."""
    @property
    def frames(self) -> List[Tuple[str, str, str]]:
        """Every frame as (name, kind "link"/"joint"/"user", body link name or "world")."""
    @property
    def tree(self) -> List[Tuple[str, str, str, str]]:
        """Every joint as (joint, kind, parent link, child link)."""
    @property
    def visuals(self) -> List[Dict[str, Any]]:
        """Visual elements for viewers: dicts with frame, origin (4x4), type and its parameters, rgba."""
    def summary(self) -> str:
        """A readable summary of the model."""
    def add_frame(self, name: str, parent: str, placement: Optional[_ArrayLike] = None) -> int:
        """Adds a frame attached to ``parent`` at ``placement`` (4x4, default identity); returns its index."""
    def frame_index(self, name: str) -> int:
        """Index of a frame by name."""
    # ---- configurations (robot.rs) and kinematics (kinematics.rs)
    def neutral(self) -> _Array:
        """The neutral configuration (zeros clamped into limits; identity base pose)."""
    def random_configuration(self, seed: int = 0, n: Optional[int] = None) -> _Array:
        """A configuration drawn uniformly within the limits ((n, nq) with ``n``), reproducible by ``seed``."""
    def integrate(self, q: _ArrayLike, v: _ArrayLike, dt: float = 1.0, *, out: Optional[_Array] = None) -> _Array:
        """``q ⊕ v·dt`` on the configuration manifold (quaternion-aware). Batchable."""
    def difference(self, q0: _ArrayLike, q1: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """The velocity v with ``integrate(q0, v, 1) == q1``. Batchable."""
    def frame_pose(self, q: _ArrayLike, frame: _Frame, *, out: Optional[_Array] = None) -> _Array:
        """World pose (4, 4) of ``frame`` at q. Batchable."""
    def frame_poses(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """World poses of every frame (nframes, 4, 4), in ``frame_names`` order. Batchable."""
    def jacobian(self, q: _ArrayLike, frame: _Frame, expressed: _Expressed = "world", point: Optional[_ArrayLike] = None, *, out: Optional[_Array] = None) -> _Array:
        """Jacobian (6, nv), rows [linear; angular], in "world" (⁰J) or "local" (¹J) axes. Batchable."""
    def jacobian_dot_times_v(
        self, q: _ArrayLike, v: _ArrayLike, frame: _Frame, expressed: _Expressed = "world", point: Optional[_ArrayLike] = None, *, out: Optional[_Array] = None
    ) -> _Array:
        """J̇q̇ (6,): the classical acceleration of the point and the angular acceleration at q̈ = 0. Batchable."""
    def jacobian_dot(self, q: _ArrayLike, v: _ArrayLike, frame: _Frame, expressed: _Expressed = "world", point: Optional[_ArrayLike] = None, *, out: Optional[_Array] = None) -> _Array:
        """J̇ (6, nv), the time derivative of the Jacobian. Batchable."""
    def frame_velocity(self, q: _ArrayLike, v: _ArrayLike, frame: _Frame, expressed: _Expressed = "world", point: Optional[_ArrayLike] = None, *, out: Optional[_Array] = None) -> _Array:
        """Frame velocity J q̇ (6,) = [linear; angular]. Batchable."""
    # ---- joint-space dynamics (dynamics.rs)
    def mass_matrix(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """The joint-space inertia matrix A(q) (nv, nv), full and symmetric (CRBA). Batchable."""
    def mass_matrix_inverse(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """A(q)⁻¹ (nv, nv), from the sparse LTDL factorization of A. Batchable."""
    def coriolis_centrifugal(self, q: _ArrayLike, v: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """The centrifugal and Coriolis vector b(q, q̇) (nv,). Batchable."""
    def gravity(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """The gravity vector g(q) (nv,), as in A q̈ + b + g = Γ. Batchable."""
    def inverse_dynamics(self, q: _ArrayLike, v: _ArrayLike, a: _ArrayLike, f_ext: Optional[_ArrayLike] = None, *, out: Optional[_Array] = None) -> _Array:
        """Γ = A q̈ + b + g − Σ Jᵀ f_ext (RNEA); ``f_ext`` (nbodies, 6) body wrenches [force, moment]. Batchable."""
    def forward_dynamics(self, q: _ArrayLike, v: _ArrayLike, tau: _ArrayLike, f_ext: Optional[_ArrayLike] = None, *, out: Optional[_Array] = None) -> _Array:
        """q̈ (nv,) with A q̈ + b + g − Σ Jᵀ f_ext = Γ (ABA). Batchable."""
    def christoffel(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """The Christoffel symbols (nv, nv, nv), ``[i, j, k] = b_ijk``. Batchable."""
    def mass_matrix_derivatives(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """∂A/∂q (nv, nv, nv), ``[k, i, j] = ∂a_ij/∂q_k`` (analytic). Batchable."""
    def christoffel_c(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """The notes' C(q) (nv, nv): ``C[i, j] = b_i,jj``. Batchable."""
    def christoffel_b(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """The notes' B(q) (nv, nv(nv−1)/2): ``B[i, (j,k)] = 2 b_i,jk`` for j < k. Batchable."""
    def pair_products(self, v: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """``[q̇q̇] = (q̇_1 q̇_2, q̇_1 q̇_3, …, q̇_{n−1} q̇_n)``, the vector B(q) multiplies. Batchable."""
    def coriolis_matrix(self, q: _ArrayLike, v: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """A Coriolis matrix C(q, q̇) (nv, nv) with C q̇ = b and Ȧ − 2C skew-symmetric. Batchable."""
    def mass_matrix_explicit(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """The notes' explicit A = Σ (m_i J_viᵀ J_vi + J_ωiᵀ I_i J_ωi) (reference). Batchable."""
    def gravity_explicit(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """The notes' explicit g = −Σ J_viᵀ m_i g (reference). Batchable."""
    def kinetic_energy(self, q: _ArrayLike, v: _ArrayLike, *, out: Optional[_Array] = None) -> Union[float, _Array]:
        """Kinetic energy ½ q̇ᵀ A q̇ (a float, or (N,) for a batch)."""
    def potential_energy(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> Union[float, _Array]:
        """Potential energy of gravity −Σ m_i gᵀ c_i (a float, or (N,) for a batch)."""
    # ---- operational-space dynamics (task.rs)
    def opspace_dynamics(
        self,
        q: _ArrayLike,
        v: _ArrayLike,
        task: Union[_Frame, _ArrayLike],
        jdot_v: Optional[_ArrayLike] = None,
        regularization: Optional[str] = None,
        threshold: float = ...,
        k: float = ...,
        lower: float = ...,
    ) -> OpspaceDynamics:
        """Λ, μ, p, J̄, N of a frame task (6-D) or a Jacobian task (m, nv); regularization None, "blended", "damped" or "truncated"
        (thresholds: ratios of eigenvalues of the unit-equilibrated Λ⁻¹). Batchable.
        Defaults of threshold, k and lower: ``defaults()["regularization"]``."""

    # ---- task coordinates (task.rs), singularities (linalg.rs), inverse kinematics (ik.rs)
    def task_coordinates(
        self, q: _ArrayLike, frame: _Frame, position: str = "cartesian", rotation: Optional[str] = "quaternion", point: Optional[_ArrayLike] = None, *, out: Optional[_Array] = None
    ) -> _Array:
        """Task coordinates x(q) = [x_p; x_r] of ``frame`` (rotation default "quaternion"; None: position only). Batchable."""
    def task_jacobian(
        self, q: _ArrayLike, frame: _Frame, position: str = "cartesian", rotation: Optional[str] = "quaternion", point: Optional[_ArrayLike] = None, *, out: Optional[_Array] = None
    ) -> _Array:
        """The task Jacobian J_x = E(x) J0 (m, nv) (rotation default "quaternion"); ω in world axes. Batchable."""
    def singular_values(self, q: _ArrayLike, frame: _Frame, task: str = "pose", point: Optional[_ArrayLike] = None, *, out: Optional[_Array] = None) -> _Array:
        """Singular values (decreasing) of the basic Jacobian: ``task`` "pose" (6 rows), "position" or "orientation". Batchable."""
    def manipulability(self, q: _ArrayLike, frame: _Frame, task: str = "pose", point: Optional[_ArrayLike] = None, *, out: Optional[_Array] = None) -> Union[float, _Array]:
        """Yoshikawa's manipulability √det(JJᵀ) of the basic Jacobian (a float, or (N,) for a batch)."""
    # ---- centre of mass and supports (wholebody.rs)
    def com(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """The centre of mass c(q) (3,), world axes. Batchable."""
    def com_jacobian(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """The centre-of-mass Jacobian J_c(q) (3, nv). Batchable."""
    def com_jacobian_dot_times_v(self, q: _ArrayLike, v: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """J̇_c q̇ (3,). Batchable."""
    def centroidal_momentum(self, q: _ArrayLike, v: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """h_G = [M ċ; k_G] (6,), the angular momentum about the centre of mass. Batchable."""
    def centroidal_momentum_matrix(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """A_G(q) (6, nv) with h_G = A_G q̇. Batchable."""
    def contact_dynamics(
        self, q: _ArrayLike, v: _ArrayLike, contacts: Sequence[Any], task: Union[Any, _Frame, _ArrayLike], jdot_v: Optional[_ArrayLike] = None
    ) -> Union[Dict[str, Any], List[Dict[str, Any]]]:
        """Λ*, μ*, p*, J*, N_s of a task on supports (control.Contact objects), and the predicted ground wrenches
        (a dict, a list for a batch: q (N, nq), v (N, nv)).
        ``task``: a control.task / control.com_task / control.contact object, a frame, "com", or a Jacobian (m, nv) with ``jdot_v``."""
    def singularity_analysis(
        self, q: _ArrayLike, frame: _Frame, task: str = "pose", tol: Optional[float] = None, point: Optional[_ArrayLike] = None
    ) -> Union[Dict[str, Any], List[Dict[str, Any]]]:
        """Rank, singular values and directions, manipulability, condition number and the named lost directions (a dict, a list for a batch)."""
    def inverse_kinematics(
        self,
        target: _ArrayLike,
        frame: _Frame,
        *,
        q0: Optional[_ArrayLike] = None,
        rows: Optional[Union[str, Sequence[Union[str, int]]]] = None,
        weights: Optional[_ArrayLike] = None,
        time_budget: Optional[float] = ...,
        budget_clock: str = ...,
        restarts: int = ...,
        seed: int = ...,
        tol_position: float = ...,
        tol_rotation: float = ...,
        max_iterations: int = ...,
        max_step: float = ...,
        gain: float = ...,
        error_damping: float = ...,
        linear_damping: float = ...,
        method: str = "lm",
        k: Optional[float] = None,
        k_max: Optional[float] = None,
        epsilon: Optional[float] = None,
        W: Optional[_ArrayLike] = None,
        tol: Optional[float] = None,
        q_rest: Optional[_ArrayLike] = None,
        posture_gain: float = ...,
        joint_limit_gain: float = ...,
        respect_limits: bool = ...,
    ) -> IkResult:
        """Inverse kinematics to a 4x4 pose, a position (3,) or an orientation (3, 3) (batches solved in parallel):
        Levenberg–Marquardt with the joint limits in the step and random restarts within ``time_budget`` (s; None: no limit)
        on ``budget_clock`` ('cpu': the solving thread's CPU time, the default; 'wall': elapsed time).
        ``q0`` defaults to the middle of the joint ranges; ``rows`` selects rows of e = [e_p; e_r] ('vx'..'wz' or 0..5);
        ``weights`` is (position, rotation) or 6 per-row weights. Defaults of the options: ``defaults()["ik"]``."""

@final
class OpspaceDynamics:
    """Λ, μ, p, J̄, N of a task (see ``Robot.opspace_dynamics``)."""

    @property
    def Lambda(self) -> _Array:
        """Λ (m, m) (stacked (N, m, m) for a batch)."""
    @property
    def mu(self) -> _Array:
        """μ (m,)."""
    @property
    def p(self) -> _Array:
        """p (m,)."""
    @property
    def Jbar(self) -> _Array:
        """J̄ = A⁻¹JᵀΛ (nv, m)."""
    @property
    def N(self) -> _Array:
        """N = I − J̄J (nv, nv)."""
    @property
    def regularized(self) -> Union[bool, npt.NDArray[np.bool_]]:
        """Whether the singularity treatment changed Λ (a bool, or an array for a batch)."""
    @property
    def singular(self) -> Union[int, npt.NDArray[np.int64]]:
        """The number of singular directions (ratio below the threshold; an int, or an array for a batch)."""
    @property
    def singular_directions(self) -> Union[_Array, List[_Array]]:
        """(singular, m) unit vectors in task coordinates by increasing ratio (a list for a batch)."""

@final
class IkResult:
    """The result of ``Robot.inverse_kinematics`` (for a batch every field is an array, ``reason`` a list)."""

    @property
    def q(self) -> _Array:
        """The solution (nq,) — or (N, nq) — within the joint limits."""
    @property
    def success(self) -> Union[bool, npt.NDArray[np.bool_]]:
        """Whether the task tolerance was met."""
    @property
    def reason(self) -> Union[str, List[str]]:
        """"converged", "not_converged" (the budget ran out; q is the closest found) or "out_of_reach" (established: beyond the reach bound)."""
    @property
    def iterations(self) -> Union[int, _Array]:
        """Iterations over all runs."""
    @property
    def restarts(self) -> Union[int, _Array]:
        """Random restarts used."""
    @property
    def position_residual(self) -> Union[float, _Array]:
        """‖e_p‖ (m) over the selected rows at q."""
    @property
    def rotation_residual(self) -> Union[float, _Array]:
        """‖e_r‖ = ‖log(R_target Rᵀ)‖ (rad) over the selected rows at q."""
    @property
    def time(self) -> Union[float, _Array]:
        """Wall-clock time of the solve (s)."""
    @property
    def cpu_time(self) -> Union[float, _Array]:
        """CPU time of the solving thread (s), the clock of the default budget."""
    @property
    def reach(self) -> Union[float, _Array]:
        """The bound on the distance from the base that the frame reaches (m)."""
    @property
    def damping(self) -> Union[float, _Array]:
        """Damping μ of the last step."""
    @property
    def secondary_converged(self) -> Union[bool, npt.NDArray[np.bool_]]:
        """Whether the nullspace objective (if any) converged."""

@final
class Trajectory:
    """A trajectory giving x_d, ẋ_d, ẍ_d (positions or joint vectors)."""

    @property
    def dim(self) -> int:
        """Dimension of x_d."""
    def sample(self, t: float) -> Tuple[_Array, _Array, _Array]:
        """(x_d, ẋ_d, ẍ_d) at time t."""

@final
class OrientationTrajectory:
    """An orientation trajectory (R_d, ω_d, ω̇_d in world axes)."""

    def sample(self, t: float) -> Tuple[_Array, _Array, _Array]:
        """(R_d (3, 3), ω_d (3,), ω̇_d (3,)) at time t."""

class Controller:
    """A built-in controller running in Rust on its own model estimate."""

    def torque(self, t: float, q: _ArrayLike, v: _ArrayLike) -> _Array:
        """Γ (nv,) at time t and state (q, v) — one control tick."""
    @property
    def task_dim(self) -> int:
        """Number of task coordinates logged (x, x_d)."""
    def task_state(self) -> Tuple[_Array, _Array]:
        """(x, x_d) (task_dim,) each at the last ``torque`` call."""
    def sense_contacts(self, forces: _ArrayLike) -> None:
        """Gives the measured contact forces (ncontacts, 3), world axes, on the robot."""
    def singularity(self) -> List[Dict[str, Any]]:
        """Per task at the last ``torque`` call: task, applied, singular, dropped, min_ratio, directions (singular, m), ratios, weights."""

@final
class WholeBodyController(Controller):
    """The whole-body controller (docs/whole_body.md); its last tick can be read."""

    @property
    def contact_forces(self) -> List[_Array]:
        """Per support, the ground's wrench at the last tick: (3,) force or (6,) [force; moment about the frame origin], world axes."""
    def task_lambda(self, k: int) -> _Array:
        """Λ*_{k|p} (m, m) of task k at the last tick."""
    def task_jacobian(self, k: int) -> _Array:
        """J*_{k|p} (m, nv − 6), the support-consistent Jacobian of task k at the last tick."""
    @property
    def support_nullspace(self) -> _Array:
        """N_s (nv, nv) of the last tick."""
    @property
    def internal_tensions(self) -> _Array:
        """The tensions (N) of the predicted contact forces at the last tick, in the order of ``internal_forces``."""
    def set_internal_forces(self, values: _ArrayLike) -> None:
        """Sets the desired tensions (N), in the order of ``internal_forces``."""
    @property
    def distribution_status(self) -> Dict[str, Any]:
        """The contact-wrench QP's report at the last tick: sweeps, converged, active, max_violation."""

@final
class SimLog:
    """A simulation log: one row per step."""

    @property
    def t(self) -> _Array:
        """Times (N,)."""
    @property
    def q(self) -> _Array:
        """Configurations (N, nq)."""
    @property
    def v(self) -> _Array:
        """Velocities (N, nv)."""
    @property
    def tau(self) -> _Array:
        """Applied torques (N, nv)."""
    @property
    def x(self) -> _Array:
        """Task coordinates (N, ntask) (position rows, then rotation vectors)."""
    @property
    def x_d(self) -> _Array:
        """Desired task coordinates (N, ntask)."""
    @property
    def contact_force(self) -> _Array:
        """Contact forces on the robot, world axes (N, ncontacts, 3)."""
    def __len__(self) -> int:
        """Number of rows."""
    def to_csv(self, path: _Path) -> None:
        """Writes the log as CSV (header: t, q0.., v0.., tau0.., x0.., xd0.., f0_x, ...)."""

# ---- models (robot.rs)
def load_builtin(cls: Type[_R], name: str) -> _R:
    """Built-in model constructor used by ``opspace.models.load``."""

def builtin_names() -> List[str]:
    """Names of the built-in models."""

# ---- trajectories (trajectory.rs)
def min_jerk(x0: _ArrayLike, x1: _ArrayLike, duration: float, t0: float = 0.0) -> Trajectory:
    """Minimum-jerk point-to-point trajectory from x0 to x1 over [t0, t0 + duration]."""

def quintic(
    x0: _ArrayLike, v0: _ArrayLike, a0: _ArrayLike, x1: _ArrayLike, v1: _ArrayLike, a1: _ArrayLike, duration: float, t0: float = 0.0
) -> Trajectory:
    """Quintic with boundary positions, velocities and accelerations."""

def sinusoid(center: _ArrayLike, amplitude: _ArrayLike, omega: float, phase: Union[float, _ArrayLike, None] = None) -> Trajectory:
    """x_d = center + amplitude · sin(ω t + phase)."""

def constant(x: _ArrayLike) -> Trajectory:
    """A constant set-point."""

def slerp(r0: _ArrayLike, r1: _ArrayLike, duration: float, t0: float = 0.0) -> OrientationTrajectory:
    """Slerp from R0 to R1 with the minimum-jerk time law over [t0, t0 + duration]."""

def axis_sinusoid(r0: _ArrayLike, axis: _ArrayLike, amplitude: float, omega: float, phase: float = 0.0, center: float = 0.0) -> OrientationTrajectory:
    """R_d(t) = Rot(axis, center + amplitude · sin(ω t + phase)) · r0, about a fixed world axis."""

def constant_orientation(r: _ArrayLike) -> OrientationTrajectory:
    """A fixed orientation."""

# ---- controllers (control.rs)
def joint_pd(robot: Robot, q_goal: _ArrayLike, kp: float, kv: float) -> Controller:
    """Joint-space PD with gravity compensation on the estimate ``robot``."""

def computed_torque(robot: Robot, trajectory: Trajectory, kp: float, kv: float) -> Controller:
    """Computed-torque tracking of a joint trajectory on the estimate ``robot``."""

def task_pd(robot: Robot, task: "opspace.control.Task") -> Controller:
    """Task-oriented Γ = JᵀF, F = −kp(x − x_g) − kv ẋ + p̂ (no decoupling), for an ``opspace.control.Task``."""

def whole_body_controller(
    robot: Robot,
    contacts: List[Any],
    tasks: List[Any],
    posture: Optional[Any] = None,
    internal_forces: Optional[Any] = None,
    margins: Optional[Dict[str, float]] = None,
) -> WholeBodyController:
    """The whole-body controller: Contact objects, Task/ComTask objects (decreasing priority), a Posture, desired internal tensions and the distribution's margins."""

def opspace_controller(
    robot: Robot,
    tasks: List["opspace.control.Task"],
    posture: Optional["opspace.control.Posture"] = None,
    force: Optional["opspace.control.Force"] = None,
) -> Controller:
    """The operational-space controller: ``opspace.control.Task`` objects (decreasing priority), a ``Posture`` and a ``Force``."""

# ---- simulation (sim.rs)
def simulate(
    robot: Robot,
    controller: Union[Controller, Callable[[float, _Array, _Array], _ArrayLike]],
    q0: _ArrayLike,
    duration: float,
    v0: Optional[_ArrayLike] = None,
    dt: float = ...,
    integrator: str = ...,
    joint_limits: bool = ...,
    torque_limits: bool = ...,
    contacts: Optional[List[Union[_Frame, Tuple[_Frame, Sequence[float]]]]] = None,
    plane: Optional["opspace.sim.Plane"] = None,
    max_speed: float = ...,
    max_position: float = ...,
    t0: float = 0.0,
) -> SimLog:
    """Simulates ``robot`` in closed loop with ``controller`` from (q0, v0) for ``duration`` seconds.
    Defaults of the settings: ``defaults()["sim"]``."""

# ---- defaults (defaults.rs)
def defaults() -> Dict[str, Dict[str, Any]]:
    """The default options of the Python API, by group: "task", "regularization", "posture", "force", "plane", "sim", "ik"."""

# ---- large batch outputs (outbuf.rs)
def _spare_output_bytes() -> int:
    """The bytes of the freed batch-output mappings kept for reuse (at most two; MADV_FREE'd). For tests."""
