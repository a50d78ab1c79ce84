#!/usr/bin/env python3
"""Floating-point operation counts of the rows of benchmarks/run_all.py, from the models'
structure, for docs/performance.md (how far each measured time is from the machine's limit).

    python benchmarks/flops.py [--robots panda,talos] [--json FILE] [--times RUN_ALL_JSON] [--ghz 2.6]

With --times (the --json output of run_all.py), prints the markdown table of
docs/performance.md: each row's flops, the measured median time of every column, and the
time at this core's limits — 4 flops/cycle (two 2-wide SSE2 multiply-or-add units: the
baseline x86-64 code rustc and the C++ builds emit) and 32 flops/cycle (two 8-wide AVX-512 FMA
units) — at the nominal clock.

A flop is one double-precision add, subtract or multiply (a fused multiply-add counts two);
divisions, square roots and sin/cos are listed apart (`div`, `sqrt`, `sincos`), not in `flops`.
The counts are those of the algorithms as opspace writes them (world-axes spatial algebra at
the world origin, revolute joints about coordinate axes, placements with a general rotation
unless the URDF's is the identity), per moving joint, with these unit costs:

| operation | flops |
|---|---|
| R · Rot(axis, θ), coordinate axis (two columns rotated) | 18 |
| compose two rigid transforms (R₁R₂, R₁t₂ + t₁) | 63 |
| compose when the placement's rotation is the identity (o_R_p · Rot, o_R_p t + o_p) | 36 |
| world motion subspace column of a revolute joint (ω = R e_k: free; p × ω) | 9 |
| body inertia to world axes at the origin (c_w = R c + t; R I_c Rᵀ, symmetric; h = m c_w; I_o = I + m [c]ᵀ[c]) | 108 |
| spatial inertia · motion (world form: I_o ω + h × v, m v − h × ω) | 42 |
| spatial cross product (motion × motion or motion ×* force) | 30 |
| 6-vector dot / add | 11 / 6 |
| composite inertia add (10 numbers) | 10 |

with n moving joints (a floating base counts as 6 column operations where a column
operation is done per dof), nv dofs, d_k the number of ancestor dofs of dof k (the entries of
A's column k above the diagonal, the length of its λ chain). These are estimates of the
arithmetic the code performs (±15 %: small terms are rounded); the instruction counts of
PROFILE.md are the measured side.
"""

import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

FK_GENERAL, FK_IDENTITY, RJ = 63, 36, 18
S_COL, WORLD_INERTIA, I_APPLY, CROSS, DOT, ADD6, IC_ADD = 9, 108, 42, 30, 11, 6, 10


def structure(urdf, free_flyer, frame):
    """Moving joints, dofs, ancestor-dof counts d_k, identity-placement joints, the frame's
    support (joints, dofs), from Pinocchio's model of the URDF (the same tree as opspace's)."""
    import numpy as np
    import pinocchio as pin

    import run_all

    m = run_all.H.pin_model(urdf, free_flyer)
    fid = m.getFrameId(frame)
    jb = m.frames[fid].parentJoint
    depth = []
    ident = 0
    for j in range(1, m.njoints):
        anc = sum(m.joints[a].nv for a in m.supports[j][1:]) - m.joints[j].nv
        depth += [anc + k for k in range(m.joints[j].nv)]
        if np.allclose(m.jointPlacements[j].rotation, np.eye(3)) and m.joints[j].nv == 1:
            ident += 1
    sup = list(m.supports[jb][1:])
    return {
        "n": m.njoints - 1,
        "nv": m.nv,
        "floating": int(free_flyer),
        "depth": depth,
        "identity_placements": ident,
        "support_joints": len(sup),
        "support_dofs": sum(m.joints[a].nv for a in sup),
        "pin_model": m,
    }


def counts(s):
    """flops (and sincos) per row, from `structure`'s facts."""
    n, nv, depth = s["n"], s["nv"], s["depth"]
    ff = s["floating"]
    n1 = n - ff  # 1-dof joints
    sum_d = sum(depth)
    # FK: a revolute joint: Rot about its axis applied to the placement (18), compose (63);
    # a floating base: quaternion → R (~30) + compose (63).
    fk = n1 * (RJ + FK_GENERAL) + ff * (30 + FK_GENERAL)
    fk_identity = n1 * RJ + s["identity_placements"] * FK_IDENTITY + (n1 - s["identity_placements"]) * FK_GENERAL + ff * (30 + FK_GENERAL)
    sup_j, sup_v = s["support_joints"], s["support_dofs"]
    fk_sup = sup_j * (RJ + FK_GENERAL) + (30 if ff else 0)
    jac = sup_v * (3 + 9)  # lin = ω × (p − o_i), ω a column of R
    # RNEA: FK; per joint: S (9), v_i = v_λ + S q̇ (6 + 6), a_i = a_λ + S q̈ + v_i × S q̇ (6 + 6 + 30),
    # world inertia (108), f = I a + v ×* (I v) (42 + 42 + 30 + 6); backward: f_λ += f (6), τ = S·f (11).
    per_rnea = S_COL + 12 + 42 + WORLD_INERTIA + (I_APPLY * 2 + CROSS + ADD6) + ADD6 + DOT
    rnea = fk + n1 * per_rnea + ff * (per_rnea + 5 * (S_COL + DOT))
    # gravity (body axes, a purely linear −g carried down): a = Rᵀ a_λ (15), f = (c × m a, m a)
    # (12), backward f_λ += λX_i* f (48), τ = S·f (2 for a coordinate axis), per joint.
    gravity = fk + n * (15 + 12 + 48 + ADD6 + 2)
    # CRBA: FK, world inertia, S per dof; backward: per dof I^c S (42) and one dot per entry
    # on and above the diagonal (11 each), composite add.
    crba = fk + n * WORLD_INERTIA + nv * S_COL + nv * I_APPLY + (nv + sum_d) * DOT + n * IC_ADD
    # ABA (world form, 1-dof): FK + RNEA-like forward pass, articulated inertias (~ 6x6 sym
    # rank-1 updates: U = I^A S (42), D = S·U (11), I^A -= U Uᵀ/D (21 × 2), p^A ... (42 + 30)),
    # forward accelerations (S·a 11 + 6 + 6).
    aba = fk + n * (S_COL + 12 + 30 + WORLD_INERTIA + I_APPLY + CROSS + 6) + nv * (42 + 11 + 42 + 72 + 23) + n * 21
    # LTDL (sparse, RBDA Table 6.3): for each k, each ancestor i of k: one division, 2 flops per
    # ancestor j of i (and i itself).
    d_of = depth
    ltdl = 0
    for k in range(nv):
        # the λ chain of k: d_k ancestors with depths d_k − 1, d_k − 2, ... 0 along a chain
        for t in range(d_of[k]):
            ltdl += 2 * (t + 1)
    ltdl_div = sum_d
    # Λ route: CRBA + LTDL + J (from CRBA's poses) + Y = J L⁻¹ (6 rows, 2 flops per λ entry)
    # + Λ⁻¹ = Y D⁻¹ Yᵀ (21 entries × 2 nv + 6 nv) + 6 × 6 Cholesky (~ 2·6³/6 = 72) and Λ (~ 2·6³/3 = 144)
    lam = crba + ltdl + jac + 6 * 2 * sum_d + 21 * 2 * nv + 6 * nv + 72 + 144
    return {
        "fk": {"flops": fk, "flops_identity_placements": fk_identity, "sincos": n1},
        "fk_jac": {"flops": fk_sup + jac, "sincos": sup_j},
        "rnea": {"flops": rnea, "sincos": n1},
        "crba": {"flops": crba, "sincos": n1},
        "aba": {"flops": aba, "sincos": n1},
        "gravity": {"flops": gravity, "sincos": n1},
        "lambda": {"flops": lam, "div": ltdl_div + nv, "sincos": n1},
    }


def main():
    import run_all

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robots", default="panda,talos")
    ap.add_argument("--json", default=None)
    ap.add_argument("--times", default=None, help="run_all.py --json output: print the limit table")
    ap.add_argument("--ghz", type=float, default=2.6, help="the core's clock for the limits (nominal)")
    args = ap.parse_args()
    robots_dir = run_all.erd_robots_dir()
    out = {}
    for r in args.robots.split(","):
        rel, ff, frame = run_all.ROBOTS[r]
        s = structure(os.path.join(robots_dir, rel), ff, frame)
        c = counts(s)
        out[r] = {"n": s["n"], "nv": s["nv"], "sum_depth": sum(s["depth"]), "identity_placements": s["identity_placements"],
                  "support": [s["support_joints"], s["support_dofs"]], "rows": c}
        print(f"{r}: n = {s['n']} joints, nv = {s['nv']}, Σ d_k = {sum(s['depth'])}, "
              f"identity placements {s['identity_placements']}, frame support {s['support_joints']} joints / {s['support_dofs']} dofs")
        for op, v in c.items():
            print(f"  {op:8s} " + ", ".join(f"{k} {x}" for k, x in v.items()))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    if args.times:
        limit_table(out, json.load(open(args.times))["times_ns"], args.ghz)


def limit_table(fl, times, ghz):
    """Markdown: row, flops, measured µs (opspace, fastest Pinocchio, MuJoCo), the time of the
    flops at 4 and at 32 flops/cycle, and opspace's time as a multiple of each."""
    import statistics

    print("| robot | row | flops | opspace µs | Pinocchio µs | MuJoCo µs | limit µs at 4 / 32 flops/cycle | opspace / limit (4) | opspace / limit (32) | opspace GFLOP/s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r, info in fl.items():
        for op, c in info["rows"].items():
            t = {k: statistics.median(v) for k, v in times.get(r, {}).get(op, {}).items()}
            if "rust" not in t:
                continue
            pin = min([t[k] for k in ("pin_hdr", "pin_lib") if k in t], default=None)
            mj = t.get("mujoco")
            f = c["flops"]
            l4, l32 = f / (4 * ghz) / 1000, f / (32 * ghz) / 1000  # µs
            tr = t["rust"] / 1000
            fmt = lambda x: "—" if x is None else f"{x / 1000:.3f}"  # noqa: E731
            print(f"| {r} | {op} | {f} | {tr:.3f} | {fmt(pin)} | {fmt(mj)} | {l4:.3f} / {l32:.3f} | {tr / l4:.1f} | {tr / l32:.0f} | {f / (tr * 1000):.1f} |")


if __name__ == "__main__":
    main()
