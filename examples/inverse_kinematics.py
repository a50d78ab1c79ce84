"""Inverse kinematics of the Panda: a pose, a position, an orientation, some rows of a
pose (rows=), a weighted compromise for a pose beyond the reach, a posture in the
nullspace, and a batch of random reachable targets solved in parallel.

Each solve is checked by forward kinematics. The solver is Levenberg–Marquardt with
Sugihara's error-dependent damping, the joint limits inside the step, and random
restarts within a time budget of the thread's CPU time (docs/inverse_kinematics.md).

    python examples/inverse_kinematics.py [--quick]
"""

import numpy as np

import opspace
from _util import parse_args


def main():
    args = parse_args(__doc__)
    robot = opspace.models.load("panda")

    # a position target, from the default seed (the middle of the joint ranges)
    r = robot.inverse_kinematics([0.5, 0.0, 0.5], "ee")
    print(r)
    p = robot.frame_pose(r.q, "ee")[:3, 3]
    print(f"position target: |p - p_target| = {np.linalg.norm(p - [0.5, 0, 0.5]):.2e} m")
    assert r.success

    # a pose target (4x4), from a given start
    T = robot.frame_pose(robot.random_configuration(seed=2), "ee")
    r = robot.inverse_kinematics(T, "ee", q0=np.zeros(7))
    got = robot.frame_pose(r.q, "ee")
    print(f"pose target: {r.reason} after {r.iterations} iterations, {r.restarts} restarts, {1e3 * r.time:.3f} ms")
    print(f"pose target: max |T - T_target| = {np.abs(got - T).max():.2e}")
    assert r.success

    # the budget counts the solving thread's CPU time (default: another process's load does
    # not shorten the solver's work); budget_clock="wall" makes it a bound on latency
    r = robot.inverse_kinematics(T, "ee", time_budget=1e-3, budget_clock="wall")
    print(f"wall-clock budget of 1 ms: {r.reason}, {1e3 * r.time:.3f} ms wall, {1e3 * r.cpu_time:.3f} ms CPU")
    assert r.success and r.cpu_time <= r.time + 1e-4

    # an orientation (3x3): the position is free
    r = robot.inverse_kinematics(T[:3, :3], "ee")
    print(f"orientation target: rotation residual = {r.rotation_residual:.2e} rad")
    assert r.success

    # rows of a pose: x, y of the position and the rotation about world z (vertical axis)
    r = robot.inverse_kinematics(T, "ee", rows=["vx", "vy", "wz"])
    got = robot.frame_pose(r.q, "ee")
    print(f"rows vx, vy, wz: |xy - xy_target| = {np.abs(got[:2, 3] - T[:2, 3]).max():.2e} m, z differs by {got[2, 3] - T[2, 3]:+.3f} m")
    assert r.success

    # a pose beyond the reach: the weights (position 1/m², rotation 1/rad²) set the compromise
    far = T.copy()
    far[:3, 3] = [1.0, 0.3, 0.6]
    for w in [(100.0, 1.0), (1.0, 100.0)]:
        r = robot.inverse_kinematics(far, "ee", weights=w)
        print(f"beyond the reach, weights {w}: {r.reason}, residuals {r.position_residual:.3f} m, {r.rotation_residual:.3f} rad")
        assert r.reason == "out_of_reach"

    # a posture in the nullspace: the same pose, closer to a rest posture
    q_rest = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 2.0, 0.8])
    plain = robot.inverse_kinematics(T, "ee", q0=q_rest)
    post = robot.inverse_kinematics(T, "ee", q0=q_rest, q_rest=q_rest, posture_gain=0.2, max_iterations=500)
    print(f"posture: |q - q_rest| = {np.linalg.norm(plain.q - q_rest):.3f} without, {np.linalg.norm(post.q - q_rest):.3f} with the nullspace posture")
    assert post.success and np.linalg.norm(post.q - q_rest) <= np.linalg.norm(plain.q - q_rest) + 1e-9

    # a batch of random reachable targets, solved in parallel
    n = 200 if args.quick else 2000
    Ts = robot.frame_pose(robot.random_configuration(seed=3, n=n), "ee")
    rb = robot.inverse_kinematics(Ts, "ee")
    ok = rb.success
    err = np.abs(robot.frame_pose(rb.q[ok], "ee") - Ts[ok]).max()
    print(f"batch of {n}: success rate = {ok.mean():.4f}, max FK error of the successes = {err:.2e}, median time {1e3 * np.median(rb.time):.3f} ms")
    assert ok.mean() >= 0.99 and err < 1e-8
    print("OK")


if __name__ == "__main__":
    main()
