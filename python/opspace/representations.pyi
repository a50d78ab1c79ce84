"""Type stubs of opspace.representations (functions of the compiled opspace._core.representations)."""

from typing import Optional

import numpy as np
import numpy.typing as npt

_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike

__all__ = [
    "position_coordinates",
    "position_point",
    "position_E",
    "position_E_inv",
    "position_E_dot",
    "rotation_coordinates",
    "rotation_matrix",
    "rotation_E",
    "rotation_E_plus",
    "rotation_E_dot",
    "task_coordinates",
    "task_E",
    "task_E_plus",
    "task_E_dot",
    "direction_cosine_error",
    "quaternion_error",
    "rotation_vector_error",
]

def position_coordinates(p: _ArrayLike, rep: str = "cartesian") -> _Array:
    """Position coordinates x_p of a point: rep "cartesian", "cylindrical" (ρ, θ, z) or "spherical" (ρ, θ, φ)."""

def position_point(x: _ArrayLike, rep: str = "cartesian") -> _Array:
    """The point p(x_p)."""

def position_E(x: _ArrayLike, rep: str = "cartesian") -> _Array:
    """E_p(x_p) with ẋ_p = E_p v; SingularityError at ρ = 0 (and sin φ = 0 for spherical)."""

def position_E_inv(x: _ArrayLike, rep: str = "cartesian") -> _Array:
    """E_p⁻¹(x_p) = ∂p/∂x_p (defined everywhere)."""

def position_E_dot(x: _ArrayLike, xdot: _ArrayLike, rep: str = "cartesian") -> _Array:
    """Ė_p(x_p, ẋ_p)."""

def rotation_coordinates(R: _ArrayLike, rep: str = "quaternion") -> _Array:
    """Rotation coordinates x_r of R: "direction_cosines", "euler_zxz", "euler_zyz", "rpy" or "quaternion" (scalar first)."""

def rotation_matrix(x: _ArrayLike, rep: str = "quaternion") -> _Array:
    """The rotation matrix R(x_r)."""

def rotation_E(x: _ArrayLike, rep: str = "quaternion") -> _Array:
    """E_r(x_r) (m_r × 3): ẋ_r = E_r ω with ω in world axes."""

def rotation_E_plus(x: _ArrayLike, rep: str = "quaternion") -> _Array:
    """E_r⁺(x_r) (3 × m_r): ω = E_r⁺ ẋ_r."""

def rotation_E_dot(x: _ArrayLike, xdot: _ArrayLike, rep: str = "quaternion") -> _Array:
    """Ė_r(x_r, ẋ_r)."""

def task_coordinates(T: _ArrayLike, position: str = "cartesian", rotation: Optional[str] = "quaternion") -> _Array:
    """Task coordinates x = [x_p; x_r] of a 4×4 pose (rotation default "quaternion"; None: position only)."""

def task_E(x: _ArrayLike, position: str = "cartesian", rotation: Optional[str] = "quaternion") -> _Array:
    """E(x) = diag(E_p, E_r) (m × m0); rotation default "quaternion"."""

def task_E_plus(x: _ArrayLike, position: str = "cartesian", rotation: Optional[str] = "quaternion") -> _Array:
    """E⁺(x) = diag(E_p⁻¹, E_r⁺) (m0 × m): the reduction δx0 = E⁺δx; rotation default "quaternion"."""

def task_E_dot(x: _ArrayLike, xdot: _ArrayLike, position: str = "cartesian", rotation: Optional[str] = "quaternion") -> _Array:
    """Ė(x, ẋ) (m × m0); rotation default "quaternion"."""

def direction_cosine_error(R: _ArrayLike, Rd: _ArrayLike) -> _Array:
    """The notes' angular error of direction cosines −½ Σ r_i × r_di (world axes)."""

def quaternion_error(q: _ArrayLike, qd: _ArrayLike) -> _Array:
    """The quaternion counterpart 2 sgn(s) vec(λ ⊗ λ_d⁻¹) (world axes; unit quaternions)."""

def rotation_vector_error(R: _ArrayLike, Rd: _ArrayLike) -> _Array:
    """The exact rotation vector log(R R_dᵀ) (world axes)."""
