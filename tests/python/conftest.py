"""Shared fixtures: where example-robot-data keeps its URDFs, and loaders for
the same robot in opspace and in Pinocchio."""

import os
import sys
import sysconfig

import numpy as np
import pytest


def _erd_root():
    """The robots/ folder of the PyPI package example-robot-data (a cmeel package:
    it has no importable Python module, only data under cmeel.prefix)."""
    candidates = []
    for key in ("purelib", "platlib"):
        candidates.append(os.path.join(sysconfig.get_paths()[key], "cmeel.prefix", "share", "example-robot-data", "robots"))
    for p in sys.path:
        candidates.append(os.path.join(p, "cmeel.prefix", "share", "example-robot-data", "robots"))
    for c in candidates:
        if os.path.isdir(c):
            return c
    raise RuntimeError("example-robot-data is not installed (pip install example-robot-data)")


ERD_URDFS = {
    "panda": "panda_description/urdf/panda.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "solo12": "solo_description/urdf/solo12.urdf",
    "talos": "talos_data/robots/talos_reduced.urdf",
    "g1": "g1_description/urdf/g1_29dof_rev_1_0.urdf",
}


@pytest.fixture(scope="session")
def erd_root():
    return _erd_root()


def erd_urdf(name):
    """Absolute path of an example-robot-data URDF by short name (see ERD_URDFS)."""
    root = _erd_root()
    rel = ERD_URDFS.get(name, name)
    path = os.path.join(root, rel)
    if not os.path.exists(path):
        raise FileNotFoundError(path)
    return path


def pin_q_from_opspace(model_pin, q):
    """Converts an opspace configuration to Pinocchio's: the floating base
    quaternion goes from (w, x, y, z) to (x, y, z, w); continuous joints
    (nq = 1 in opspace, 2 in Pinocchio) become (cos, sin)."""
    out = []
    i = 0
    for j in model_pin.joints[1:]:
        sn = j.shortname()
        if "FreeFlyer" in sn:
            p, w = q[i : i + 3], q[i + 3 : i + 7]
            out.extend(list(p) + [w[1], w[2], w[3], w[0]])
            i += 7
        elif "RUB" in sn:  # continuous (unbounded revolute)
            out.extend([np.cos(q[i]), np.sin(q[i])])
            i += 1
        else:
            out.extend(q[i : i + j.nq])
            i += j.nq
    return np.array(out)
