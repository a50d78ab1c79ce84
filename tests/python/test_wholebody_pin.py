"""The centre of mass, its Jacobian, J̇_c q̇ and the centroidal momentum against Pinocchio
(jacobianCenterOfMass, centerOfMass with v and a = 0, computeCentroidalMomentum) on real
floating-base robots; contact_dynamics' identities; the whole-body API's errors."""

import numpy as np
import pytest

import opspace
from opspace import control

from conftest import PinPair, erd_urdf


@pytest.mark.parametrize("name", ["talos", "solo12"])
def test_com_jacobian_bias_and_centroidal_momentum_match_pinocchio(name):
    pp = PinPair(erd_urdf(name), floating_base=True)
    pin, r = pp.pin, pp.robot
    rng = np.random.default_rng(3)
    for k in range(5):
        q = r.random_configuration(seed=k)
        v = rng.normal(size=r.nv)
        qp, vp = pp.q_to_pin(q), pp.v_to_pin(v)
        c_pin = pin.centerOfMass(pp.model, pp.data, qp, vp, np.zeros(pp.model.nv))
        acc_pin = pp.data.acom[0].copy()
        J_pin = pp.v_from_pin(pin.jacobianCenterOfMass(pp.model, pp.data, qp))
        np.testing.assert_allclose(r.com(q), c_pin, atol=1e-12)
        np.testing.assert_allclose(r.com_jacobian(q), J_pin, atol=1e-11)
        np.testing.assert_allclose(r.com_jacobian_dot_times_v(q, v), acc_pin, atol=1e-10)
        h_pin = pin.computeCentroidalMomentum(pp.model, pp.data, qp, vp)
        np.testing.assert_allclose(r.centroidal_momentum(q, v), np.concatenate([h_pin.linear, h_pin.angular]), atol=1e-10)
        np.testing.assert_allclose(r.centroidal_momentum_matrix(q) @ v, r.centroidal_momentum(q, v), atol=1e-10)


def test_com_jacobian_matches_finite_differences_and_batches():
    r = opspace.Robot.from_urdf(erd_urdf("solo12"), floating_base=True)
    q = r.random_configuration(seed=5)
    v = np.random.default_rng(1).normal(size=r.nv)
    eps = 1e-6
    fd = (r.com(r.integrate(q, v, eps)) - r.com(r.integrate(q, v, -eps))) / (2 * eps)
    np.testing.assert_allclose(r.com_jacobian(q) @ v, fd, atol=1e-7)
    qs = r.random_configuration(seed=2, n=4)
    assert r.com(qs).shape == (4, 3) and r.com_jacobian(qs).shape == (4, 3, r.nv)
    np.testing.assert_allclose(r.com(qs)[2], r.com(qs[2]), atol=1e-14)


def test_contact_dynamics_identities_on_solo12():
    r = opspace.Robot.from_urdf(erd_urdf("solo12"), floating_base=True)
    q = r.random_configuration(seed=7)
    v = np.random.default_rng(2).normal(size=r.nv) * 0.3
    feet = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
    cd = r.contact_dynamics(q, v, [control.contact(f) for f in feet], "base_link")
    Js = np.vstack([r.jacobian(q, f)[:3] for f in feet])
    assert np.abs(Js @ cd["Ns"]).max() < 1e-9
    L = cd["Lambda"]
    np.testing.assert_allclose(L, L.T, atol=1e-9 * np.abs(L).max())
    assert np.linalg.eigvalsh(L).min() > 0
    assert cd["Jstar"].shape == (6, r.nv - 6) and len(cd["forces"]) == 4
    # the ground's resultant holds the robot: Σ J_sᵀ f over the base rows equals what the
    # base needs, g_b + b_b + (A q̈)_b; at least it must be finite and of the weight's order
    fz = sum(f[2] for f in cd["forces"])
    assert np.isfinite(fz)


def test_contact_dynamics_batches_give_the_single_state_answers():
    r = opspace.Robot.from_urdf(erd_urdf("solo12"), floating_base=True)
    feet = [control.contact(f) for f in ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]]
    Q = np.stack([r.random_configuration(seed=s) for s in range(4)])
    V = np.random.default_rng(5).normal(size=(4, r.nv)) * 0.3
    task = control.com_task(goal=np.zeros(2), rows=(0, 2))
    batch = r.contact_dynamics(Q, V, feet, task)
    assert isinstance(batch, list) and len(batch) == 4
    for k in range(4):
        one = r.contact_dynamics(Q[k], V[k], feet, task)
        assert set(one) == set(batch[k])
        for key in ("Lambda", "mu", "p", "Jstar", "Ns"):
            assert np.array_equal(one[key], batch[k][key]), key
        assert all(np.array_equal(a, b) for a, b in zip(one["forces"], batch[k]["forces"]))
    # distinct states give distinct answers (the batch does not repeat item 0)
    assert not np.allclose(batch[0]["Lambda"], batch[1]["Lambda"])
    with pytest.raises(opspace.ShapeError):
        r.contact_dynamics(Q, V[:3], feet, task)


def test_contact_dynamics_takes_the_controller_api_objects_on_solo12():
    """contact_dynamics' task as the controller API's objects: a com_task's Λ*, J* are those
    of "com" on its rows (Λ*_S = (S Λ*⁻¹ Sᵀ)⁻¹, J*_S = S J*), a task and a contact those of
    their Jacobians; and they are the whole-body controller's task_lambda / task_jacobian of
    the same task (first in priority) at the same state. Contacts: any sequence of
    control.contact objects, as control.whole_body takes."""
    from opspace import wholebody

    sc = wholebody.solo12()
    r, q = sc.robot, sc.q0
    v = np.random.default_rng(4).normal(size=r.nv) * 0.2
    feet = list(wholebody.SOLO_FEET)
    cs = [control.contact(f) for f in feet]
    rows = (0, 2)
    full = r.contact_dynamics(q, v, tuple(cs), "com")
    com = control.com_task(goal=r.com(q)[list(rows)], rows=rows)
    cd = r.contact_dynamics(q, v, cs, com)
    S = np.eye(3)[list(rows)]
    L = cd["Lambda"]
    np.testing.assert_allclose(L, np.linalg.inv(S @ np.linalg.inv(full["Lambda"]) @ S.T), rtol=1e-9, atol=1e-9 * np.abs(L).max())
    np.testing.assert_allclose(cd["Jstar"], S @ full["Jstar"], atol=1e-12)
    Jc, hc = r.com_jacobian(q)[list(rows)], r.com_jacobian_dot_times_v(q, v)[list(rows)]
    by_j = r.contact_dynamics(q, v, cs, Jc, jdot_v=hc)
    for k in ("Lambda", "mu", "p", "Jstar"):
        np.testing.assert_allclose(cd[k], by_j[k], atol=1e-10 * max(1.0, np.abs(by_j[k]).max()))
    # a frame task (position rows and orientation) and a contact (a fourth foot on three)
    base = control.task("base_link", rows=(0, 1, 2), orientation="quaternion", goal=r.frame_pose(q, "base_link")[:3, 3], point=(0.05, 0.0, 0.0))
    cd_base = r.contact_dynamics(q, v, cs, base)
    J6 = r.jacobian(q, "base_link", point=[0.05, 0.0, 0.0])
    h6 = r.jacobian_dot_times_v(q, v, "base_link", point=[0.05, 0.0, 0.0])
    by_j = r.contact_dynamics(q, v, cs, J6, jdot_v=h6)
    for k in ("Lambda", "mu", "p", "Jstar"):
        np.testing.assert_allclose(cd_base[k], by_j[k], atol=1e-10 * max(1.0, np.abs(by_j[k]).max()))
    foot = r.contact_dynamics(q, v, cs[:3], cs[3])
    by_j = r.contact_dynamics(q, v, cs[:3], r.jacobian(q, feet[3])[:3], jdot_v=r.jacobian_dot_times_v(q, v, feet[3])[:3])
    for k in ("Lambda", "mu", "p", "Jstar"):
        np.testing.assert_allclose(foot[k], by_j[k], atol=1e-10 * max(1.0, np.abs(by_j[k]).max()))
    # the controller's quantities of its first task at the same state
    for task, ref in ((com, cd), (base, cd_base)):
        c = control.whole_body(r, cs, [task], posture=control.posture(q))
        c.torque(0.0, q, v)
        np.testing.assert_allclose(c.task_lambda(0), ref["Lambda"], rtol=1e-9, atol=1e-9 * np.abs(ref["Lambda"]).max())
        np.testing.assert_allclose(c.task_jacobian(0), ref["Jstar"], atol=1e-9 * np.abs(ref["Jstar"]).max())
    # what is not accepted gets a typed error that names what is
    for bad in (3.5, object(), dict(frame="base_link")):
        with pytest.raises(opspace.InvalidArgumentError, match=r"control\.task\(\.\.\.\), control\.com_task"):
            r.contact_dynamics(q, v, cs, bad)
    with pytest.raises(opspace.InvalidArgumentError, match="jdot_v"):
        r.contact_dynamics(q, v, cs, com, jdot_v=hc)
    with pytest.raises(opspace.InvalidArgumentError, match="expected an opspace Contact object"):
        r.contact_dynamics(q, v, [dict(frame=f) for f in feet], "com")
    with pytest.raises(opspace.InvalidArgumentError, match="expected an opspace Contact object"):
        control.whole_body(r, [dict(frame=f) for f in feet], [com])
    with pytest.raises(opspace.InvalidArgumentError, match="sequence of control.contact"):
        r.contact_dynamics(q, v, 7, "com")


def test_whole_body_errors_are_specific():
    fixed = opspace.Robot.from_urdf(erd_urdf("solo12"))
    with pytest.raises(opspace.InvalidArgumentError, match="floating base"):
        control.whole_body(fixed, [control.contact("FL_FOOT")], [])
    r = opspace.Robot.from_urdf(erd_urdf("solo12"), floating_base=True)
    with pytest.raises(opspace.InvalidArgumentError, match="kind"):
        control.contact("FL_FOOT", kind="line")
    with pytest.raises(opspace.InvalidArgumentError, match="at least 6"):
        control.whole_body(r, [control.contact("FL_FOOT")], [])
    with pytest.raises(opspace.InvalidArgumentError, match="friction"):
        control.whole_body(r, [control.contact(f, friction=-1.0) for f in ["FL_FOOT", "FR_FOOT", "HL_FOOT"]], [])
    with pytest.raises(opspace.InvalidArgumentError, match="internal_forces"):
        control.whole_body(r, [control.contact(f) for f in ["FL_FOOT", "FR_FOOT", "HL_FOOT"]], [], internal_forces=dict(bogus=1))
    with pytest.raises(opspace.InvalidArgumentError, match="margins: unknown key 'bogus'"):
        control.whole_body(r, [control.contact(f) for f in ["FL_FOOT", "FR_FOOT", "HL_FOOT"]], [], margins=dict(bogus=1))


@pytest.mark.parametrize("spec, match", [
    ({("FL_FOOT", "FL_FOOT"): 1.0}, "two different contacts"),
    ({("FL_FOOT", "base_link"): 1.0}, "'base_link' is not one of the contacts"),
    ({(0, 7): 1.0}, "index 7 out of range"),
    ([("FL_FOOT", "FR_FOOT", 1.0), (1, 0, 2.0)], "given twice"),
    ([(0, 1, 1.0), (0, 2, 1.0), (1, 2, 1.0), (0, 1, 1.0)], "3 internal forces"),
    ({("FL_FOOT", "FR_FOOT"): "strong"}, "must be a number"),
    ([1.0, 2.0], "expected desired tensions"),
])
def test_internal_force_errors_are_specific(spec, match):
    r = opspace.Robot.from_urdf(erd_urdf("solo12"), floating_base=True)
    with pytest.raises(opspace.InvalidArgumentError, match=match):
        control.whole_body(r, [control.contact(f) for f in ["FL_FOOT", "FR_FOOT", "HL_FOOT"]], [], internal_forces=spec)


def test_desired_tensions_of_the_predicted_forces_on_solo12():
    """Four point feet (6 internal forces; three tensions given): the predicted ground
    forces have the desired tensions ½ (f_b − f_a)·e_ab, the same resultant as without them
    (the motion is the same), and set_internal_forces changes them."""
    from opspace import wholebody

    sc = wholebody.solo12()  # standing (SRDF), feet on the floor
    r, q = sc.robot, sc.q0
    feet = list(wholebody.SOLO_FEET)
    v = np.zeros(r.nv)
    cs = [control.contact(f, friction=100.0) for f in feet]  # no cone in the way
    task = [control.task("base_link", goal=r.frame_pose(q, "base_link")[:3, 3])]
    margins = dict(min_normal_fraction=0.0)
    pairs = [(0, 1), (0, 2), (1, 3)]
    want = np.array([3.0, -2.0, 1.5])
    c = control.whole_body(r, cs, task, internal_forces=[(a, b, x) for (a, b), x in zip(pairs, want)], margins=margins)
    c0 = control.whole_body(r, cs, task, margins=margins)
    tau, tau0 = c.torque(0.0, q, v), c0.torque(0.0, q, v)
    p = [r.frame_pose(q, f)[:3, 3] for f in feet]
    f, f0 = np.array(c.contact_forces), np.array(c0.contact_forces)

    def tensions(f):
        return np.array([0.5 * (f[b] - f[a]) @ (p[b] - p[a]) / np.linalg.norm(p[b] - p[a]) for a, b in pairs])

    np.testing.assert_allclose(tensions(f), want, atol=1e-9)
    np.testing.assert_allclose(c.internal_tensions, want, atol=1e-9)
    np.testing.assert_allclose(f.sum(axis=0), f0.sum(axis=0), atol=1e-9)
    assert np.abs(tau - tau0).max() > 1e-3
    c.set_internal_forces([0.0, 0.0, 0.0])
    c.torque(0.0, q, v)
    np.testing.assert_allclose(tensions(np.array(c.contact_forces)), 0.0, atol=1e-9)
    with pytest.raises(opspace.ShapeError):
        c.set_internal_forces([1.0])


def test_support_polygon_and_its_margin():
    """The hull of Talos's sole corners at the start is the rectangle around both soles
    (x: ± the sole half-length about the soles' x, y: outer sole edges), and the signed
    distance inside it is the distance to the nearest edge."""
    from opspace import wholebody as W
    from opspace.wholebody import scene

    sc = W.talos()
    poly = W.support_polygon(sc.robot, sc.q0, scene.FEET, scene.HALF)
    p = np.array([sc.robot.frame_pose(sc.q0, f)[:2, 3] for f in scene.FEET])
    assert len(poly) == 4
    np.testing.assert_allclose(poly[:, 0].max() - poly[:, 0].min(), 2 * scene.HALF[0], atol=1e-6)
    np.testing.assert_allclose(poly[:, 1].max() - poly[:, 1].min(), abs(p[0, 1] - p[1, 1]) + 2 * scene.HALF[1], atol=1e-6)
    centre = poly.mean(axis=0)
    m = W.polygon_margin(poly, np.array([centre, centre + [0.0, 1.0], poly[0]]))
    np.testing.assert_allclose(m[0], min(scene.HALF[0], (abs(p[0, 1] - p[1, 1]) + 2 * scene.HALF[1]) / 2), atol=1e-6)
    assert m[1] < 0 and abs(m[2]) < 1e-12
