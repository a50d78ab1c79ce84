"""The simulator: fixed-step forward dynamics (RK4 or semi-implicit Euler) in
closed loop with a controller, optional joint and torque limits, a compliant
plane contact, and a log.

>>> import numpy as np, opspace
>>> from opspace import control, sim
>>> robot = opspace.models.load("planar_2r")
>>> c = control.joint_pd(robot, [0.5, 0.5], kp=50.0, kv=10.0)
>>> log = sim.simulate(robot, c, q0=[0.0, 0.0], duration=0.1)
>>> log.q.shape
(100, 2)

A divergence (NaN, or a state past ``max_speed`` / ``max_position``) raises
:class:`opspace.SimulationDiverged` with attributes ``time``, ``step`` and
``log`` (the rows up to the divergence).
"""

from ._core import SimLog, simulate  # noqa: F401


def plane(point, normal, stiffness=1e4, damping=100.0, friction=0.0):
    """A compliant plane: a spring-damper normal force (N/m, N s/m) and viscous friction (N s/m)."""
    return dict(point=point, normal=normal, stiffness=stiffness, damping=damping, friction=friction)


__all__ = ["SimLog", "simulate", "plane"]
