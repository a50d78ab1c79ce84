"""Kinematics from Python on built-in models: closed forms, finite differences,
batching and errors."""

import numpy as np
import pytest

import opspace


def test_rp_arm_jacobian_closed_form():
    """The notes' RP arm: ⁰J = [[-d2 s1, c1], [d2 c1, s1]] and ¹J = [[0, 1], [d2, 0]]."""
    robot = opspace.models.load("rp_arm")
    for q1, d2 in [(0.3, 0.7), (-1.2, 1.5), (2.5, 0.2)]:
        q = np.array([q1, d2])
        J0 = robot.jacobian(q, "ee")
        s1, c1 = np.sin(q1), np.cos(q1)
        np.testing.assert_allclose(J0[:2], [[-d2 * s1, c1], [d2 * c1, s1]], atol=1e-14)
        np.testing.assert_allclose(J0[5], [1.0, 0.0], atol=1e-14)
        J1 = robot.jacobian(q, "ee", expressed="local")
        np.testing.assert_allclose(J1[:2], [[0.0, 1.0], [d2, 0.0]], atol=1e-14)
        # ⁰J = R(q1) ¹J, as in the notes
        R = np.array([[c1, -s1], [s1, c1]])
        np.testing.assert_allclose(J0[:2], R @ J1[:2], atol=1e-14)


def test_jacobian_matches_finite_differences_planar():
    robot = opspace.models.load("planar_2r")
    q = np.array([0.4, -0.9])
    J = robot.jacobian(q, "ee")
    h = 1e-6
    for k in range(2):
        dq = np.zeros(2)
        dq[k] = h
        dp = (robot.frame_pose(q + dq, "ee")[:3, 3] - robot.frame_pose(q - dq, "ee")[:3, 3]) / (2 * h)
        np.testing.assert_allclose(J[:3, k], dp, atol=1e-8)


def test_batch_equals_loop():
    robot = opspace.models.load("planar_2r")
    Q = robot.random_configuration(seed=3, n=64)
    V = np.random.default_rng(0).normal(size=(64, 2))
    Jb = robot.jacobian(Q, "ee")
    Ab = robot.jacobian_dot_times_v(Q, V, "ee")
    assert Jb.shape == (64, 6, 2) and Ab.shape == (64, 6)
    for k in range(64):
        np.testing.assert_array_equal(Jb[k], robot.jacobian(Q[k], "ee"))
        np.testing.assert_array_equal(Ab[k], robot.jacobian_dot_times_v(Q[k], V[k], "ee"))


def test_errors_are_specific():
    robot = opspace.models.load("planar_2r")
    with pytest.raises(opspace.ShapeError, match=r"expected shape \(2,\) or \(N, 2\), got \(3,\)"):
        robot.jacobian(np.zeros(3), "ee")
    with pytest.raises(opspace.ShapeError):
        robot.jacobian(np.zeros((4, 3)), "ee")
    with pytest.raises(opspace.NonFiniteError, match="index 1"):
        robot.jacobian([0.0, np.nan], "ee")
    with pytest.raises(opspace.NonFiniteError):
        robot.frame_pose([np.inf, 0.0], "ee")
    with pytest.raises(opspace.FrameError, match="known frames: .*ee"):
        robot.jacobian(np.zeros(2), "no_such_frame")
    with pytest.raises(KeyError):  # FrameError is also a KeyError
        robot.jacobian(np.zeros(2), "no_such_frame")
    with pytest.raises(opspace.ShapeError, match="same length"):
        robot.jacobian_dot_times_v(np.zeros((3, 2)), np.zeros((4, 2)), "ee")
    with pytest.raises(opspace.InvalidArgumentError):
        robot.jacobian(np.zeros(2), "ee", expressed="sideways")
    with pytest.raises(opspace.UnknownModelError, match="built-in models"):
        opspace.models.load("no_such_robot")
    with pytest.raises(TypeError):
        opspace.Robot()


def test_add_frame_point_and_offset_agree():
    robot = opspace.models.load("planar_2r")
    T = np.eye(4)
    T[:3, 3] = [0.1, 0.2, 0.0]
    robot.add_frame("tool", "ee", T)
    q = np.array([0.2, 0.3])
    np.testing.assert_allclose(robot.jacobian(q, "tool"), robot.jacobian(q, "ee", point=[0.1, 0.2, 0.0]), atol=1e-14)
    np.testing.assert_allclose(robot.frame_pose(q, "tool"), robot.frame_pose(q, "ee") @ T, atol=1e-14)
