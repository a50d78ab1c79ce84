"""Redundancy: the Panda (7 dof) with a 3-D position task of its flange and a
joint posture in the task's nullspace, Γ = JᵀF + Nᵀ Γ_posture, N = I − J̄J,
J̄ = A⁻¹JᵀΛ (dynamically consistent).

Nᵀ Γ_posture produces no task acceleration: J A⁻¹ Nᵀ Γ = 0 (checked with the
forward dynamics, ABA). In closed loop the task error follows the same
ε̈ + k_v ε̇ + k_p ε = 0 with the posture holding q0 or pulling towards another
posture, while the joints move differently.

    python examples/redundancy.py [--quick] [--plot]
"""

import os

import numpy as np

import opspace
from opspace import control, sim
from _util import parse_args, second_order


def main():
    args = parse_args(__doc__)
    robot = opspace.models.load("panda")
    q0 = np.array([0.2, -0.4, 0.1, -2.0, 0.2, 1.8, 0.5])
    x0 = robot.frame_pose(q0, "ee")[:3, 3]
    goal = x0 + np.array([0.08, -0.05, 0.06])
    kp, kv = 100.0, 14.0
    T = 1.0 if args.quick else 2.0

    # 1. one instant: the nullspace torque does not accelerate the task
    rng = np.random.default_rng(0)
    q, v = robot.random_configuration(seed=4), rng.normal(size=7)
    J = robot.jacobian(q, "ee")[:3]
    d = robot.opspace_dynamics(q, v, J)
    tau, g0 = rng.normal(size=7) * 5, rng.normal(size=7) * 5
    dqdd = robot.forward_dynamics(q, v, tau + d.N.T @ g0) - robot.forward_dynamics(q, v, tau)
    instant = np.linalg.norm(J @ dqdd) / np.linalg.norm(dqdd)
    print(f"one state: |J Δq̈| / |Δq̈| for Δτ = Nᵀ Γ0 = {instant:.3e} (joint accelerations change by {np.linalg.norm(dqdd):.3f} rad/s²)")

    # 2. closed loop: the same task with two different nullspace postures
    task = control.task("ee", rows=[0, 1, 2], goal=goal, kp=kp, kv=kv)
    q_other = q0 + np.array([0.5, 0.0, -0.4, 0.0, 0.4, 0.0, 0.6])
    runs = {}
    for name, qp in (("posture = q0", q0), ("posture = q_other", q_other)):
        ctl = control.operational_space(robot, [task], posture=control.posture(q=qp, kp=25.0, kv=10.0))
        log = sim.simulate(robot, ctl, q0=q0, duration=T, dt=1e-3)
        ana = np.stack([second_order(kp, kv, x0[i] - goal[i], 0.0, log.t) for i in range(3)], axis=1)
        gap = np.abs((log.x - goal) - ana).max()
        runs[name] = (log, gap)
        print(f"{name}: max |ε - ε_analytic| = {gap:.3e} m, ‖q_end − q_other‖ = {np.linalg.norm(log.q[-1] - q_other):.4f} rad "
              f"(start {np.linalg.norm(q0 - q_other):.4f}), final task error {np.linalg.norm(log.x[-1] - goal):.2e} m")
    la, lb = runs["posture = q0"][0], runs["posture = q_other"][0]
    dx = np.abs(la.x - lb.x).max()
    dq = np.abs(la.q - lb.q).max()
    gap = max(r[1] for r in runs.values())
    print(f"\nbetween the two postures: max joint difference {dq:.4f} rad, max task-coordinate difference {dx:.3e} m")
    print(f"task difference = {dx:.3e}")
    print(f"joint difference = {dq:.4f}")
    print(f"max gap = {gap:.3e}")
    print(f"instant = {instant:.3e}")
    assert instant < 1e-9, instant
    assert dq > 0.05, dq  # the posture task does move the arm
    assert dx < 1e-2 * np.linalg.norm(goal - x0) and gap < 5e-3 * 0.08, (dx, gap)

    if args.plot:
        from _util import figure

        figure(os.path.join(os.path.dirname(os.path.abspath(__file__)), "redundancy.png"),
               [(la.t, la.q[:, 0], "q1, posture q0"), (lb.t, lb.q[:, 0], "q1, posture q_other"),
                (la.t, la.x[:, 0], "x, posture q0"), (lb.t, lb.x[:, 0], "x, posture q_other")],
               "t (s)", "rad / m", "Same task motion, different joint motion")
    print("OK")


if __name__ == "__main__":
    main()
