"""robot.task_jacobian: finite differences of robot.task_coordinates on Panda and
UR5, agreement with robot.jacobian for Cartesian positions, batching, errors."""

import numpy as np
import pytest

import opspace
from conftest import erd_urdf

REPS = [(p, r) for p in ("cartesian", "cylindrical", "spherical") for r in ("quaternion", "direction_cosines", "euler_zxz", "euler_zyz", "rpy", None)]


def robots():
    return [(opspace.models.load("panda"), "ee"), (opspace.Robot.from_urdf(erd_urdf("ur5")), "tool0")]


@pytest.mark.parametrize("position,rotation", REPS)
def test_task_jacobian_is_the_derivative_of_the_task_coordinates(position, rotation):
    rng = np.random.default_rng(20)
    h = 1e-6
    for robot, frame in robots():
        checked = 0
        for seed in range(60):
            q = robot.random_configuration(seed=seed)
            try:
                Jx = robot.task_jacobian(q, frame, position=position, rotation=rotation)
            except opspace.SingularityError:
                continue
            x = robot.task_coordinates(q, frame, position=position, rotation=rotation)
            if np.abs(Jx).max() > 50 or (position != "cartesian" and abs(abs(x[1]) - np.pi) < 0.05):
                continue
            if rotation in ("euler_zxz", "euler_zyz", "rpy") and np.any(np.abs(np.abs(x[3:]) - np.pi) < 0.05):
                continue
            dq = rng.normal(size=robot.nq)
            xp = robot.task_coordinates(q + h * dq, frame, position=position, rotation=rotation)
            xm = robot.task_coordinates(q - h * dq, frame, position=position, rotation=rotation)
            if rotation == "quaternion":
                xp[3:] *= np.sign(xp[3:] @ x[3:])
                xm[3:] *= np.sign(xm[3:] @ x[3:])
            np.testing.assert_allclose(Jx @ dq, (xp - xm) / (2 * h), atol=1e-6 * (1 + np.abs(Jx @ dq).max()))
            checked += 1
        assert checked >= 20


def test_cartesian_task_jacobian_rows_equal_the_basic_jacobian():
    for robot, frame in robots():
        Q = robot.random_configuration(seed=1, n=16)
        J0 = robot.jacobian(Q, frame)
        np.testing.assert_allclose(robot.task_jacobian(Q, frame, rotation=None), J0[:, :3], atol=1e-14)
        Jq = robot.task_jacobian(Q, frame)  # quaternion: rows 3.. are ½ λ̌ ω
        assert Jq.shape == (16, 7, robot.nv)
        for k in range(16):
            np.testing.assert_array_equal(Jq[k], robot.task_jacobian(Q[k], frame))


def test_task_jacobian_errors():
    robot = opspace.models.load("panda")
    with pytest.raises(opspace.InvalidArgumentError):
        robot.task_jacobian(robot.neutral(), "ee", rotation="axis_angle")
    with pytest.raises(opspace.FrameError):
        robot.task_jacobian(robot.neutral(), "nope")
    with pytest.raises(opspace.ShapeError):
        robot.task_jacobian(np.zeros(3), "ee")
    # the origin of link 1 stays on the z axis (ρ = 0): cylindrical coordinates are singular there
    with pytest.raises(opspace.SingularityError):
        robot.task_jacobian(robot.random_configuration(seed=3), "panda_link1", position="cylindrical")
