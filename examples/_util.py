"""Shared helpers of the examples: the command line, the analytic solution of
the decoupled closed loop, and optional figures."""

import argparse
import math

import numpy as np


def parse_args(doc):
    """--quick (shorter runs, for the tests) and --plot (write a PNG figure)."""
    p = argparse.ArgumentParser(description=doc.strip().splitlines()[0])
    p.add_argument("--quick", action="store_true", help="shorter simulations (used by the tests)")
    p.add_argument("--plot", action="store_true", help="write a figure NAME.png next to the script (needs matplotlib)")
    return p.parse_args()


def second_order(kp, kv, e0, ed0, t):
    """ε(t) solving ε̈ + kv ε̇ + kp ε = 0 with ε(0) = e0, ε̇(0) = ed0 (any damping)."""
    t = np.asarray(t, dtype=float)
    disc = kv * kv - 4.0 * kp
    if abs(disc) < 1e-12 * max(1.0, kv * kv):  # critically damped: s = −kv/2 (double root)
        s = -kv / 2.0
        return (e0 + (ed0 - s * e0) * t) * np.exp(s * t)
    if disc < 0.0:  # underdamped
        sig, wd = -kv / 2.0, math.sqrt(-disc) / 2.0
        return np.exp(sig * t) * (e0 * np.cos(wd * t) + (ed0 - sig * e0) / wd * np.sin(wd * t))
    r = math.sqrt(disc) / 2.0  # overdamped: two real roots
    s1, s2 = -kv / 2.0 + r, -kv / 2.0 - r
    c1 = (ed0 - s2 * e0) / (s1 - s2)
    return c1 * np.exp(s1 * t) + (e0 - c1) * np.exp(s2 * t)


def cross2(a, b):
    """z component of the cross product of planar vectors (rows of b may be stacked)."""
    return a[0] * b[..., 1] - a[1] * b[..., 0]


def figure(path, curves, xlabel, ylabel, title):
    """Plots [(t, y, label), ...] into path (only called with --plot)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for t, y, label in curves:
        ax.plot(t, y, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"figure written: {path}")
