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
    "solo12": "solo_description/robots/solo12.urdf",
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


class PinPair:
    """The same URDF loaded in opspace and in Pinocchio, with maps between
    their coordinates. Joints are matched by name (Pinocchio may order the
    branches of a tree differently); the floating base is 'root_joint' in both.
    """

    def __init__(self, urdf, floating_base=False):
        import pinocchio as pin

        import opspace

        self.pin = pin
        self.robot = opspace.Robot.from_urdf(urdf, floating_base=floating_base)
        if floating_base:
            self.model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
        else:
            self.model = pin.buildModelFromUrdf(urdf)
        self.data = self.model.createData()
        names = list(self.robot.joint_names)
        assert self.model.nv == self.robot.nv, (self.model.nv, self.robot.nv)
        # for each opspace joint: (opspace idx_q, idx_v, nq, nv) and pin's (idx_q, idx_v, nq, kind)
        self.vperm = np.zeros(self.robot.nv, dtype=int)  # opspace v index -> pin v index
        self._qmap = []
        oq = ov = 0
        for name in names:
            jid = self.model.getJointId(name)
            assert jid < self.model.njoints, f"pin has no joint {name}"
            j = self.model.joints[jid]
            sn = j.shortname()
            if "FreeFlyer" in sn:
                nq, nv, kind = 7, 6, "free"
            elif "RUB" in sn:
                nq, nv, kind = 1, 1, "continuous"
            else:
                nq, nv, kind = j.nq, j.nv, "plain"
            self.vperm[ov : ov + nv] = np.arange(j.idx_v, j.idx_v + nv)
            self._qmap.append((oq, nq, j.idx_q, kind))
            oq += nq
            ov += nv

    def q_to_pin(self, q):
        out = np.zeros(self.model.nq)
        for oq, nq, pq, kind in self._qmap:
            if kind == "free":
                p, w = q[oq : oq + 3], q[oq + 3 : oq + 7]
                out[pq : pq + 7] = [p[0], p[1], p[2], w[1], w[2], w[3], w[0]]
            elif kind == "continuous":
                out[pq : pq + 2] = [np.cos(q[oq]), np.sin(q[oq])]
            else:
                out[pq : pq + nq] = q[oq : oq + nq]
        return out

    def v_to_pin(self, v):
        out = np.zeros(self.model.nv)
        out[self.vperm] = v
        return out

    def v_from_pin(self, vp):
        """A pin v-indexed vector (or the last axis of a matrix) in opspace order."""
        return np.asarray(vp)[..., self.vperm]

    def mat_from_pin(self, M):
        """An (nv, nv) pin matrix in opspace order."""
        M = np.asarray(M)
        return M[np.ix_(self.vperm, self.vperm)]

    def common_frames(self):
        """Link frames present in both (pin BODY frames)."""
        pin = self.pin
        mine = set(self.robot.link_names)
        out = []
        for f in self.model.frames:
            if f.type == pin.FrameType.BODY and f.name in mine:
                out.append(f.name)
        return out
