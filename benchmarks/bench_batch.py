"""Batches against a Python loop, and the per-call overhead, in one run.

    python benchmarks/bench_batch.py [--rounds 7] [--n 10000] [--out-arg]

For each robot (Panda; Talos with a free-flyer) and call (frame Jacobian, mass
matrix): a batch of n states (`robot.jacobian(Q, frame)`) against the Python
loop of single calls over the same states, interleaved A B / B A over rounds;
prints the ratio loop / batch per round (median and range). With `--out-arg`
the batch also runs with a preallocated `out=` array (reused over rounds).
The CPU ratio (the process's user + system time of the loop over the batch's) is
the batch's efficiency per state; the wall ratio also counts how many cores the
batch got (printed: CPU time / wall time; on a machine shared by other sessions
the scheduler gives the process a share, and a batch's threads split it).
Then the time of one small call (`frame_pose`, `gravity`, `nv`) in ns, the
median of many blocks. The machine is shared: read the ranges, not one number.
"""

import argparse
import os
import resource
import statistics
import time

import numpy as np

import opspace

ROBOTS = {
    "panda": ("panda_description/urdf/panda.urdf", False, "panda_hand_tcp"),
    "talos": ("talos_data/robots/talos_reduced.urdf", True, "arm_left_7_link"),
}


def find_urdf(rel):
    """An example-robot-data URDF (a cmeel package: the data under cmeel.prefix)."""
    import sysconfig

    for key in ("purelib", "platlib"):
        path = os.path.join(sysconfig.get_paths()[key], "cmeel.prefix", "share", "example-robot-data", "robots", rel)
        if os.path.exists(path):
            return path
    raise FileNotFoundError(rel)


def timed(f):
    """(wall ns, CPU ns of the process: user + system, all threads)."""
    u0, t0 = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter_ns()
    f()
    t1, u1 = time.perf_counter_ns(), resource.getrusage(resource.RUSAGE_SELF)
    return t1 - t0, 1e9 * (u1.ru_utime - u0.ru_utime + u1.ru_stime - u0.ru_stime)


def batch_rows(n, rounds, with_out):
    for name, (rel, ff, frame) in ROBOTS.items():
        robot = opspace.Robot.from_urdf(find_urdf(rel), floating_base=ff)
        Q = robot.random_configuration(seed=1, n=n)
        qs = list(Q)
        cases = [("frame Jacobian", lambda Q=Q, **k: robot.jacobian(Q, frame, **k), lambda: [robot.jacobian(q, frame) for q in qs],
                  (n, 6, robot.nv)),
                 ("mass matrix", lambda Q=Q, **k: robot.mass_matrix(Q, **k), lambda: [robot.mass_matrix(q) for q in qs],
                  (n, robot.nv, robot.nv))]
        for label, fb, fl, shape in cases:
            out = np.empty(shape)
            ratios, ratios_out, cpu, cpu_out, tb, tl, share = [], [], [], [], [], [], []
            for r in range(rounds):
                order = [("b", lambda: fb()), ("l", fl)] + ([("o", lambda: fb(out=out))] if with_out else [])
                if r % 2:
                    order.reverse()
                t = {k: timed(f) for k, f in order}
                ratios.append(t["l"][0] / t["b"][0])
                cpu.append(t["l"][1] / t["b"][1])
                share.append(t["b"][1] / t["b"][0])
                tb.append(t["b"][0] / n)
                tl.append(t["l"][0] / n)
                if with_out:
                    ratios_out.append(t["l"][0] / t["o"][0])
                    cpu_out.append(t["l"][1] / t["o"][1])
            rng = lambda x: f"{statistics.median(x):5.2f} ({min(x):.2f}-{max(x):.2f})"  # noqa: E731
            line = (f"{name:6s} {label:15s} batch {statistics.median(tb):7.0f} ns/state, loop {statistics.median(tl):7.0f}; "
                    f"loop/batch wall {rng(ratios)}, CPU {rng(cpu)}")
            if with_out:
                line += f"; out= wall {rng(ratios_out)}, CPU {rng(cpu_out)}"
            line += f"; cores the batch got {statistics.median(share):.2f}"
            print(line, flush=True)


def per_call(rounds):
    robot = opspace.models.load("panda")
    q = robot.random_configuration(seed=2)
    cases = [("frame_pose(q, 'ee')", lambda: robot.frame_pose(q, "ee")), ("gravity(q)", lambda: robot.gravity(q)),
             ("nv", lambda: robot.nv)]
    for label, f in cases:
        blocks = []
        for _ in range(max(rounds, 5) * 5):
            t0 = time.perf_counter_ns()
            for _ in range(2000):
                f()
            blocks.append((time.perf_counter_ns() - t0) / 2000)
        print(f"per call {label:22s} {statistics.median(blocks):7.0f} ns (q20 {sorted(blocks)[len(blocks) // 5]:.0f})", flush=True)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--out-arg", action="store_true", help="also time the batch with a preallocated out=")
    ap.add_argument("--skip-batch", action="store_true")
    a = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores")
    if not a.skip_batch:
        batch_rows(a.n, a.rounds, a.out_arg)
    per_call(a.rounds)
