"""Controllers of the operational-space framework, running in Rust.

Each controller is built on a robot that serves as its **model estimate**;
simulate it on another (or the same) robot with :func:`opspace.sim.simulate`.

>>> import numpy as np, opspace
>>> from opspace import control
>>> robot = opspace.models.load("planar_2r")
>>> c = control.operational_space(robot, [control.task("ee", rows=[0, 1], goal=[1.0, 1.0], kp=100, kv=20)])
>>> c.torque(0.0, np.array([0.3, 1.2]), np.zeros(2)).shape
(2,)

* :func:`joint_pd`: Γ = −k_p (q ⊖ q_g) − k_v q̇ + ĝ.
* :func:`computed_torque`: Γ = Â(q̈_d − k_v ε̇ − k_p ε) + b̂ + ĝ.
* :func:`task_pd`: Γ = JᵀF, F = −k_p (x − x_g) − k_v ẋ + p̂ (no decoupling).
* :func:`operational_space`: F = Λ̂F* + μ̂ + p̂ per task (laws "goal",
  "velocity_saturation", "tracking"), a strict hierarchy of tasks, a posture in
  the remaining nullspace, and unified motion/force control on the first task.
* :func:`whole_body`: a floating-base robot on its supports (:class:`Contact`): frame
  tasks and :class:`ComTask` in strict priority with the supports' dynamics (Λ*, μ*, p*),
  the posture in N*ᵀ, the contact wrenches kept in their friction cones and centres of
  pressure in their soles (docs/whole_body.md).

Tasks, postures and force control are typed, immutable objects
(:class:`Task`, :class:`Posture`, :class:`Force`; ``task``, ``posture`` and
``force`` build them); their defaults are the core's (``opspace._core.defaults()``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple, Union

from . import _args
from ._args import DEFAULTS as _D
from ._core import Controller, OrientationTrajectory, Trajectory, WholeBodyController, computed_torque, joint_pd, opspace_controller, task_pd, whole_body_controller  # noqa: F401
from ._errors import InvalidArgumentError

_T, _R, _P, _F = _D["task"], _D["regularization"], _D["posture"], _D["force"]
_C, _CT = _D["contact"], _D["com_task"]


@dataclass(frozen=True, repr=False)
class Task(_args.Typed):
    """A frame task: position rows ``rows`` (world x, y, z = 0, 1, 2) of the point
    ``point`` of ``frame`` and, with ``orientation`` ("quaternion" or
    "direction_cosines"), the frame's orientation. Targets: ``goal`` or
    ``trajectory`` for the position rows, ``orientation_goal`` (3x3) or
    ``orientation_trajectory`` for the orientation. ``law``: "goal",
    "tracking" or "velocity_saturation" (``v_max``, ``w_max``); gains ``kp``,
    ``kv`` (the rotation rows' ``kp_rot``, ``kv_rot`` default to them);
    ``regularization`` of Λ near singularities: "blended" (the default: a direction whose
    eigenvalue ratio μ/μ_max of the equilibrated Λ⁻¹ falls below ``threshold`` leaves the
    task smoothly, gone at ``lower``, and is handed to the posture), "damped" (``threshold``,
    ``k``), "truncated" (``threshold``) or None (exact Λ; SingularityError at a singularity).
    ``Controller.singularity()`` reports the singular directions."""

    frame: Union[str, int]
    rows: Tuple[int, ...] = _T["rows"]
    orientation: Optional[str] = None
    goal: Optional[Tuple[float, ...]] = None
    trajectory: Optional[Trajectory] = None
    orientation_goal: Optional[Tuple[Tuple[float, ...], ...]] = None
    orientation_trajectory: Optional[OrientationTrajectory] = None
    law: str = _T["law"]
    kp: float = _T["kp"]
    kv: float = _T["kv"]
    kp_rot: Optional[float] = None
    kv_rot: Optional[float] = None
    v_max: Optional[float] = None
    w_max: Optional[float] = None
    point: Optional[Tuple[float, float, float]] = None
    regularization: Optional[str] = _R["kind"]
    threshold: float = _R["threshold"]
    k: float = _R["k"]
    lower: float = _R["lower"]

    def __post_init__(self):
        _args.one_of(self, "frame", (str, int), "a frame name (str) or index (int)", optional=False)
        try:
            rows = tuple(int(r) for r in self.rows)
        except (TypeError, ValueError):
            raise InvalidArgumentError(f"Task.rows: expected a sequence of row indices, got {self.rows!r}") from None
        object.__setattr__(self, "rows", rows)
        for name in ("orientation", "law", "regularization"):
            _args.one_of(self, name, str, "a string", optional=name != "law")
        _args.array(self, "goal")
        _args.array(self, "point", shape=(3,))
        _args.array(self, "orientation_goal", shape=(3, 3), ndim=2)
        _args.one_of(self, "trajectory", Trajectory, "an opspace Trajectory")
        _args.one_of(self, "orientation_trajectory", OrientationTrajectory, "an opspace OrientationTrajectory")
        for name in ("kp", "kv", "threshold", "k", "lower"):
            _args.real(self, name)
        for name in ("kp_rot", "kv_rot"):
            _args.real(self, name, optional=True)
        for name in ("v_max", "w_max"):
            _args.real(self, name, allow_inf=True, optional=True)


@dataclass(frozen=True, repr=False)
class Posture(_args.Typed):
    """A joint posture for the nullspace of the tasks: hold ``q`` or track ``trajectory``."""

    q: Optional[Tuple[float, ...]] = None
    trajectory: Optional[Trajectory] = None
    kp: float = _P["kp"]
    kv: float = _P["kv"]

    def __post_init__(self):
        if (self.q is None) == (self.trajectory is None):
            raise InvalidArgumentError("posture: give exactly one of 'q' and 'trajectory'")
        _args.array(self, "q")
        _args.one_of(self, "trajectory", Trajectory, "an opspace Trajectory")
        _args.real(self, "kp")
        _args.real(self, "kv")


@dataclass(frozen=True, repr=False)
class Force(_args.Typed):
    """Force control on the first task: the force ``directions`` (vectors of the
    task's coordinates), the desired force ``f_d`` the robot applies on the
    environment, gains, and the simulator contact that measures it."""

    directions: Tuple[Tuple[float, ...], ...]
    f_d: Tuple[float, ...]
    kpf: float = _F["kpf"]
    kif: float = _F["kif"]
    kvf: float = _F["kvf"]
    contact: int = _F["contact"]

    def __post_init__(self):
        _args.array(self, "directions", ndim=2, optional=False)
        _args.array(self, "f_d", optional=False)
        for name in ("kpf", "kif", "kvf"):
            _args.real(self, name)
        _args.one_of(self, "contact", int, "a contact index (int)", optional=False)


@dataclass(frozen=True, repr=False)
class Contact(_args.Typed):
    """A support of a whole-body controller: ``kind`` "point" (3 rows: the point
    ``point`` of ``frame`` does not move) or "surface" (6 rows, a flat foot: the frame's z
    axis is the ground normal; ``size`` = the sole's half-lengths (x, y) in m, for the
    centre-of-pressure constraint). ``friction``: Coulomb μ. ``normal``: the ground normal
    (world) of a point contact. ``kp``, ``kv``: contact stabilization
    J_s q̈ + J̇_s q̇ = −k_v J_s q̇ − k_p e_s (0: the rigid-support model)."""

    frame: Union[str, int]
    kind: str = _C["kind"]
    friction: float = _C["friction"]
    point: Optional[Tuple[float, float, float]] = None
    size: Optional[Tuple[float, float]] = None
    normal: Optional[Tuple[float, float, float]] = None
    kp: float = _C["kp"]
    kv: float = _C["kv"]

    def __post_init__(self):
        _args.one_of(self, "frame", (str, int), "a frame name (str) or index (int)", optional=False)
        if self.kind not in ("point", "surface"):
            raise InvalidArgumentError(f"Contact.kind must be 'point' or 'surface', got {self.kind!r}")
        _args.array(self, "point", shape=(3,))
        _args.array(self, "size", shape=(2,))
        _args.array(self, "normal", shape=(3,))
        for name in ("friction", "kp", "kv"):
            _args.real(self, name)


@dataclass(frozen=True, repr=False)
class ComTask(_args.Typed):
    """A centre-of-mass task on the world rows ``rows``: a fixed ``goal`` or a
    ``trajectory`` (of dimension len(rows)); F* = ẍ_d − k_v (ẋ − ẋ_d) − k_p (x − x_d)."""

    goal: Optional[Tuple[float, ...]] = None
    trajectory: Optional[Trajectory] = None
    kp: float = _CT["kp"]
    kv: float = _CT["kv"]
    rows: Tuple[int, ...] = _CT["rows"]

    def __post_init__(self):
        if (self.goal is None) == (self.trajectory is None):
            raise InvalidArgumentError("com_task: give exactly one of 'goal' and 'trajectory'")
        _args.array(self, "goal")
        _args.one_of(self, "trajectory", Trajectory, "an opspace Trajectory")
        object.__setattr__(self, "rows", tuple(int(r) for r in self.rows))
        _args.real(self, "kp")
        _args.real(self, "kv")


#: Builders with the historical lower-case names (the same call signatures).
task, posture, force = Task, Posture, Force
contact, com_task = Contact, ComTask


def whole_body(robot, contacts, tasks, posture=None, internal_forces=None, margins=None):
    """The whole-body controller (docs/whole_body.md) on the floating-base estimate
    ``robot``: supports ``contacts`` (:class:`Contact`), ``tasks`` (:class:`Task`,
    :class:`ComTask`) in decreasing strict priority, a ``posture`` in the remaining null
    space.

    ``internal_forces``: desired tensions of the virtual linkage between supports (Sentis,
    Park & Khatib 2010), ``{(a, b): t}`` or ``[(a, b, t)]`` with a, b contacts (their index
    in ``contacts`` or their frame name) and t in N: t_ab = ½ (f_b − f_a)·e_ab of the
    ground's forces f at the contacts' points, e_ab the unit vector from a to b (> 0: the
    ground pulls the supports apart). They change the contact forces only, not the motion;
    ``set_internal_forces(values)`` changes them between ticks, ``internal_tensions`` reads
    the predicted ones. None: the least-norm distribution (docs/whole_body.md §4).

    ``margins``: the distribution's constraint margins, a dict of ``min_normal_fraction``,
    ``friction``, ``cop``, ``moment_length`` (missing keys: ``_core.defaults()["margins"]``).

    Returns a :class:`WholeBodyController`; its ``contact_forces``, ``task_lambda(k)``,
    ``task_jacobian(k)`` describe the last tick."""
    return whole_body_controller(robot, list(contacts), list(tasks), posture, internal_forces, margins)


def operational_space(robot, tasks, posture=None, force=None):
    """The operational-space controller on the estimate ``robot`` (see the module doc)."""
    return opspace_controller(robot, list(tasks), posture, force)


__all__ = ["Controller", "WholeBodyController", "Task", "Posture", "Force", "Contact", "ComTask", "task", "posture", "force", "contact", "com_task", "whole_body", "joint_pd", "computed_torque", "task_pd", "operational_space"]
