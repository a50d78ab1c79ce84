"""Forward kinematics, Jacobians and J̇q̇ agree with Pinocchio on real URDFs of
example-robot-data (Panda, UR5, Solo12 with a floating base), 100 random
configurations each."""

import numpy as np
import pytest

from conftest import PinPair, erd_urdf

CASES = [("panda", False), ("ur5", False), ("solo12", True)]


@pytest.fixture(scope="module", params=CASES, ids=[c[0] for c in CASES])
def pair(request):
    name, floating = request.param
    return PinPair(erd_urdf(name), floating_base=floating)


def test_fk_and_jacobians_match_pinocchio(pair):
    pin = pair.pin
    robot, model, data = pair.robot, pair.model, pair.data
    frames = pair.common_frames()
    assert len(frames) >= 5
    rng = np.random.default_rng(0)
    worst = 0.0
    for k in range(100):
        q = robot.random_configuration(seed=k)
        v = rng.normal(size=robot.nv)
        qp, vp = pair.q_to_pin(q), pair.v_to_pin(v)
        pin.forwardKinematics(model, data, qp, vp, np.zeros(model.nv))
        pin.computeJointJacobians(model, data, qp)
        pin.updateFramePlacements(model, data)
        poses = robot.frame_poses(q)
        names = robot.frame_names
        for name in frames:
            fid = model.getFrameId(name)
            T = poses[names.index(name)]
            np.testing.assert_allclose(T, data.oMf[fid].homogeneous, atol=1e-10, err_msg=name)
            for ref, mine in (("world", pin.LOCAL_WORLD_ALIGNED), ("local", pin.LOCAL)):
                Jp = pair.v_from_pin(pin.getFrameJacobian(model, data, fid, mine))
                J = robot.jacobian(q, name, expressed=ref)
                np.testing.assert_allclose(J, Jp, atol=1e-10, err_msg=f"{name} {ref}")
                a = pin.getFrameClassicalAcceleration(model, data, fid, mine)
                ap = np.concatenate([a.linear, a.angular])
                am = robot.jacobian_dot_times_v(q, v, name, expressed=ref)
                np.testing.assert_allclose(am, ap, atol=1e-9, err_msg=f"J̇q̇ {name} {ref}")
                worst = max(worst, np.abs(J - Jp).max())
    print(f"\n{robot.name}: max |J - J_pin| over 100 configurations = {worst:.2e}")


def test_batch_jacobian_matches_pinocchio(pair):
    pin = pair.pin
    robot, model, data = pair.robot, pair.model, pair.data
    name = pair.common_frames()[-1]
    fid = model.getFrameId(name)
    Q = robot.random_configuration(seed=5, n=50)
    Jb = robot.jacobian(Q, name)
    for k in range(50):
        Jp = pin.computeFrameJacobian(model, data, pair.q_to_pin(Q[k]), fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(Jb[k], pair.v_from_pin(Jp), atol=1e-10)
