"""MuJoCo as the second peer of benchmarks/run_all.py: the same example-robot-data URDF
compiled by MuJoCo, and the same states in MuJoCo's layout.

The URDF is compiled by MuJoCo's own URDF parser (`mujoco.MjSpec.from_string`), with:
- its visual and collision elements removed before parsing (the meshes are `package://` paths
  MuJoCo cannot resolve, and no row needs geometry: the inertias come from `<inertial>`);
- MuJoCo's URDF default `fusestatic` (bodies welded by fixed joints merged into their moving
  parent, as opspace and Pinocchio merge fixed-joint inertias), and a site named "task" on the
  task frame's link (it moves with the merge), for the Jacobian and Λ rows;
- a free joint on the root body for a floating base (named as opspace's floating joint);
- joint damping, friction loss and equality constraints (the Panda finger's `mimic`) removed,
  because opspace and Pinocchio model none of them; a 1 ms step, semi-implicit Euler (MuJoCo's
  default integrator), no contacts (no geometry).

States: opspace's layout is MuJoCo's except for a free joint's linear velocity, which MuJoCo
expresses in world axes and opspace in the base's: v_lin(world) = R(λ) v_lin(base). The same
rotation is applied to the linear parts of q̈ and Γ (the timing does not depend on it; the
quantities compared in `check` are those that do not involve them).
"""

import os

import numpy as np


def compile_urdf(urdf, floating_name, task_link, dt=1e-3):
    """(MjModel, MJCF text) of `urdf` as described in the module's docstring (the harness's
    `mujoco_model`, python/opspace/bench.py, which the Python simulator rows use too)."""
    from _harness import harness

    return harness.mujoco_model(urdf, floating_name, task_link, dt)


def _quat_to_matrix(w, x, y, z):
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def index_maps(m, desc):
    """For each MuJoCo joint, its (qpos slice, qvel slice) in opspace's layout (by name)."""
    import mujoco

    oq, ov, off = {}, {}, (0, 0)
    for j in desc["joints"]:
        oq[j["name"]] = (off[0], j["nq"])
        ov[j["name"]] = (off[1], j["nv"])
        off = (off[0] + j["nq"], off[1] + j["nv"])
    maps = []
    for i in range(m.njnt):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i)
        if name not in oq:
            raise ValueError(f"MuJoCo joint {name!r} has no opspace joint of that name")
        kind = int(m.jnt_type[i])
        maps.append((int(m.jnt_qposadr[i]), int(m.jnt_dofadr[i]), oq[name], ov[name], kind == mujoco.mjtJoint.mjJNT_FREE))
    return maps


def to_mujoco(m, desc, Q, V, A, T):
    """opspace-layout states to MuJoCo's (see the module's docstring)."""
    maps = index_maps(m, desc)
    out = ([], [], [], [])
    for q, v, a, t in zip(Q, V, A, T):
        qm, vm, am, tm = np.zeros(m.nq), np.zeros(m.nv), np.zeros(m.nv), np.zeros(m.nv)
        for qa, da, (oqa, nq), (ova, nv), free in maps:
            qm[qa : qa + nq] = q[oqa : oqa + nq]
            for src, dst in ((v, vm), (a, am), (t, tm)):
                dst[da : da + nv] = src[ova : ova + nv]
            if free:
                R = _quat_to_matrix(*q[oqa + 3 : oqa + 7])
                for src, dst in ((v, vm), (a, am), (t, tm)):
                    dst[da : da + 3] = R @ src[ova : ova + 3]
        for lst, x in zip(out, (qm, vm, am, tm)):
            lst.append(x)
    return out


def check(m, pin_model, pin_q, mj_q, floating):
    """Largest relative difference between MuJoCo's and Pinocchio's mass matrix at one state,
    over the joint-joint block (which does not depend on how a free joint's velocity is
    parametrised): guards against a mis-compiled model. Joints are matched by name."""
    import mujoco
    import pinocchio as pin

    d = mujoco.MjData(m)
    d.qpos[:] = mj_q
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    pd = pin_model.createData()
    Mp = pin.crba(pin_model, pd, pin_q)
    Mp = np.triu(Mp) + np.triu(Mp, 1).T
    im, ip = [], []
    for i in range(m.njnt):
        if int(m.jnt_type[i]) == mujoco.mjtJoint.mjJNT_FREE:
            continue
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i)
        im.append(int(m.jnt_dofadr[i]))
        ip.append(pin_model.joints[pin_model.getJointId(name)].idx_v)
    a, b = M[np.ix_(im, im)], Mp[np.ix_(ip, ip)]
    return float(np.max(np.abs(a - b)) / (1 + np.max(np.abs(b))))


def write_model(path, xml):
    with open(path, "w") as f:
        f.write(xml)
    return os.path.abspath(path)
