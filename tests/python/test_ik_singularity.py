"""robot.singularity_analysis on Panda, UR5 and PUMA 560 at singular configurations:
detection, the lost direction named correctly, and agreement of that direction
with the SVD (numpy) of Pinocchio's Jacobian of the same URDF."""

import numpy as np
import pytest

import opspace
from conftest import PinPair, erd_urdf


def pin_jacobian(pair, q, frame):
    pin = pair.pin
    qp = pair.q_to_pin(q)
    fid = pair.model.getFrameId(frame)
    pin.computeJointJacobians(pair.model, pair.data, qp)
    pin.updateFramePlacements(pair.model, pair.data)
    J = pin.getFrameJacobian(pair.model, pair.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    return pair.v_from_pin(J)


def lost(report):
    return [d for d in report["lost"] if not d["structural"]]


def parallel(a, b):
    return abs(np.dot(a, b)) / (np.linalg.norm(a) * np.linalg.norm(b))


def check_against_pinocchio(pair, q, frame, report):
    J = pin_jacobian(pair, q, frame)
    U, s, Vt = np.linalg.svd(J)
    u = U[:, -1]
    ours = lost(report)[0]["direction"]
    assert parallel(u, ours) > 1 - 1e-9, (u, ours)
    assert s[-1] < 1e-9


def test_ur5_stretched_elbow_loses_the_translation_along_the_arm():
    pair = PinPair(erd_urdf("ur5"))
    robot = pair.robot
    q = np.array([0.4, -1.0, 0.0, -0.5, 1.2, 0.3])  # elbow_joint = 0: upper arm and forearm aligned
    r = robot.singularity_analysis(q, "tool0", tol=1e-9)
    print(r["text"])
    assert r["singular"] and r["rank"] == 5
    d = lost(r)[0]
    # the axis of the three parallel joints (shoulder lift, elbow, wrist 1) and the arm line
    a = robot.jacobian(q, "tool0")[3:, 1]
    o2 = robot.frame_pose(q, "shoulder_lift_joint")[:3, 3]
    o3 = robot.frame_pose(q, "elbow_joint")[:3, 3]
    arm = (o3 - o2) - ((o3 - o2) @ a) * a
    # mostly a translation nearly along the arm line (the exact left singular vector mixes
    # in a little rotation: tool0 and the wrist axes are offset from the arm line)
    assert np.linalg.norm(d["translation"]) ** 2 > 0.9
    assert parallel(d["translation"], arm) > 0.98
    assert d["description"].startswith("translation along")
    check_against_pinocchio(pair, q, "tool0", r)


def test_ur5_wrist_singularity():
    pair = PinPair(erd_urdf("ur5"))
    robot = pair.robot
    q = np.array([0.3, -1.0, 1.0, -0.5, 0.0, 0.3])  # wrist_2 = 0: wrist 1 and wrist 3 axes parallel
    J = robot.jacobian(q, "tool0")
    assert parallel(J[3:, 3], J[3:, 5]) > 1 - 1e-12
    r = robot.singularity_analysis(q, "tool0", tol=1e-9)
    print(r["text"])
    assert r["rank"] == 5
    d = lost(r)[0]
    # no joint velocity has a component along the lost direction: uᵀJ = 0
    np.testing.assert_allclose(d["direction"] @ J, 0, atol=1e-12)
    n = np.cross(J[3:, 3], J[3:, 4])
    assert "rotation about" in d["description"]
    check_against_pinocchio(pair, q, "tool0", r)
    # the orientation block of the wrist alone: rank 2, lost rotation about z4 × z5
    Jw = J[3:, 3:]
    r = opspace.linalg.analyze(Jw, rows="orientation")
    assert r["rank"] == 2 and parallel(lost(r)[0]["rotation"], n) > 1 - 1e-12


def test_panda_upright_loses_the_rotation_about_x():
    robot = opspace.models.load("panda")
    r = robot.singularity_analysis(np.zeros(7), "ee", tol=1e-9)
    assert r["rank"] == 5
    assert lost(r)[0]["description"] == "rotation about (+1.000, +0.000, +0.000)"
    assert r["null_motions"].shape == (7, 2)


def test_puma_wrist_singularity_at_q5_zero():
    robot = opspace.models.load("puma560")
    q = np.array([0.3, 0.5, -1.0, 0.6, 0.0, 0.2])
    r = robot.singularity_analysis(q, "ee", tol=1e-9)
    assert r["rank"] == 5
    z4 = robot.frame_pose(q, "joint4")[:3, 2]
    z5 = robot.frame_pose(q, "joint5")[:3, 2]
    # "ee" is the wrist centre: the rotation part of the lost direction is along z4 × z5
    assert parallel(lost(r)[0]["rotation"], np.cross(z4, z5)) > 1 - 1e-9


def test_batch_analysis_and_singular_values():
    robot = opspace.models.load("puma560")
    Q = robot.random_configuration(seed=2, n=8)
    Q[3, 4] = 0.0
    rs = robot.singularity_analysis(Q, "ee", tol=1e-9)
    assert isinstance(rs, list) and len(rs) == 8
    assert rs[3]["singular"] and not any(rs[k]["singular"] for k in (0, 1, 2))
    S = robot.singular_values(Q, "ee")
    assert S.shape == (8, 6)
    for k in range(8):
        np.testing.assert_allclose(S[k], np.linalg.svd(robot.jacobian(Q[k], "ee"), compute_uv=False), atol=1e-12)
    w = robot.manipulability(Q, "ee")
    np.testing.assert_allclose(w, [abs(np.linalg.det(robot.jacobian(Q[k], "ee"))) for k in range(8)], atol=1e-12)
    assert robot.manipulability(Q[0], "ee", task="position") > 0
    with pytest.raises(opspace.InvalidArgumentError):
        robot.singularity_analysis(Q[0], "ee", task="twist")
