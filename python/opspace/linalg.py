"""Generalized inverses and singularity analysis of a matrix (the notes'
"Jacobian Generalized Inverse", "Pseudo Inverse", "Singularity Robust Inverse").

>>> import numpy as np, opspace.linalg as la
>>> A = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
>>> bool(np.allclose(la.pinv(A), np.linalg.pinv(A)))
True
>>> bool(np.all(la.penrose_residuals(A, la.pinv(A)) < 1e-12))
True

Functions: ``pinv``, ``rank``, ``left_inverse``, ``right_inverse``,
``weighted_inverse``, ``weighted_left_inverse``, ``weighted_right_inverse``,
``sr_inverse`` (fixed ``k`` or adaptive ``k_max``/``epsilon``, optional weight ``W``),
``nullspace_projector``, ``general_solution``, ``penrose_residuals``, ``svd``,
``manipulability``, ``condition_number`` and ``analyze`` (the singularity report).
Bad input raises ``opspace.InvalidArgumentError`` (e.g. a weight that is not
symmetric positive definite, a negative damping), ``opspace.SingularityError``
(a rank-deficient matrix where the formula needs full rank), ``opspace.ShapeError``
or ``opspace.NonFiniteError``.
"""

from ._core import linalg as _linalg

pinv = _linalg.pinv
rank = _linalg.rank
left_inverse = _linalg.left_inverse
right_inverse = _linalg.right_inverse
weighted_inverse = _linalg.weighted_inverse
weighted_left_inverse = _linalg.weighted_left_inverse
weighted_right_inverse = _linalg.weighted_right_inverse
sr_inverse = _linalg.sr_inverse
nullspace_projector = _linalg.nullspace_projector
general_solution = _linalg.general_solution
penrose_residuals = _linalg.penrose_residuals
svd = _linalg.svd
manipulability = _linalg.manipulability
condition_number = _linalg.condition_number
analyze = _linalg.analyze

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
