"""Joint-space dynamics from Python, opspace side by side with Pinocchio in one
run: RNEA, CRBA, ABA and g per call on Panda and Talos (example-robot-data
URDFs, the same files for both), and a batch of 10,000 states against a loop.

    python benchmarks/bench_dynamics.py [--n-batch 10000]

The Rust-level numbers are in `cargo bench -p opspace --bench dynamics`.
"""

import argparse
import os
import sys
import sysconfig
import time

import numpy as np

import opspace


def erd_root():
    for base in [sysconfig.get_paths()[k] for k in ("purelib", "platlib")] + sys.path:
        p = os.path.join(base, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(p):
            return p
    sys.exit("example-robot-data is not installed (pip install example-robot-data)")


ROBOTS = [("panda", "panda_description/urdf/panda.urdf", False), ("talos", "talos_data/robots/talos_reduced.urdf", True)]


def per_call_us(f, n=5000, repeat=7):
    """Best of `repeat` runs of n calls, in µs per call (the best run is the least disturbed)."""
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(n):
            f()
        best = min(best, (time.perf_counter() - t) / n)
    return best * 1e6


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-batch", type=int, default=10000)
    args = ap.parse_args()
    import pinocchio as pin

    root = erd_root()
    print(f"{'robot':8} {'algorithm':10} {'opspace µs':>11} {'pin µs':>8} {'ratio':>6}")
    for name, rel, floating in ROBOTS:
        path = os.path.join(root, rel)
        robot = opspace.Robot.from_urdf(path, floating_base=floating)
        model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()) if floating else pin.buildModelFromUrdf(path)
        data = model.createData()
        rng = np.random.default_rng(0)
        q, v, a = robot.random_configuration(seed=0), rng.normal(size=robot.nv), rng.normal(size=robot.nv)
        qp, vp, ap_ = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq)), rng.normal(size=model.nv), rng.normal(size=model.nv)
        if floating:
            qp[3:7] /= np.linalg.norm(qp[3:7])
        rows = [
            ("rnea", lambda: robot.inverse_dynamics(q, v, a), lambda: pin.rnea(model, data, qp, vp, ap_)),
            ("crba", lambda: robot.mass_matrix(q), lambda: pin.crba(model, data, qp)),
            ("aba", lambda: robot.forward_dynamics(q, v, a), lambda: pin.aba(model, data, qp, vp, ap_)),
            ("gravity", lambda: robot.gravity(q), lambda: pin.computeGeneralizedGravity(model, data, qp)),
        ]
        for alg, mine, theirs in rows:
            t1, t2 = per_call_us(mine), per_call_us(theirs)
            print(f"{name:8} {alg:10} {t1:11.2f} {t2:8.2f} {t1 / t2:6.2f}")
        n = args.n_batch
        Q = robot.random_configuration(seed=1, n=n)
        V, A = rng.normal(size=(n, robot.nv)), rng.normal(size=(n, robot.nv))
        robot.inverse_dynamics(Q[:64], V[:64], A[:64])  # start the thread pool
        t_batch = t_loop = float("inf")
        for _ in range(3):
            t = time.perf_counter()
            robot.inverse_dynamics(Q, V, A)
            t_batch = min(t_batch, time.perf_counter() - t)
            t = time.perf_counter()
            for k in range(n):
                robot.inverse_dynamics(Q[k], V[k], A[k])
            t_loop = min(t_loop, time.perf_counter() - t)
        print(f"{name:8} batch of {n} RNEA: {t_batch * 1e3:.1f} ms, loop {t_loop * 1e3:.1f} ms, speed-up {t_loop / t_batch:.1f}x "
              f"({os.cpu_count()} cores)")


if __name__ == "__main__":
    main()
