#!/usr/bin/env python3
"""Side-by-side speed of opspace and Pinocchio, in one run, on the same models and states.

    python benchmarks/run_all.py [--rounds 5] [--budget 0.15] [--robots panda,talos]
                                 [--skip-cpp] [--skip-python] [--instructions] [--out FILE]

What it runs (see benchmarks/RESULTS.md for the last results and how to read them):

1. Rust vs C++. Builds benchmarks/pinocchio_cpp (build.sh: Pinocchio 4.1 from the `pin`
   wheel, header-only and shipped-library builds) and the opspace bench binary
   crates/opspace/benches/compare.rs (`cargo bench --no-run`, the release profile).
   Both load the same example-robot-data URDF (Talos with a free-flyer root) and read the
   same fixed states (written here, converted between the two layouts), and time the
   same operations with the same harness. Rows are measured interleaved: for each round,
   robot and operation, each implementation runs in turn (the order rotates every
   round), so that the load of the shared machine hits all columns alike; a cell is the
   median over rounds of each run's median per-call time.
   With --instructions, also counts instructions per call under
   `valgrind --tool=callgrind` (independent of the machine's load).
2. Python. In this process, opspace's Python API against pin's, per call, alternating
   A B A B in blocks, medians; a batch of 10,000 states against a Python loop; and one
   operational-space control tick built from each.

Prints one table with ratios opspace / Pinocchio (< 1: opspace is faster) and writes
benchmarks/RESULTS.md (machine, date, flags, numbers). Speed is never asserted.
"""

import argparse
import datetime
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import sysconfig
import tempfile
import time

# One BLAS thread: a control tick is single-threaded, and on a loaded 2-core machine
# OpenBLAS's spinning worker threads make numpy's small inverses erratic.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from _harness import harness as H  # noqa: E402  (python/opspace/bench.py: the Python rows)
from _harness import opspace  # noqa: E402  (the opspace the harness runs)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CPP_DIR = os.path.join(HERE, "pinocchio_cpp")
CPP_BUILD = os.path.join(CPP_DIR, "build")

# Robot, URDF (relative to example-robot-data's robots/), free-flyer root, task frame: the
# harness's (python/opspace/bench.py), which the Python rows share.
ROBOTS = H.ROBOTS
OPS = ["fk", "fk_jac", "rnea", "crba", "aba", "gravity", "lambda", "step"]
OP_LABEL = {
    "fk": "forward kinematics",
    "fk_jac": "FK + frame Jacobian",
    "rnea": "RNEA (inverse dynamics)",
    "crba": "CRBA (A, symmetric)",
    "aba": "ABA (forward dynamics)",
    "gravity": "gravity g(q)",
    "lambda": "Λ route",
    "step": "simulator step (1 ms, semi-implicit Euler)",
}
# The operations each peer computes (Pinocchio has no simulator).
PIN_OPS = [op for op in OPS if op != "step"]
# Rust-only operations of the bench binary, for profiles (--only tick): the control tick.
IMPL_OPS = {"pin_hdr": PIN_OPS, "pin_lib": PIN_OPS}
PIN_IMPLS = ("pin_hdr", "pin_lib")
MJ_DIR = os.path.join(HERE, "mujoco_c")
MJ_BUILD = os.path.join(MJ_DIR, "build")
# Pinocchio 4.1 C++ times on this machine named by the issues (µs), for reference.
ISSUE_REF = {
    ("panda", "fk"): 0.26,
    ("panda", "fk_jac"): 0.35,
    ("panda", "rnea"): 0.83,
    ("panda", "crba"): 0.56,
    ("panda", "aba"): 1.6,
    ("panda", "lambda"): 2.2,
    ("talos", "rnea"): 5.5,
    ("talos", "crba"): 4.1,
    ("talos", "aba"): 10.9,
}
NSTATES = H.NSTATES


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def erd_robots_dir():
    d = H.erd_robots_dir()
    if d is None:
        sys.exit("example-robot-data is not installed (pip install example-robot-data)")
    return d


# ---------------------------------------------------------------- builds


def niced(cmd):
    """A build command under `nice -n $BENCH_NICE` (default 10): builds yield the CPU to whatever
    else runs on a shared machine; the timed runs are never niced."""
    n = os.environ.get("BENCH_NICE", "10")
    return ["nice", "-n", n] + cmd if shutil.which("nice") and n != "0" else cmd


def build_native(src_dir, build_dir, sources, names, what, force=False):
    """Builds the binaries `names` of src_dir/build.sh into build_dir unless they were built
    from the same sources (build.sh records a hash of its sources); the Python that runs this
    script is the one whose packages (pin, mujoco) they are built against. Returns their paths
    and the compiler flags."""
    import hashlib

    bins = [os.path.join(build_dir, b) for b in names]
    h = hashlib.sha256()
    for f in sources:
        h.update(open(os.path.join(src_dir, f), "rb").read())
    stamp = os.path.join(build_dir, "SOURCE_HASH")
    built = open(stamp).read().strip() if os.path.exists(stamp) else None
    if force or built != h.hexdigest() or not all(os.path.exists(b) for b in bins):
        log(f"building the {what} benchmark ...")
        env = dict(os.environ, PYTHON=sys.executable)
        subprocess.run(niced(["bash", os.path.join(src_dir, "build.sh"), build_dir]), check=True, env=env)
    fl = os.path.join(build_dir, "FLAGS")
    return bins, (open(fl).read().strip() if os.path.exists(fl) else "?")


def build_cpp(force=False):
    bins, flags = build_native(CPP_DIR, CPP_BUILD, ("bench.cpp", "build.sh"), ("bench_hdr", "bench_lib"),
                               "Pinocchio C++ (a few minutes)", force)
    return {"pin_hdr": bins[0], "pin_lib": bins[1]}, flags


def build_mujoco(force=False):
    bins, _ = build_native(MJ_DIR, MJ_BUILD, ("bench.c", "build.sh"), ("bench_mj",), "MuJoCo C", force)
    return {"mujoco": bins[0]}


def build_rust():
    log("building the opspace bench binary (cargo bench --no-run --bench compare) ...")
    out = subprocess.run(
        niced(["cargo", "bench", "-p", "opspace", "--bench", "compare", "--no-run", "--message-format=json"]),
        cwd=ROOT, check=True, stdout=subprocess.PIPE, text=True,
    ).stdout
    exe = None
    for line in out.splitlines():
        try:
            msg = json.loads(line)
        except ValueError:
            continue
        if msg.get("reason") == "compiler-artifact" and msg.get("target", {}).get("name") == "compare" and msg.get("executable"):
            exe = msg["executable"]
    if not exe:
        sys.exit("could not find the compare bench executable in cargo's output")
    return exe


# ---------------------------------------------------------------- states


def write_states(path, Q, V, A, T):
    with open(path, "w") as f:
        f.write(f"{len(Q)} {len(Q[0])} {len(V[0])}\n")
        for row in zip(Q, V, A, T):
            f.write(" ".join(repr(float(x)) for x in np.concatenate(row)) + "\n")


# ---------------------------------------------------------------- native runs


def run_native(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()}")
    return json.loads(r.stdout)


def native_commands(impls, robot_args):
    """impl -> base command (URDF, frame, states file) for one robot."""
    urdf, ff, frame, pin_file, ops_file, mj_xml, mj_file = robot_args
    cmds = {}
    for name, exe in impls.items():
        if name == "rust" or name.startswith("base"):
            cmds[name] = [exe, "--urdf", urdf] + (["--free-flyer"] if ff else []) + ["--frame", frame, "--inputs", ops_file]
        elif name == "mujoco":
            if mj_xml:
                cmds[name] = [exe, mj_xml, "--site", "task", "--inputs", mj_file]
        else:
            cmds[name] = [exe, urdf] + (["--free-flyer"] if ff else []) + ["--frame", frame, "--inputs", pin_file]
    return cmds


def op_args(impl, op):
    # Pinocchio's crba and aba are timed in both conventions; the faster counts.
    if impl in PIN_IMPLS and op in ("crba", "aba"):
        return f"{op},{op}_local"
    return op


def op_value(impl, op, res, key="median_ns"):
    r = res["results"]
    if impl in PIN_IMPLS and op in ("crba", "aba"):
        return min(r[op][key], r[op + "_local"][key]), ("world" if r[op][key] <= r[op + "_local"][key] else "local")
    return r[op][key], None


def native_rounds(impls, robots_args, rounds, budget):
    """times[robot][op][impl] = list of per-round medians (ns); conv[robot][op][impl] = conventions."""
    times, conv = {}, {}
    order = list(impls)
    for r in range(rounds):
        for robot, args in robots_args.items():
            cmds = native_commands(impls, args)
            for op in OPS:
                seq = order[r % len(order):] + order[: r % len(order)]
                for impl in seq:
                    if impl not in cmds or op not in IMPL_OPS.get(impl, OPS):
                        continue
                    res = run_native(cmds[impl] + ["--budget", str(budget), "--only", op_args(impl, op)])
                    if op not in res["results"]:
                        continue  # an operation that a --baseline-rust binary of an older commit lacks
                    v, c = op_value(impl, op, res)
                    times.setdefault(robot, {}).setdefault(op, {}).setdefault(impl, []).append(v)
                    if c:
                        conv.setdefault(robot, {}).setdefault(op, {}).setdefault(impl, []).append(c)
        log(f"  round {r + 1}/{rounds} done")
    return times, conv


def instruction_counts(impls, robots_args, n=2000):
    """Instructions per call under callgrind (only inside bench_run_iters)."""
    if not shutil.which("valgrind"):
        log("valgrind not found: no instruction counts")
        return {}
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for robot, args in robots_args.items():
            cmds = native_commands(impls, args)
            for op in OPS:
                for impl, cmd in cmds.items():
                    if op not in IMPL_OPS.get(impl, OPS):
                        continue
                    counts = []
                    subops = op_args(impl, op).split(",")
                    for sub in subops:
                        cg = os.path.join(tmp, "cg.out")
                        run = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}", "--toggle-collect=*bench_run_iters*"]
                        r = subprocess.run(run + cmd + ["--only", sub, "--iters", str(n)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                        if r.returncode != 0:
                            raise RuntimeError(f"callgrind run failed: {r.stderr[-2000:]}")
                        total = None
                        for line in open(cg):
                            if line.startswith("summary:") or line.startswith("totals:"):
                                total = int(line.split()[1])
                        counts.append(total / n)
                    out.setdefault(robot, {}).setdefault(op, {})[impl] = min(counts)
            log(f"  instruction counts for {robot} done")
    return out


# ---------------------------------------------------------------- Python level


# ---------------------------------------------------------------- report


def _version(module):
    try:
        return __import__(module).__version__
    except ImportError:
        return "?"


def machine_info():
    cpu = "?"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass

    def ver(cmd):
        try:
            return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True).stdout.splitlines()[0]
        except (OSError, IndexError):
            return "?"

    import pinocchio
    from importlib import metadata

    try:
        erd = metadata.version("example-robot-data")
    except metadata.PackageNotFoundError:
        erd = "?"
    return {
        "erd": erd,
        "date": datetime.datetime.now().strftime("%Y-%m-%d %H:%M"),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "kernel": platform.release(),
        "load": os.getloadavg(),
        "rustc": ver(["rustc", "--version"]),
        "gxx": ver(["g++", "--version"]),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pinocchio": pinocchio.__version__,
        "mujoco": _version("mujoco"),
    }


def us(ns):
    return "—" if ns is None else f"{ns / 1000:.3f}"


def ratio(a, b):
    return "—" if a is None or b is None else f"{a / b:.2f}"


def round_ratios(t, a, peers):
    """The ratio a / (the fastest of `peers`) of each round in which both ran."""
    rr = []
    for k in range(len(t.get(a, []))):
        pk = [t[x][k] for x in peers if x in t and k < len(t[x])]
        if pk:
            rr.append(t[a][k] / min(pk))
    return rr


def ratio_cell(rr):
    return f"**{statistics.median(rr):.2f}** ({min(rr):.2f}–{max(rr):.2f})" if rr else "—"


def report(info, flags, times, conv, instr, py_rows, batch_rows, tick_rows, rounds, budget, load_end):
    L = []
    L.append("# opspace vs Pinocchio: measured side by side\n")
    L.append("Written by `python benchmarks/run_all.py` (do not edit by hand; rerun it).\n")
    L.append(f"- Date: {info['date']}; machine: {info['cpu']}, {info['cores']} cores, Linux {info['kernel']}.")
    L.append(f"- The machine is shared: other jobs (builds and tests of other agents) ran during the "
             f"measurement; load average {info['load'][0]:.1f} at the start, {load_end[0]:.1f} at the end on "
             f"{info['cores']} cores. Absolute times are therefore inflated and noisy; the ratios are the "
             "meaningful numbers, because every row is measured interleaved (each round runs the "
             "implementations in turn, the order rotating, and a cell is the median over "
             f"{rounds} rounds of each run's median over ~{budget} s of 0.5 ms samples).")
    L.append(f"- Toolchains: {info['rustc']}; {info['gxx']}; Python {info['python']}, numpy {info['numpy']}, "
             f"Pinocchio {info['pinocchio']} (PyPI `pin`), Eigen 3.4.0 (Debian).")
    L.append(f"- Flags: opspace: cargo's release profile (opt-level 3, codegen-units 1, thin LTO), no "
             f"target-cpu (baseline x86-64). Pinocchio C++: g++ `{flags}` (no -march=native, to match rustc), "
             "two builds of the same source: *hdr* compiles Pinocchio's templates here; *lib* uses the "
             "explicit instantiations of the shipped libpinocchio_default.so (GCC 14, baseline x86-64) where "
             "their signature matches (RNEA, CRBA, ABA, gravity; FK and the frame Jacobian are inlined from "
             "the headers in both builds). The ratio is against the faster of the two builds.")
    L.append(f"- Inputs: {NSTATES} fixed random states per robot (seed 0; q within limits, v, q̈, Γ in [-1, 1]), "
             "the same for both libraries (converted between the layouts), each call on the next state.")
    L.append(f"- Models: example-robot-data {info['erd']} URDFs: Panda (panda.urdf, nq = nv = 9 with the two finger "
             "joints; task frame panda_hand_tcp) and Talos (talos_reduced.urdf with a free-flyer, nq = 39, "
             "nv = 38; task frame arm_left_7_link).\n")

    if times:  # (none with --python-only)
        L.append("## Rust core vs Pinocchio C++ (µs per call, median)\n")
        hdr = ("| robot | operation | opspace Rust | Pinocchio hdr | Pinocchio lib | ratio opspace/Pinocchio | MuJoCo | "
               "ratio opspace/MuJoCo | issue's Pinocchio ref |")
        if instr:
            hdr += " instr. opspace | instr. Pinocchio | instr. ratio | instr. MuJoCo | instr. ratio MuJoCo |"
        L.append(hdr)
        L.append("|" + "---|" * (hdr.count("|") - 1))
        slower = []
        for robot in times:
            for op in OPS:
                t = times[robot].get(op, {})
                med = {k: statistics.median(v) for k, v in t.items()}
                pins = [med[k] for k in ("pin_hdr", "pin_lib") if k in med]
                best = min(pins) if pins else None
                ref = ISSUE_REF.get((robot, op))
                label = OP_LABEL[op]
                c = conv.get(robot, {}).get(op, {})
                if c:
                    convs = sorted({x for v in c.values() for x in v})
                    label += f" (Pinocchio {'/'.join(convs)} conv.)"
                # the ratio of each round (its runs were next to each other in time), then their median
                rr = round_ratios(t, "rust", PIN_IMPLS)
                rm = round_ratios(t, "rust", ("mujoco",))
                rcell, mcell = ratio_cell(rr), ratio_cell(rm)
                if rr and statistics.median(rr) > 1.0:
                    slower.append((robot, OP_LABEL[op], statistics.median(rr)))
                row = (f"| {robot} | {label} | {us(med.get('rust'))} | {us(med.get('pin_hdr'))} | {us(med.get('pin_lib'))} | "
                       f"{rcell} | {us(med.get('mujoco'))} | {mcell} | {ref if ref else ''} |")
                if instr:
                    ic = instr.get(robot, {}).get(op, {})
                    ipin = min([ic[k] for k in ("pin_hdr", "pin_lib") if k in ic], default=None)
                    ir, imj = ic.get("rust"), ic.get("mujoco")
                    row += (f" {'' if ir is None else f'{ir:.0f}'} | {'' if ipin is None else f'{ipin:.0f}'} | {ratio(ir, ipin)} |"
                            f" {'' if imj is None else f'{imj:.0f}'} | {ratio(ir, imj)} |")
                L.append(row)
        L.append("")
        L.append("Operations: *forward kinematics* = every body's world pose; *FK + frame Jacobian* = the 6 × nv "
                 "Jacobian of the task frame's origin in world axes from q (Pinocchio: computeFrameJacobian with "
                 "LOCAL_WORLD_ALIGNED, which runs its own forward pass over the frame's support only); *CRBA* = "
                 "A(q) full and symmetric (Pinocchio's upper triangle copied down); *Λ route* = Λ of the task "
                 "frame from q (Pinocchio: computeMinverse + computeFrameJacobian + J A⁻¹ Jᵀ + Cholesky + Λ "
                 "from it; opspace: CRBA + sparse LTDL factor + frame Jacobian + lambda_inverse, "
                 "Λ⁻¹ = (J L⁻¹) D⁻¹ (J L⁻¹)ᵀ, + invert_lambda, 6 × 6 Cholesky and Λ). Pinocchio's CRBA and ABA are timed in both its LOCAL and WORLD conventions "
                 "and the faster is used. The ratio is the median over rounds of each round's ratio (opspace / the "
                 "faster Pinocchio build of that round), with the range over rounds in brackets: a range that "
                 "straddles 1 means the two are not distinguishable on this machine. Instruction counts "
                 "(callgrind, per call, load-independent) count a `rep stosb` memset or `rep movsb` copy once "
                 "per byte (opspace's CRBA writes only A's non-zero pattern; its zeros are written once, "
                 "at set-up).\n")
        L.append("MuJoCo column (benchmarks/mujoco_c/bench.c, the `mujoco` wheel's libmujoco, "
                 f"MuJoCo {info.get('mujoco', '?')}): the same URDF compiled by MuJoCo's URDF parser (meshes dropped, static "
                 "bodies fused, a site at the task frame, a free joint for Talos; no damping, friction loss or "
                 "equality constraint, as in the other two), the same states (a free joint's linear velocity "
                 "rotated to world axes); its joint-joint block of A is checked against Pinocchio's before timing. "
                 "Each row runs the pipeline stages its quantity needs from q: *FK* mj_kinematics; *FK + frame "
                 "Jacobian* + mj_comPos + mj_jacSite; *RNEA* mj_kinematics, mj_comPos, mj_comVel, mj_rne(q̈); "
                 "*CRBA* mj_kinematics, mj_comPos, mj_crb, mj_fullM; *ABA* (q̈ from Γ, MuJoCo's way: CRBA, "
                 "mj_factorM, mj_rne bias, mj_solveM); *gravity* mj_rne at q̇ = 0; *Λ route* CRBA, "
                 "mj_factorM, mj_jacSite, mj_solveM2 (Y = D^-½ L^-ᵀ Jᵀ), Λ⁻¹ = YᵀY, mju_cholFactor, Λ; "
                 "*simulator step* qfrc_applied = Γ, mj_step (1 ms, Euler), against opspace's Simulator::step "
                 "(semi-implicit Euler over ABA, a constant-Γ controller; Pinocchio has no simulator).\n")
        if slower:
            L.append("Rows where opspace's median ratio is above 1: " + "; ".join(f"{r} {o} ({x:.2f})" for r, o, x in slower)
                     + ". See benchmarks/PROFILE.md for where the time goes.\n")
        else:
            L.append("opspace's median ratio is at or below 1 on every row.\n")

    if py_rows:
        L.append("## Python API, per call (µs: 20th percentile over alternating blocks of ~0.5 ms)\n")
        L.append("Ratio: median over adjacent block pairs (their quartiles in brackets).\n")
        L.append("| robot | call | opspace | pin | ratio opspace/pin | what pin runs |")
        L.append("|---|---|---|---|---|---|")
        for robot, label, ta, tb, rr, note, _ in py_rows + tick_rows:
            rc = f"**{rr[0]:.2f}** ({rr[1]:.2f}–{rr[2]:.2f})" if rr else "—"
            L.append(f"| {robot} | {label} | {us(ta)} | {us(tb)} | {rc} | {note} |")
        L.append("")
    if batch_rows:
        L.append("## Python, a batch of 10,000 states (µs per state)\n")
        L.append(f"| robot | call | opspace batch ({info['cores']} cores) | opspace Python loop | pin Python loop | loop / batch | pin loop / batch |")
        L.append("|---|---|---|---|---|---|---|")
        for robot, label, tb_, tl_, tp_ in batch_rows:
            L.append(f"| {robot} | {label} | {us(tb_)} | {us(tl_)} | {us(tp_)} | {tl_ / tb_:.2f} | {tp_ / tb_:.2f} |")
        L.append("")
    return "\n".join(L)


def python_before_after(robots_states, reps, base_python, rounds, tmp):
    """The Python rows of this interpreter's opspace ("after") and of `base_python`'s
    ("before"), each in its own subprocess, in turn (the order alternating), `rounds` times.
    Returns {"after": [rows, ...], "before": [rows, ...]} (rows as python_level returns them)."""
    import pickle

    st = os.path.join(tmp, "states.pickle")
    with open(st, "wb") as f:
        pickle.dump((robots_states, reps), f)
    out = {"after": [], "before": []}
    for r in range(rounds):
        seq = [("after", sys.executable), ("before", base_python)]
        for which, py in seq if r % 2 == 0 else seq[::-1]:
            res = os.path.join(tmp, f"py_{which}_{r}.json")
            log(f"Python rows, round {r + 1}/{rounds}: {which} ({py}) ...")
            subprocess.run([py, os.path.abspath(__file__), "--python-rows", st, res], check=True)
            out[which].append(json.load(open(res)))
    return out


def before_after_report(times, py_ab, baselines=None):
    """The before/after tables: each baseline binary ("base", "base2", ...: `baselines` maps
    them to their labels) against this build ("rust"), each as a ratio to the fastest
    Pinocchio build of the same round, and their quotient; the Python rows of both
    interpreters as ratios to pin."""
    L = []
    labels = dict(baselines or {"base": "the baseline"})
    pairs = [(b, "rust", f"before = {label}, after = this build") for b, label in labels.items()]
    # with several baselines, also each later one against the first (e.g. an older commit
    # against main: main's own before/after)
    names = list(labels)
    pairs += [(b, names[0], f"before = {labels[b]}, after = {labels[names[0]]}") for b in names[1:]]
    for before, after, title in pairs:
        if not any(before in times[r].get(op, {}) for r in times for op in OPS):
            continue
        L.append(f"\n## Before / after: Rust core, {title} (ratio to the fastest Pinocchio build of the same round)\n")
        L.append("| robot | operation | before / Pinocchio | after / Pinocchio | after / before | before / MuJoCo | after / MuJoCo |")
        L.append("|---|---|---|---|---|---|---|")
        for robot in times:
            for op in OPS:
                t = times[robot].get(op, {})
                if before not in t or after not in t:
                    continue
                cells = [ratio_cell(round_ratios(t, before, PIN_IMPLS)), ratio_cell(round_ratios(t, after, PIN_IMPLS)),
                         ratio_cell(round_ratios(t, after, (before,))), ratio_cell(round_ratios(t, before, ("mujoco",))),
                         ratio_cell(round_ratios(t, after, ("mujoco",)))]
                L.append(f"| {robot} | {OP_LABEL[op]} | " + " | ".join(cells) + " |")
    if py_ab:
        L.append("\n## Before / after: Python API (ratio opspace / pin, median over subprocess rounds)\n")
        L.append("| robot | call | before / pin | after / pin | after / before |")
        L.append("|---|---|---|---|---|")

        def collect(runs, rows_of, value):
            """(robot, label) -> the values of that row over the subprocess rounds."""
            acc = {}
            for run in runs:
                for row in rows_of(run):
                    x = value(row)
                    if x is not None:
                        acc.setdefault((row[0], row[1]), []).append(x)
            return acc

        def per_row(runs):
            return collect(runs, lambda run: run[0] + run[2], lambda row: row[4][0] if row[4] else None)

        bef, aft = per_row(py_ab["before"]), per_row(py_ab["after"])
        for key in aft:
            b, a = bef.get(key), aft[key]
            mb, ma = (statistics.median(b) if b else None), statistics.median(a)
            cb = "—" if not b else f"{mb:.2f} ({min(b):.2f}–{max(b):.2f})"
            L.append(f"| {key[0]} | {key[1]} | {cb} | {ma:.2f} ({min(a):.2f}–{max(a):.2f}) | {ratio(ma, mb)} |")
        L.append("\n## Before / after: a batch of 10,000 states (Python loop / batch, median over rounds)\n")
        L.append("| robot | call | before | after |")
        L.append("|---|---|---|---|")

        def per_batch(runs):
            return collect(runs, lambda run: run[1], lambda row: row[3] / row[2])

        bb, ab = per_batch(py_ab["before"]), per_batch(py_ab["after"])
        for key in ab:
            b = bb.get(key, [float("nan")])
            L.append(f"| {key[0]} | {key[1]} | {statistics.median(b):.2f} | {statistics.median(ab[key]):.2f} |")
    return "\n".join(L) + ("\n" if L else "")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--budget", type=float, default=0.15, help="seconds of samples per run")
    ap.add_argument("--robots", default="panda,talos")
    ap.add_argument("--skip-cpp", action="store_true", help="no C++ column (no build)")
    ap.add_argument("--skip-python", action="store_true")
    ap.add_argument("--python-only", action="store_true", help="only the Python rows (no native builds or runs)")
    ap.add_argument("--skip-mujoco", action="store_true", help="no MuJoCo column")
    ap.add_argument("--rebuild-cpp", action="store_true")
    ap.add_argument("--instructions", action="store_true", help="also count instructions with callgrind")
    ap.add_argument("--py-reps", type=int, default=101)
    ap.add_argument("--out", default=os.path.join(HERE, "RESULTS.md"))
    ap.add_argument("--json", default=None, help="also write the raw numbers here")
    ap.add_argument("--baseline-rust", action="append", default=[], metavar="EXE[=LABEL]",
                    help="a compare bench binary of another commit, run interleaved as one more column (before/after); "
                         "repeatable (one before/after table each; LABEL names it, e.g. a commit)")
    ap.add_argument("--baseline-python", default=None, metavar="PYTHON",
                    help="a Python whose opspace is another commit's: the Python rows run in subprocesses of both "
                         "interpreters in turn (--py-rounds times), and are reported before/after")
    ap.add_argument("--py-rounds", type=int, default=3)
    ap.add_argument("--rust", default=None, metavar="EXE", help="time this compare bench binary instead of building one")
    ap.add_argument("--python-rows", nargs=2, default=None, metavar=("STATES", "OUT"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.python_rows:  # a subprocess of --baseline-python: the Python rows only
        import pickle

        with open(args.python_rows[0], "rb") as f:
            robots_states, reps = pickle.load(f)
        rows = H.python_level(robots_states, reps)
        with open(args.python_rows[1], "w") as f:
            json.dump(rows, f)
        return

    info = machine_info()
    robots_dir = erd_robots_dir()
    robots = [r.strip() for r in args.robots.split(",") if r.strip()]
    impls = {}
    flags = "?"
    if args.python_only:
        args.skip_cpp = args.skip_mujoco = True
    if not args.skip_cpp:
        cpp, flags = build_cpp(args.rebuild_cpp)
        impls.update(cpp)
    if not args.python_only:
        impls["rust"] = os.path.abspath(args.rust) if args.rust else build_rust()
    baselines = {}
    for k, spec in enumerate(args.baseline_rust if not args.python_only else []):
        exe, _, label = spec.partition("=")
        name = "base" if k == 0 else f"base{k + 1}"
        impls[name] = os.path.abspath(exe)
        baselines[name] = label or exe
    if not args.skip_mujoco:
        try:
            import mujoco  # noqa: F401

            import mujoco_peer
        except ImportError:
            log("mujoco is not installed: no MuJoCo column (pip install mujoco)")
        else:
            impls.update(build_mujoco(args.rebuild_cpp))

    tmp = tempfile.mkdtemp(prefix="opspace_bench_")
    robots_args, robots_states = {}, {}
    for r in robots:
        rel, ff, frame = ROBOTS[r]
        urdf = os.path.join(robots_dir, rel)
        m = H.pin_model(urdf, ff)
        pst = H.pin_states(m, NSTATES)
        ost = H.opspace_states(opspace.Robot.from_urdf(urdf, floating_base=ff), m, *pst)
        robots_states[r] = (urdf, ff, frame, pst, ost)
        if args.python_only:
            continue
        desc = run_native([impls["rust"], "--urdf", urdf] + (["--free-flyer"] if ff else []) + ["--frame", frame, "--describe"])
        pf, of = os.path.join(tmp, f"{r}_pin.txt"), os.path.join(tmp, f"{r}_opspace.txt")
        write_states(pf, *pst)
        write_states(of, *ost)
        mj_xml = mj_file = None
        if "mujoco" in impls:
            floating = next((j["name"] for j in desc["joints"] if j["kind"] == "floating"), None)
            mjm, xml = mujoco_peer.compile_urdf(urdf, floating, frame)
            mst = mujoco_peer.to_mujoco(mjm, desc, *ost)
            err = mujoco_peer.check(mjm, m, pst[0][0], mst[0][0], ff)
            if not err < 1e-9:
                sys.exit(f"{r}: MuJoCo's mass matrix differs from Pinocchio's by {err:.1e} (relative): mis-compiled model")
            log(f"{r}: MuJoCo model nq = {mjm.nq}, nv = {mjm.nv}, {mjm.nbody} bodies; A agrees with Pinocchio's to {err:.0e}")
            mj_xml = mujoco_peer.write_model(os.path.join(tmp, f"{r}_mujoco.xml"), xml)
            mj_file = os.path.join(tmp, f"{r}_mujoco.txt")
            write_states(mj_file, *mst)
        robots_args[r] = (urdf, ff, frame, pf, of, mj_xml, mj_file)

    log(f"native rounds: {args.rounds} x {len(robots)} robots x {len(OPS)} operations x {len(impls)} implementations")
    times, conv = native_rounds(impls, robots_args, args.rounds, args.budget)
    instr = instruction_counts(impls, robots_args) if args.instructions else {}

    py_rows, batch_rows, tick_rows = [], [], []
    py_ab = None
    if not args.skip_python and args.baseline_python:
        py_ab = python_before_after(robots_states, args.py_reps, args.baseline_python, args.py_rounds, tmp)
    elif not args.skip_python:
        log("Python-level comparison ...")
        py_rows, batch_rows, tick_rows = H.python_level(robots_states, args.py_reps)

    text = report(info, flags, times, conv, instr, py_rows, batch_rows, tick_rows, args.rounds, args.budget, os.getloadavg())
    text += before_after_report(times, py_ab, baselines)
    print(text)
    with open(args.out, "w") as f:
        f.write(text + "\n")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"info": info, "times_ns": times, "instructions": instr, "python": py_rows, "batch": batch_rows, "tick": tick_rows}, f, indent=1)
    shutil.rmtree(tmp, ignore_errors=True)
    log(f"wrote {args.out}")


if __name__ == "__main__":
    main()
