"""Velocity saturation (the notes' "velocity-like control"): the PD
F* = −k_v ẋ − k_p (x − x_g) read as F* = −k_v (ẋ − ẋ_d), ẋ_d = (k_p/k_v)(x_g − x),
and the commanded speed capped: F* = −k_v (ẋ − ν ẋ_d), ν = sat(V_max / |ẋ_d|).

A long approach on the planar 2R with plain decoupled PD reaches a peak speed
set by the gains and the distance; with saturation the effector cruises at
V_max along the straight line, then the PD takes over near the goal.

    python examples/velocity_saturation.py [--quick] [--plot]
"""

import os

import numpy as np

import opspace
from opspace import control, sim
from _util import cross2, parse_args


def main():
    args = parse_args(__doc__)
    robot = opspace.models.load("planar_2r")
    q0 = np.array([0.3, 1.2])
    x0 = robot.frame_pose(q0, "ee")[:2, 3]
    goal = np.array([0.2, 1.0])
    kp, kv, v_max = 100.0, 20.0, 0.3
    T = 4.0 if args.quick else 6.0
    dist0 = np.linalg.norm(goal - x0)
    print(f"planar 2R from x0 = {x0} to x_g = {goal}: distance {dist0:.4f} m; k_p = {kp}, k_v = {kv}, V_max = {v_max} m/s")
    out = {}
    for name, law in (("plain PD", dict(law="goal")), ("saturated", dict(law="velocity_saturation", v_max=v_max, w_max=1.0))):
        # (w_max must be given finite even for a position task, whose rotation rows do not exist)
        ctl = control.operational_space(robot, [control.task("ee", rows=[0, 1], goal=goal, kp=kp, kv=kv, **law)])
        log = sim.simulate(robot, ctl, q0=q0, duration=T, dt=1e-3)
        J = robot.jacobian(log.q, "ee")[:, :2, :]  # (N, 2, nv), batched
        speed = np.linalg.norm(np.einsum("nij,nj->ni", J, log.v), axis=1)
        at_cap = np.count_nonzero(speed > 0.99 * v_max) * 1e-3
        final = np.linalg.norm(log.x[-1] - goal)
        line = np.abs(cross2(goal - x0, log.x - x0)).max() / dist0
        out[name] = (log.t, speed)
        print(f"\n{name}: peak speed {speed.max():.6f} m/s, time above 0.99 V_max {at_cap:.3f} s, "
              f"max distance from the line {line:.2e} m, final error {final:.3e} m")
        if name == "saturated":
            sat_peak, sat_cap, sat_final = speed.max(), at_cap, final
        else:
            pd_peak = speed.max()
    print(f"\npeak speed saturated = {sat_peak:.6f} (V_max = {v_max})")
    print(f"peak speed plain = {pd_peak:.6f}")
    print(f"cruise time = {sat_cap:.3f}")
    print(f"final error saturated = {sat_final:.3e}")
    assert sat_peak <= v_max * (1 + 1e-3), sat_peak
    assert pd_peak > 2 * v_max, pd_peak
    assert sat_cap > 1.0 and sat_final < 1e-4, (sat_cap, sat_final)

    if args.plot:
        from _util import figure

        figure(os.path.join(os.path.dirname(os.path.abspath(__file__)), "velocity_saturation.png"),
               [(t, s, n) for n, (t, s) in out.items()], "t (s)", "|ẋ| (m/s)", "Effector speed")
    print("OK")


if __name__ == "__main__":
    main()
