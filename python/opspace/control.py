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
"""

from ._core import Controller, computed_torque, joint_pd, opspace_controller, task_pd  # noqa: F401


def task(
    frame,
    rows=(0, 1, 2),
    orientation=None,
    goal=None,
    trajectory=None,
    orientation_goal=None,
    orientation_trajectory=None,
    law="goal",
    kp=100.0,
    kv=20.0,
    kp_rot=None,
    kv_rot=None,
    v_max=None,
    w_max=None,
    point=None,
    regularization=None,
    threshold=1e-6,
    k=1e-3,
):
    """A frame task: position rows ``rows`` (world x, y, z = 0, 1, 2) of the point
    ``point`` of ``frame`` and, with ``orientation`` ("quaternion" or
    "direction_cosines"), the frame's orientation. Targets: ``goal`` or
    ``trajectory`` for the position rows, ``orientation_goal`` (3x3) or
    ``orientation_trajectory`` for the orientation."""
    d = dict(frame=frame, rows=list(rows), law=law, kp=float(kp), kv=float(kv), threshold=threshold, k=k)
    for key, val in dict(
        orientation=orientation,
        goal=goal,
        trajectory=trajectory,
        orientation_goal=orientation_goal,
        orientation_trajectory=orientation_trajectory,
        kp_rot=kp_rot,
        kv_rot=kv_rot,
        v_max=v_max,
        w_max=w_max,
        point=point,
        regularization=regularization,
    ).items():
        if val is not None:
            d[key] = val
    return d


def posture(q=None, trajectory=None, kp=10.0, kv=5.0):
    """A joint posture for the nullspace of the tasks: hold ``q`` or track ``trajectory``."""
    d = dict(kp=float(kp), kv=float(kv))
    if q is not None:
        d["q"] = q
    if trajectory is not None:
        d["trajectory"] = trajectory
    return d


def force(directions, f_d, kpf=1.0, kif=0.0, kvf=10.0, contact=0):
    """Force control on the first task: the force ``directions`` (vectors of the
    task's coordinates), the desired force ``f_d`` the robot applies on the
    environment, gains, and the simulator contact that measures it."""
    return dict(directions=[list(map(float, d)) for d in directions], f_d=f_d, kpf=kpf, kif=kif, kvf=kvf, contact=contact)


def operational_space(robot, tasks, posture=None, force=None):
    """The operational-space controller on the estimate ``robot`` (see the module doc)."""
    return opspace_controller(robot, list(tasks), posture, force)


__all__ = ["Controller", "task", "posture", "force", "joint_pd", "computed_torque", "task_pd", "operational_space"]
