"""Issue 14: wrong or silent answers. Precision of far-away floating bases
(against Pinocchio and against the same robot at the origin: uniform gravity
makes the dynamics invariant under a translation of the base), zero
quaternions, singular tasks, the demo on every arm of example-robot-data,
batched task Jacobians, divergence inside an RK4 step, a step longer than the
simulation."""

import os

import numpy as np
import pytest

import opspace
from opspace import cli, control, sim
from conftest import PinPair, erd_urdf, _erd_root


def rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


# --------------------------------------------------------------------------- far-away floating bases


def _far(pair, q, distance):
    qf = q.copy()
    qf[:3] = [distance, 0.3 * distance, 0.0]
    return qf


def test_solo12_forward_dynamics_at_10_km():
    pair = PinPair(erd_urdf("solo12"), floating_base=True)
    pin, r = pair.pin, pair.robot
    rng = np.random.default_rng(5)
    q = r.random_configuration(seed=5)
    v, tau = rng.standard_normal(r.nv), rng.standard_normal(r.nv)
    near = r.forward_dynamics(q, v, tau)
    worst_pin = worst_shift = 0.0
    for d in (1e3, 1e4, 1e6):
        qf = _far(pair, q, d)
        a = r.forward_dynamics(qf, v, tau)
        ap = pair.v_from_pin(pin.aba(pair.model, pair.data, pair.q_to_pin(qf), pair.v_to_pin(v), pair.v_to_pin(tau)))
        worst_pin, worst_shift = max(worst_pin, rel(a, ap)), max(worst_shift, rel(a, near))
    print(f"Solo12 ABA at 10 km: relative to Pinocchio {worst_pin:.1e}, to the origin {worst_shift:.1e}")
    assert worst_pin < 1e-11 and worst_shift < 1e-11


def test_ur5_floating_mass_matrix_at_1e6_m():
    pair = PinPair(erd_urdf("ur5"), floating_base=True)
    pin, r = pair.pin, pair.robot
    q = r.random_configuration(seed=6)
    near = r.mass_matrix(q)
    qf = _far(pair, q, 1e6)
    M = r.mass_matrix(qf)
    Mp = pin.crba(pair.model, pair.data, pair.q_to_pin(qf))
    Mp = np.triu(Mp) + np.triu(Mp, 1).T
    e_pin, e_shift = rel(M, pair.mat_from_pin(Mp)), rel(M, near)
    print(f"UR5 floating-base A at 1e6 m: relative to Pinocchio {e_pin:.1e}, to the origin {e_shift:.1e}")
    assert e_pin < 1e-10 and e_shift < 1e-10


def test_solo12_dynamics_and_world_jacobians_at_1e6_m():
    """Everything computed with world-frame spatial quantities, at 1e6 m: the
    same as at the origin (uniform gravity: a translation of the base changes
    none of them) and as Pinocchio. RNEA, b, g are compared with Pinocchio at
    1e6 m; the world Jacobians (a foot's J and J̇q̇, the centre-of-mass Jacobian,
    the centroidal momentum matrix) with Pinocchio at the origin, because
    Pinocchio's own world-frame Jacobians lose ~1e-10 at 1e6 m (printed)."""
    pair = PinPair(erd_urdf("solo12"), floating_base=True)
    pin, r = pair.pin, pair.robot
    rng = np.random.default_rng(7)
    q = r.random_configuration(seed=7)
    v, a = rng.standard_normal(r.nv), rng.standard_normal(r.nv)
    foot = "FL_FOOT"
    fid = pair.model.getFrameId(foot)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def ours(qq):
        return {
            "rnea": r.inverse_dynamics(qq, v, a),
            "b": r.coriolis_centrifugal(qq, v),
            "g": r.gravity(qq),
            "J": r.jacobian(qq, foot),
            "Jdot v": r.jacobian_dot_times_v(qq, v, foot),
            "J_com": r.com_jacobian(qq),
            "A_G": r.centroidal_momentum_matrix(qq),
        }

    def pinocchio(qq):
        qp, vp, ap = pair.q_to_pin(qq), pair.v_to_pin(v), pair.v_to_pin(a)
        m, d = pair.model, pair.data
        out = {"rnea": pair.v_from_pin(pin.rnea(m, d, qp, vp, ap))}
        out["g"] = pair.v_from_pin(pin.computeGeneralizedGravity(m, d, qp))
        out["b"] = pair.v_from_pin(pin.nonLinearEffects(m, d, qp, vp)) - out["g"]
        pin.computeJointJacobians(m, d, qp)
        pin.framesForwardKinematics(m, d, qp)
        out["J"] = pair.v_from_pin(pin.getFrameJacobian(m, d, fid, lwa))
        pin.forwardKinematics(m, d, qp, vp, 0 * vp)
        out["Jdot v"] = pin.getFrameClassicalAcceleration(m, d, fid, lwa).vector
        out["J_com"] = pair.v_from_pin(pin.jacobianCenterOfMass(m, d, qp))
        out["A_G"] = pair.v_from_pin(pin.computeCentroidalMap(m, d, qp))
        return out

    near = ours(q)
    qf = _far(pair, q, 1e6)
    far, pin_near, pin_far = ours(qf), pinocchio(q), pinocchio(qf)
    worst = {}
    for k, x in far.items():
        peer = pin_far[k] if k in ("rnea", "b", "g") else pin_near[k]
        worst[k] = (rel(x, near[k]), rel(x, peer))
        print(f"Solo12 {k:<7} at 1e6 m: relative to the origin {worst[k][0]:.1e}, to Pinocchio {worst[k][1]:.1e}"
              f" (Pinocchio at 1e6 m vs at the origin: {rel(pin_far[k], pin_near[k]):.1e})")
    bad = {k: w for k, w in worst.items() if not (w[0] < 1e-12 and w[1] < 1e-11)}
    assert not bad, bad


# --------------------------------------------------------------------------- quaternions


@pytest.mark.parametrize("scale", [0.0, 1e-20, 1e-300])
def test_zero_or_tiny_quaternion_is_refused(scale):
    r = opspace.Robot.from_urdf(erd_urdf("solo12"), floating_base=True)
    q = r.neutral()
    q[3:7] = scale * np.array([1.0, 0.0, 0.0, 0.0])
    v = np.zeros(r.nv)
    calls = {
        "mass_matrix": lambda: r.mass_matrix(q),
        "forward_dynamics": lambda: r.forward_dynamics(q, v, v),
        "jacobian": lambda: r.jacobian(q, r.frame_names[-1]),
        "frame_pose": lambda: r.frame_pose(q, r.frame_names[-1]),
        "integrate": lambda: r.integrate(q, v),
    }
    for name, f in calls.items():
        with pytest.raises(opspace.Error) as e:
            f()
        assert not isinstance(e.value, opspace.SingularityError), f"{name}: {e.value}"
        assert "quaternion" in str(e.value), f"{name}: {e.value}"


# --------------------------------------------------------------------------- singular tasks


def _max_torque(robot, frame, q, rows, offset, orientation=None):
    x = robot.frame_pose(q, frame)[:3, 3]
    t = control.task(frame, rows=rows, goal=x[rows] + offset, kp=100.0, kv=20.0, orientation=orientation)
    c = control.operational_space(robot, [t])
    try:
        return float(np.abs(c.torque(0.0, q, np.zeros(robot.nv))).max())
    except opspace.SingularityError as e:  # no torque at all: as bad as an unbounded one
        print(f"  SingularityError: {e}")
        return float("inf")


def test_torque_stays_bounded_at_singular_configurations():
    """The operational-space controller with default settings, a goal 2 cm
    away: max |Γ| at (near-)singular configurations stays within 10x of the
    same task at a well-conditioned configuration."""
    cases = []
    r2 = opspace.models.load("planar_2r")
    ref = _max_torque(r2, "ee", np.array([0.3, 1.2]), [0, 1], np.array([0.02, 0.02]))
    for q2 in (1e-2, 1e-4, 1e-6, 1e-8, 0.0):
        cases.append(("planar_2r q2=%g" % q2, _max_torque(r2, "ee", np.array([0.3, q2]), [0, 1], np.array([0.02, 0.02])), ref))
    puma = opspace.models.load("puma560")
    qp = np.array([0.2, -0.5, 0.6, 0.3, 0.8, 0.1])
    ref = _max_torque(puma, "ee", qp, [0, 1, 2], np.full(3, 0.02), orientation="quaternion")
    for q5 in (1e-3, 1e-6, 0.0):
        q = qp.copy()
        q[4] = q5
        cases.append(("puma560 q5=%g" % q5, _max_torque(puma, "ee", q, [0, 1, 2], np.full(3, 0.02), orientation="quaternion"), ref))
    panda = opspace.models.load("panda")
    qn = panda.random_configuration(seed=1)
    ref = _max_torque(panda, "ee", qn, [0, 1, 2], np.full(3, 0.02), orientation="quaternion")
    cases.append(("panda q=0", _max_torque(panda, "ee", np.zeros(7), [0, 1, 2], np.full(3, 0.02), orientation="quaternion"), ref))
    for name, tau, ref in cases:
        print(f"{name:<20} max |tau| = {tau:10.4g} N m (regular configuration: {ref:.4g})")
    bad = [(n, t, ref) for n, t, ref in cases if not np.isfinite(t) or t > 10 * ref]
    assert not bad, bad


def test_singularity_analysis_sees_a_near_singular_2r():
    r = opspace.models.load("planar_2r")
    a = r.singularity_analysis(np.array([0.3, 1e-8]), "ee", task="position")
    # the singular values are 1e-8 apart in scale: rank 1 for the planar task
    s = np.asarray(a["singular_values"])
    assert s[-1] / s[0] < 1e-7
    assert a["singular"] and not a["full_rank"], a["text"]


def test_regularization_engages_relative_to_the_task_scale():
    """The same near-singular 2R, scaled by 1000 in length and mass: the
    treatment engages at the same configuration (it depends on the
    conditioning of the task, not on its units)."""
    small = opspace.models.load("planar_2r")
    big = opspace.Robot.from_dh([dict(a=1000.0, mass=1000.0, com=[-500.0, 0, 0]), dict(a=1000.0, mass=1000.0, com=[-500.0, 0, 0])])
    J = np.zeros((2, 2))
    for q2 in (1e-3, 1e-5):
        q, v = np.array([0.3, q2]), np.zeros(2)
        flags = []
        for r, frame in ((small, "ee"), (big, "ee")):
            J = r.jacobian(q, frame)[:2]
            flags.append(r.opspace_dynamics(q, v, J, regularization="damped").regularized)
        assert flags == [True, True], (q2, flags)


def test_the_blend_engages_relative_to_the_task_scale():
    """The default treatment (blended) of a 2R of point masses and of the same 2R scaled by
    1000 in length and mass engages at the same configurations, with the same weights: Λ of
    the big one is exactly 1000 times that of the small one."""
    small = opspace.Robot.from_dh([dict(a=1.0, mass=1.0, com=[-0.5, 0, 0]), dict(a=1.0, mass=1.0, com=[-0.5, 0, 0])])
    big = opspace.Robot.from_dh([dict(a=1000.0, mass=1000.0, com=[-500.0, 0, 0]), dict(a=1000.0, mass=1000.0, com=[-500.0, 0, 0])])
    seen = set()
    for q2 in (0.5, 0.05, 0.03, 0.02, 1e-2, 1e-3):
        q, v = np.array([0.3, q2]), np.zeros(2)
        out = [r.opspace_dynamics(q, v, r.jacobian(q, "ee")[:2], regularization="blended") for r in (small, big)]
        assert out[0].regularized == out[1].regularized and out[0].singular == out[1].singular, q2
        # Λ scales with the mass (1000) only: the treatment is the same
        np.testing.assert_allclose(out[1].Lambda, 1000.0 * out[0].Lambda, rtol=1e-9)
        seen.add(out[0].regularized)
    assert seen == {True, False}


def test_the_controller_reports_the_singular_directions():
    """At the stretched 2R the radial direction is singular: the controller says so (one
    direction, radial, removed entirely); at a regular configuration nothing is reported.
    On the Panda at q = 0 the reported directions u are the lost ones: Jᵀu = 0."""
    r = opspace.models.load("planar_2r")
    c = control.operational_space(r, [control.task("ee", rows=[0, 1], goal=[1.5, 0.5])])
    c.torque(0.0, np.array([0.3, 1e-6]), np.zeros(2))
    rep = c.singularity()[0]
    assert rep["applied"] and rep["singular"] == 1 and rep["dropped"] == 1, rep
    radial = np.array([np.cos(0.3), np.sin(0.3)])
    assert abs(abs(rep["directions"][0] @ radial) - 1.0) < 1e-6 and rep["weights"][0] == 0.0, rep
    c.torque(0.0, np.array([0.3, 1.2]), np.zeros(2))
    rep = c.singularity()[0]
    assert not rep["applied"] and rep["singular"] == 0 and rep["directions"].shape == (0, 2)
    panda = opspace.models.load("panda")
    q = np.zeros(7)
    d = panda.opspace_dynamics(q, np.zeros(7), "ee", regularization="blended")
    J = panda.jacobian(q, "ee")
    assert d.regularized and d.singular >= 1 and d.singular_directions.shape == (d.singular, 6)
    for u in d.singular_directions:
        assert np.linalg.norm(J.T @ u) < 1e-9 * np.linalg.norm(J), (u, J.T @ u)
    # without a treatment: a typed error naming the Python argument
    with pytest.raises(opspace.SingularityError, match='regularization="blended"'):
        panda.opspace_dynamics(q, np.zeros(7), "ee")


def test_torque_over_a_sweep_into_the_stretched_2r():
    """max |Γ| of the default controller (goal 2 cm away) over a sweep of q2 from 1.2 to 0:
    bounded (the blend's peak, where a direction is partly kept, is the largest), while the
    exact Λ (regularization=None) grows as 1/q2."""
    r2 = opspace.models.load("planar_2r")
    def tau(q2, reg):
        q = np.array([0.3, q2])
        x = r2.frame_pose(q, "ee")[:3, 3]
        t = control.task("ee", rows=[0, 1], goal=x[:2] + 0.02, kp=100.0, kv=20.0, regularization=reg)
        return float(np.abs(control.operational_space(r2, [t]).torque(0.0, q, np.zeros(2))).max())
    sweep = np.concatenate([np.geomspace(1.2, 1e-8, 200), [0.0]])
    blended = np.array([tau(q2, "blended") for q2 in sweep])
    exact = np.array([tau(q2, None) for q2 in sweep[sweep > 1e-6]])
    ref = blended[0]
    k = int(np.argmax(blended))
    print(f"planar_2r sweep: regular {ref:.3f} N m; blended max {blended.max():.3f} N m at q2 = {sweep[k]:.3g} "
          f"({blended.max() / ref:.1f}x); exact Λ max {exact.max():.4g} N m at q2 = {sweep[sweep > 1e-6][-1]:.1g}")
    assert np.all(np.isfinite(blended)) and blended.max() < 50 * ref
    assert exact.max() > 1e4 * ref


# --------------------------------------------------------------------------- the demo on every arm


def _erd_arms():
    root = _erd_root()
    arms = [
        ("panda_description/urdf/panda.urdf", "panda_hand"),
        ("panda_description/urdf/panda_collision.urdf", "panda_hand"),
        ("ur_description/urdf/ur3_robot.urdf", "tool0"),
        ("ur_description/urdf/ur5_robot.urdf", "tool0"),
        ("ur_description/urdf/ur10_robot.urdf", "tool0"),
        # the variants: joint limits ±π (the demo's start and goal come from the limits) and grippers
        ("ur_description/urdf/ur3_joint_limited_robot.urdf", "tool0"),
        ("ur_description/urdf/ur5_joint_limited_robot.urdf", "tool0"),
        ("ur_description/urdf/ur10_joint_limited_robot.urdf", "tool0"),
        ("ur_description/urdf/ur3_gripper.urdf", "tool0"),
        ("ur_description/urdf/ur5_gripper.urdf", "tool0"),
        ("kinova_description/robots/kinova.urdf", None),
        ("xarm_description/urdf/xarm7.urdf", None),
        ("z1_description/urdf/z1.urdf", None),
        ("so_arm_description/urdf/so100.urdf", None),
        ("so_arm_description/urdf/so101.urdf", None),
    ]
    return [pytest.param(os.path.join(root, p), f, id=os.path.basename(p))
            for p, f in arms if os.path.exists(os.path.join(root, p))]


@pytest.mark.parametrize("urdf,frame", _erd_arms())
def test_demo_runs_on_every_arm(urdf, frame):
    robot = opspace.Robot.from_urdf(urdf, balance_inertia=True)
    frame = frame or cli.default_frame(robot)
    log = cli.run_simulation(robot, frame, 5.0, "decoupled", cli.DEMO_KP, cli.DEMO_KV)
    rms, mx, dev, e0 = cli.tracking_errors(log)
    err_end = np.linalg.norm(log["x"][-1] - log["x_d"][-1])
    print(f"{os.path.basename(urdf)} {frame}: RMS {1e3 * rms:.2f} mm, max {1e3 * mx:.2f} mm, final {1e3 * err_end:.3f} mm")
    assert err_end < 1e-3 and mx <= e0 + 1e-3


def test_the_demo_command_on_the_ur5_tool0(tmp_path):
    """The issue's command line, `opspace demo --urdf <ERD>/ur_description/urdf/ur5_robot.urdf
    --frame tool0` (it diverged at 3.3 s): it ends normally, and the log it writes ends at the
    goal with the error never above its initial value."""
    import subprocess, sys
    urdf = erd_urdf("ur5")  # example-robot-data is a test dependency: a missing file fails
    r = subprocess.run([sys.executable, "-m", "opspace", "demo", "--urdf", urdf, "--frame", "tool0", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "diverge" not in (r.stdout + r.stderr).lower()
    head = (tmp_path / "log.csv").read_text().splitlines()[0].split(",")
    log = np.loadtxt(tmp_path / "log.csv", delimiter=",", skiprows=1)
    x = log[:, [i for i, h in enumerate(head) if h.startswith("x_")]]
    xd = log[:, [i for i, h in enumerate(head) if h.startswith("xd_")]]
    err = np.linalg.norm(x - xd, axis=1)
    print(f"opspace demo ur5 tool0: {log[-1, 0]:.2f} s simulated, error {1e3 * err[0]:.1f} mm at start, "
          f"max {1e3 * err.max():.1f} mm, final {1e3 * err[-1]:.4f} mm")
    assert x.shape == xd.shape and x.shape[1] >= 3
    assert log[-1, 0] >= 4.99 and err[-1] < 1e-3 and err.max() <= err[0] + 1e-3


# --------------------------------------------------------------------------- batched task Jacobians


def test_batched_opspace_dynamics_with_batched_jacobians():
    r = opspace.models.load("panda")
    Q = r.random_configuration(seed=3, n=5)
    V = np.random.default_rng(3).standard_normal((5, r.nv))
    Js = r.jacobian(Q, "ee")[:, :3]
    out = r.opspace_dynamics(Q, V, Js)
    for k in range(5):
        one = r.opspace_dynamics(Q[k], V[k], Js[k])
        for name in ("Lambda", "mu", "p", "Jbar", "N"):
            assert np.array_equal(getattr(out, name)[k], getattr(one, name)), name


# --------------------------------------------------------------------------- simulation


def test_divergence_inside_an_rk4_step_is_simulation_diverged():
    r = opspace.models.load("planar_2r")

    def blow_up(t, q, v):
        return np.full(2, 1e200 if t > 0.0105 else 0.0)

    with pytest.raises(opspace.SimulationDiverged) as e:
        sim.simulate(r, blow_up, q0=[0.1, 0.2], duration=1.0, dt=1e-3)
    err = e.value
    assert 0.01 <= err.time <= 0.013 and err.step in (10, 11, 12), (err.time, err.step)
    assert len(err.log) == err.step and np.all(np.isfinite(err.log.q))


def test_a_step_longer_than_the_simulation_is_refused():
    r = opspace.models.load("planar_2r")
    c = control.joint_pd(r, [0.0, 0.0], 10.0, 2.0)
    with pytest.raises(opspace.InvalidArgumentError) as e:
        sim.simulate(r, c, q0=[0.1, 0.2], duration=0.1, dt=2.0)
    assert "dt" in str(e.value) and "duration" in str(e.value)
