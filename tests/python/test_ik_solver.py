"""robot.inverse_kinematics on Panda, UR5 and PUMA 560: success rate and median
iterations over 1000 random reachable targets (UR5 solutions checked with
Pinocchio's forward kinematics), unreachable targets, bounded damped steps at a
singularity, the nullspace posture, batching and bad input."""

import numpy as np
import pytest

import opspace
from conftest import PinPair, erd_urdf

HOME = {
    "panda": [0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4],
    "puma560": [0.0, np.pi / 4, -np.pi, 0.0, np.pi / 4, 0.0],
    "ur5": [0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0],
}


def pose_rotation_error(R, Rd):
    c = np.clip((np.trace(R @ Rd.T) - 1) / 2, -1, 1)
    return np.arccos(c)


def solve_1000(robot, frame, home, **kw):
    Q = robot.random_configuration(seed=11, n=1000)
    T = robot.frame_pose(Q, frame)
    res = robot.inverse_kinematics(T, frame, q0=home, **kw)
    return T, res


@pytest.mark.parametrize("name", ["panda", "ur5", "puma560"])
def test_success_rate_over_1000_random_reachable_targets(name):
    if name == "ur5":
        pair = PinPair(erd_urdf("ur5"))
        robot, frame = pair.robot, "tool0"
    else:
        pair, robot, frame = None, opspace.models.load(name), "ee"
    lines = []
    # "5 restarts": the defaults (the core's IkOptions::default(), 100 iterations per run)
    # with at most 5 restarts; the budget counts the thread's CPU time, so that 6 runs fit
    # it even in a debug build on a loaded machine
    for label, kw, floor in [("default", {}, 0.5), ("5 restarts", {"restarts": 5}, 0.85)]:
        T, res = solve_1000(robot, frame, HOME[name], **kw)
        rate = res.success.mean()
        med = np.median(res.iterations[res.success])
        stops = {r: res.reason.count(r) for r in sorted(set(res.reason))}
        lines.append(f"IK {name} ({label}): success {rate:.1%}, median iterations {med:.0f}, stops {stops}")
        assert rate >= floor
        lo, hi = robot.lower_limits, robot.upper_limits
        assert np.all(res.q >= lo - 1e-12) and np.all(res.q <= hi + 1e-12)
        ok = res.success
        got = robot.frame_pose(res.q[ok], frame)
        assert np.abs(got[:, :3, 3] - T[ok, :3, 3]).max() < 1e-8
        if pair is not None:
            # independent: Pinocchio's forward kinematics of the returned q
            pin = pair.pin
            fid = pair.model.getFrameId(frame)
            for k in np.flatnonzero(ok)[:200]:
                pin.framesForwardKinematics(pair.model, pair.data, pair.q_to_pin(res.q[k]))
                M = pair.data.oMf[fid]
                assert np.linalg.norm(M.translation - T[k, :3, 3]) < 1e-8
                assert pose_rotation_error(M.rotation, T[k, :3, :3]) < 1e-7
    print("\n" + "\n".join(lines))


def test_batch_equals_single_calls():
    robot = opspace.models.load("panda")
    Q = robot.random_configuration(seed=5, n=6)
    T = robot.frame_pose(Q, "ee")
    b = robot.inverse_kinematics(T, "ee", q0=HOME["panda"])
    assert b.q.shape == (6, 7) and b.success.dtype == bool and len(b.reason) == 6
    for k in range(6):
        s = robot.inverse_kinematics(T[k], "ee", q0=HOME["panda"])
        np.testing.assert_array_equal(s.q, b.q[k])
        assert s.reason == b.reason[k] and s.iterations == b.iterations[k]
    # position targets and per-target starts
    P = T[:, :3, 3]
    r = robot.inverse_kinematics(P, "ee", q0=np.tile(HOME["panda"], (6, 1)))
    assert r.success.all()
    np.testing.assert_allclose(robot.frame_pose(r.q, "ee")[:, :3, 3], P, atol=1e-9)


def test_unreachable_target_is_reported():
    pair = PinPair(erd_urdf("ur5"))
    robot = pair.robot
    T = np.eye(4)
    T[:3, 3] = [1.5, 1.0, 0.8]
    r = robot.inverse_kinematics(T, "tool0", q0=HOME["ur5"], restarts=2)
    print(r)
    # 1.96 m from the base, beyond the UR5's reach: established, so no restart is tried
    assert not r.success and r.reason == "out_of_reach" and r.position_residual > 0.5 and r.restarts == 0
    # Panda: a point 2 m above the base (its reach is about 1.2 m): it ends stretched towards it
    panda = opspace.models.load("panda")
    r = panda.inverse_kinematics(np.array([0.0, 0.0, 2.0]), "ee", q0=HOME["panda"])
    assert r.reason == "out_of_reach" and 0.7 < r.position_residual < 0.9
    tip = panda.frame_pose(r.q, "ee")[:3, 3]
    assert tip[2] > 1.1


def test_damped_step_is_bounded_at_a_singularity():
    robot = opspace.models.load("panda")
    q0 = np.zeros(7)  # upright: rotation about x lost
    T = robot.frame_pose(q0, "ee")
    Rx = np.array([[1, 0, 0], [0, np.cos(0.2), -np.sin(0.2)], [0, np.sin(0.2), np.cos(0.2)]])
    T[:3, :3] = Rx @ T[:3, :3]
    k = 1e-3
    r = robot.inverse_kinematics(T, "ee", q0=q0, k=k, max_iterations=1, max_step=100.0, error_damping=0.0, respect_limits=False)
    assert np.linalg.norm(r.q - q0) <= 0.2 / (2 * np.sqrt(k)) * (1 + 1e-9)
    r = robot.inverse_kinematics(T, "ee", q0=q0, respect_limits=False, restarts=20)
    assert r.success


def test_posture_objective():
    robot = opspace.models.load("panda")
    qs = robot.random_configuration(seed=9)
    T = robot.frame_pose(qs, "ee")
    q_rest = qs + 0.2
    r = robot.inverse_kinematics(T, "ee", q0=qs, q_rest=q_rest, posture_gain=0.2, max_iterations=500)
    assert r.success and r.secondary_converged
    assert np.linalg.norm(r.q - q_rest) < np.linalg.norm(qs - q_rest)
    np.testing.assert_allclose(robot.frame_pose(r.q, "ee"), T, atol=1e-8)


def test_every_method_runs():
    robot = opspace.models.load("puma560")
    q = robot.random_configuration(seed=4)
    T = robot.frame_pose(q, "ee")
    q0 = q + 0.1
    for kw in [{"method": "pseudo"}, {"method": "damped", "k": 1e-4}, {"method": "weighted", "W": np.diag(np.arange(1.0, 7.0))}, {"method": "weighted", "W": np.eye(6), "k_max": 1e-3, "epsilon": 0.05}]:
        r = robot.inverse_kinematics(T, "ee", q0=q0, **kw)
        assert r.success, kw


def test_bad_input():
    robot = opspace.models.load("panda")
    T = robot.frame_pose(robot.random_configuration(seed=1), "ee")
    W = np.eye(7)
    W[3, 3] = -1
    with pytest.raises(opspace.InvalidArgumentError, match="positive definite"):
        robot.inverse_kinematics(T, "ee", method="weighted", W=W)
    with pytest.raises(opspace.InvalidArgumentError, match="damping"):
        robot.inverse_kinematics(T, "ee", k=-1.0)
    with pytest.raises(opspace.InvalidArgumentError):
        robot.inverse_kinematics(T, "ee", method="newton")
    with pytest.raises(opspace.InvalidArgumentError):
        robot.inverse_kinematics(T, "ee", method="weighted")
    with pytest.raises(opspace.ShapeError):
        robot.inverse_kinematics(np.zeros((2, 2)), "ee")
    with pytest.raises(opspace.ShapeError):
        robot.inverse_kinematics(np.zeros((2, 4, 3)), "ee")
    bad = T.copy()
    bad[:3, :3] *= 1.1
    with pytest.raises(opspace.InvalidArgumentError):
        robot.inverse_kinematics(bad, "ee")
    with pytest.raises(opspace.NonFiniteError):
        robot.inverse_kinematics([np.nan, 0, 0], "ee")
    with pytest.raises(opspace.ShapeError):
        robot.inverse_kinematics(T, "ee", q0=np.zeros(3))
    with pytest.raises(opspace.InvalidArgumentError):
        robot.inverse_kinematics(T, "ee", gain=0.0)
    with pytest.raises(opspace.FrameError):
        robot.inverse_kinematics(T, "nope")
