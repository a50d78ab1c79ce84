"""opspace's inverse kinematics side by side with TRAC-IK (PyPI ``pytracik``) and the
classic Pinocchio CLIK loop (damped least squares), on the same URDF, base, tip and
targets, in one run.

Targets: the tip pose (6-D) at uniformly random joint configurations within the limits
(reachable by construction), ``--n`` per arm (default 1000), numpy seed fixed. Every
solver starts from the middle of the joint ranges. Every success is checked by forward
kinematics (opspace's FK of the returned q, the chain's joints in the URDF model), and the
q against the limits: a "success" whose FK misses the target by more than the checked
tolerance counts as a false success.

- opspace: ``robot.inverse_kinematics(T, tip, q0=mid)`` with its defaults (tolerance
  1e-9 m / 1e-9 rad, time budget 5 ms), one call per target, twice: with the budget on
  the solving thread's CPU clock (``budget_clock="cpu"``, the default) and on the wall
  clock (``budget_clock="wall"``).
- TRAC-IK: ``TracIK(base, tip, urdf)`` defaults: 5 ms timeout (wall clock, its only
  clock), epsilon 1e-5 (per twist component), solve type Speed, one call per target. It
  runs its two solvers (KDL Newton with random restarts, NLopt SQP) in two threads.
- Pinocchio CLIK: the loop of Pinocchio's documentation (inverse-kinematics example):
  e = log6(oMf⁻¹ oMdes), J = −Jlog6(e⁻¹)·J_local, v = −Jᵀ(JJᵀ + 1e-12 I)⁻¹e,
  q ← q ⊕ 0.1 v (here clamped into the limits), until ‖e‖ < 1e-5 or 1000 iterations,
  on the first ``--pin-n`` targets (it is pure Python and slow).

Position (3-D) targets: the tip position at as many other random configurations (numpy
seed + 1), through opspace (both clocks) and the same CLIK loop on the position rows
(e = p_des − p, the linear rows of the world-aligned frame Jacobian); not TRAC-IK:
pytracik's ``ik()`` takes no tolerance bounds (TRAC-IK's ``bounds`` twist, which frees
the rotation, is not exposed). The built-in PUMA 560 and Stanford arm (``--builtin``,
``opspace.models.load``, frame "ee") have no URDF: opspace alone, pose and position.

The solvers are interleaved: target k goes to each solver in turn (in a random order),
so that they meet the same machine load. Times per call in Python: wall clock
(time.perf_counter) and CPU time: the calling thread's (time.thread_time) for opspace
and Pinocchio, the process's (time.process_time, every thread: fair to TRAC-IK's two
threads) for TRAC-IK; medians and 95th percentiles over the targets; ratios are
opspace / TRAC-IK of the medians for poses, opspace / Pinocchio CLIK for positions. All
solvers pay one Python call per target; the FK check of a success is made after the
clock stopped (session 3 timed it with the call: ~20 µs more per solver). Each line
ends with the load average (1 min) after it. Run:

    python benchmarks/ik_tracik.py [--n 1000] [--pin-n 200] [--arms panda,ur5,...] [--builtin puma560,stanford_arm] [--budget 0.005]
"""

import argparse
import os
import sys
import tempfile
import time

import numpy as np

import opspace

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python"))
from conftest import _erd_root  # noqa: E402

# name: (URDF under example-robot-data/robots, base link, tip link)
ARMS = {
    "panda": ("panda_description/urdf/panda.urdf", "panda_link0", "panda_link8"),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "base_link", "tool0"),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", "base_link", "tool0"),
    "kinova": ("kinova_description/robots/kinova.urdf", "j2s6s200_link_base", "j2s6s200_end_effector"),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", "link_base", "link_eef"),
    "z1": ("z1_description/urdf/z1.urdf", "link00", "link06"),
}
# built-in models (opspace.models.load, frame "ee"), no URDF: opspace alone
BUILTIN = ["puma560", "stanford_arm"]


def rot_err(R, Rd):
    """The angle of R Rdᵀ by atan2 (the arccos of the trace has an error of ~1e-8 near 0)."""
    M = R @ Rd.T
    w = 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
    return float(np.arctan2(np.linalg.norm(w), 0.5 * (np.trace(M) - 1)))


def with_world_root(path):
    """The URDF with a massless root link "ik_bench_world" fixed to its root: KDL (TRAC-IK)
    drops a root link that has an inertia (the Panda's panda_link0). Both solvers and the
    targets use this same file."""
    import xml.etree.ElementTree as ET

    tree = ET.parse(path)
    robot = tree.getroot()
    children = {j.find("child").get("link") for j in robot.findall("joint")}
    root = next(link.get("name") for link in robot.findall("link") if link.get("name") not in children)
    ET.SubElement(robot, "link", name="ik_bench_world")
    j = ET.SubElement(robot, "joint", name="ik_bench_world_joint", type="fixed")
    ET.SubElement(j, "parent", link="ik_bench_world")
    ET.SubElement(j, "child", link=root)
    # pytracik reads the limits of a joint that has a <safety_controller> as [0, 0] (seen on
    # the Panda); where present, the soft limits equal the hard ones in these files
    for joint in robot.findall("joint"):
        for sc in joint.findall("safety_controller"):
            joint.remove(sc)
    out = os.path.join(tempfile.gettempdir(), f"ik_bench_{os.getpid()}_{os.path.basename(path)}")
    tree.write(out)
    return out


class Arm:
    """An arm of ARMS (its URDF, for every solver) or a built-in model of opspace.models
    (BUILTIN: no URDF, so opspace alone), with its pose targets (numpy seed ``seed``) and
    position targets (seed ``seed + 1``): the tip at uniformly random configurations of
    the chain within the limits."""

    def __init__(self, name, n, seed):
        self.name = name
        if name in ARMS:
            rel, self.base, self.tip = ARMS[name]
            self.urdf = with_world_root(os.path.join(_erd_root(), rel))
            self.robot = opspace.Robot.from_urdf(self.urdf)
        else:
            self.urdf, self.base, self.tip = None, None, "ee"
            self.robot = opspace.models.load(name)
        # the chain's joints: those whose column of the tip Jacobian is not zero everywhere
        J = self.robot.jacobian(self.robot.random_configuration(seed=1), self.tip)
        self.chain = np.flatnonzero(np.abs(J).sum(axis=0) > 0)
        lo, hi = self.robot.lower_limits, self.robot.upper_limits
        self.lo, self.hi = lo, hi
        bounded = np.isfinite(lo) & np.isfinite(hi)
        self.mid = np.where(bounded, 0.5 * (np.where(bounded, lo, 0.0) + np.where(bounded, hi, 0.0)), 0.0)
        self.targets = self.robot.frame_pose(self.sample(n, seed), self.tip)  # world poses
        self.positions = self.robot.frame_pose(self.sample(n, seed + 1), self.tip)[:, :3, 3]
        if self.base is not None:
            self.T_base = self.robot.frame_pose(self.mid, self.base)  # fixed (the chain starts after it)

    def sample(self, n, seed):
        lo_c = np.where(np.isfinite(self.lo), self.lo, -np.pi)
        hi_c = np.where(np.isfinite(self.hi), self.hi, np.pi)
        Q = np.tile(self.mid, (n, 1))
        Q[:, self.chain] = np.random.default_rng(seed).uniform(lo_c[self.chain], hi_c[self.chain], size=(n, len(self.chain)))
        return Q

    def check(self, q, T, tol_p, tol_r):
        """FK check of a returned configuration q (full nq vector) for a pose T (4, 4) or
        a position T (3,)."""
        # 1e-6 of slack: TRAC-IK parses the limits in single precision (2π → 6.28318548)
        if np.any(q < self.lo - 1e-6) or np.any(q > self.hi + 1e-6):
            return False
        got = self.robot.frame_pose(q, self.tip)
        if T.shape == (3,):
            return np.linalg.norm(got[:3, 3] - T) <= tol_p
        return np.linalg.norm(got[:3, 3] - T[:3, 3]) <= tol_p and rot_err(got[:3, :3], T[:3, :3]) <= tol_r


def timed(fn, cpu_clock):
    """(result, wall s, CPU s) of one call. ``cpu_clock``: time.thread_time for the solvers
    that run in the calling thread (opspace's single solve, the Python CLIK loop),
    time.process_time (every thread of the process) for TRAC-IK, which runs its two solvers
    in two threads. (The process clock would charge a solver with the CPU time that
    TRAC-IK's losing thread spends after ik() returned, while it winds down: seen as
    opspace's CPU median 1.5x its wall median right after TRAC-IK on the Kinova.)"""
    w0, c0 = time.perf_counter(), cpu_clock()
    out = fn()
    return out, time.perf_counter() - w0, cpu_clock() - c0


class Tally:
    def __init__(self):
        self.ok, self.false, self.n, self.wall, self.cpu = 0, 0, 0, [], []

    def add(self, success, checked, wall, cpu):
        self.n += 1
        self.wall.append(wall)
        self.cpu.append(cpu)
        if success:
            if checked:
                self.ok += 1
            else:
                self.false += 1


def opspace_solver(arm, **kw):
    """opspace with its defaults (1e-9 m / 1e-9 rad, 5 ms budget), ``kw`` overriding; a
    pose (4, 4) or a position (3,) target."""

    def solve(T):
        r = arm.robot.inverse_kinematics(T, arm.tip, q0=arm.mid, **kw)
        return r.success, r.q, 1e-8

    return solve


def tracik_solver(arm, timeout):
    from trac_ik import TracIK

    solver = TracIK(arm.base, arm.tip, arm.urdf, timeout=timeout)
    assert solver.dof == len(arm.chain), (solver.dof, arm.chain)
    Tb_inv = np.linalg.inv(arm.T_base)
    seed = arm.mid[arm.chain].copy()

    def solve(T):
        Tl = Tb_inv @ T  # the target in the base link's frame
        sol = solver.ik(Tl[:3, 3], Tl[:3, :3], seed)
        if sol is None:
            return False, None, 0.0
        q = arm.mid.copy()
        q[arm.chain] = sol
        # TRAC-IK's epsilon bounds each twist component by 1e-5: the norm by √3·1e-5
        return True, q, 2e-5

    return solve


def pin_clik_solver(arm, eps=1e-5, it_max=1000, dt=0.1, damp=1e-12):
    import pinocchio as pin

    model = pin.buildModelFromUrdf(arm.urdf)
    data = model.createData()
    fid = model.getFrameId(arm.tip)
    # opspace q index -> pinocchio q index (revolute: one coordinate; continuous: cos, sin)
    idx, cont = [], []
    for name in arm.robot.joint_names:
        j = model.joints[model.getJointId(name)]
        idx.append(j.idx_q)
        cont.append(j.nq == 2)

    def to_pin(q):
        out = pin.neutral(model)
        for k, (i, c) in enumerate(zip(idx, cont)):
            if c:
                out[i], out[i + 1] = np.cos(q[k]), np.sin(q[k])
            else:
                out[i] = q[k]
        return out

    def from_pin(qp):
        return np.array([np.arctan2(qp[i + 1], qp[i]) if c else qp[i] for i, c in zip(idx, cont)])

    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    lo_ok, hi_ok = np.isfinite(lo) & (lo > -1e10), np.isfinite(hi) & (hi < 1e10)

    def clamp(q):
        q = np.where(lo_ok, np.maximum(q, lo), q)
        return np.where(hi_ok, np.minimum(q, hi), q)

    def solve_pose(T):
        oMdes = pin.SE3(T[:3, :3], T[:3, 3])
        q = to_pin(arm.mid)
        for _ in range(it_max):
            pin.framesForwardKinematics(model, data, q)
            iMd = data.oMf[fid].actInv(oMdes)
            err = pin.log(iMd).vector
            if np.linalg.norm(err) < eps:
                return True, from_pin(q), 2e-5
            J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)
            J = -pin.Jlog6(iMd.inverse()) @ J
            v = -J.T @ np.linalg.solve(J @ J.T + damp * np.eye(6), err)
            q = clamp(pin.integrate(model, q, v * dt))
        return False, None, 0.0

    def solve_position(p):
        # the same loop on the position rows: e = p_des − p, J = the linear rows of the
        # frame Jacobian in world axes (LOCAL_WORLD_ALIGNED)
        q = to_pin(arm.mid)
        for _ in range(it_max):
            pin.framesForwardKinematics(model, data, q)
            err = p - data.oMf[fid].translation
            if np.linalg.norm(err) < eps:
                return True, from_pin(q), 2e-5
            J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            v = J.T @ np.linalg.solve(J @ J.T + damp * np.eye(3), err)
            q = clamp(pin.integrate(model, q, v * dt))
        return False, None, 0.0

    return lambda T: (solve_position if T.shape == (3,) else solve_pose)(T)


def run_arm(arm, targets, solvers, n_of, seed):
    """Every target through every solver, interleaved: target k goes to the solvers in a
    random order (seeded), so that all of them meet the same load and each follows each
    other equally often (the solver that runs after the Python CLIK loop finds cold caches:
    in a fixed rotation one solver would always pay that, 10-15 us of a 50 us median).
    ``n_of[name]``: how many of the targets that solver gets (the slow Pinocchio loop gets
    the first few)."""
    names = list(solvers)
    tallies = {name: Tally() for name in names}
    rng = np.random.default_rng(seed + 2)
    for k, T in enumerate(targets):
        for i in rng.permutation(len(names)):
            name = names[i]
            if k >= n_of.get(name, len(targets)):
                continue
            clock = time.process_time if name == "TRAC-IK" else time.thread_time
            (success, q, tol), wall, cpu = timed(lambda: solvers[name](T), clock)
            # the FK check after the clock stopped
            tallies[name].add(success, success and arm.check(q, T, tol, tol), wall, cpu)
    return tallies


def report(name, kind, tallies, ref):
    """One line per solver: success, false successes, wall and CPU median / p95, the
    median ratios to ``ref`` (TRAC-IK for poses, Pinocchio CLIK for positions, where run),
    the load average."""
    load = os.getloadavg()[0]
    r = tallies.get(ref)
    for solver, t in tallies.items():
        wm, w95 = np.median(t.wall), np.percentile(t.wall, 95)
        cm, c95 = np.median(t.cpu), np.percentile(t.cpu, 95)
        ratio = f"{'':>16}" if r is None or solver == ref else f"{wm / np.median(r.wall):9.3f} {cm / np.median(r.cpu):6.3f}"
        print(f"{name:12} {kind:8} {solver:21} {100 * t.ok / t.n:6.1f}% {t.n:5d} {t.false:5d} {1e3 * wm:9.4f} {1e3 * w95:7.3f} {1e3 * cm:9.4f} {1e3 * c95:7.3f} {ratio} {load:5.1f}")
    sys.stdout.flush()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--pin-n", type=int, default=200, help="targets per arm for the (slow, pure Python) Pinocchio CLIK loop; 0: none")
    ap.add_argument("--arms", default=",".join(ARMS))
    ap.add_argument("--builtin", default=",".join(BUILTIN), help="built-in models (opspace alone: no URDF for the peers); '' for none")
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--budget", type=float, default=5e-3, help="the time budget of opspace and TRAC-IK (s)")
    a = ap.parse_args()
    print(f"{a.n} random reachable pose (6-D) and position (3-D) targets per arm (seeds {a.seed}, {a.seed + 1}; Pinocchio CLIK: the first {a.pin_n});")
    print(f"start: middle of the joint ranges; budget {1e3 * a.budget:g} ms; solvers interleaved per target; load average at start {os.getloadavg()[0]:.1f}")
    print(f"{'arm':12} {'target':8} {'solver':21} {'success':>7} {'n':>5} {'false':>5} {'wall ms':>9} {'p95':>7} {'CPU ms':>9} {'p95':>7} {'ratio: wall':>9} {'CPU':>6} {'load':>5}")
    print(f"{'':12} {'':8} {'':21} {'':>7} {'':>5} {'':>5} {'median':>9} {'':>7} {'median':>9} {'':>7} {'(medians / TRAC-IK; position: / Pinocchio)':>16}")
    for name in [x for x in a.arms.split(",") + a.builtin.split(",") if x]:
        arm = Arm(name, a.n, a.seed)
        for kind, targets in (("pose", arm.targets), ("position", arm.positions)):
            solvers = {
                "opspace (CPU budget)": opspace_solver(arm, time_budget=a.budget, budget_clock="cpu"),
                "opspace (wall budget)": opspace_solver(arm, time_budget=a.budget, budget_clock="wall"),
            }
            n_of = {}
            if arm.urdf is not None:
                if kind == "pose":  # pytracik's ik() takes no bounds: no position-only targets
                    solvers["TRAC-IK"] = tracik_solver(arm, a.budget)
                if a.pin_n > 0:
                    solvers["Pinocchio CLIK"] = pin_clik_solver(arm)
                    n_of["Pinocchio CLIK"] = min(a.pin_n, a.n)
            tallies = run_arm(arm, targets, solvers, n_of, a.seed)
            report(name, kind, tallies, "TRAC-IK" if kind == "pose" else "Pinocchio CLIK")
    print(f"load average at end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
