"""Λ, μ, p (and J̄, N) of robot.opspace_dynamics against references built
from Pinocchio's A, b, g, J and J̇q̇ (dense numpy inverses, built only here),
to 1e-9, on four example-robot-data robots: Panda (redundant 7-dof), UR5
(non-redundant), Solo12 and G1 (floating bases)."""

import numpy as np
import pytest

from conftest import PinPair, erd_urdf

# (robot, floating base, task frame)
CASES = [
    ("panda", False, "panda_link8"),
    ("ur5", False, "tool0"),
    ("solo12", True, "FL_FOOT"),
    ("g1", True, "right_rubber_hand"),
]


@pytest.fixture(scope="module", params=CASES, ids=[c[0] for c in CASES])
def case(request):
    name, floating, frame = request.param
    return PinPair(erd_urdf(name), floating_base=floating), frame


def pin_quantities(pair, q, v, frame):
    """A, b, g, J (world-aligned, rows [linear; angular]), J̇q̇ from Pinocchio, in opspace's v order."""
    pin, model, data = pair.pin, pair.model, pair.data
    qp, vp = pair.q_to_pin(q), pair.v_to_pin(v)
    A = pin.crba(model, data, qp)
    A = np.triu(A) + np.triu(A, 1).T
    nle = pin.nonLinearEffects(model, data, qp, vp)
    g = pin.computeGeneralizedGravity(model, data, qp)
    b = nle - g
    fid = model.getFrameId(frame)
    J = pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED)
    pin.forwardKinematics(model, data, qp, vp, np.zeros(model.nv))
    a = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
    h = np.concatenate([a.linear, a.angular])
    return pair.mat_from_pin(A), pair.v_from_pin(b), pair.v_from_pin(g), pair.v_from_pin(J), h


def reference(A, J, h, b, g):
    Ainv = np.linalg.inv(A)
    Lam = np.linalg.inv(J @ Ainv @ J.T)
    Jbar = Ainv @ J.T @ Lam
    return Lam, Jbar.T @ b - Lam @ h, Jbar.T @ g, Jbar, np.eye(A.shape[0]) - Jbar @ J


def check(mine, ref, what, kappa):
    """max |mine − ref| relative to max(1, max |ref|) must be ≤ 1e-9. The dense
    reference is itself exact only to about κ(Λ⁻¹)·ε, so states with κ > 1e6 are
    left out by the caller."""
    err = np.abs(mine - ref).max() / max(1.0, np.abs(ref).max())
    assert err <= 1e-9, f"{what}: relative error {err:.3e} (κ = {kappa:.1e})"
    return err


def test_lambda_mu_p_match_pinocchio_references(case):
    pair, frame = case
    robot = pair.robot
    rng = np.random.default_rng(1)
    worst = {}
    n_done = 0
    for k in range(40):
        q = robot.random_configuration(seed=100 + k)
        v = rng.normal(size=robot.nv)
        A, b, g, J, h = pin_quantities(pair, q, v, frame)
        ev = np.linalg.eigvalsh(J @ np.linalg.solve(A, J.T))
        kappa = ev.max() / ev.min()
        if kappa > 1e6:  # too close to a singularity for the dense reference
            continue
        n_done += 1
        ref = reference(A, J, h, b, g)
        d = robot.opspace_dynamics(q, v, frame)
        for what, mine, r in zip(("Lambda", "mu", "p", "Jbar", "N"), (d.Lambda, d.mu, d.p, d.Jbar, d.N), ref):
            worst[what] = max(worst.get(what, 0.0), check(mine, r, what, kappa))
        assert d.regularized is False
        # the Jacobian form with Pinocchio's J and J̇q̇ gives the same
        dj = robot.opspace_dynamics(q, v, J, jdot_v=h)
        for what, mine, r in zip(("Lambda", "mu", "p"), (dj.Lambda, dj.mu, dj.p), ref):
            check(mine, r, what + " (Jacobian task)", kappa)
        # a subset of rows (the position rows)
        J3, h3 = J[:3], h[:3]
        ref3 = reference(A, J3, h3, b, g)
        d3 = robot.opspace_dynamics(q, v, J3, jdot_v=h3)
        ev3 = np.linalg.eigvalsh(J3 @ np.linalg.solve(A, J3.T))
        if ev3.max() / ev3.min() > 1e6:
            continue
        for what, mine, r in zip(("Lambda3", "mu3", "p3"), (d3.Lambda, d3.mu, d3.p), ref3):
            check(mine, r, what, ev3.max() / ev3.min())
    assert n_done >= 20
    print(f"\n{robot.name} ({frame}): max relative errors over {n_done} states: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))


def test_batch_equals_single_calls(case):
    pair, frame = case
    robot = pair.robot
    Q = robot.random_configuration(seed=3, n=16)
    V = np.random.default_rng(2).normal(size=(16, robot.nv))
    d = robot.opspace_dynamics(Q, V, frame)
    assert d.Lambda.shape == (16, 6, 6) and d.N.shape == (16, robot.nv, robot.nv) and d.regularized.shape == (16,)
    for k in (0, 7, 15):
        s = robot.opspace_dynamics(Q[k], V[k], frame)
        np.testing.assert_allclose(d.Lambda[k], s.Lambda, rtol=0, atol=1e-12 * max(1, np.abs(s.Lambda).max()))
        np.testing.assert_allclose(d.mu[k], s.mu, rtol=0, atol=1e-12 * max(1, np.abs(s.mu).max()))
        np.testing.assert_allclose(d.Jbar[k], s.Jbar, rtol=0, atol=1e-12 * max(1, np.abs(s.Jbar).max()))
    # per-item Jacobians (N, m, nv)
    J = np.stack([robot.jacobian(Q[k], frame)[:3] for k in range(16)])
    dj = robot.opspace_dynamics(Q, V, J, jdot_v=np.zeros((16, 3)))
    assert dj.Lambda.shape == (16, 3, 3)
