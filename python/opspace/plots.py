"""Plots of simulation logs (matplotlib).

Every ``plot_*`` helper draws on a matplotlib ``Axes`` you give it and
returns it; :func:`plot_log` lays out a figure of the responses of one log
and, given a path, writes it as a PNG with the Agg backend (no display
needed, and pyplot's global backend is left alone).

A log is a mapping or an object with these fields (numpy arrays, one row per
sample): ``t`` (N,), ``q`` (N, nq), ``v`` (N, nv), ``tau`` (N, nv), ``x`` and
``x_d`` (N, m) (task position and its desired value), ``contact_force``
(N,) or (N, 3). Any may be missing except ``t``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "ideal_response",
    "plot_task_error",
    "plot_joint_torques",
    "plot_joint_positions",
    "plot_contact_force",
    "plot_task_position",
    "plot_log",
    "log_field",
]

_ALIASES = {
    "t": ("t", "time"),
    "q": ("q",),
    "v": ("v", "qd", "dq"),
    "tau": ("tau", "torque", "torques", "Gamma"),
    "x": ("x",),
    "x_d": ("x_d", "xd", "x_des"),
    "contact_force": ("contact_force", "f_contact", "force"),
}


def log_field(log, name):
    """The field ``name`` of a log (a mapping or an object), trying the usual
    spellings (``tau``/``torque``, ``x_d``/``xd``, ...); None if absent."""
    for key in _ALIASES.get(name, (name,)):
        if isinstance(log, dict) or hasattr(log, "keys"):
            if key in log:
                val = log[key]
            else:
                continue
        else:
            val = getattr(log, key, None)
        if val is not None:
            return np.asarray(val, dtype=float)
    return None


def ideal_response(t, kp, kv, e0, de0=0.0):
    """The solution of ε̈ + k_v ε̇ + k_p ε = 0 with ε(t0) = e0, ε̇(t0) = de0,
    at the times t (measured from t[0]); one column per component of e0.

    This is the closed-loop task error that dynamic decoupling with perfect
    estimates promises (F* = −k_v ẋ − k_p (x − x_d) on a unit mass). The
    characteristic roots are r = (−k_v ± √(k_v² − 4k_p))/2: two real roots
    (over-damped), one double root (critically damped, k_v² = 4k_p) or a
    complex pair σ ± iω_d (under-damped)."""
    if not (np.isfinite(kp) and np.isfinite(kv)) or kp < 0 or kv < 0:
        raise ValueError(f"gains must be finite and non-negative, got kp={kp}, kv={kv}")
    t = np.asarray(t, dtype=float).reshape(-1)
    s = (t - t[0])[:, None]
    e0 = np.atleast_1d(np.asarray(e0, dtype=float))[None, :]
    de0 = np.broadcast_to(np.atleast_1d(np.asarray(de0, dtype=float)), e0.shape[1:])[None, :]
    disc = kv * kv - 4.0 * kp
    sigma = -0.5 * kv
    scale = max(kv * kv, kp, 1e-300)
    if abs(disc) <= 1e-12 * scale:
        return np.exp(sigma * s) * (e0 + (de0 - sigma * e0) * s)
    if disc < 0.0:
        wd = 0.5 * math.sqrt(-disc)
        return np.exp(sigma * s) * (e0 * np.cos(wd * s) + (de0 - sigma * e0) / wd * np.sin(wd * s))
    h = 0.5 * math.sqrt(disc)
    r1, r2 = sigma + h, sigma - h
    c1 = (de0 - r2 * e0) / (r1 - r2)
    c2 = e0 - c1
    return c1 * np.exp(r1 * s) + c2 * np.exp(r2 * s)


def _labels(names, n, prefix):
    if names is not None and len(names) == n:
        return list(names)
    return [f"{prefix}{i}" for i in range(n)]


def _missing(ax, title, why):
    ax.set_title(title)
    ax.text(0.5, 0.5, why, ha="center", va="center", transform=ax.transAxes, fontsize=9, color="0.35", wrap=True)
    ax.set_xticks([])
    ax.set_yticks([])
    return ax


def plot_task_error(ax, t, err, kp=None, kv=None, de0=None, labels=None, title="Task error"):
    """Task error components against time; with gains kp, kv, each beside the
    ideal second-order response from the same initial error (and initial
    error rate ``de0``, by default the first finite difference of err)."""
    t = np.asarray(t, dtype=float)
    err = np.asarray(err, dtype=float).reshape(len(t), -1)
    names = _labels(labels, err.shape[1], "e")
    colors = [f"C{i % 10}" for i in range(err.shape[1])]
    for i in range(err.shape[1]):
        ax.plot(t, err[:, i], color=colors[i], label=names[i])
    if kp is not None and kv is not None and len(t) > 1:
        if de0 is None:
            de0 = (err[1] - err[0]) / (t[1] - t[0])
        ideal = ideal_response(t, kp, kv, err[0], de0)
        for i in range(err.shape[1]):
            ax.plot(t, ideal[:, i], color="k", linestyle="--", linewidth=0.9, alpha=0.75, zorder=3,
                    label=f"ideal: ε̈ + {kv:g} ε̇ + {kp:g} ε = 0" if i == 0 else None)
    ax.axhline(0.0, color="0.6", linewidth=0.6)
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("error [m]")
    ax.legend(fontsize=7, loc="best")
    ax.grid(True, alpha=0.3)
    return ax


def plot_joint_torques(ax, t, tau, names=None, title="Joint torques"):
    """Joint torques (or forces, for prismatic joints) against time."""
    tau = np.asarray(tau, dtype=float).reshape(len(t), -1)
    for i, n in enumerate(_labels(names, tau.shape[1], "τ")):
        ax.plot(t, tau[:, i], label=n)
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("Γ [N m | N]")
    ax.legend(fontsize=7, loc="best", ncol=2)
    ax.grid(True, alpha=0.3)
    return ax


def plot_task_position(ax, t, x, x_d=None, labels=None, title="Task position"):
    """Task coordinates (solid) and their desired values (dashed) against time."""
    x = np.asarray(x, dtype=float).reshape(len(t), -1)
    names = _labels(labels, x.shape[1], "x")
    for i in range(x.shape[1]):
        ax.plot(t, x[:, i], color=f"C{i % 10}", label=names[i])
    if x_d is not None:
        xd = np.asarray(x_d, dtype=float).reshape(len(t), -1)
        for i in range(xd.shape[1]):
            ax.plot(t, xd[:, i], color=f"C{i % 10}", linestyle="--", linewidth=1.0, label="desired" if i == 0 else None)
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("x [m]")
    ax.legend(fontsize=7, loc="best", ncol=2)
    ax.grid(True, alpha=0.3)
    return ax


def plot_joint_positions(ax, t, q, names=None, title="Joint positions"):
    """Joint coordinates against time."""
    q = np.asarray(q, dtype=float).reshape(len(t), -1)
    for i, n in enumerate(_labels(names, q.shape[1], "q")):
        ax.plot(t, q[:, i], label=n)
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("q [rad | m]")
    ax.legend(fontsize=7, loc="best", ncol=2)
    ax.grid(True, alpha=0.3)
    return ax


def plot_contact_force(ax, t, force, desired=None, title="Contact force"):
    """Contact force against time: its components if (N, 3), else its value;
    ``desired`` (a number or an array) as a dashed line."""
    f = np.asarray(force, dtype=float)
    if f.ndim == 2 and f.shape[1] > 1:
        for i, n in enumerate("xyz"[: f.shape[1]]):
            ax.plot(t, f[:, i], label=f"f_{n}")
    else:
        ax.plot(t, f.reshape(-1), label="f")
    if desired is not None:
        d = np.broadcast_to(np.asarray(desired, dtype=float), np.shape(t)) if np.ndim(desired) == 0 else np.asarray(desired)
        ax.plot(t, d, "k--", linewidth=1.0, label="desired")
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.legend(fontsize=7, loc="best")
    ax.grid(True, alpha=0.3)
    return ax


def plot_log(log, path=None, *, kp=None, kv=None, joint_names=None, title=None,
             panels=("task_error", "joint_torques", "task_position", "joint_positions", "contact_force"),
             task_labels=None, note=None, dpi=110):
    """A figure of the responses in a log: the task error beside the ideal
    second-order response (given kp, kv), joint torques, the task position
    with its desired value, joint positions and, where the log has one, the
    contact force (``task_labels`` names the task coordinates). A panel whose data the log lacks
    says so instead of staying blank (``contact_force`` is left out then).
    With ``path``, writes a PNG. Returns the matplotlib Figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    t = log_field(log, "t")
    if t is None:
        raise ValueError("the log has no time column 't'")
    f = log_field(log, "contact_force")
    chosen = [p for p in panels if p != "contact_force" or f is not None]
    n = len(chosen)
    cols = 2 if n > 1 else 1
    rows = int(math.ceil(n / cols))
    fig = Figure(figsize=(6.0 * cols, 3.6 * rows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(rows, cols, i + 1) for i in range(n)]
    x, xd = log_field(log, "x"), log_field(log, "x_d")
    for ax, p in zip(axes, chosen):
        if p == "task_error":
            if x is None or xd is None:
                _missing(ax, "Task error", note or "no task x and x_d in this log")
            else:
                err = x.reshape(len(t), -1) - xd.reshape(len(t), -1)
                labels = [f"e_{c}" for c in (task_labels or ("xyz" if err.shape[1] == 3 else []))] or None
                plot_task_error(ax, t, err, kp=kp, kv=kv, labels=labels)
        elif p == "task_position":
            if x is None:
                _missing(ax, "Task position", note or "no task x in this log")
            else:
                labels = list(task_labels or ("xyz" if x.reshape(len(t), -1).shape[1] == 3 else [])) or None
                plot_task_position(ax, t, x, xd, labels=labels)
        elif p == "joint_torques":
            tau = log_field(log, "tau")
            if tau is None:
                _missing(ax, "Joint torques", note or "no torques in this log")
            else:
                plot_joint_torques(ax, t, tau, names=joint_names)
        elif p == "joint_positions":
            q = log_field(log, "q")
            if q is None:
                _missing(ax, "Joint positions", note or "no q in this log")
            else:
                plot_joint_positions(ax, t, q, names=joint_names)
        elif p == "contact_force":
            plot_contact_force(ax, t, f)
        else:
            raise ValueError(f"unknown panel {p!r}")
    if title:
        fig.suptitle(title)
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig
