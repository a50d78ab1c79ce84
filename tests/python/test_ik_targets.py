"""robot.inverse_kinematics with its defaults (issue 13): success rates on arms the Rust
tests do not name (example-robot-data URDFs: UR5, UR10, Kinova Jaco, xArm7, Z1, the
Panda's URDF), every success checked with Pinocchio's forward kinematics; position,
orientation, partial (rows=) and weighted targets; the default seed; the result's fields
and printout. Deterministic: time_budget=None with a restart cap."""

import numpy as np
import pytest

import opspace
from conftest import PinPair, erd_urdf

# name: (URDF under example-robot-data/robots, tip)
ARMS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0"),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", "tool0"),
    "kinova": ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector"),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", "link_eef"),
    "z1": ("z1_description/urdf/z1.urdf", "link06"),
    "panda": ("panda_description/urdf/panda.urdf", "panda_link8"),
}
DET = dict(time_budget=None, restarts=200)


def rot_err(R, Rd):
    M = R @ Rd.T
    w = 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
    return np.arctan2(np.linalg.norm(w), 0.5 * (np.trace(M) - 1))


@pytest.mark.parametrize("name", sorted(ARMS))
def test_default_options_solve_reachable_targets_of_urdf_arms(name):
    rel, tip = ARMS[name]
    pair = PinPair(erd_urdf(rel))
    robot = pair.robot
    Q = robot.random_configuration(seed=17, n=500)
    T = robot.frame_pose(Q, tip)
    res = robot.inverse_kinematics(T, tip, **DET)
    rate = res.success.mean()
    lo, hi = robot.lower_limits, robot.upper_limits
    assert np.all(res.q >= lo) and np.all(res.q <= hi)
    assert "out_of_reach" not in res.reason
    fid = pair.model.getFrameId(tip)
    for k in np.flatnonzero(res.success):
        pair.pin.framesForwardKinematics(pair.model, pair.data, pair.q_to_pin(res.q[k]))
        M = pair.data.oMf[fid]
        assert np.linalg.norm(M.translation - T[k, :3, 3]) < 1e-8
        assert rot_err(M.rotation, T[k, :3, :3]) < 1e-8
    P = T[:, :3, 3]
    pos = robot.inverse_kinematics(P, tip, **DET)
    got = robot.frame_pose(pos.q[pos.success], tip)[:, :3, 3]
    assert np.abs(got - P[pos.success]).max() <= 1e-9
    print(f"\n{name}: pose {rate:.1%}, position {pos.success.mean():.1%}, median iterations {np.median(res.iterations):.0f}")
    assert rate >= 0.995 and pos.success.mean() >= 0.999


def test_the_panda_case_of_issue_13_and_the_default_seed():
    robot = opspace.models.load("panda")
    r = robot.inverse_kinematics([0.5, 0, 0.5], "ee")
    assert r.success and r.reason == "converged"
    np.testing.assert_allclose(robot.frame_pose(r.q, "ee")[:3, 3], [0.5, 0, 0.5], atol=1e-9)
    # the default seed is the middle of the joint ranges: one iteration from there moves
    # as one iteration from q0=mid does
    mid = 0.5 * (robot.lower_limits + robot.upper_limits)
    a = robot.inverse_kinematics([0.5, 0, 0.5], "ee", max_iterations=1, restarts=0)
    b = robot.inverse_kinematics([0.5, 0, 0.5], "ee", q0=mid, max_iterations=1, restarts=0)
    np.testing.assert_array_equal(a.q, b.q)
    # q0 is a keyword
    with pytest.raises(TypeError):
        robot.inverse_kinematics([0.5, 0, 0.5], "ee", mid)


def test_result_prints_what_a_user_needs():
    robot = opspace.models.load("panda")
    r = robot.inverse_kinematics([0.5, 0, 0.5], "ee")
    text = repr(r)
    for field in ("success=True", "reason='converged'", "position_residual=", "rotation_residual=", "iterations=", "restarts=", "time=", "cpu_time="):
        assert field in text, text
    assert 0 < r.time < 1 and r.reach > 0.8
    # the thread's CPU time within the solve cannot exceed the elapsed time
    assert 0 < r.cpu_time <= r.time + 1e-4
    far = robot.inverse_kinematics([0, 0, 3.0], "ee")
    assert far.reason == "out_of_reach" and far.restarts == 0 and far.position_residual > 3.0 - 0.333 - far.reach - 1e-9


def test_orientation_partial_and_weighted_targets():
    robot = opspace.models.load("panda")
    T = robot.frame_pose(robot.random_configuration(seed=4), "ee")
    # orientation only: a (3, 3) rotation
    r = robot.inverse_kinematics(T[:3, :3], "ee", **DET)
    assert r.success and r.position_residual == 0.0
    assert rot_err(robot.frame_pose(r.q, "ee")[:3, :3], T[:3, :3]) < 1e-9
    # rows: x, y of the position and the rotation about world z, by name or by index
    for rows in (["vx", "vy", "wz"], [0, 1, 5]):
        r = robot.inverse_kinematics(T, "ee", rows=rows, **DET)
        got = robot.frame_pose(r.q, "ee")
        assert r.success and np.abs(got[:2, 3] - T[:2, 3]).max() <= 1e-9
    # weights (position, rotation): an unattainable pose is traded towards the heavier rows
    far = T.copy()
    far[:3, 3] = [1.0, 0.3, 0.6]
    a = robot.inverse_kinematics(far, "ee", weights=(100.0, 1.0), restarts=0, max_iterations=300)
    b = robot.inverse_kinematics(far, "ee", weights=(1.0, 100.0), restarts=0, max_iterations=300)
    assert a.position_residual < b.position_residual and b.rotation_residual < a.rotation_residual
    # batches of orientations
    R = robot.frame_pose(robot.random_configuration(seed=5, n=4), "ee")[:, :3, :3]
    rb = robot.inverse_kinematics(R, "ee", **DET)
    assert rb.success.all() and rb.q.shape == (4, 7)


def test_bad_targets_rows_and_weights():
    robot = opspace.models.load("panda")
    with pytest.raises(opspace.InvalidArgumentError, match="rows"):
        robot.inverse_kinematics([0.5, 0, 0.5], "ee", rows=["wx"])
    with pytest.raises(opspace.InvalidArgumentError, match="rows"):
        robot.inverse_kinematics([0.5, 0, 0.5], "ee", rows=["up"])
    with pytest.raises(opspace.InvalidArgumentError, match="rows"):
        robot.inverse_kinematics([0.5, 0, 0.5], "ee", rows=[7])
    with pytest.raises(opspace.InvalidArgumentError, match="weights"):
        robot.inverse_kinematics([0.5, 0, 0.5], "ee", weights=(1.0, -1.0))
    with pytest.raises(opspace.ShapeError, match="weights"):
        robot.inverse_kinematics([0.5, 0, 0.5], "ee", weights=(1.0, 2.0, 3.0))
    with pytest.raises(opspace.InvalidArgumentError, match="time_budget"):
        robot.inverse_kinematics([0.5, 0, 0.5], "ee", time_budget=0.0)
    with pytest.raises(opspace.InvalidArgumentError, match="budget_clock"):
        robot.inverse_kinematics([0.5, 0, 0.5], "ee", budget_clock="cpu_time")
    bad = np.eye(3) * 1.1
    with pytest.raises(opspace.InvalidArgumentError):
        robot.inverse_kinematics(bad, "ee")


def test_the_usage_block_of_the_docs_runs():
    """Every ```python block of docs/inverse_kinematics.md runs (and its asserts hold)."""
    import os
    import re

    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docs", "inverse_kinematics.md")
    blocks = re.findall(r"```python\n(.*?)```", open(path, encoding="utf-8").read(), re.S)
    assert blocks
    for code in blocks:
        exec(compile(code, path, "exec"), {})


PLANAR_2R = """<robot name="planar_2r">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="ee"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="0.5" upper="1.0" effort="1" velocity="1"/></joint>
  <joint name="tip" type="fixed"><parent link="l2"/><child link="ee"/><origin xyz="1 0 0"/></joint>
</robot>"""


def test_out_of_reach_only_beyond_the_reach_otherwise_not_converged():
    """A planar 2R (links 1 m, 1 m: reach 2 m) with q2 limited to [0.5, 1.0]: a target at
    1.99 m is within the reach but the limits forbid it (it needs q2 ≈ 0.14): not_converged,
    with the closest pose the limits allow (q2 at its lower limit, distance √(2 + 2 cos 0.5)),
    after restarts; a target at 2.5 m is beyond the reach: out_of_reach, no restart, the arm
    stretched towards it as far as the limits allow."""
    robot = opspace.Robot.from_urdf_string(PLANAR_2R)
    assert abs(robot.inverse_kinematics([1.0, 1.0, 0.0], "ee").reach - 2.0) < 1e-12
    r = robot.inverse_kinematics([1.99, 0.0, 0.0], "ee", time_budget=None, restarts=20)
    assert not r.success and r.reason == "not_converged" and r.restarts == 20
    assert abs(r.q[1] - 0.5) < 1e-9
    assert abs(r.position_residual - (1.99 - np.sqrt(2 + 2 * np.cos(0.5)))) < 1e-6
    # with the default budget as well
    assert robot.inverse_kinematics([1.99, 0.0, 0.0], "ee").reason == "not_converged"
    r = robot.inverse_kinematics([2.5, 0.0, 0.0], "ee")
    assert r.reason == "out_of_reach" and r.restarts == 0
    assert abs(r.position_residual - (2.5 - np.sqrt(2 + 2 * np.cos(0.5)))) < 1e-6


def test_default_seed_on_ball_joints():
    # MJCF ball joints: the default seed (the middle of the ranges) must be a unit quaternion
    # per ball joint; a zero one made every unseeded solve raise QuaternionError
    from mjcf_models import dm_control_model

    robot = opspace.Robot.from_mjcf(dm_control_model("ball_joints"))
    for seed in range(5):
        T = robot.frame_pose(robot.random_configuration(seed=seed), "gripsite")
        for target in (T[:3, 3], T):
            r = robot.inverse_kinematics(target, "gripsite")
            assert r.success, r
            got = robot.frame_pose(r.q, "gripsite")
            assert np.linalg.norm(got[:3, 3] - T[:3, 3]) < 1e-6
            for i in (0, 4):  # the two ball joints' quaternions stay unit
                assert abs(np.linalg.norm(r.q[i:i + 4]) - 1.0) < 1e-9
