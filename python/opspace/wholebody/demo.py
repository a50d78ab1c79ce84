"""``opspace demo --robot talos`` and ``--robot solo12``: the whole-body scenes of
:mod:`opspace.wholebody` in MuJoCo, with a progress bar, the issue's numbers as a summary,
plots (centre of mass over the support polygon, each contact's force with its
friction-cone margin, the task's tracking against the ideal response) and the 3D animation
(:func:`animate`: the desired path and the moving target drawn, a floor under the feet)."""

from __future__ import annotations

import math
import os
import time

import numpy as np

from . import scene
from .. import wholebody as W

ROBOTS = {
    "talos": "Talos on two flat feet: CoM held, right hand on a 10 cm circle, a 20 N·s lateral push at the pelvis mid-run",
    "solo12": "Solo12 on four point feet: trunk height (3 cm) and roll-pitch (0.1 rad) on a 0.5 Hz sinusoid",
}
#: The default duration (s) of the whole-body demo: the issue's 10 s.
DURATION = 10.0


def _com_panel(ax, robot, log, poly, goal=None):
    step = max(len(log["t"]) // 500, 1)
    c = np.asarray(robot.com(log["q"][::step]))
    ring = np.vstack([poly, poly[:1]])
    ax.fill(ring[:, 0], ring[:, 1], color="C2", alpha=0.15, label="support polygon")
    ax.plot(ring[:, 0], ring[:, 1], color="C2", linewidth=1.0)
    ax.plot(c[:, 0], c[:, 1], color="C0", linewidth=1.2, label="centre of mass (x, y)")
    ax.plot(c[0, 0], c[0, 1], "o", color="C0", markersize=4)
    ref = c[0] if goal is None else np.asarray(goal)
    if goal is not None:
        ax.plot(goal[0], goal[1], "x", color="k", label="CoM goal")
    dev = np.linalg.norm(c[:, :2] - ref[:2], axis=1).max()
    ax.text(0.02, 0.02, f"max horizontal CoM deviation from the {'goal' if goal is not None else 'start'}: {dev * 1e3:.2f} mm",
            transform=ax.transAxes, fontsize=8)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Centre of mass over the support polygon")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=7, loc="best")
    ax.grid(True, alpha=0.3)


def _force_panel(ax, t, log, names):
    for i, n in enumerate(names):
        ax.plot(t, log["meas"][:, i, 2], color=f"C{i}", linewidth=1.0, label=f"{n}: f_n (MuJoCo)")
        ax.plot(t, log["pred"][:, i, 2], color=f"C{i}", linestyle=":", linewidth=1.2, label="predicted" if i == 0 else None)
        ax.plot(t, log["margin"][:, i], color=f"C{i}", linestyle="--", linewidth=1.0, label="μ f_n − |f_t|" if i == 0 else None)
    ax.axhline(0.0, color="r", linewidth=0.8)
    ax.set_title(f"Contact forces and friction-cone margins (μ = {scene.MU})")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.legend(fontsize=6, loc="best", ncol=2)
    ax.grid(True, alpha=0.3)


def _figure(n):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = int(math.ceil(n / 2))
    fig = Figure(figsize=(12.0, 3.8 * rows), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, [fig.add_subplot(rows, 2, i + 1) for i in range(n)]


def plot_talos(sc, log, path):
    from ..plots import plot_task_error

    t = log["t"]
    fig, ax = _figure(6)
    _com_panel(ax[0], sc.robot, log, W.support_polygon(sc.robot, sc.q0, scene.FEET, scene.HALF), goal=sc.robot.com(sc.q0))
    _force_panel(ax[1], t, log, ["left sole", "right sole"])
    kp, kv = scene.GAINS["hand"]
    plot_task_error(ax[2], t, log["err"], kp=kp, kv=kv, de0=log["derr"][0], labels=["e_x", "e_y", "e_z"], title="Right hand: tracking error and the ideal response")
    ax[3].plot(t, (log["z"] - log["z0"]) * 1e3, label="base height − start")
    ax[3].set_title("Base height")
    ax[3].set_xlabel("t [s]")
    ax[3].set_ylabel("[mm]")
    pt, pd, imp = log["push"]
    for a in (ax[1], ax[2], ax[3]):
        if imp:
            a.axvspan(pt, pt + pd, color="0.8", alpha=0.5, label=f"push {imp:g} N·s")
    ax[3].legend(fontsize=7)
    ax[3].grid(True, alpha=0.3)
    # the hand's departure from the ideal response, and its path against the circle
    dev = np.linalg.norm(log["err"] - W.ideal(log, kp, kv), axis=1)
    ax[4].semilogy(t, np.maximum(dev, 1e-9) * 1e3)
    if imp:
        ax[4].axvspan(pt, pt + pd, color="0.8", alpha=0.5)
    ax[4].set_title("Right hand: |ε − ε_ideal| (the push disturbs it)")
    ax[4].set_xlabel("t [s]")
    ax[4].set_ylabel("[mm]")
    ax[4].grid(True, alpha=0.3, which="both")
    x = log["err"] + np.array([sc.circle.sample(tt)[0] for tt in t])
    xd = x - log["err"]
    ax[5].plot(xd[:, 0], xd[:, 2], "k--", linewidth=1.0, label="desired circle")
    ax[5].plot(x[:, 0], x[:, 2], color="C0", linewidth=1.0, label="hand")
    ax[5].set_aspect("equal", adjustable="datalim")
    ax[5].set_title("Right hand in the x–z plane")
    ax[5].set_xlabel("x [m]")
    ax[5].set_ylabel("z [m]")
    ax[5].legend(fontsize=7)
    ax[5].grid(True, alpha=0.3)
    fig.suptitle("Talos, whole-body control in MuJoCo")
    fig.savefig(path, dpi=100)


def plot_solo12(sc, log, path):
    from ..plots import plot_task_position

    t = log["t"]
    fig, ax = _figure(4)
    _com_panel(ax[0], sc.robot, log, W.support_polygon(sc.robot, sc.q0, W.SOLO_FEET))
    _force_panel(ax[1], t, log, list(W.SOLO_FEET))
    plot_task_position(ax[2], t, log["x"][:, 2:], log["xd"][:, 2:], labels=["trunk z"], title="Trunk height and its desired value")
    ax[3].plot(t, log["err"] * 1e3, label="height error [mm]")
    ax[3].plot(t, log["rot_err"] * 1e3, label="orientation error [mrad]")
    ax[3].set_title("Trunk tracking errors")
    ax[3].set_xlabel("t [s]")
    ax[3].legend(fontsize=7)
    ax[3].grid(True, alpha=0.3)
    fig.suptitle("Solo12, whole-body control in MuJoCo")
    fig.savefig(path, dpi=100)


def _talos_summary(m):
    return [
        f"  base height: max deviation {m['base_height_dev'] * 100:.2f} cm (limit 2 cm)",
        f"  foot slip: max {m['slip_max'] * 1e3:.3f} mm (limit 1 mm; at the contact), foot origin travel {m['travel_max'] * 1e3:.3f} mm",
        f"  friction-cone margin μ f_n − |f_t| per foot, min: left {m['margin_min'][0]:.1f} N, right {m['margin_min'][1]:.1f} N "
        f"(worst contact point |f_t|/(μ f_n) = {m['friction_ratio_max']:.3f})",
        f"  centre of mass: max horizontal deviation from its goal {m['com_dev_stand'] * 1e3:.3f} mm before the push, "
        f"{m['com_dev'] * 1e3:.2f} mm with it; at least {m['com_polygon_margin'] * 100:.1f} cm inside the support polygon",
        f"  hand decoupling: |ε₀| = {m['hand_e0'] * 100:.1f} cm, max |ε − ε_ideal| / |ε₀| before the push = {m['hand_vs_ideal'] * 100:.3f} % (limit 2 %)",
        f"  predicted vs MuJoCo-measured force per foot: mean {m['force_error_mean'] * 100:.3f} %, max {m['force_error_max'] * 100:.3f} % "
        f"(limit 5 %; the push and the 0.8 s after it left out: with them max {m['force_error_max_push'] * 100:.1f} %)",
    ]


def _solo12_summary(m):
    return [
        f"  trunk: height error max {m['height_error_max'] * 1e3:.3f} mm, orientation error max {m['rotation_error_max'] * 1e3:.3f} mrad",
        f"  foot slip: max {m['slip_max'] * 1e3:.3f} mm (limit 1 mm; at the contact), foot origin travel {m['travel_max'] * 1e3:.3f} mm "
        "(the 5 mm ball's rolling r·θ included)",
        f"  centre of mass: at least {m['com_polygon_margin'] * 100:.1f} cm inside the support polygon",
        "  friction-cone margin μ f_n − |f_t| per foot, min: " + ", ".join(f"{n} {x:.1f} N" for n, x in zip(W.SOLO_FEET, m["margin_min"]))
        + f" (worst |f_t|/(μ f_n) = {m['friction_ratio_max']:.3f})",
        f"  predicted vs MuJoCo-measured force per foot: mean {m['force_error_mean'] * 100:.3f} %, max {m['force_error_max'] * 100:.3f} % (limit 5 %)",
    ]


def add_floor(v, half=1.0, step=0.1):
    """A floor grid (2·half square, lines every ``step`` m) at z = 0 in the viewer ``v``, at
    ``/floor`` (outside the robot's tree); meshcat's own grid hidden."""
    import meshcat.geometry as mg

    v.vis["/Grid"].set_property("visible", False)
    g = np.arange(-half, half + 1e-9, step)
    pts = np.array([p for x in g for p in ([x, -half, 0.0], [x, half, 0.0], [-half, x, 0.0], [half, x, 0.0])]).T
    v.vis["/floor"].set_object(mg.LineSegments(mg.PointsGeometry(pts), mg.LineBasicMaterial(color=0xA0A0A0)))


def animate(robot, t, Q, html, path, targets, fps=30.0):
    """The 3D animation (self-contained HTML, looping): the robot over (t, Q), the desired
    path (K, 3) as a line, the target x_d(t) (``targets``: (len(t), 3)) as a red sphere that
    moves along it, and a floor grid at z = 0 (meshcat's own grid is hidden: in the exported page it
    is drawn as a band at the camera's height, not under the feet)."""
    import meshcat.geometry as mg

    from .. import viewer

    v = viewer.Viewer(robot)
    # the path and the target are drawn over the robot (no depth test, after the opaque
    # meshes): the hand's circle lies inside Talos's gripper, the trunk's line inside Solo's body
    over = dict(transparent=True, opacity=0.99, depthTest=False)
    marker = f"{viewer._ROOT}/overlay/target"
    P = np.asarray(path, dtype=float).reshape(-1, 3).T
    v.vis[f"{viewer._ROOT}/overlay/desired_path"].set_object(mg.Line(mg.PointsGeometry(P), mg.LineBasicMaterial(color=0x00E5FF, **over)))
    v.vis[marker].set_object(mg.Mesh(mg.Sphere(0.015), mg.MeshLambertMaterial(color=0xE61A1A, **over)))
    add_floor(v)

    def at(i):
        T = np.eye(4)
        T[:3, 3] = targets[i]
        return T

    v.vis[marker].set_transform(at(0))
    v.play(t, Q, fps=fps, repetitions=math.inf, each_frame=lambda frame, i: frame[marker].set_transform(at(i)))
    return v.save_html(html)


def _world_path(points, step):
    return np.asarray(points)[:: max(step, 1)]


def cli(args) -> int:
    """``opspace demo --robot talos|solo12`` (called by opspace.cli with its parsed args)."""
    from ..cli import CliError, Progress, _make_out

    if args.frame is not None or args.controller is not None or args.engine not in (None, "mujoco") or args.balance_inertia:
        raise CliError(f"--robot {args.robot} runs the whole-body controller in MuJoCo: --frame, --controller, --engine "
                       "and --balance-inertia do not apply")
    try:
        scene.erd_root()
    except RuntimeError as e:
        raise CliError(str(e)) from None
    duration = DURATION if args.duration is None else args.duration
    _make_out(args.out)
    run(args.robot, duration, args.out, progress=Progress(duration))
    return 0


def run(name, duration, out, progress=None):
    """Runs the demo of robot ``name`` for ``duration`` s (after 1 s of settling), writes
    ``out``/responses.png, animation.html, log.csv and prints the summary. Returns the
    metrics."""
    print(f"opspace demo: {name} — {ROBOTS[name]}; {scene.SETTLE:g} s settling, then {duration:g} s at 1 kHz in MuJoCo")
    w0 = time.perf_counter()
    if name == "talos":
        sc = W.talos()
        log = W.run_talos(sc, duration, progress=progress)
        m = W.talos_metrics(log, sc)
        lines = _talos_summary(m)
        plot = plot_talos
        xd = np.array([sc.circle.sample(t)[0] for t in log["t"][:: max(len(log["t"]) // 400, 1)]])
        targets = np.array([sc.circle.sample(t)[0] for t in log["t"]])
    else:
        sc = W.solo12()
        log = W.run_solo12(sc, duration, progress=progress)
        m = W.solo12_metrics(log, sc)
        lines = _solo12_summary(m)
        plot = plot_solo12
        xd = _world_path(log["xd"], len(log["t"]) // 400)
        targets = log["xd"]
    wall = time.perf_counter() - w0
    png, html, csv = (os.path.join(out, f) for f in ("responses.png", "animation.html", "log.csv"))
    plot(sc, log, png)
    animate(sc.robot, log["t"], log["q"], html, xd, targets)
    _write_csv(csv, sc.robot, log)
    print("summary:")
    for line in lines:
        print(line)
    print(f"  real-time factor: {(duration + scene.SETTLE) / wall:.2f} (simulated seconds per wall-clock second, controller and MuJoCo)")
    print(f"  plots: {png}")
    print(f"  log: {csv}")
    print(f"  3D animation (self-contained, opens offline): {html} ({os.path.getsize(html) / 1024:.0f} KiB)")
    return m


def _write_csv(path, robot, log):
    nf = log["meas"].shape[1]
    cols = [log["t"][:, None], log["q"], log["meas"][:, :, :3].reshape(len(log["t"]), -1), log["pred"][:, :, :3].reshape(len(log["t"]), -1)]
    names = ["t"] + [f"q_{i}" for i in range(log["q"].shape[1])]
    names += [f"f{k}_meas_{c}" for k in range(nf) for c in "xyz"] + [f"f{k}_pred_{c}" for k in range(nf) for c in "xyz"]
    np.savetxt(path, np.hstack(cols), delimiter=",", header=",".join(names), comments="", fmt="%.9g")
