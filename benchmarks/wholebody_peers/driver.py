"""Runs the shared Talos standing-and-reaching task (scene.py) on opspace, PlaCo and TSID,
each in its own virtual environment, interleaved in one run (``--rounds`` rounds of
opspace, PlaCo, TSID), and prints a table (the medians over the rounds) with the tick
ratios to opspace (the median of each round's ratio) and the load average.

    python benchmarks/wholebody_peers/driver.py [duration] [--rounds 3] \
        --opspace .venv/bin/python --placo /work/venv-placo/bin/python --tsid /work/venv-tsid/bin/python

A peer whose interpreter is missing is reported as such (never skipped silently). The
peers' environments (each pins its own Pinocchio):
    python3 -m venv /work/venv-placo && /work/venv-placo/bin/pip install placo mujoco
    python3 -m venv /work/venv-tsid && /work/venv-tsid/bin/pip install tsid==1.7.1 mujoco \
        pin==3.4.0 cmeel-urdfdom==4.0.1 cmeel-tinyxml2==10.0.0
(tsid 1.7.1's wheel links Pinocchio 3.4.0's libraries; see run_tsid.py).
"""
import argparse
import json
import os
import subprocess
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def erd_robots(python):
    """example-robot-data's robots folder as seen from the opspace interpreter (the
    peers' venvs need not install it)."""
    code = "import scene; print(scene.erd_root())"
    return subprocess.run([python, "-c", code], cwd=HERE, capture_output=True, text=True, check=True).stdout.strip()


def run(python, script, duration, env, extra=()):
    if not os.path.exists(python):
        return {"error": f"interpreter {python} not found"}
    p = subprocess.run([python, script, str(duration), *extra], cwd=HERE, capture_output=True, text=True, env=env)
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("{")]
    if p.returncode != 0 or not lines:
        return {"error": (p.stderr or p.stdout).strip().splitlines()[-1] if (p.stderr or p.stdout).strip() else f"exit {p.returncode}"}
    return json.loads(lines[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("duration", type=float, nargs="?", default=4.0)
    ap.add_argument("--opspace", default=sys.executable)
    ap.add_argument("--opspace-impl", default="rust")
    ap.add_argument("--placo", default="/work/venv-placo/bin/python")
    ap.add_argument("--tsid", default="/work/venv-tsid/bin/python")
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    # the runners run in this folder: interpreters given relative to the caller's
    for k in ("opspace", "placo", "tsid"):
        setattr(a, k, os.path.abspath(getattr(a, k)))
    env = dict(os.environ, EXAMPLE_ROBOT_DATA_ROBOTS=erd_robots(a.opspace))
    runs = {
        "opspace": (a.opspace, "run_opspace.py", ["--impl", a.opspace_impl]),
        "placo": (a.placo, "run_placo.py", []),
        "tsid": (a.tsid, "run_tsid.py", []),
    }
    rounds = {name: [] for name in runs}
    loads = [os.getloadavg()[0]]
    for _ in range(a.rounds):
        for name, (python, script, extra) in runs.items():
            rounds[name].append(run(python, script, a.duration, env, extra))
            loads.append(os.getloadavg()[0])
    res = {}
    for name, rs in rounds.items():
        ok = [r for r in rs if "error" not in r]
        res[name] = {k: float(statistics.median([r[k] for r in ok])) for k in ok[0] if isinstance(ok[0][k], (int, float))} if ok else rs[-1]
    ratios = {}
    for name in ("placo", "tsid"):
        pairs = [(o["tick_median_us"], r["tick_median_us"]) for o, r in zip(rounds["opspace"], rounds[name]) if "error" not in o and "error" not in r]
        if pairs:
            ratios[name] = [x / y for x, y in pairs]
    keys = ["tick_median_us", "tick_min_us", "hand_vs_ideal_pct", "hand_rms_mm_after_1s", "hand_max_mm_after_1s", "com_rms_mm", "com_max_mm", "base_height_dev_mm", "foot_slip_mm", "max_friction_ratio"]
    print(f"Talos standing and reaching, {a.duration:g} s after 1 s settling, MuJoCo dt 1 ms, μ 0.7; medians of {a.rounds} interleaved rounds")
    print(f"{'metric':24s}" + "".join(f"{k:>22s}" for k in res))
    for k in keys:
        row = f"{k:24s}"
        for name, r in res.items():
            row += f"{r[k]:22.3f}" if k in r else f"{'-':>22s}"
        print(row)
    for name in ("placo", "tsid"):
        if "error" in res[name]:
            print(f"{name}: {res[name]['error']}")
        elif name in ratios:
            rs = ratios[name]
            print(f"tick ratio opspace / {name}: median {statistics.median(rs):.3f} (rounds: {', '.join(f'{x:.3f}' for x in rs)})")
    if "error" in res["opspace"]:
        print(f"opspace: {res['opspace']['error']}")
    print(f"load average (1 min) during the run: {min(loads):.1f} to {max(loads):.1f} on {os.cpu_count()} cores")
    print(json.dumps(dict(res, ratios=ratios, loads=loads)))


if __name__ == "__main__":
    main()
