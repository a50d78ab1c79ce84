"""Type stubs of opspace.linalg (functions of the compiled opspace._core.linalg)."""

from typing import Any, Dict, Literal, Optional, Tuple, overload

import numpy as np
import numpy.typing as npt

_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike

__all__ = [
    "pinv",
    "rank",
    "left_inverse",
    "right_inverse",
    "weighted_inverse",
    "weighted_left_inverse",
    "weighted_right_inverse",
    "sr_inverse",
    "nullspace_projector",
    "general_solution",
    "penrose_residuals",
    "svd",
    "manipulability",
    "condition_number",
    "analyze",
]

def pinv(A: _ArrayLike, tol: Optional[float] = None) -> _Array:
    """Moore–Penrose pseudo-inverse A⁺ by SVD; singular values ≤ tol count as zero."""

def rank(A: _ArrayLike, tol: Optional[float] = None) -> int:
    """The numerical rank (singular values above tol, default max(m, n)·ε·σ_max)."""

def left_inverse(A: _ArrayLike) -> _Array:
    """Left inverse (AᵀA)⁻¹Aᵀ (m ≥ n, rank n); SingularityError if rank < n."""

def right_inverse(A: _ArrayLike) -> _Array:
    """Right inverse Aᵀ(AAᵀ)⁻¹ (m ≤ n, rank m); SingularityError if rank < m."""

def weighted_inverse(A: _ArrayLike, W: _ArrayLike) -> _Array:
    """The notes' weighted generalized inverse (W symmetric positive definite, n×n for m < n, m×m for m > n)."""

def weighted_left_inverse(A: _ArrayLike, W: _ArrayLike) -> _Array:
    """Left weighted inverse (AᵀW⁻¹A)⁻¹AᵀW⁻¹ (m ≥ n, W m×m)."""

def weighted_right_inverse(A: _ArrayLike, W: _ArrayLike) -> _Array:
    """Right weighted inverse W⁻¹Aᵀ(AW⁻¹Aᵀ)⁻¹ (m ≤ n, W n×n)."""

@overload
def sr_inverse(
    J: _ArrayLike,
    k: Optional[float] = None,
    k_max: Optional[float] = None,
    epsilon: Optional[float] = None,
    W: Optional[_ArrayLike] = None,
    return_damping: Literal[False] = False,
) -> _Array:
    """Singularity-robust inverse J* = Jᵀ(JJᵀ + kI)⁻¹ (fixed k, or adaptive k_max, epsilon; optional weight W)."""

@overload
def sr_inverse(
    J: _ArrayLike,
    k: Optional[float] = None,
    k_max: Optional[float] = None,
    epsilon: Optional[float] = None,
    W: Optional[_ArrayLike] = None,
    *,
    return_damping: Literal[True],
) -> Tuple[_Array, float]:
    """With ``return_damping=True``: (J*, the damping k applied)."""

def nullspace_projector(J: _ArrayLike, J_sharp: Optional[_ArrayLike] = None) -> _Array:
    """The nullspace projector I − J#J (J# defaults to the pseudo-inverse)."""

def general_solution(J: _ArrayLike, dx: _ArrayLike, dq0: Optional[_ArrayLike] = None, J_sharp: Optional[_ArrayLike] = None) -> _Array:
    """The general solution δq = J#δx + (I − J#J)δq0."""

def penrose_residuals(A: _ArrayLike, X: _ArrayLike) -> _Array:
    """Relative residuals of the four Penrose conditions for X as the pseudo-inverse of A."""

def svd(J: _ArrayLike) -> Tuple[_Array, _Array, _Array]:
    """Full SVD J = U diag(s) Vᵀ: (U (m, m), s decreasing, V (n, n))."""

def manipulability(J: _ArrayLike) -> float:
    """Yoshikawa's manipulability √det(JJᵀ) (0 when m > n)."""

def condition_number(J: _ArrayLike) -> float:
    """σ_max/σ_min (inf when rank-deficient)."""

def analyze(J: _ArrayLike, rows: Any = None, tol: Optional[float] = None) -> Dict[str, Any]:
    """Singularity analysis: rank, singular values, U, V, manipulability, condition number, the named lost directions."""
