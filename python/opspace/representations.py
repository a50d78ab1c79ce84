"""Task representations x(q) and their E(x) (the notes' "Position
Representations" and "Rotation Representations"): ẋ = E(x) [v; ω] with ω the
angular velocity in **world** axes for every representation.

Positions: ``'cartesian'``, ``'cylindrical'`` (ρ, θ, z), ``'spherical'`` (ρ, θ, φ)
with p = (ρ cos θ sin φ, ρ sin θ sin φ, ρ cos φ). Rotations: ``'direction_cosines'``
(the nine entries of R, columns stacked), ``'euler_zxz'`` (the notes' set),
``'euler_zyz'``, ``'rpy'`` (R = Rz(yaw) Ry(pitch) Rx(roll), x = (roll, pitch, yaw)) and
``'quaternion'`` (Euler parameters, scalar first).

>>> import numpy as np, opspace.representations as rep
>>> x = rep.position_coordinates([1.0, 1.0, 0.5], "cylindrical")
>>> bool(np.allclose(rep.position_E(x, "cylindrical") @ rep.position_E_inv(x, "cylindrical"), np.eye(3)))
True

Functions: ``position_coordinates``, ``position_point``, ``position_E``,
``position_E_inv``, ``position_E_dot``, ``rotation_coordinates``,
``rotation_matrix``, ``rotation_E``, ``rotation_E_plus``, ``rotation_E_dot``,
``task_coordinates`` (of a 4×4 pose), ``task_E``, ``task_E_plus``, ``task_E_dot``,
``direction_cosine_error``, ``quaternion_error``, ``rotation_vector_error``.
A representation evaluated at its singularity (ρ = 0, sin φ = 0, sin θ = 0 for the
Z–X–Z/Z–Y–Z sets, cos(pitch) = 0) raises ``opspace.SingularityError``; a non-unit
quaternion or a matrix that is not a rotation raises ``opspace.InvalidArgumentError``.
"""

from ._core import representations as _r

position_coordinates = _r.position_coordinates
position_point = _r.position_point
position_E = _r.position_E
position_E_inv = _r.position_E_inv
position_E_dot = _r.position_E_dot
rotation_coordinates = _r.rotation_coordinates
rotation_matrix = _r.rotation_matrix
rotation_E = _r.rotation_E
rotation_E_plus = _r.rotation_E_plus
rotation_E_dot = _r.rotation_E_dot
task_coordinates = _r.task_coordinates_of
task_E = _r.task_E
task_E_plus = _r.task_E_plus
task_E_dot = _r.task_E_dot
direction_cosine_error = _r.direction_cosine_error
quaternion_error = _r.quaternion_error
rotation_vector_error = _r.rotation_vector_error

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
