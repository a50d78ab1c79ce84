"""The notes' 2-DOF example: the task PD Γ = JᵀF, F = −k_p (x − x_g) − k_v ẋ + p̂
(gravity compensated, not decoupled) against dynamic decoupling
F = Λ̂F* + μ̂ + p̂, F* = −k_p (x − x_g) − k_v ẋ.

With Γ = JᵀF alone the closed loop is, per axis (the notes),
    m11 ẍ + k_v ẋ + k_p (x − x_g) = −(m12 ÿ + μ1)
    m22 ÿ + k_v ẏ + k_p (y − y_g) = −(m12 ẍ + μ2)
so a goal step along x alone also moves y. With decoupling (perfect estimates)
the end effector is a unit mass per axis, ε̈ + k_v ε̇ + k_p ε = 0, ε = x − x_g:
it moves along the straight line to the goal and each coordinate follows the
analytic solution.

The arm is a vertical planar 2R (two 1 m, 1 kg uniform rods, gravity −y), built
from a DH table, so the gravity compensation p̂ matters.

    python examples/closed_loop_2dof.py [--quick] [--plot]
"""

import os

import numpy as np

import opspace
from opspace import control, sim
from _util import cross2, parse_args, second_order


def vertical_2r():
    rod = dict(type="revolute", a=1.0, alpha=0.0, d=0.0, theta=0.0, mass=1.0, com=[-0.5, 0.0, 0.0], inertia=[1e-6, 1 / 12, 1 / 12, 0.0, 0.0, 0.0])
    return opspace.Robot.from_dh([rod, dict(rod)], name="vertical_2r", gravity=[0.0, -9.81, 0.0])


def main():
    args = parse_args(__doc__)
    robot = vertical_2r()
    q0 = np.array([0.3, 1.2])
    x0 = robot.frame_pose(q0, "ee")[:2, 3]
    goal = x0 + np.array([-0.3, 0.0])
    kp, kv = 100.0, 20.0
    T = 1.5 if args.quick else 3.0
    d = robot.opspace_dynamics(q0, np.zeros(2), robot.jacobian(q0, "ee")[:2])
    print(f"vertical 2R at q0 = {q0}: x0 = {x0}, goal x_g = {goal} (a 0.3 m step along x only)")
    print(f"Λ(q0) = {np.array2string(d.Lambda, precision=4)}  (off-diagonal m12 = {d.Lambda[0, 1]:.4f} kg couples x and y)")
    print(f"p(q0) = {d.p} N (gravity at the effector, compensated by both controllers)")

    task = control.task("ee", rows=[0, 1], goal=goal, kp=kp, kv=kv)
    results = {}
    for name, ctl in (("JᵀF PD", control.task_pd(robot, task)), ("decoupled", control.operational_space(robot, [task]))):
        log = sim.simulate(robot, ctl, q0=q0, duration=T, dt=1e-3)
        x = log.x
        eps = x - goal
        off_axis = np.abs(x[:, 1] - x0[1]).max()
        # distance from the straight segment x0 → goal
        line = np.abs(cross2(goal - x0, x - x0)) / np.linalg.norm(goal - x0)
        ana = np.stack([second_order(kp, kv, x0[i] - goal[i], 0.0, log.t) for i in range(2)], axis=1)
        gap = np.abs(eps - ana).max()
        final = np.linalg.norm(eps[-1])
        results[name] = (log, off_axis, gap, final)
        print(f"\n{name}:")
        print(f"  off-axis motion max |y - y0| = {off_axis:.4e} m, max distance from the straight line = {line.max():.4e} m")
        print(f"  max |ε - ε_analytic| (ε̈ + k_v ε̇ + k_p ε = 0) = {gap:.4e} m")
        print(f"  final error |x - x_g| = {final:.3e} m at t = {log.t[-1]:.2f} s")
    pd_off, dec_off = results["JᵀF PD"][1], results["decoupled"][1]
    dec_gap = results["decoupled"][2]
    print(f"\ncoupling: off-axis motion JᵀF PD {pd_off:.4e} m vs decoupled {dec_off:.4e} m (ratio {pd_off / max(dec_off, 1e-300):.0f})")
    print(f"decoupled off-axis = {dec_off:.4e}")
    print(f"decoupled gap = {dec_gap:.4e}")
    print(f"pd off-axis = {pd_off:.4e}")
    # the decoupled loop is the analytic one up to the hold of the torque over a step (first order in dt)
    assert dec_gap < 5e-3 * 0.3, dec_gap
    assert pd_off > 1e-3 and dec_off < 1e-2 * pd_off, (pd_off, dec_off)

    if args.plot:
        from _util import figure

        curves = []
        for name in results:
            log = results[name][0]
            curves.append((log.t, log.x[:, 1] - x0[1], f"y − y0, {name}"))
        figure(os.path.join(os.path.dirname(os.path.abspath(__file__)), "closed_loop_2dof.png"), curves, "t (s)", "m", "Off-axis motion for a step along x")
    print("OK")


if __name__ == "__main__":
    main()
