"""The Python rows of the benchmark table: opspace's Python API against Pinocchio's Python
bindings (and the simulator against MuJoCo's ``mj_step``), per call, on the same
example-robot-data models and the same states, measured interleaved in one process.

``opspace bench`` prints them; ``benchmarks/run_all.py`` puts them under its Rust/C++
table (it loads this file by path, so that a ``--baseline-python`` interpreter with another
commit's opspace runs the same harness). This module uses only the public ``opspace`` API
(no relative imports) for that reason.

The harness (:func:`py_pair`): the two calls run in alternating blocks of about 0.5 ms
(A B, then B A, ...), each its own number of calls per block so that both blocks of a pair
last about as long; a row's ratio is the median over adjacent block pairs, with their
quartiles (a block the scheduler preempts gives a pair ratio far off in either direction:
min and max say nothing); its times are the 20th percentiles of the blocks. The number of
pairs adapts: at least ``min_reps``, then until ``reps`` pairs or ``budget_s`` seconds.
"""

from __future__ import annotations

import os
import statistics
import sys
import time

import numpy as np

import opspace

#: Robot, URDF (relative to example-robot-data's robots/), free-flyer root, task frame.
ROBOTS = {
    "panda": ("panda_description/urdf/panda.urdf", False, "panda_hand_tcp"),
    "talos": ("talos_data/robots/talos_reduced.urdf", True, "arm_left_7_link"),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", False, "tool0"),
}
#: Fixed random states per robot (each call takes the next one).
NSTATES = 64


def erd_robots_dir():
    """example-robot-data's robots/ folder (its cmeel prefix), or None."""
    import sysconfig

    cands = [sysconfig.get_paths()[k] for k in ("purelib", "platlib")] + [p for p in sys.path if p]
    for c in cands:
        d = os.path.join(c, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(d):
            return d
    return None


def pin_model(urdf, free_flyer):
    import pinocchio as pin

    return pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer()) if free_flyer else pin.buildModelFromUrdf(urdf)


def pin_states(model, n, seed=0):
    """n states in Pinocchio's layout: q uniform within finite limits (a free-flyer: position
    in [-1, 1]^3, a uniform random unit quaternion; an unbounded revolute: angle in [-pi, pi]),
    v, a, tau uniform in [-1, 1]."""
    rng = np.random.default_rng(seed)
    Q, V, A, T = [], [], [], []
    for _ in range(n):
        q = np.zeros(model.nq)
        for j in model.joints[1:]:
            i, sn = j.idx_q, j.shortname()
            if "FreeFlyer" in sn:
                q[i : i + 3] = rng.uniform(-1, 1, 3)
                x = rng.normal(size=4)
                q[i + 3 : i + 7] = x / np.linalg.norm(x)  # (x, y, z, w)
            elif "RUB" in sn:
                a = rng.uniform(-np.pi, np.pi)
                q[i : i + 2] = [np.cos(a), np.sin(a)]
            else:
                for k in range(j.nq):
                    lo, hi = model.lowerPositionLimit[i + k], model.upperPositionLimit[i + k]
                    if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
                        lo, hi = -np.pi, np.pi
                    q[i + k] = rng.uniform(lo, hi)
        Q.append(q)
        V.append(rng.uniform(-1, 1, model.nv))
        A.append(rng.uniform(-1, 1, model.nv))
        T.append(rng.uniform(-1, 1, model.nv))
    return Q, V, A, T


def opspace_states(robot, model, Q, V, A, T):
    """Pinocchio-layout states in opspace's layout (joints matched by name:
    :class:`opspace.interop.pinocchio.JointMap`)."""
    from opspace.interop.pinocchio import JointMap

    jm = JointMap(robot, model)
    return ([jm.q_from_pinocchio(q) for q in Q],) + tuple([np.ascontiguousarray(jm.v_from_pinocchio(x)) for x in X] for X in (V, A, T))


def robot_states(names, robots_dir=None, nstates=NSTATES):
    """{name: (urdf, free_flyer, frame, Pinocchio states, opspace states)} for the robots
    of :data:`ROBOTS` named."""
    robots_dir = robots_dir or erd_robots_dir()
    if robots_dir is None:
        raise RuntimeError("example-robot-data is not installed (pip install example-robot-data)")
    out = {}
    for r in names:
        rel, ff, frame = ROBOTS[r]
        urdf = os.path.join(robots_dir, rel)
        m = pin_model(urdf, ff)
        pst = pin_states(m, nstates)
        out[r] = (urdf, ff, frame, pst, opspace_states(opspace.Robot.from_urdf(urdf, floating_base=ff), m, *pst))
    return out


def mujoco_model(urdf, floating_name, task_link, dt=1e-3):
    """(MjModel, MJCF text) of `urdf` compiled by MuJoCo's own URDF parser, as the peer of
    the benchmark: visual and collision elements removed before parsing (no row needs
    geometry: the inertias come from ``<inertial>``); ``fusestatic`` (bodies welded by fixed
    joints merged into their moving parent, as opspace and Pinocchio merge them); a site
    "task" on the task frame's link; a free joint on the root body for a floating base;
    joint damping, friction loss and equality constraints (the Panda finger's mimic)
    removed (opspace and Pinocchio model none of them); a step of `dt`, Euler."""
    import xml.etree.ElementTree as ET

    import mujoco

    root = ET.parse(urdf).getroot()
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    spec.compiler.fusestatic = True
    spec.compiler.discardvisual = True
    spec.option.timestep = dt
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    body = spec.body(task_link)
    if body is None:
        raise ValueError(f"{urdf}: no link {task_link!r} for the task site")
    body.add_site(name="task")
    if floating_name is not None:
        spec.worldbody.first_body().add_freejoint(name=floating_name)
    for eq in list(spec.equalities):
        spec.delete(eq)
    for j in spec.joints:
        for attr in ("damping", "frictionloss"):  # a scalar or (MuJoCo 4) a vector
            setattr(j, attr, np.zeros_like(np.asarray(getattr(j, attr), dtype=float)) if np.ndim(getattr(j, attr)) else 0.0)
    m = spec.compile()
    return m, spec.to_xml()


# ---------------------------------------------------------------- the harness


def _block(fn, args_list):
    t0 = time.perf_counter_ns()
    for a in args_list:
        fn(*a)
    return (time.perf_counter_ns() - t0) / len(args_list)


def _quantile(x, p):
    s = sorted(x)
    return s[int(p * (len(s) - 1) + 0.5)]


def py_pair(fa, aa, fb, ab, reps=101, block_s=0.0005, min_reps=21, budget_s=None):
    """Per-call times (ns) of fa(*aa[i]) and fb(*ab[i]), measured in alternating blocks
    (A B, then B A, ...) of about `block_s` seconds, their 20th percentiles over the pairs;
    and the ratio A/B of each pair of adjacent blocks: its median and quartiles. Short
    blocks, because on a loaded machine a block that the scheduler preempts is an outlier:
    most adjacent pairs of short blocks run unpreempted, so the median pair ratio and the
    low quantile of the times are stable where medians of long blocks are not. Each function
    gets its own number of calls per block, so that both blocks of a pair last about as long.
    Runs `reps` pairs, or (with `budget_s`) stops after `min_reps` once `budget_s` seconds
    have passed."""

    def calls(f, args):
        per = _block(f, args)  # warm-up + calibration
        n = max(1, int(block_s * 1e9 / max(per, 1.0)))
        return [args[i % len(args)] for i in range(n)]

    la, lb = calls(fa, aa), calls(fb, ab)
    ta, tb = [], []
    t_end = None if budget_s is None else time.perf_counter() + budget_s
    for r in range(reps):
        if r % 2 == 0:
            ta.append(_block(fa, la))
            tb.append(_block(fb, lb))
        else:
            tb.append(_block(fb, lb))
            ta.append(_block(fa, la))
        if t_end is not None and r + 1 >= min_reps and time.perf_counter() > t_end:
            break
    r = [a / b for a, b in zip(ta, tb)]
    return _quantile(ta, 0.2), _quantile(tb, 0.2), (statistics.median(r), _quantile(r, 0.25), _quantile(r, 0.75))


# ---------------------------------------------------------------- the rows


def _sym(M):
    M = np.asarray(M)
    return np.triu(M) + np.triu(M, 1).T


def per_call_cases(rb, m, d, frame, pst, ost):
    """(label, opspace call, its argument tuples, pin call, its argument tuples, what pin
    runs, diff(opspace result, pin result)) of each per-call row."""
    import pinocchio as pin

    try:
        from opspace.interop.pinocchio import JointMap

        vi = JointMap(rb, m).vperm
    except ImportError:  # an older opspace (a --baseline-python of run_all.py): no check of the results
        vi = None
    LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    fid = m.getFrameId(frame)
    Qp, Vp, Ap, Tp = pst
    Qo, Vo, Ao, To = ost

    def pin_pose(q):
        pin.forwardKinematics(m, d, q)
        return pin.updateFramePlacement(m, d, fid).homogeneous

    def vec_diff(o, p):
        return float("nan") if vi is None else np.abs(np.asarray(o) - np.asarray(p)[vi]).max()

    cases = [
        ("frame pose (4×4)", rb.frame_pose, [(q, frame) for q in Qo], pin_pose, [(q,) for q in Qp],
         "pin: forwardKinematics + updateFramePlacement + .homogeneous", lambda o, p: np.abs(o - p).max()),
        ("frame Jacobian", rb.jacobian, [(q, frame) for q in Qo],
         lambda q: pin.computeFrameJacobian(m, d, q, fid, LWA), [(q,) for q in Qp],
         "pin: computeFrameJacobian(LOCAL_WORLD_ALIGNED)", lambda o, p: float("nan") if vi is None else np.abs(o - np.asarray(p)[:, vi]).max()),
    ]
    if hasattr(rb, "mass_matrix"):
        cases += [
            ("mass matrix", rb.mass_matrix, [(q,) for q in Qo], lambda q: pin.crba(m, d, q), [(q,) for q in Qp],
             "pin: crba, upper triangle only (not symmetrised)", lambda o, p: float("nan") if vi is None else np.abs(o - _sym(p)[np.ix_(vi, vi)]).max()),
            ("inverse dynamics", rb.inverse_dynamics, list(zip(Qo, Vo, Ao)), lambda q, v, a: pin.rnea(m, d, q, v, a),
             list(zip(Qp, Vp, Ap)), "pin: rnea", vec_diff),
            ("forward dynamics", rb.forward_dynamics, list(zip(Qo, Vo, To)), lambda q, v, t: pin.aba(m, d, q, v, t),
             list(zip(Qp, Vp, Tp)), "pin: aba", vec_diff),
            ("gravity g(q)", rb.gravity, [(q,) for q in Qo], lambda q: pin.computeGeneralizedGravity(m, d, q),
             [(q,) for q in Qp], "pin: computeGeneralizedGravity", vec_diff),
        ]
    return cases


def python_level(robots_states, reps=101, batch_n=10000, budget_s=None, ticks=True, sim_steps=100):
    """The Python rows for {robot: (urdf, free_flyer, frame, pin states, opspace states)}:
    per-call rows (robot, label, opspace ns, pin ns, (ratio median, q25, q75), note, x), x
    the largest difference of the two results (of the two torques for the control ticks,
    relative; the real-time factor of opspace for the simulator rows); batch rows (robot, label,
    opspace batch ns/state, opspace Python loop, pin Python loop); and the Panda's control
    tick and simulator rows (per-call rows). `budget_s`: per row (see :func:`py_pair`);
    batch_n = 0 leaves the batch rows out."""
    import pinocchio as pin

    rows, batch_rows, tick_rows = [], [], []
    LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for robot, (urdf, ff, frame, pst, ost) in robots_states.items():
        m = pin_model(urdf, ff)
        d = m.createData()
        fid = m.getFrameId(frame)
        rb = opspace.Robot.from_urdf(urdf, floating_base=ff)
        Qp = pst[0]
        Qo = ost[0]
        for label, fa, aa, fb, ab, note, diff in per_call_cases(rb, m, d, frame, pst, ost):
            ta, tb, rr = py_pair(fa, aa, fb, ab, reps=reps, budget_s=budget_s)
            err = max(float(diff(np.asarray(fa(*a)), np.asarray(fb(*b)))) for a, b in zip(aa[:4], ab[:4]))
            rows.append((robot, label, ta, tb, rr, f"{note}; max |difference| {err:.0e}", err))

        if batch_n:
            # a batch of batch_n states vs a Python loop. Each call's result is dropped before the
            # next call, as in a loop over batches: from the second round on, a fresh batch output
            # of 4 MB or more is served by the mapping that the previous one gave back (outbuf.rs:
            # no page faults), as glibc serves the loop's 10 000 small arrays from the heap memory
            # it kept (no page faults either). The first batch of a process pays them.
            rng = np.random.default_rng(1)
            idx = rng.integers(0, len(Qo), batch_n)
            QB = np.array([Qo[i] for i in idx])
            QBp = [Qp[i] for i in idx]
            QBo = [Qo[i] for i in idx]
            batch_cases = [("frame Jacobian", lambda: rb.jacobian(QB, frame), lambda: [rb.jacobian(q, frame) for q in QBo],
                            lambda: [pin.computeFrameJacobian(m, d, q, fid, LWA) for q in QBp])]
            if hasattr(rb, "mass_matrix"):
                batch_cases.append(("mass matrix", lambda: rb.mass_matrix(QB), lambda: [rb.mass_matrix(q) for q in QBo],
                                    lambda: [pin.crba(m, d, q) for q in QBp]))
            for label, fbatch, floop, fpin in batch_cases:
                tb_, tl_, tp_ = [], [], []
                for r in range(min(7, max(3, reps // 3))):
                    for f, acc in ((fbatch, tb_), (floop, tl_), (fpin, tp_)) if r % 2 == 0 else ((fpin, tp_), (floop, tl_), (fbatch, tb_)):
                        t0 = time.perf_counter_ns()
                        f()
                        acc.append((time.perf_counter_ns() - t0) / batch_n)
                batch_rows.append((robot, label, statistics.median(tb_), statistics.median(tl_), statistics.median(tp_)))

        # one operational-space control tick (Panda only: the target)
        if robot == "panda" and ticks:
            tick_rows += control_tick(urdf, m, d, fid, rb, frame, pst, ost, reps, budget_s, sim_steps)
    return rows, batch_rows, tick_rows


def control_tick(urdf, m, d, fid, rb, frame, pst, ost, reps, budget_s=None, sim_steps=100):
    """One operational-space control tick: Λ, μ, p, J̄, N of the frame's 6-D task and the
    torque Γ = Jᵀ(Λ F* + μ + p) + Nᵀ Γ0 (F* = −kp e − kv ẋ on position and direction-cosine
    error; a posture Γ0 = A q̈0 + b + g, q̈0 = −kq (q − q0) − dq q̇, in the nullspace: the law
    of opspace's built-in operational-space controller). pin + numpy against opspace
    (+ numpy for the same torque assembly), and against the built-in controller's single
    call, on the same states; the torques are compared. Then the simulator rows
    (:func:`simulator_rows`) with that controller."""
    import pinocchio as pin

    LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    nv = m.nv
    kp, kv, kq, dq = 100.0, 20.0, 10.0, 2.0
    xd = np.array([0.4, 0.1, 0.5])
    Rd = np.eye(3)
    Qp, Vp, _, _ = pst
    Qo, Vo, _, _ = ost
    q0p, q0o = Qp[0].copy(), Qo[0].copy()
    eye = np.eye(nv)
    zero = np.zeros(nv)

    il = np.tril_indices(nv, -1)

    def torque(x, R, xdot, Lam, mu, p, J, N, G0):
        # δφ = −½ Σ r_i × r_di (the notes' direction-cosine error) = −½ vee(R_d Rᵀ − R R_dᵀ)
        W = Rd @ R.T
        dphi = -0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
        err = np.concatenate((x - xd, dphi))
        F = Lam @ (-kp * err - kv * xdot) + mu + p
        return J.T @ F + N.T @ G0

    def qdd0(q, v, q0):
        # posture acceleration (the Panda's coordinates are all revolute or prismatic)
        return -kq * (q - q0) - dq * v

    def pin_tick(q, v):
        Minv = pin.computeMinverse(m, d, q)  # upper triangle
        Minv[il] = Minv.T[il]
        nle = pin.nonLinearEffects(m, d, q, v)
        g = pin.computeGeneralizedGravity(m, d, q)
        J = pin.computeFrameJacobian(m, d, q, fid, LWA)
        pin.forwardKinematics(m, d, q, v, zero)
        X = pin.updateFramePlacement(m, d, fid)
        xdot = pin.getFrameVelocity(m, d, fid, LWA).vector
        h = pin.getFrameClassicalAcceleration(m, d, fid, LWA).vector
        MJt = Minv @ J.T
        Lam = np.linalg.inv(J @ MJt)
        Jbar = MJt @ Lam
        mu = Jbar.T @ (nle - g) - Lam @ h
        p = Jbar.T @ g
        N = eye - Jbar @ J
        G0 = pin.rnea(m, d, q, v, qdd0(q, v, q0p))  # Γ0 = A q̈0 + b + g
        return torque(X.translation, X.rotation, xdot, Lam, mu, p, J, N, G0)

    rows = []
    if hasattr(rb, "opspace_dynamics"):

        def ops_tick(q, v):
            od = rb.opspace_dynamics(q, v, frame)
            T = rb.frame_pose(q, frame)
            J = rb.jacobian(q, frame)
            xdot = rb.frame_velocity(q, v, frame)
            G0 = rb.inverse_dynamics(q, v, qdd0(q, v, q0o))
            return torque(T[:3, 3], T[:3, :3], xdot, od.Lambda, od.mu, od.p, J, od.N, G0)

        # the two ticks agree (same physics, both layouts are the same for the Panda)
        a, b = ops_tick(Qo[1], Vo[1]), pin_tick(Qp[1], Vp[1])
        agree = float(np.max(np.abs(a - b)) / (1 + np.max(np.abs(b))))
        ta, tb, rr = py_pair(ops_tick, list(zip(Qo, Vo)), pin_tick, list(zip(Qp, Vp)), reps=reps, budget_s=budget_s)
        rows.append(("panda", "control tick: opspace_dynamics + numpy", ta, tb, rr,
                     "pin: computeMinverse, nonLinearEffects, computeGeneralizedGravity, computeFrameJacobian, FK with v, frame pose, velocity, J̇q̇, rnea (posture) + numpy Λ = inv(J A⁻¹ Jᵀ), J̄, μ, p, N, Γ; "
                     f"opspace: opspace_dynamics, frame_pose, jacobian, frame_velocity, inverse_dynamics + the same numpy Γ; max rel. difference of Γ {agree:.0e}",
                     agree))
    try:
        from opspace import control
    except ImportError:
        control = None
    if control is not None and hasattr(control, "operational_space"):
        # The whole tick in Rust behind one Python call: the built-in operational-space
        # controller, the same goal, gains and posture (Γ = Jᵀ(Λ̂F* + μ̂ + p̂) + NᵀΓ0).
        c = control.operational_space(
            rb,
            [control.task(frame, rows=[0, 1, 2], orientation="direction_cosines", goal=xd, orientation_goal=Rd, kp=kp, kv=kv)],
            posture=control.posture(q=q0o, kp=kq, kv=dq),
        )
        ta, tb, rr = py_pair(lambda q, v: c.torque(0.0, q, v), list(zip(Qo, Vo)), pin_tick, list(zip(Qp, Vp)), reps=reps, budget_s=budget_s)
        a, b = c.torque(0.0, Qo[1], Vo[1]), pin_tick(Qp[1], Vp[1])
        diff = float(np.max(np.abs(a - b)) / (1 + np.max(np.abs(b))))
        rows.append(("panda", "control tick: built-in Rust controller", ta, tb, rr,
                     "opspace: control.operational_space(...).torque(t, q, v), one call; pin: the pin + numpy tick above; "
                     f"max rel. difference of Γ from the pin tick {diff:.0e}", diff))
        rows += simulator_rows(urdf, rb, c, frame, Qo[1], steps=sim_steps, budget_s=budget_s)
    return rows


def simulator_rows(urdf, rb, c, frame, q0, steps=100, budget_s=None):
    """The simulator in closed loop with the built-in controller `c`, per 1 ms step:
    opspace.sim.simulate (semi-implicit Euler, and RK4) against a Python loop of MuJoCo's
    mj_step with the same controller call c.torque(t, qpos, qvel) on the same URDF compiled
    by MuJoCo (:func:`mujoco_model`), MuJoCo's integrator the same (Euler, RK4). The note
    carries opspace's real-time factor."""
    try:
        import mujoco
    except ImportError:
        return []
    from opspace import sim

    mjm, _ = mujoco_model(urdf, None, frame)
    names = [mujoco.mj_id2name(mjm, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(mjm.njnt)]
    if mjm.nq != rb.nq or mjm.nv != rb.nv:
        return []
    mjd = mujoco.MjData(mjm)
    dt = 1e-3
    mj_integrator = {"euler": mujoco.mjtIntegrator.mjINT_EULER, "rk4": mujoco.mjtIntegrator.mjINT_RK4}

    def mj_run():
        mjd.qpos[:] = q0
        mjd.qvel[:] = 0.0
        mjd.time = 0.0
        for _ in range(steps):
            mjd.qfrc_applied[:] = c.torque(mjd.time, mjd.qpos, mjd.qvel)
            mujoco.mj_step(mjm, mjd)

    rows = []
    for integ in ("euler", "rk4"):
        mjm.opt.integrator = mj_integrator[integ]

        def ops_run(integ=integ):
            sim.simulate(rb, c, q0=q0, duration=steps * dt, dt=dt, integrator=integ)

        ta, tb, rr = py_pair(ops_run, [()], mj_run, [()], reps=31, min_reps=11, budget_s=budget_s)
        rows.append(("panda", f"simulator step, OSC in the loop ({integ}), per step", ta / steps, tb / steps, rr,
                     f"opspace: sim.simulate({steps} steps of 1 ms, {integ}): real-time factor {dt * 1e9 * steps / ta:.0f}; "
                     f"MuJoCo: Python loop of c.torque(t, qpos, qvel) + mj_step ({integ}, Γ held over the step) on the same URDF "
                     f"(joints {', '.join(names[:2])}, ...); ratio opspace / MuJoCo", dt * 1e9 * steps / ta))
    return rows


def rounds(robots_states, n_rounds=3, **kw):
    """:func:`python_level` `n_rounds` times; each row's ratio as the median over the rounds
    of the rounds' median pair ratios, with their range: rows (robot, label, opspace ns,
    pin ns, (median, min, max), note, x) (times and x: medians over the rounds), and the
    batch rows of the last round."""
    runs = [python_level(robots_states, **kw) for _ in range(n_rounds)]

    def merge(k):
        out = []
        for i, row in enumerate(runs[0][k]):
            same = [run[k][i] for run in runs]
            r = [x[4][0] for x in same]
            med = lambda j: statistics.median(x[j] for x in same)  # noqa: E731
            out.append(row[:2] + (med(2), med(3), (statistics.median(r), min(r), max(r)), row[5], med(6)))
        return out

    return merge(0), runs[-1][1], merge(2)
