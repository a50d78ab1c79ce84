"""The ``opspace`` command line.

    opspace info MODEL [--balance-inertia]   a built-in model name, a URDF path or an MJCF file (.xml)
    opspace demo [--robot NAME | --urdf PATH --frame NAME] [--duration S]
                 [--controller NAME] [--engine builtin|mujoco] [--out DIR]
    opspace bench [--robots panda,talos] [--quick]

Bad input (an unknown robot, a missing URDF, an unknown frame, a bad option)
gives one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

import opspace


#: The closed-loop controllers the demo offers.
CONTROLLERS = {
    "decoupled": "dynamic decoupling F = Λ̂F* + μ̂ + p̂ tracking the trajectory, posture task in the nullspace",
    "saturated": "dynamic decoupling to the goal with velocity saturation (|ẋ| ≤ 0.25 m/s), posture in the nullspace",
    "jt-pd": "Γ = JᵀF, F = −kp(x − x_g) − kv ẋ + p̂ to the goal (no decoupling)",
}
DEFAULT_ROBOT = "panda"
#: Gains of the demo's task (the ideal response plotted beside the error).
DEMO_KP, DEMO_KV = 100.0, 20.0


class CliError(Exception):
    """Bad command-line input: reported as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (no usage block)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {_one_line(message)}\n")


def _one_line(msg) -> str:
    return " ".join(str(msg).split())


def _positive_seconds(s):
    try:
        x = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {s!r}") from None
    if not math.isfinite(x) or x <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {s!r}")
    return x


# --------------------------------------------------------------------------
# Loading robots
# --------------------------------------------------------------------------

def _looks_like_path(s: str) -> bool:
    return s.lower().endswith((".urdf", ".xml")) or os.sep in s or (os.altsep is not None and os.altsep in s)


def load_urdf(path: str, floating_base: bool = False, balance_inertia: bool = False):
    if not os.path.isfile(path):
        raise CliError(f"no such URDF file: {path}")
    return opspace.Robot.from_urdf(path, floating_base=floating_base, balance_inertia=balance_inertia)


def load_model(spec: str, floating_base: bool = False, balance_inertia: bool = False):
    """A built-in model by name, a URDF by path, or an MJCF file (.xml, compiled by MuJoCo)."""
    if spec.lower().endswith(".xml"):
        if not os.path.isfile(spec):
            raise CliError(f"no such MJCF file: {spec}")
        if floating_base or balance_inertia:
            raise CliError("--floating-base and --balance-inertia apply to a URDF; an MJCF file says itself")
        return opspace.Robot.from_mjcf(spec)
    if os.path.isfile(spec) or _looks_like_path(spec):
        return load_urdf(spec, floating_base, balance_inertia)
    if floating_base:
        raise CliError("--floating-base applies to a URDF, not to a built-in model")
    return opspace.models.load(spec)


def _short_list(names, n=12):
    names = list(names)
    s = ", ".join(names[:n])
    return s + (f", ... ({len(names)} in all)" if len(names) > n else "")


def check_frame(robot, frame: str) -> str:
    """The frame name, or a CliError with the closest known names (the core's FrameError)."""
    try:
        robot.frame_index(frame)
    except opspace.FrameError as e:
        raise CliError(f"{e} in robot {robot.name!r}; `opspace info` lists every frame") from None
    return frame


def default_frame(robot) -> str:
    """The task frame of a built-in robot: 'ee' if it has one, else the last link."""
    names = list(robot.frame_names)
    for cand in ("ee", "end_effector", "tool0", "panda_hand", "hand"):
        if cand in names:
            return cand
    links = list(getattr(robot, "link_names", []) or names)
    return links[-1]


# --------------------------------------------------------------------------
# info
# --------------------------------------------------------------------------

def _joint_q_slices(tree):
    i = 0
    out = []
    for (_, kind, _, _) in tree:
        n = {"floating": 7, "ball": 4}.get(kind, 1)
        out.append((i, n))
        i += n
    return out


def info_text(robot) -> str:
    """The tree, degrees of freedom, masses and frames of a robot, as text."""
    lines = []
    base = "floating base" if getattr(robot, "floating_base", False) else "fixed base"
    lines.append(f"robot {robot.name!r}: nq = {robot.nq}, nv = {robot.nv} ({base}), total mass {robot.total_mass:.4f} kg")
    tree = list(robot.tree)
    masses = list(robot.body_masses)
    lower, upper = np.asarray(robot.lower_limits), np.asarray(robot.upper_limits)
    slices = _joint_q_slices(tree)
    children: dict[str, list[int]] = {}
    for i, (_, _, parent, _) in enumerate(tree):
        children.setdefault(parent, []).append(i)
    frames = list(robot.frames)
    on_body: dict[str, list[str]] = {}
    for name, kind, body in frames:
        if kind != "joint":
            on_body.setdefault(body, []).append(name)

    lines.append("")
    lines.append(f"tree ({len(tree)} moving joints; body masses include merged fixed links):")
    roots = [p for p in children if p not in {c for (_, _, _, c) in tree}]

    def body_line(prefix, i):
        joint, kind, _, child = tree[i]
        q0, n = slices[i]
        if n == 1:
            lo, hi = lower[q0], upper[q0]
            lim = f" [{lo:.4g}, {hi:.4g}]" if (np.isfinite(lo) or np.isfinite(hi)) else " (unbounded)"
            qs = f"q[{q0}]"
        else:
            lim, qs = "", f"q[{q0}:{q0 + n}]"
        extra = [f for f in on_body.get(child, []) if f != child]
        tail = f"  frames: {', '.join(extra)}" if extra else ""
        lines.append(f"{prefix}{child}  <- {joint} ({kind}, {qs}{lim})  mass {masses[i]:.4f} kg{tail}")

    def walk(link, depth):
        for i in children.get(link, []):
            body_line("  " * depth + "- ", i)
            walk(tree[i][3], depth + 1)

    for r in roots:
        extra = [f for f in on_body.get(r, []) if f != r]
        lines.append(f"  {r}" + (f"  frames: {', '.join(extra)}" if extra else ""))
        walk(r, 2)

    lines.append("")
    lines.append(f"frames ({len(frames)}):")
    for name, kind, body in frames:
        lines.append(f"  {name:<32} {kind:<6} on {body}")
    return "\n".join(lines)


def cmd_info(args) -> int:
    robot = load_model(args.model, args.floating_base, args.balance_inertia)
    print(info_text(robot))
    return 0


# --------------------------------------------------------------------------
# demo
# --------------------------------------------------------------------------

class Progress:
    """A progress bar on stderr (redrawn in place on a terminal; at quarters
    otherwise, so logs stay short)."""

    def __init__(self, total: float, label: str = "simulating", stream=None, width: int = 30):
        self.total = float(total)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._last = -1

    def __call__(self, t: float):
        frac = min(max(t / self.total, 0.0), 1.0) if self.total > 0 else 1.0
        step = int(frac * 100) if self.tty else int(frac * 4) * 25
        if step == self._last:
            return
        self._last = step
        n = int(round(frac * self.width))
        bar = "#" * n + "-" * (self.width - n)
        end = "" if self.tty and frac < 1.0 else "\n"
        lead = "\r" if self.tty else ""
        self.stream.write(f"{lead}  {self.label} [{bar}] {100 * frac:5.1f}%  t = {t:.2f} / {self.total:.2f} s{end}")
        self.stream.flush()


def _task_rows(robot, frame, q):
    """The world position rows (x, y, z = 0, 1, 2) the robot can move its task
    frame along at q (a planar arm has two), at most nv of them."""
    Jv = np.asarray(robot.jacobian(q, frame))[:3]
    norms = np.linalg.norm(Jv, axis=1)
    rows = [i for i in range(3) if norms[i] > 1e-6 * max(norms.max(), 1e-300)]
    if len(rows) > robot.nv:
        rows = sorted(sorted(rows, key=lambda i: -norms[i])[: robot.nv])
    if not rows:
        raise CliError(f"frame {frame!r} does not move with the joints of {robot.name!r}")
    return rows


def _start_configuration(robot, frame):
    """Where the demo starts: the middle of the joint limits (the neutral
    configuration where a joint has none), unless its task Jacobian is badly
    conditioned there (a stretched or folded arm: the UR arms' middle is
    stretched); then the best conditioned of a few seeded configurations
    halfway towards it. Conditioning: the smallest singular value of the
    task rows of the Jacobian, the distance to a singularity."""
    lo, hi = np.asarray(robot.lower_limits), np.asarray(robot.upper_limits)
    q_mid = np.asarray(robot.neutral(), dtype=float).copy()
    both = np.isfinite(lo) & np.isfinite(hi)
    if robot.nq == robot.nv:  # no quaternion to keep unit
        q_mid[both] = 0.5 * (lo[both] + hi[both])
    rows = _task_rows(robot, frame, robot.random_configuration(seed=11))

    def sigma_min(q):
        return float(np.linalg.svd(np.asarray(robot.jacobian(q, frame))[rows], compute_uv=False)[-1])

    cands = [q_mid] + [np.asarray(robot.random_configuration(seed=s), dtype=float) for s in range(1, 17)]
    if robot.nq == robot.nv:
        cands[1:] = [q_mid + 0.5 * (c - q_mid) for c in cands[1:]]
    s = [sigma_min(c) for c in cands]
    q0 = q_mid if s[0] >= 0.5 * max(s) else cands[int(np.argmax(s))]
    return q0, rows


def demo_setup(robot, frame, duration, controller, kp, kv):
    """The demo's controller and start: the task frame's position starts
    off its desired trajectory by a few centimetres (so the error shows the
    closed-loop response), then follows a minimum-jerk move. Returns
    (controller, q0, rows, goal)."""
    from . import control, trajectory

    q0, rows = _start_configuration(robot, frame)
    x0 = np.asarray(robot.frame_pose(q0, frame))[:3, 3][rows]
    origins = np.asarray(robot.frame_poses(q0))[:, :3, 3]
    size = max(float(np.max(np.linalg.norm(origins - origins[0], axis=1))), 0.2)
    direction = np.array([1.0, 1.0, -0.6])[rows]
    direction /= np.linalg.norm(direction)
    if direction @ (x0 - origins[0][rows]) > 0:  # towards the base: the goal stays within reach
        direction = -direction
    offset = -0.04 * size * np.array([1.0, -0.5, 0.8])[rows]
    start = x0 - offset  # x(0) − x_d(0) = offset
    goal = start + 0.12 * size * direction
    tr = trajectory.min_jerk(start, goal, 0.55 * duration, t0=0.2 * duration)
    posture = control.posture(q=q0, kp=10.0, kv=5.0)
    if controller == "decoupled":
        task = control.task(frame, rows=rows, trajectory=tr, law="tracking", kp=kp, kv=kv)
        c = control.operational_space(robot, [task], posture=posture)
    elif controller == "saturated":
        task = control.task(frame, rows=rows, goal=goal, law="velocity_saturation", kp=kp, kv=kv, v_max=0.25,
                            w_max=1.0)  # w_max unused (no orientation rows); left out it is inf, which the binding refuses
        c = control.operational_space(robot, [task], posture=posture)
    elif controller == "jt-pd":
        c = control.task_pd(robot, control.task(frame, rows=rows, goal=goal, kp=kp, kv=kv))
    else:  # argparse has checked the name
        raise CliError(f"unknown controller {controller!r}")
    return c, q0, rows, goal


def run_simulation(robot, frame, duration, controller, kp, kv, progress=None, dt=None, engine="builtin"):
    """The demo's closed-loop simulation (opspace.sim with its default step and
    integrator unless ``dt`` is given, the robot as its own model estimate),
    run in slices so that ``progress(t)`` can be called between them. Returns a
    dict log (t, q, v, tau, x, x_d, contact_force, rows, wall: seconds spent
    simulating). ``engine="mujoco"`` runs it in MuJoCo
    (:class:`opspace.mujoco.Simulation`, floor included)."""
    from . import sim
    from ._args import DEFAULTS

    dt = DEFAULTS["sim"]["dt"] if dt is None else dt

    c, q0, rows, goal = demo_setup(robot, frame, duration, controller, kp, kv)
    if engine == "mujoco":
        from . import mujoco as omj

        s = omj.Simulation(robot, dt=dt)
        s.set_state(q0)
        w0 = time.perf_counter()
        log = s.run(c, int(round(duration / dt)) * dt, progress=progress)
        out = {k: np.asarray(getattr(log, k)) for k in ("t", "q", "v", "tau", "x", "x_d")}
        out.update(rows=rows, goal=goal, wall=time.perf_counter() - w0)
        return out
    n_total = int(round(duration / dt))
    n_slice = max(n_total // 50, 10)
    parts = []
    q, v, t0 = np.asarray(q0, dtype=float), np.zeros(robot.nv), 0.0
    done = 0
    wall = 0.0
    while done < n_total:
        n = min(n_slice, n_total - done)
        w0 = time.perf_counter()
        # one step more than kept: its first row is the state that starts the next slice
        log = sim.simulate(robot, c, q, (n + 1) * dt, v0=v, dt=dt, t0=t0)
        wall += time.perf_counter() - w0
        part = {k: np.asarray(getattr(log, k)) for k in ("t", "q", "v", "tau", "x", "x_d", "contact_force")}
        q, v, t0 = part["q"][n].copy(), part["v"][n].copy(), float(part["t"][n])
        parts.append({k: a[:n] for k, a in part.items()})
        done += n
        if progress is not None:
            progress(done * dt)
    out = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    if out["contact_force"].size == 0:
        del out["contact_force"]
    out.update(rows=rows, goal=goal, wall=wall)
    return out


#: The simulation the demo runs: simulate(robot, frame, duration, controller,
#: kp, kv, progress=callable(t)) -> log, a mapping with arrays t (N,), q (N, nq),
#: v (N, nv), tau (N, nv), x and x_d (N, rows: the task frame's position rows
#: and their desired values), optionally contact_force, and ``wall`` (seconds
#: spent simulating). kp, kv are the task gains, those of the ideal response
#: ε̈ + kv ε̇ + kp ε = 0 drawn beside the error.
simulate = run_simulation


def tracking_errors(log, kp=DEMO_KP, kv=DEMO_KV):
    """(RMS, max, largest departure from the ideal response from the same
    start (None if the log is too short), initial value) of |x − x_d| over the
    log; None if the log has no x_d."""
    from .plots import ideal_response, log_field

    x, xd, t = log_field(log, "x"), log_field(log, "x_d"), log_field(log, "t")
    if x is None or xd is None or x.size == 0:
        return None
    err = (x - xd).reshape(len(x), -1)
    e = np.linalg.norm(err, axis=1)
    dev = None
    if len(t) > 1:
        ideal = ideal_response(t, kp, kv, err[0], (err[1] - err[0]) / (t[1] - t[0]))
        dev = float(np.max(np.linalg.norm(err - ideal, axis=1)))
    return float(np.sqrt(np.mean(e**2))), float(np.max(e)), dev, float(e[0])


#: The floating-base robots of the whole-body demo (opspace.wholebody.demo).
WHOLE_BODY_ROBOTS = ("talos", "solo12")


def _make_out(out):
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise CliError(f"cannot create the output folder {out}: {e.strerror}") from None


def cmd_demo(args) -> int:
    if args.urdf is None and args.robot in WHOLE_BODY_ROBOTS:
        from .wholebody import demo as wb_demo

        return wb_demo.cli(args)
    args.duration = 5.0 if args.duration is None else args.duration
    args.controller = "decoupled" if args.controller is None else args.controller
    args.engine = "builtin" if args.engine is None else args.engine
    if args.urdf is not None:
        if args.frame is None:
            raise CliError("--urdf needs --frame NAME (the task frame)")
        robot = load_urdf(args.urdf, args.floating_base, args.balance_inertia)
        frame = check_frame(robot, args.frame)
        label = os.path.basename(args.urdf)
    else:
        if args.floating_base:
            raise CliError("--floating-base applies to --urdf, not to a built-in robot")
        robot = opspace.models.load(args.robot)
        frame = check_frame(robot, args.frame) if args.frame else default_frame(robot)
        label = args.robot
    if robot.floating_base:
        raise CliError("the demo drives fixed-base arms; load the URDF without --floating-base")
    out = args.out
    _make_out(out)
    try:
        from . import viewer as _viewer

        _viewer._require_meshcat()
    except ImportError as e:
        raise CliError(str(e)) from None

    print(f"opspace demo: {label} ({robot.nv} dof), task frame {frame!r}, controller {args.controller!r} "
          f"({CONTROLLERS[args.controller]}), {args.duration:g} s at 1 kHz")
    wall0 = time.perf_counter()
    log = simulate(robot, frame, args.duration, args.controller, DEMO_KP, DEMO_KV, progress=Progress(args.duration), engine=args.engine)
    wall = float(log.get("wall", time.perf_counter() - wall0)) if hasattr(log, "get") else time.perf_counter() - wall0

    from . import plots, viewer

    png = os.path.join(out, "responses.png")
    html = os.path.join(out, "animation.html")
    csv = os.path.join(out, "log.csv")
    t = plots.log_field(log, "t")
    rows = list(log.get("rows", range(3))) if hasattr(log, "get") else [0, 1, 2]
    axes = "".join("xyz"[i] for i in rows)
    title = f"{label}: {args.controller}, task frame {frame} ({axes}), k_p = {DEMO_KP:g}, k_v = {DEMO_KV:g}"
    plots.plot_log(log, png, kp=DEMO_KP, kv=DEMO_KV, joint_names=list(robot.joint_names), title=title, task_labels=list(axes))
    viewer.animate(robot, t, plots.log_field(log, "q"), out_html=html, repetitions=math.inf,
                   path=_desired_path(robot, frame, log, rows), target=_in_world(robot, frame, log, rows, log.get("goal")))
    _write_csv(csv, log, robot, axes)

    print("summary:")
    errs = tracking_errors(log)
    if errs is None:
        print("  tracking error: n/a (no desired trajectory in the log)")
    else:
        rms, mx, dev, e0 = errs
        print(f"  tracking error |x − x_d|: RMS {1e3 * rms:.2f} mm, max {1e3 * mx:.2f} mm (from an initial error of {1e3 * e0:.1f} mm)")
        if dev is not None:
            note = "" if args.controller == "decoupled" else (
                f" ({args.controller} does not decouple the task dynamics: it is not expected to follow the ideal response)")
            print(f"  largest departure of the error from the ideal response ε̈ + k_v ε̇ + k_p ε = 0: {1e3 * dev:.3f} mm{note}")
    print(f"  real-time factor: {args.duration / wall:.1f} (simulated seconds per wall-clock second)")
    print(f"  plots: {png}")
    print(f"  log: {csv}")
    print(f"  3D animation (self-contained, opens offline): {html} ({os.path.getsize(html) / 1024:.0f} KiB)")
    return 0


def _in_world(robot, frame, log, rows, x):
    """A point of the task's rows `x` in world coordinates: the other rows
    from the task frame's start position (a planar task stays in its plane)."""
    if x is None:
        return None
    from .plots import log_field

    p = np.asarray(robot.frame_pose(log_field(log, "q")[0], frame))[:3, 3].copy()
    p[list(rows)] = np.asarray(x, dtype=float)
    return p


def _desired_path(robot, frame, log, rows):
    """The desired path x_d of the log in world coordinates, (K, 3), or None."""
    from .plots import log_field

    xd = log_field(log, "x_d")
    if xd is None or len(xd) == 0:
        return None
    step = max(len(xd) // 400, 1)  # a few hundred points draw the curve
    return np.array([_in_world(robot, frame, log, rows, x) for x in xd[::step]])


def _write_csv(path, log, robot, axes):
    from .plots import log_field

    cols, names = [log_field(log, "t")[:, None]], ["t"]
    for key, lab in (("q", "q"), ("v", "v"), ("tau", "tau")):
        a = log_field(log, key)
        cols.append(a)
        names += [f"{lab}_{j}" for j in robot.joint_names]
    for key, lab in (("x", "x"), ("x_d", "xd")):
        a = log_field(log, key)
        if a is not None:
            cols.append(a)
            names += [f"{lab}_{c}" for c in axes]
    np.savetxt(path, np.hstack(cols), delimiter=",", header=",".join(names), comments="", fmt="%.9g")


# --------------------------------------------------------------------------
# bench
# --------------------------------------------------------------------------

def cmd_bench(args) -> int:
    """The Python rows of benchmarks/run_all.py's table (opspace.bench), interleaved with
    Pinocchio's Python bindings and MuJoCo, in well under a minute."""
    from . import bench

    robots = [r.strip() for r in args.robots.split(",") if r.strip()]
    for name in robots:
        if name not in bench.ROBOTS:
            raise CliError(f"unknown bench robot {name!r} (known: {', '.join(bench.ROBOTS)})")
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        raise CliError("the comparison needs Pinocchio's Python bindings: pip install pin") from None
    try:
        states = bench.robot_states(robots)
    except RuntimeError as e:
        raise CliError(str(e)) from None
    w0 = time.perf_counter()
    n_rounds = 2 if args.quick else 3
    rows, batch_rows, tick_rows = bench.rounds(
        states, n_rounds, reps=41 if args.quick else 101, batch_n=1000 if args.quick else 10000, budget_s=0.3 if args.quick else 1.0
    )
    print("Python per call, opspace against Pinocchio's Python bindings: same URDF (example-robot-data), same states, "
          "interleaved in one run")
    print(f"(µs: 20th percentile over alternating ~0.5 ms blocks; ratio: median over adjacent block pairs, its median over "
          f"{n_rounds} round(s)")
    print(" with the range over the rounds in brackets; max |diff|: the largest difference of the two results)")
    print(f"{'robot':<7} {'call':<18} {'opspace [us]':>13} {'pin [us]':>10} {'opspace/pin':>12} {'(range)':>11} {'max |diff|':>11}")
    for robot, label, ta, tb, rr, _, diff in rows:
        print(f"{robot:<7} {label:<18} {ta / 1e3:>13.3f} {tb / 1e3:>10.3f} {rr[0]:>12.2f} {f'({rr[1]:.2f}-{rr[2]:.2f})':>11} {diff:>11.1e}")
    if batch_rows:
        print()
        print("a batch of states in one call (all cores, GIL released) against a Python loop, µs per state:")
        print(f"{'robot':<7} {'call':<18} {'batch':>9} {'loop':>9} {'pin loop':>9} {'loop/batch':>11} {'pin loop/batch':>15}")
        for robot, label, tb_, tl_, tp_ in batch_rows:
            print(f"{robot:<7} {label:<18} {tb_ / 1e3:>9.3f} {tl_ / 1e3:>9.3f} {tp_ / 1e3:>9.3f} {tl_ / tb_:>11.2f} {tp_ / tb_:>15.2f}")
    ticks = [r for r in tick_rows if r[1].startswith("control tick")]
    if ticks:
        print()
        print("one operational-space control tick of the Panda (6-D task, posture in the nullspace) against pin + numpy:")
        for robot, label, ta, tb, rr, _, diff in ticks:
            print(f"  {label:<40} {ta / 1e3:>9.2f} us {tb / 1e3:>9.2f} us {rr[0]:>6.2f} ({rr[1]:.2f}-{rr[2]:.2f})  Γ agrees to {diff:.0e}")
    sims = [r for r in tick_rows if r[1].startswith("simulator")]
    if sims:
        print()
        print("simulator, Panda, the built-in controller in the loop, 1 ms steps: opspace.sim.simulate against a Python loop of "
              "the same controller call + MuJoCo's mj_step (same integrator)")
        print(f"  {'integrator':<10} {'opspace [us/step]':>18} {'mujoco [us/step]':>17} {'opspace/mujoco':>15} {'(range)':>11} {'real-time factor':>17}")
        for robot, label, ta, tb, rr, _, _rtf in sims:
            integ = label[label.index("(") + 1 : label.index(")")]
            # the factor of the printed per-step time (1 ms simulated per ta ns): the rounds'
            # median of the factors differs from it when the count of rounds is even
            print(f"  {integ:<10} {ta / 1e3:>18.2f} {tb / 1e3:>17.2f} {rr[0]:>15.2f} {f'({rr[1]:.2f}-{rr[2]:.2f})':>11} {1e6 / ta:>17.0f}")
    print()
    print(f"(measured in {time.perf_counter() - w0:.0f} s; the whole table, Rust and C++ too: scripts/bench.sh)")
    return 0


# --------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="opspace", description="opspace: robot kinematics, dynamics and operational-space control")
    parser.add_argument("--version", action="version", version=f"opspace {opspace.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="{info,demo,bench}")
    sub.required = True

    p = sub.add_parser("info", help="print a model's tree, degrees of freedom, masses and frames")
    p.add_argument("model", help="a built-in model name (" + ", ".join(_builtin_names()) + "), a URDF path or an MJCF file (.xml)")
    p.add_argument("--floating-base", action="store_true", help="load the URDF with a floating base")
    p.add_argument("--balance-inertia", action="store_true", help="replace non-physical URDF link inertias by tr(I)/3")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("demo", help="closed-loop simulation: plots and a 3D animation (HTML)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--robot", default=DEFAULT_ROBOT, help=f"a built-in robot (default {DEFAULT_ROBOT}), or "
                   + " or ".join(WHOLE_BODY_ROBOTS) + " (example-robot-data): whole-body control on the floor in MuJoCo")
    g.add_argument("--urdf", metavar="PATH", help="a URDF file instead of a built-in robot (needs --frame)")
    p.add_argument("--frame", metavar="NAME", help="the task frame (default for built-ins: the end effector)")
    p.add_argument("--floating-base", action="store_true", help="load the URDF with a floating base")
    p.add_argument("--balance-inertia", action="store_true", help="replace non-physical URDF link inertias by tr(I)/3")
    p.add_argument("--duration", type=_positive_seconds, default=None, metavar="S",
                   help="simulated seconds (default 5; talos, solo12: 10 after 1 s of settling)")
    p.add_argument("--controller", choices=list(CONTROLLERS), default=None,
                   help="(default decoupled) " + "; ".join(f"{k}: {v}" for k, v in CONTROLLERS.items()))
    p.add_argument("--engine", choices=["builtin", "mujoco"], default=None,
                   help="builtin: opspace's simulator (default); mujoco: MuJoCo with a floor (URDF robots)")
    p.add_argument("--out", default="opspace-out", metavar="DIR", help="output folder (default opspace-out)")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("bench", help="time opspace against Pinocchio (if installed), printing ratios")
    p.add_argument("--robots", default="panda,talos", help="comma-separated: panda, talos, ur5")
    p.add_argument("--quick", action="store_true", help="fewer repetitions")
    p.set_defaults(func=cmd_bench)
    return parser


def _builtin_names():
    try:
        return list(opspace.models.names())
    except Exception:  # pragma: no cover
        return []


def _tolerant_streams():
    """Characters the console cannot encode (ε̈, Λ̂ on a cp1252 console) are
    replaced instead of ending the command with a UnicodeEncodeError."""
    for stream in (sys.stdout, sys.stderr):
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="replace")


def main(argv=None) -> int:
    _tolerant_streams()
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (CliError, opspace.Error) as e:
        print(f"opspace {args.command}: error: {_one_line(e)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("opspace: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader left (`opspace info X | head`): stop quietly, as a shell tool does;
        # stdout goes to devnull so that the interpreter's last flush does not fail again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
