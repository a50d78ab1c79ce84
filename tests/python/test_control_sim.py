"""Controllers and the simulator from Python: decoupled closed loop against
the analytic second-order solution, a Python callback controller equal to the
built-in one, model estimates separate from the simulated robot, motion in
contact, the log and its CSV, divergence, and bad input."""

import numpy as np
import pytest

import opspace
from opspace import control, sim, trajectory


def analytic(kp, kv, e0, t):
    w = np.sqrt(kp)
    z = kv / (2 * w)
    wd = w * np.sqrt(1 - z * z)
    return np.exp(-z * w * t) * (e0 * np.cos(wd * t) + z * w * e0 / wd * np.sin(wd * t))


def test_decoupled_panda_error_follows_the_second_order_law():
    robot = opspace.models.load("panda")
    q0 = np.array([0.2, -0.4, 0.1, -2.0, 0.2, 1.8, 0.5])
    T0 = robot.frame_pose(q0, "ee")
    goal = T0[:3, 3] + [0.08, -0.05, 0.06]
    kp, kv = 100.0, 14.0
    c = control.operational_space(
        robot,
        [control.task("ee", orientation="quaternion", goal=goal, orientation_goal=T0[:3, :3], kp=kp, kv=kv)],
        posture=control.posture(q=q0, kp=25.0, kv=10.0),
    )
    log = sim.simulate(robot, c, q0=q0, duration=1.5, dt=5e-4)
    assert log.x.shape == (3000, 6)
    e0 = T0[:3, 3] - goal
    err = log.x[:, :3] - goal
    gap = np.abs(err - analytic(kp, kv, e0[None, :], log.t[:, None])).max()
    assert gap < 5e-3 * np.abs(e0).max(), gap
    # the task x_d logged is the goal
    np.testing.assert_allclose(log.x_d[:, :3], np.tile(goal, (3000, 1)))


def test_python_callback_controller_equals_the_builtin():
    robot = opspace.models.load("planar_2r")  # horizontal: g = 0, so PD + ĝ is plain PD
    q_goal = np.array([0.7, -0.4])
    kp, kv = 30.0, 6.0
    builtin = control.joint_pd(robot, q_goal, kp, kv)
    log1 = sim.simulate(robot, builtin, q0=[0.0, 0.5], duration=0.5)
    calls = []

    def pd(t, q, v):
        calls.append(t)
        return -kp * (q - q_goal) - kv * v

    log2 = sim.simulate(robot, pd, q0=[0.0, 0.5], duration=0.5)
    assert len(calls) == 500
    np.testing.assert_allclose(log2.q, log1.q, atol=1e-13)
    np.testing.assert_allclose(log2.tau, log1.tau, atol=1e-11)
    assert log2.x.shape == (500, 0)


def test_model_error_is_visible_and_perfect_estimates_decouple():
    # the estimate is a lighter arm: decoupling is then imperfect, the error no longer follows the law
    true = opspace.models.load("planar_2r")
    wrong = opspace.Robot.from_dh(
        [dict(a=1.0, mass=0.7, com=[-0.5, 0, 0], inertia=[1e-6, 0.06, 0.06, 0, 0, 0]), dict(a=1.0, mass=0.7, com=[-0.5, 0, 0], inertia=[1e-6, 0.06, 0.06, 0, 0, 0])]
    )
    q0 = np.array([0.3, 1.2])
    x0 = true.frame_pose(q0, "ee")[:3, 3]
    goal = x0[:2] + [-0.15, 0.1]
    kp, kv = 100.0, 14.0

    def gap(estimate, frame):
        c = control.operational_space(estimate, [control.task(frame, rows=[0, 1], goal=goal, kp=kp, kv=kv)])
        log = sim.simulate(true, c, q0=q0, duration=1.5, dt=5e-4)
        return np.abs(log.x - goal - analytic(kp, kv, (x0[:2] - goal)[None, :], log.t[:, None])).max()

    g_true = gap(true, "ee")
    g_wrong = gap(wrong, wrong.frame_names[-1])
    assert g_true < 1e-3, g_true
    assert g_wrong > 10 * g_true, (g_wrong, g_true)


def test_pressing_on_a_plane_from_python():
    robot = opspace.models.load("panda")
    q0 = np.array([0.0, 0.3, 0.0, -2.0, 0.0, 2.3, 0.8])
    p0 = robot.frame_pose(q0, "ee")[:3, 3]
    floor = p0[2] - 0.002
    tr = trajectory.min_jerk([p0[0], p0[1], floor], [p0[0] + 0.1, p0[1] - 0.08, floor], duration=2.0, t0=0.5)
    c = control.operational_space(
        robot,
        [control.task("ee", trajectory=tr, law="tracking", kp=400, kv=40)],
        posture=control.posture(q=q0, kp=20, kv=8),
        force=control.force([[0, 0, 1]], [0, 0, -15.0], kpf=1.0, kif=10.0, kvf=30.0, contact=0),
    )
    log = sim.simulate(robot, c, q0=q0, duration=4.0, contacts=[("ee", [0, 0, 0])], plane=sim.plane([0, 0, floor], [0, 0, 1], 2e4, 200.0))
    late = log.t > 1.0
    f = log.contact_force[:, 0, :]
    assert np.abs(f[late, 2] - 15.0).max() < 0.05
    assert np.abs(log.x[late, :2] - log.x_d[late, :2]).max() < 1e-4
    assert abs(f[-1, 2] - 15.0) < 1e-2


def test_log_to_csv_round_trips(tmp_path):
    robot = opspace.models.load("planar_2r")
    c = control.operational_space(robot, [control.task("ee", rows=[0, 1], goal=[1.0, 1.0])])
    log = sim.simulate(robot, c, q0=[0.3, 1.2], duration=0.05, contacts=["ee"], plane=sim.plane([1.5, 0, 0], [-1, 0, 0]))
    path = tmp_path / "log.csv"
    log.to_csv(path)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    header = path.read_text().splitlines()[0].split(",")
    assert header[:3] == ["t", "q0", "q1"] and header[-1] == "f0_z"
    assert data.shape == (50, 1 + 2 + 2 + 2 + 2 + 2 + 3)
    np.testing.assert_array_equal(data[:, 0], log.t)
    np.testing.assert_array_equal(data[:, 1:3], log.q)
    np.testing.assert_array_equal(data[:, 7:9], log.x)


def test_divergence_raises_with_time_step_and_the_log():
    robot = opspace.models.load("planar_2r")

    def pump(t, q, v):
        return 20.0 * v + 0.1

    with pytest.raises(opspace.SimulationDiverged) as e:
        sim.simulate(robot, pump, q0=[0.1, 0.5], duration=10.0, max_speed=50.0)
    err = e.value
    assert "v[" in str(err) and 0 < err.time < 10.0
    assert len(err.log) == err.step and np.isfinite(err.log.v).all()
    # a controller returning NaN
    with pytest.raises(opspace.SimulationDiverged, match="Γ"):
        sim.simulate(robot, lambda t, q, v: np.full(2, np.nan), q0=[0.1, 0.5], duration=1.0)


def test_bad_input_gets_specific_exceptions():
    robot = opspace.models.load("panda")
    q, v = robot.neutral(), np.zeros(7)
    with pytest.raises(opspace.FrameError):
        robot.opspace_dynamics(q, v, "no_such_frame")
    with pytest.raises(KeyError):
        control.operational_space(robot, [control.task("no_such_frame")])
    with pytest.raises(opspace.ShapeError):
        robot.opspace_dynamics(q, v, np.zeros((6, 6)))
    with pytest.raises(opspace.ShapeError):
        robot.opspace_dynamics(q, v, np.zeros((3, 7)), jdot_v=np.zeros(4))
    with pytest.raises(opspace.NonFiniteError):
        robot.opspace_dynamics(q, v, np.full((3, 7), np.nan))
    with pytest.raises(opspace.InvalidArgumentError, match="kp"):
        control.joint_pd(robot, q, -1.0, 1.0)
    with pytest.raises(opspace.InvalidArgumentError, match="kv"):
        control.operational_space(robot, [control.task("ee", kv=-3.0)])
    c = control.joint_pd(robot, q, 1.0, 1.0)
    for dt in (0.0, -1e-3):
        with pytest.raises(opspace.InvalidArgumentError, match="dt"):
            sim.simulate(robot, c, q0=q, duration=0.1, dt=dt)
    with pytest.raises(opspace.InvalidArgumentError):
        sim.simulate(robot, c, q0=q, duration=0.1, integrator="leapfrog")
    with pytest.raises(opspace.SingularityError):
        p2 = opspace.models.load("planar_2r")
        p2.opspace_dynamics([0.3, 0.0], [0.0, 0.0], p2.jacobian([0.3, 0.0], "ee")[:2])
    d = opspace.models.load("planar_2r").opspace_dynamics([0.3, 0.0], [0, 0], opspace.models.load("planar_2r").jacobian([0.3, 0.0], "ee")[:2], regularization="damped", threshold=1e-3, k=0.05)
    assert d.regularized is True and np.isfinite(d.Lambda).all()
    with pytest.raises(opspace.ShapeError):
        sim.simulate(opspace.models.load("planar_2r"), c, q0=[0, 0], duration=0.1)


def test_trajectories_from_python():
    tr = trajectory.min_jerk([0.0, 1.0], [1.0, -1.0], duration=2.0, t0=1.0)
    assert tr.dim == 2
    x, xd, xdd = tr.sample(2.0)
    np.testing.assert_allclose(x, [0.5, 0.0], atol=1e-14)
    h = 1e-6
    xp, _, _ = tr.sample(2.3 + h)
    xm, _, _ = tr.sample(2.3 - h)
    np.testing.assert_allclose((xp - xm) / (2 * h), tr.sample(2.3)[1], atol=1e-7)
    R1 = robot_rot = opspace.models.load("panda").frame_pose(np.full(7, 0.3) * [1, 1, 1, -3, 1, 3, 1], "ee")[:3, :3]
    s = trajectory.slerp(np.eye(3), robot_rot, duration=1.0)
    np.testing.assert_allclose(s.sample(5.0)[0], R1, atol=1e-12)
    with pytest.raises(opspace.InvalidArgumentError):
        trajectory.min_jerk([0.0], [1.0], duration=0.0)
