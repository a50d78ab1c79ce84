"""Whole-body scenes on real robots in MuJoCo (issue 11; docs/whole_body.md §8–9): the one
set-up of each scene, used by ``opspace demo --robot talos|solo12``, by the tests
(tests/python/test_wholebody_mujoco.py) and by the benchmark against PlaCo and TSID
(benchmarks/wholebody_peers/run_opspace.py).

* :func:`talos`: Talos on its two flat feet (surface contacts, μ = 0.7) holds its centre of
  mass, its right hand tracks a 10 cm vertical circle (starting 5 cm off), torso and hand
  keep their orientation, posture in the null space (the task of :mod:`.scene`).
  :func:`run_talos` runs it in MuJoCo with a lateral push at the pelvis and logs what the
  issue's numbers need; :func:`talos_metrics` computes them.
* :func:`solo12`: Solo12 on its four point feet moves its trunk height (3 cm) and roll–pitch
  (0.1 rad) on a 0.5 Hz sinusoid that starts at rest; :func:`run_solo12`,
  :func:`solo12_metrics`.

The plant (:class:`.scene.MujocoTalos`) exchanges states in opspace's convention; every
number is measured on MuJoCo's state and contact forces, the predictions are the
controller's (``contact_forces``)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Callable, Dict, Optional

import numpy as np

from . import scene

#: The issue's bounds (issue 11, "Must show").
BOUNDS = dict(base_height=0.02, slip=1e-3, hand_vs_ideal=0.02, force_error=0.05)
SOLO_FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")


def support_polygon(robot, q, frames, half=None):
    """The convex hull (K, 2), counter-clockwise, of the soles' corners (``half``: the soles'
    half-sizes in their frames) or of the frames' origins (point feet), at q."""
    pts = []
    for f in frames:
        X = np.asarray(robot.frame_pose(q, f))
        if half is None:
            pts.append(X[:2, 3])
        else:
            for sx in (-1, 1):
                for sy in (-1, 1):
                    pts.append((X[:3, :3] @ [sx * half[0], sy * half[1], 0.0] + X[:3, 3])[:2])
    return _hull(np.array(pts))


def _cross2(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _hull(P):
    """Andrew's monotone chain."""
    P = P[np.lexsort((P[:, 1], P[:, 0]))]

    def half(points):
        h = []
        for p in points:
            while len(h) >= 2 and _cross2(h[-1] - h[-2], p - h[-2]) <= 0:
                h.pop()
            h.append(p)
        return h

    lower, upper = half(P), half(P[::-1])
    return np.array(lower[:-1] + upper[:-1])



def _state(plant):
    bq, bv, qj, vj = plant.state()
    return np.concatenate([bq, qj]), np.concatenate([bv, vj])


def polygon_margin(poly, points):
    """The signed distance (m) of each point (N, 2) to the edges of the convex polygon
    ``poly`` (K, 2, counter-clockwise): > 0 inside."""
    a, b = poly, np.roll(poly, -1, axis=0)
    e = b - a
    n = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.linalg.norm(e, axis=1)[:, None]  # inward normals
    return ((np.asarray(points)[:, None, :] - a[None]) * n[None]).sum(axis=2).min(axis=1)


def com_margins(robot, q_log, poly, every=10):
    """The centre of mass (opspace's, of the logged q, every ``every`` samples) and its
    distance inside the support polygon."""
    c = np.asarray(robot.com(q_log[::every]))
    return c, polygon_margin(poly, c[:, :2])


# --------------------------------------------------------------------------
# Talos
# --------------------------------------------------------------------------

@dataclass
class TalosScene:
    """The Talos scene: the opspace model, the MuJoCo plant, the start q0 (soles on the
    floor), the hand's start h0 and its circle, and the controllers for settling (hand held
    at h0) and tracking."""

    robot: Any
    plant: Any
    q0: np.ndarray
    h0: np.ndarray
    circle: Any
    settle: Any
    track: Any


def talos_controller(robot, q0, hand_target, internal_forces=None):
    """The whole-body controller of the Talos task (scene.py): CoM held at its start, the
    hand (``hand_target``: dict(goal=...) or dict(trajectory=...)), torso and hand
    orientations, posture q0; soles as surface contacts with their half-sizes."""
    from .. import control

    R = lambda f: robot.frame_pose(q0, f)[:3, :3]  # noqa: E731
    G = scene.GAINS
    tasks = [
        control.com_task(goal=robot.com(q0), kp=G["com"][0], kv=G["com"][1]),
        control.task(scene.HAND, rows=(0, 1, 2), law="tracking", kp=G["hand"][0], kv=G["hand"][1], **hand_target),
        control.task(scene.TORSO, rows=(), orientation="quaternion", orientation_goal=R(scene.TORSO), kp=G["torso"][0], kv=G["torso"][1]),
        control.task(scene.HAND, rows=(), orientation="quaternion", orientation_goal=R(scene.HAND), kp=G["hand_rot"][0], kv=G["hand_rot"][1]),
    ]
    contacts = [control.contact(f, kind="surface", friction=scene.MU, size=scene.HALF) for f in scene.FEET]
    posture = control.posture(q=q0, kp=G["posture"][0], kv=G["posture"][1])
    return control.whole_body(robot, contacts, tasks, posture=posture, internal_forces=internal_forces)


def talos(internal_forces=None):
    """The Talos scene (see :class:`TalosScene`); ``internal_forces``: desired tensions of
    the tracking controller (``control.whole_body``)."""
    import opspace
    from .. import trajectory

    urdf = scene.talos_urdf()
    robot = opspace.Robot.from_urdf(urdf, floating_base=True)
    names = list(robot.joint_names)[1:]
    plant = scene.MujocoTalos(urdf, names)
    start = scene.start_joints()
    q0 = np.asarray(robot.neutral(), dtype=float)
    q0[7:] = [start.get(n, 0.0) for n in names]
    q0[2] = -min(robot.frame_pose(q0, f)[2, 3] for f in scene.FEET)
    h0 = robot.frame_pose(q0, scene.HAND)[:3, 3].copy()
    # x_d = h0 + r (cos ωt, 0, sin ωt): starts r = 5 cm from the hand
    circle = trajectory.sinusoid(h0, [scene.R_CIRC, 0.0, scene.R_CIRC], scene.OMEGA, phase=[np.pi / 2, 0.0, 0.0])
    settle = talos_controller(robot, q0, dict(goal=h0))
    track = talos_controller(robot, q0, dict(trajectory=circle), internal_forces=internal_forces)
    return TalosScene(robot, plant, q0, h0, circle, settle, track)


def _settle(sc, controller, seconds):
    """Starts the plant at q0 at rest and runs ``controller`` for ``seconds`` (task time < 0)."""
    robot, plant = sc.robot, sc.plant
    plant.set_state(sc.q0[:7], np.zeros(6), sc.q0[7:], np.zeros(robot.nv - 6))
    n = int(round(seconds / scene.DT))
    for k in range(n):
        q, v = _state(plant)
        plant.step(controller.torque((k - n) * scene.DT, q, v)[6:])


class _Slip:
    """Foot slip, measured at the contact: per foot, the horizontal displacement of the foot
    relative to the floor at its contact points, the integral of MuJoCo's tangential contact
    velocities (:meth:`scene.MujocoTalos.contact_slip_velocities`). Beside it, the foot body
    origin's horizontal travel from the start: on a ball foot (Solo12) that includes rolling
    without slipping, a ball of radius r that turns by θ moving its centre by r θ; on a flat
    sole the origin lies on the contact plane and the two agree."""

    def __init__(self, plant):
        self.plant = plant
        self.origin0 = [plant.d.xpos[f].copy() for f in plant.feet]
        self.slip = np.zeros((len(plant.feet), 2))

    def step(self):
        """After a plant step: (max slip, max origin travel) over the feet, m."""
        d = self.plant.d
        self.slip += self.plant.contact_slip_velocities()[:, :2] * self.plant.m.opt.timestep
        travel = max(np.linalg.norm((d.xpos[f] - f0)[:2]) for f, f0 in zip(self.plant.feet, self.origin0))
        return float(np.linalg.norm(self.slip, axis=1).max()), travel


def _contact_log(plant, slip, log):
    """MuJoCo's measured per-foot forces, friction ratio, margins, foot slip and travel."""
    meas, ratio = plant.foot_forces()
    log["meas"].append(meas)
    log["ratio"].append(ratio)
    log["margin"].append(scene.MU * meas[:, 2] - np.hypot(meas[:, 0], meas[:, 1]))
    s, travel = slip.step()
    log["slip"].append(s)
    log["travel"].append(travel)
    log["z"].append(plant.state()[0][2])


def run_talos(sc, duration=10.0, push_time=None, push_duration=0.2, push_impulse=20.0, progress: Optional[Callable[[float], None]] = None,
              tensions: Optional[Callable[[float], Any]] = None):
    """Settles 1 s, then runs the tracking controller for ``duration`` s with a lateral push
    (``push_impulse`` N·s along world y over ``push_duration`` s at ``push_time``, default
    mid-run; None impulse: no push). Returns the log: arrays t, q, z (base height), slip and travel (:class:`_Slip`),
    ratio (worst contact point |f_t|/(μ f_n)), margin and meas (per foot, MuJoCo), pred
    (per foot, the controller's), err/derr (hand x − x_d, ẋ − ẋ_d), tension (predicted)
    and the push's window. ``tensions(t)``: the desired tensions at t (a controller built
    with ``internal_forces``), set before each tick."""
    robot, plant, track = sc.robot, sc.plant, sc.track
    push_time = duration / 2 if push_time is None else push_time
    _settle(sc, sc.settle, scene.SETTLE)
    slip = _Slip(plant)
    n = int(round(duration / scene.DT))
    log: Dict[str, list] = {k: [] for k in ("t", "q", "z", "slip", "travel", "ratio", "margin", "err", "derr", "pred", "meas", "tension")}
    for k in range(n):
        t = k * scene.DT
        q, v = _state(plant)
        if tensions is not None:
            track.set_internal_forces(np.atleast_1d(tensions(t)))
        tau = track.torque(t, q, v)
        if not np.all(tau[:6] == 0.0):
            raise AssertionError(f"non-zero base torque at t = {t}: {tau[:6]}")
        on = push_impulse and push_time <= t < push_time + push_duration
        push = np.array([0.0, push_impulse / push_duration, 0.0]) if on else None
        xd, vd, _ = sc.circle.sample(t)
        log["err"].append(robot.frame_pose(q, scene.HAND)[:3, 3] - xd)
        log["derr"].append(robot.frame_velocity(q, v, scene.HAND)[:3] - vd)
        log["pred"].append(np.array(track.contact_forces))
        log["tension"].append(np.array(track.internal_tensions))
        log["t"].append(t)
        log["q"].append(q)
        plant.step(tau[6:], push)
        _contact_log(plant, slip, log)
        if progress is not None and (k % 100 == 99 or k == n - 1):
            progress((k + 1) * scene.DT)
    out = {k: np.array(v) for k, v in log.items()}
    out.update(push=(push_time, push_duration, push_impulse), z0=out["z"][0] if n else np.nan)
    return out


def ideal(log, kp, kv, mask=None):
    """The ideal response ε̈ + k_v ε̇ + k_p ε = 0 from the log's first error and its rate."""
    from ..plots import ideal_response

    t = log["t"] if mask is None else log["t"][mask]
    return ideal_response(t, kp, kv, log["err"][0], log["derr"][0])


def force_errors(log, quiet):
    """|f_pred − f_MuJoCo| / |f_MuJoCo| per sample and foot (forces only), over ``quiet``."""
    pred, meas = log["pred"][:, :, :3], log["meas"][:, :, :3]
    e = np.linalg.norm(pred - meas, axis=2) / np.linalg.norm(meas, axis=2)
    return e[quiet]


def talos_metrics(log, sc=None) -> Dict[str, float]:
    """The issue's numbers of a :func:`run_talos` log (NaN where the run is too short); with
    the scene ``sc``, also the centre of mass's deviation from its goal and its distance
    inside the support polygon (the soles at q0)."""
    t = log["t"]
    pt, pd, _ = log["push"]
    stand = t < pt
    e0 = float(np.linalg.norm(log["err"][0]))
    dev = np.linalg.norm(log["err"][stand] - ideal(log, *scene.GAINS["hand"], mask=stand), axis=1)
    quiet = (t > 0.05) & ((t < pt) | (t > pt + pd + 0.8))
    ferr = force_errors(log, quiet)
    ferr_all = force_errors(log, t > 0.05)
    nan = float("nan")
    com = {}
    if sc is not None:
        c, margin = com_margins(sc.robot, log["q"], support_polygon(sc.robot, sc.q0, scene.FEET, scene.HALF))
        cdev = np.linalg.norm(c[:, :2] - sc.robot.com(sc.q0)[:2], axis=1)
        before = stand[::10]
        com = dict(com_dev=float(cdev.max()), com_dev_stand=float(cdev[before].max()) if before.any() else nan, com_polygon_margin=float(margin.min()))
    return dict(
        **com,
        base_height_dev=float(np.abs(log["z"] - log["z0"]).max()),
        slip_max=float(log["slip"].max()),
        travel_max=float(log["travel"].max()),
        friction_ratio_max=float(log["ratio"].max()),
        margin_min=log["margin"].min(axis=0),
        hand_e0=e0,
        hand_vs_ideal=float(dev.max() / e0) if dev.size else nan,
        force_error_mean=float(ferr.mean()) if ferr.size else nan,
        force_error_max=float(ferr.max()) if ferr.size else nan,
        force_error_max_push=float(ferr_all.max()) if ferr_all.size else nan,
    )


def measured_tension(log, sc, a=0, b=1):
    """The tension ½ (f_b − f_a)·e_ab of MuJoCo's per-foot forces (e_ab: from the start
    positions of the contact frames a to b)."""
    pa, pb = (sc.robot.frame_pose(sc.q0, scene.FEET[i])[:3, 3] for i in (a, b))
    e = (pb - pa) / np.linalg.norm(pb - pa)
    return 0.5 * (log["meas"][:, b, :3] - log["meas"][:, a, :3]) @ e


# --------------------------------------------------------------------------
# Solo12
# --------------------------------------------------------------------------

@dataclass
class Solo12Scene:
    """The Solo12 scene: model, plant (5 mm sphere feet, contact time constant 5 ms), start
    q0 (SRDF "standing", feet on the floor), the trunk's height and orientation
    trajectories, the settling and the tracking controllers."""

    robot: Any
    plant: Any
    q0: np.ndarray
    height: Any
    rotation: Any
    settle: Any
    track: Any


def solo12(omega=np.pi, height_range=0.03, angle_range=0.1):
    """The Solo12 scene: x(t) = x0 − A(1 − cos ωt)/2 for the trunk height and a roll–pitch
    about (1, 1, 0)/√2 of the same form (it starts at rest: a velocity jump would slip the
    feet)."""
    import opspace
    from .. import control, trajectory

    root = scene.erd_root()
    urdf = os.path.join(root, "solo_description/robots/solo12.urdf")
    robot = opspace.Robot.from_urdf(urdf, floating_base=True)
    names = list(robot.joint_names)[1:]
    radius = 0.005
    plant = scene.MujocoTalos(urdf, names, feet=SOLO_FEET, radius=radius, timeconst=0.005)
    st = scene.srdf_state(os.path.join(root, "solo_description/srdf/solo.srdf"), "standing")
    q0 = np.asarray(robot.neutral(), dtype=float)
    q0[7:] = [st[n][0] for n in names]
    q0[2] = radius - min(robot.frame_pose(q0, f)[2, 3] for f in SOLO_FEET)
    p0 = robot.frame_pose(q0, "base_link")[:3, 3]
    az = height_range
    height = trajectory.sinusoid(p0 - [0, 0, az / 2], [0.0, 0.0, az / 2], omega, phase=np.pi / 2)
    axis = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    rot = trajectory.axis_sinusoid(np.eye(3), axis, angle_range / 2, omega, phase=-np.pi / 2, center=angle_range / 2)
    contacts = [control.contact(f, kind="point", friction=scene.MU) for f in SOLO_FEET]
    posture = control.posture(q=q0, kp=50.0, kv=14.0)
    settle = control.whole_body(robot, contacts, [control.task("base_link", goal=p0, orientation="quaternion", orientation_goal=np.eye(3))], posture=posture)
    task = control.task("base_link", trajectory=height, orientation="quaternion", orientation_trajectory=rot, law="tracking", kp=100, kv=20)
    track = control.whole_body(robot, contacts, [task], posture=posture)
    return Solo12Scene(robot, plant, q0, height, rot, settle, track)


def _log3(R):
    c = np.clip((np.trace(R) - 1) / 2, -1, 1)
    th = np.arccos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2
    return w if th < 1e-9 else th / np.sin(th) * w


def run_solo12(sc, duration=10.0, progress: Optional[Callable[[float], None]] = None):
    """Settles 1 s, then tracks for ``duration`` s. Log: t, q, x/xd (trunk position), err
    (height), rot_err (orientation, rad), slip and travel (:class:`_Slip`), ratio, margin/meas (MuJoCo), pred."""
    robot, plant, track = sc.robot, sc.plant, sc.track
    _settle(sc, sc.settle, scene.SETTLE)
    slip = _Slip(plant)
    n = int(round(duration / scene.DT))
    log: Dict[str, list] = {k: [] for k in ("t", "q", "x", "xd", "err", "rot_err", "z", "slip", "travel", "ratio", "margin", "pred", "meas")}
    for k in range(n):
        t = k * scene.DT
        q, v = _state(plant)
        tau = track.torque(t, q, v)
        if not np.all(tau[:6] == 0.0):
            raise AssertionError(f"non-zero base torque at t = {t}: {tau[:6]}")
        x = robot.frame_pose(q, "base_link")
        xd = sc.height.sample(t)[0]
        log["x"].append(x[:3, 3])
        log["xd"].append(xd)
        log["err"].append(x[2, 3] - xd[2])
        log["rot_err"].append(np.linalg.norm(_log3(x[:3, :3] @ sc.rotation.sample(t)[0].T)))
        log["t"].append(t)
        log["q"].append(q)
        plant.step(tau[6:])
        log["pred"].append(np.array(track.contact_forces))
        _contact_log(plant, slip, log)
        if progress is not None and (k % 100 == 99 or k == n - 1):
            progress((k + 1) * scene.DT)
    return {k: np.array(v) for k, v in log.items()}


def solo12_metrics(log, sc=None) -> Dict[str, float]:
    """The issue's numbers of a :func:`run_solo12` log; with the scene ``sc``, also the
    centre of mass's distance inside the support polygon (the feet at q0)."""
    ferr = force_errors(log, log["t"] > 0.05)
    nan = float("nan")
    com = {}
    if sc is not None:
        com = dict(com_polygon_margin=float(com_margins(sc.robot, log["q"], support_polygon(sc.robot, sc.q0, SOLO_FEET))[1].min()))
    return dict(
        **com,
        height_error_max=float(np.abs(log["err"]).max()),
        rotation_error_max=float(log["rot_err"].max()),
        slip_max=float(log["slip"].max()),
        travel_max=float(log["travel"].max()),
        friction_ratio_max=float(log["ratio"].max()),
        margin_min=log["margin"].min(axis=0),
        force_error_mean=float(ferr.mean()) if ferr.size else nan,
        force_error_max=float(ferr.max()) if ferr.size else nan,
    )
