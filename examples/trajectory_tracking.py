"""Trajectory tracking (the notes): F* = ẍ_d − k_v (ẋ − ẋ_d) − k_p (x − x_d)
with decoupling gives ε̈ + k_v ε̇ + k_p ε = 0 for ε = x − x_d, whatever the
trajectory. A quintic x_d(t) (checked first against its own boundary
conditions, solved here with numpy), the planar 2R starting off the
trajectory; the simulated ε(t) against the analytic solution.

    python examples/trajectory_tracking.py [--quick] [--plot]
"""

import os

import numpy as np

import opspace
from opspace import control, sim, trajectory
from _util import parse_args, second_order


def quintic_coefficients(x0, v0, a0, x1, v1, a1, T):
    """Coefficients c0..c5 of x(t) = Σ c_k t^k meeting the six boundary conditions (numpy solve)."""
    M = np.array([
        [1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0],
        [1, T, T**2, T**3, T**4, T**5], [0, 1, 2 * T, 3 * T**2, 4 * T**3, 5 * T**4], [0, 0, 2, 6 * T, 12 * T**2, 20 * T**3],
    ], dtype=float)
    return np.linalg.solve(M, np.array([x0, v0, a0, x1, v1, a1], dtype=float))


def eval_poly(c, t):
    p = sum(c[k] * t**k for k in range(6))
    dp = sum(k * c[k] * t ** (k - 1) for k in range(1, 6))
    ddp = sum(k * (k - 1) * c[k] * t ** (k - 2) for k in range(2, 6))
    return p, dp, ddp


def main():
    args = parse_args(__doc__)
    # 1. the quintic, with non-zero boundary velocities and accelerations
    b = dict(x0=[0.0, 1.0], v0=[0.2, 0.0], a0=[0.0, -1.0], x1=[0.5, -0.5], v1=[0.0, 0.3], a1=[1.0, 0.0])
    Tq = 2.0
    tr = trajectory.quintic(b["x0"], b["v0"], b["a0"], b["x1"], b["v1"], b["a1"], duration=Tq)
    qerr = 0.0
    for t in np.linspace(0.0, Tq, 41):
        x, xd, xdd = tr.sample(t)
        for i in range(2):
            c = quintic_coefficients(*(b[k][i] for k in ("x0", "v0", "a0", "x1", "v1", "a1")), Tq)
            ref = eval_poly(c, t)
            qerr = max(qerr, abs(x[i] - ref[0]), abs(xd[i] - ref[1]), abs(xdd[i] - ref[2]))
    print(f"quintic vs its boundary-value polynomial (numpy solve): max error in x, ẋ, ẍ = {qerr:.3e}")

    # 2. tracking a min-jerk segment from an initial error
    robot = opspace.models.load("planar_2r")
    q0 = np.array([0.3, 1.2])
    x0 = robot.frame_pose(q0, "ee")[:2, 3]
    start = x0 + np.array([0.05, -0.03])
    end = x0 + np.array([-0.2, 0.15])
    kp, kv = 400.0, 28.0
    T = 1.2 if args.quick else 2.0
    dt = 5e-4
    xd_traj = trajectory.min_jerk(start, end, duration=1.0)
    ctl = control.operational_space(robot, [control.task("ee", rows=[0, 1], trajectory=xd_traj, law="tracking", kp=kp, kv=kv)])
    log = sim.simulate(robot, ctl, q0=q0, duration=T, dt=dt)
    # x_d logged by the controller vs the trajectory sampled here
    xd_here = np.array([xd_traj.sample(t)[0] for t in log.t])
    xd_gap = np.abs(log.x_d - xd_here).max()
    eps = log.x - log.x_d
    ana = np.stack([second_order(kp, kv, x0[i] - start[i], 0.0, log.t) for i in range(2)], axis=1)
    gap = np.abs(eps - ana).max()
    late = np.abs(eps[log.t > 0.5]).max()
    print(f"planar 2R tracking a 1 s min-jerk segment from |ε0| = {np.linalg.norm(x0 - start):.4f} m, k_p = {kp}, k_v = {kv}, dt = {dt}")
    print(f"  logged x_d vs the trajectory: {xd_gap:.3e}")
    print(f"  max |ε(t)| for t > 0.5 s: {late:.3e} m")
    print(f"max |ε - ε_analytic| = {gap:.3e} m")
    print(f"quintic error = {qerr:.3e}")
    assert qerr < 1e-9, qerr
    assert xd_gap < 1e-12, xd_gap
    assert gap < 5e-3 * 0.05, gap

    if args.plot:
        from _util import figure

        figure(os.path.join(os.path.dirname(os.path.abspath(__file__)), "trajectory_tracking.png"),
               [(log.t, eps[:, 0], "ε_x simulated"), (log.t, ana[:, 0], "ε_x analytic"), (log.t, eps[:, 1], "ε_y simulated"), (log.t, ana[:, 1], "ε_y analytic")],
               "t (s)", "m", "Tracking error")
    print("OK")


if __name__ == "__main__":
    main()
