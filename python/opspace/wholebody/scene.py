"""The Talos standing-and-reaching task shared by every whole-body controller (opspace's
demo and tests, and the peers PlaCo and TSID of benchmarks/wholebody_peers/), and the MuJoCo
plant of the whole-body scenes. Only numpy + mujoco: this file imports nothing of opspace,
so that the peers' virtual environments load it by its path (benchmarks/wholebody_peers/
scene.py).

* Model: example-robot-data's ``talos_reduced.urdf`` with the two gripper joints welded
  (written to a temporary file), floating base; in MuJoCo: no meshes, a free joint, a
  box of 0.21 × 0.13 m under each sole (its bottom face at the sole frame), a floor,
  elliptic Coulomb cones with μ = 0.7 (impratio 10), dt = 1 ms, the URDF's joint damping and friction
  set to zero (no controller here models them).
* Start: SRDF ``half_sitting`` with the arms bent (arm_*_1 = ±0.2, arm_*_4 = −1.0: the
  right shoulder is then 0.7 rad from its limit), soles on the floor; a settling second
  with every target at its start value.
* Task (t from 0 after settling): CoM held where it starts (over the support polygon, 3 cm
  in front of the soles' centres; k_p 30, k_v 11); the right hand (``gripper_right_base_link``) tracks a vertical
  circle of diameter 10 cm in the x–z plane, x_d(t) = h₀ + r (cos ωt, 0, sin ωt), r = 5 cm,
  ω = π rad/s (starting 5 cm from the hand: the decoupling test), k_p 100, k_v 20; the
  torso (``torso_2_link``) keeps its orientation (100, 20); then the hand keeps its
  orientation (100, 20: without it the wrist, arm_right_7, runs into its limit within 3 s);
  posture at the start (50, 14).
"""
import os
import re
import sys
import sysconfig

import mujoco
import numpy as np

MU = 0.7
DT = 0.001
SETTLE = 1.0
HAND = "gripper_right_base_link"
TORSO = "torso_2_link"
FEET = ("left_sole_link", "right_sole_link")
HALF = (0.105, 0.065)
R_CIRC, OMEGA = 0.05, np.pi
GAINS = dict(hand=(100.0, 20.0), com=(30.0, 11.0), torso=(100.0, 20.0), hand_rot=(100.0, 20.0), posture=(50.0, 14.0))


def erd_root():
    for p in [sysconfig.get_paths()["purelib"]] + sys.path:
        c = os.path.join(p, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(c):
            return c
    env = os.environ.get("EXAMPLE_ROBOT_DATA_ROBOTS")
    if env and os.path.isdir(env):
        return env
    raise RuntimeError("example-robot-data not found: pip install example-robot-data, or set EXAMPLE_ROBOT_DATA_ROBOTS")


def talos_urdf(root=None):
    """The URDF with welded grippers (path of a file written once per process)."""
    root = root or erd_root()
    xml = open(os.path.join(root, "talos_data/robots/talos_reduced.urdf")).read()
    for side in ("left", "right"):
        xml = xml.replace(f'<joint name="gripper_{side}_joint" type="revolute">', f'<joint name="gripper_{side}_joint" type="fixed">')
    xml = xml.replace("package://example-robot-data/robots/", root + "/")
    path = f"/tmp/wholebody_talos_{os.getpid()}.urdf"
    with open(path, "w") as fh:
        fh.write(xml)
    return path


def srdf_state(path, name):
    txt = open(path).read()
    blk = re.search(rf'<group_state name="{name}".*?</group_state>', txt, flags=re.S).group(0)
    return {m.group(1): [float(x) for x in m.group(2).split()] for m in re.finditer(r'<joint name="([^"]+)" value="([^"]+)"', blk)}


def start_joints(root=None):
    """Joint name -> start angle (the base pose is found by the caller from the soles)."""
    root = root or erd_root()
    st = {k: v[0] for k, v in srdf_state(os.path.join(root, "talos_data/srdf/talos.srdf"), "half_sitting").items() if k != "root_joint"}
    st.update({"arm_right_1_joint": 0.2, "arm_right_4_joint": -1.0, "arm_left_1_joint": -0.2, "arm_left_4_joint": -1.0})
    return st


def quat_R(w):
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(w, float))
    return R.reshape(3, 3)


class MujocoTalos:
    """The MuJoCo plant. State exchange in opspace/Pinocchio convention: base
    [p, quaternion (w, x, y, z)], v = [linear, angular] in BASE axes (MuJoCo's free joint
    has its linear velocity in WORLD axes), joints by name. ``feet``: the bodies that get a
    sole box (``half``: its half-sizes) or, with ``radius``, a sphere at their origin (point
    feet); ``timeconst``: the contacts' solref time constant (MuJoCo's default 0.02 s)."""

    def __init__(self, urdf, joint_names, feet=FEET, half=HALF, radius=None, timeconst=0.02):
        xml = open(urdf).read()
        xml = re.sub(r"<visual>.*?</visual>", "", xml, flags=re.S)
        xml = re.sub(r"<collision>.*?</collision>", "", xml, flags=re.S)
        xml = re.sub(r"(<robot[^>]*>)", r'\1<mujoco><compiler fusestatic="false"/></mujoco>', xml, count=1)
        spec = mujoco.MjSpec.from_string(xml)
        root = spec.worldbody.first_body()
        root.add_freejoint()
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.timestep = DT
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        # friction 10x stiffer than the normal (elliptic cones): less creep of a lightly
        # loaded foot under its tangential force (the prototype's runs used it)
        spec.option.impratio = 10.0
        fl = spec.worldbody.add_geom()
        fl.type = mujoco.mjtGeom.mjGEOM_PLANE
        fl.size = [5, 5, 0.1]
        fl.friction = [MU, 0.005, 0.0001]
        fl.solref = [timeconst, 1.0]
        for f in feet:
            b = [x for x in spec.bodies if x.name == f][0]
            g = b.add_geom()
            if radius is None:
                g.type = mujoco.mjtGeom.mjGEOM_BOX
                g.size = [half[0], half[1], 0.005]
                g.pos = [0, 0, 0.005]
            else:
                g.type = mujoco.mjtGeom.mjGEOM_SPHERE
                g.size = [radius, 0, 0]
            g.friction = [MU, 0.005, 0.0001]
            g.solref = [timeconst, 1.0]
        self.m = spec.compile()
        self.m.dof_damping[:] = 0.0
        self.m.dof_frictionloss[:] = 0.0
        self.d = mujoco.MjData(self.m)
        self.names = list(joint_names)
        self.qadr = np.array([self.m.jnt_qposadr[self.m.joint(n).id] for n in self.names])
        self.dadr = np.array([self.m.jnt_dofadr[self.m.joint(n).id] for n in self.names])
        self.base = self.m.body(root.name).id
        self.feet = [self.m.body(f).id for f in feet]

    def set_state(self, base_q, base_v, qj, vj):
        d = self.d
        d.qpos[:7] = base_q
        d.qpos[self.qadr] = qj
        d.qvel[:3] = quat_R(base_q[3:7]) @ base_v[:3]
        d.qvel[3:6] = base_v[3:6]
        d.qvel[self.dadr] = vj
        mujoco.mj_forward(self.m, d)

    def state(self):
        d = self.d
        bq = d.qpos[:7].copy()
        bq[3:7] /= np.linalg.norm(bq[3:7])
        bv = np.concatenate([quat_R(bq[3:7]).T @ d.qvel[:3], d.qvel[3:6]])
        return bq, bv, d.qpos[self.qadr].copy(), d.qvel[self.dadr].copy()

    def step(self, tau_joints, push=None):
        self.d.qfrc_applied[:] = 0.0
        self.d.qfrc_applied[self.dadr] = tau_joints
        self.d.xfrc_applied[:] = 0.0
        if push is not None:
            self.d.xfrc_applied[self.base, :3] = push
        mujoco.mj_step(self.m, self.d)

    def foot_forces(self):
        """Per foot: the ground's force (world) on it and its moment about the foot body's
        origin; the worst per-contact-point friction ratio |f_t| / (μ f_n)."""
        m, d = self.m, self.d
        out = np.zeros((len(self.feet), 6))
        ratio = 0.0
        f6 = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            mujoco.mj_contactForce(m, d, i, f6)
            fw = c.frame.reshape(3, 3).T @ f6[:3]
            for k, fb in enumerate(self.feet):
                if fb in (b1, b2):
                    f = fw if fb == b2 else -fw
                    out[k, :3] += f
                    out[k, 3:] += np.cross(c.pos - d.xpos[fb], f)
                    if f6[0] > 1e-9:
                        ratio = max(ratio, np.hypot(f6[1], f6[2]) / (MU * f6[0]))
        return out, ratio

    def contact_slip_velocities(self):
        """Per foot (rows): the mean over its contact points of the foot's velocity relative
        to the floor in the contact's tangent plane (world), MuJoCo's own ``efc_vel`` of the
        last step's friction rows (elliptic cones); zero without contact."""
        m, d = self.m, self.d
        out = np.zeros((len(self.feet), 3))
        count = np.zeros(len(self.feet))
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            fr = c.frame.reshape(3, 3)
            vt = d.efc_vel[c.efc_address + 1] * fr[1] + d.efc_vel[c.efc_address + 2] * fr[2]
            for k, fb in enumerate(self.feet):
                if fb in (b1, b2):
                    out[k] += vt if fb == b2 else -vt
                    count[k] += 1
        return out / np.maximum(count, 1)[:, None]

    def com(self):
        return self.d.subtree_com[self.base].copy()

    def site(self, body):
        return self.d.xpos[self.m.body(body).id].copy()


def circle(h0, t):
    """Hand target (x_d, ẋ_d, ẍ_d) at task time t (h0 while settling, t < 0)."""
    if t < 0:
        z = np.zeros(3)
        return h0.copy(), z, z.copy()
    c, s = np.cos(OMEGA * t), np.sin(OMEGA * t)
    return (h0 + R_CIRC * np.array([c, 0, s]), R_CIRC * OMEGA * np.array([-s, 0, c]), -R_CIRC * OMEGA**2 * np.array([c, 0, s]))


def ideal_error(e0, ed0, t, kp, kv):
    """ε(t) of ε̈ + k_v ε̇ + k_p ε = 0 (critically damped k_v = 2√k_p, as used here)."""
    lam = kv / 2.0
    assert abs(kv * kv - 4 * kp) < 1e-9
    return (e0[None, :] + (ed0 + lam * e0)[None, :] * t[:, None]) * np.exp(-lam * t)[:, None]


def summarize(log, kp, kv):
    """The metrics every runner reports (a dict of floats)."""
    t = np.array(log["t"])
    he = np.array(log["hand_err"])
    hed = np.array(log["hand_derr"])
    ideal = ideal_error(he[0], hed[0], t, kp, kv)
    e0 = np.linalg.norm(he[0])
    com_err = np.linalg.norm(np.array(log["com_err"]), axis=1)
    late = t >= 1.0
    ticks = np.array(log["tick"])
    return dict(
        steps=len(t),
        tick_median_us=float(np.median(ticks) * 1e6),
        tick_min_us=float(ticks.min() * 1e6),
        hand_vs_ideal_pct=float(np.linalg.norm(he - ideal, axis=1).max() / e0 * 100),
        hand_rms_mm_after_1s=float(np.sqrt((np.linalg.norm(he[late], axis=1) ** 2).mean()) * 1e3),
        hand_max_mm_after_1s=float(np.linalg.norm(he[late], axis=1).max() * 1e3),
        com_rms_mm=float(np.sqrt((com_err**2).mean()) * 1e3),
        com_max_mm=float(com_err.max() * 1e3),
        base_height_dev_mm=float(np.abs(np.array(log["base_z"]) - log["base_z"][0]).max() * 1e3),
        foot_slip_mm=float(np.max(log["slip"]) * 1e3),
        max_friction_ratio=float(np.max(log["friction_ratio"])),
    )


def run(controller, plant, q0_base, q0_joints, duration, h0, com_goal):
    """Closed loop: ``controller(t, base_q, base_v, qj, vj) -> joint torques``; logs
    the metrics' inputs from MuJoCo's own state (hand/CoM from MuJoCo, not the controller)."""
    import time

    plant.set_state(q0_base, np.zeros(6), q0_joints, np.zeros(len(q0_joints)))
    n_settle = int(round(SETTLE / DT))
    n = int(round(duration / DT))
    hand_id = plant.m.body(HAND).id
    log = {k: [] for k in ("t", "hand_err", "hand_derr", "com_err", "base_z", "slip", "friction_ratio", "tick")}
    feet0 = None
    jac = np.zeros((3, plant.m.nv))
    for k in range(n_settle + n):
        t = (k - n_settle) * DT
        bq, bv, qj, vj = plant.state()
        if k == n_settle:
            feet0 = [plant.d.xpos[f].copy() for f in plant.feet]
        if t >= 0:
            x = plant.d.xpos[hand_id]
            mujoco.mj_jacBody(plant.m, plant.d, jac, None, hand_id)
            xd, vd, _ = circle(h0, t)
            log["t"].append(t)
            log["hand_err"].append(x - xd)
            log["hand_derr"].append(jac @ plant.d.qvel - vd)
            log["com_err"].append(plant.com() - com_goal)
            log["base_z"].append(bq[2])
            log["slip"].append(max(np.linalg.norm((plant.d.xpos[f] - f0)[:2]) for f, f0 in zip(plant.feet, feet0)))
            log["friction_ratio"].append(plant.foot_forces()[1])
        t0 = time.perf_counter()
        tau = controller(t, bq, bv, qj, vj)
        dt_tick = time.perf_counter() - t0
        if t >= 0:
            log["tick"].append(dt_tick)
        if not np.all(np.isfinite(tau)) or bq[2] < 0.6:
            raise RuntimeError(f"fell or diverged at t = {t:.3f} s")
        plant.step(tau)
    return log
