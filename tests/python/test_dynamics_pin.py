"""Joint-space dynamics agree with Pinocchio on URDFs of example-robot-data:
A(q), b(q, q̇), g(q), inverse dynamics (with and without external forces) and
forward dynamics, to 1e-9 relative over 100 random states per robot (Panda,
UR5, and the floating-base Solo12, Talos and G1)."""

import numpy as np
import pytest

from conftest import PinPair, erd_urdf

CASES = [("panda", False), ("ur5", False), ("solo12", True), ("talos", True), ("g1", True)]
STATES = 100
RTOL = 1e-9


@pytest.fixture(scope="module", params=CASES, ids=[c[0] for c in CASES])
def pair(request):
    name, floating = request.param
    return PinPair(erd_urdf(name), floating_base=floating)


def close(mine, ref, what):
    """max |mine − ref| ≤ RTOL · max(1, max |ref|)."""
    mine, ref = np.asarray(mine), np.asarray(ref)
    assert mine.shape == ref.shape, (what, mine.shape, ref.shape)
    scale = max(1.0, float(np.abs(ref).max()))
    err = float(np.abs(mine - ref).max()) / scale
    assert err <= RTOL, f"{what}: relative error {err:.3e}"
    return err


def states(pair, seed=0):
    rng = np.random.default_rng(seed)
    robot = pair.robot
    for k in range(STATES):
        q = robot.random_configuration(seed=1000 + k)
        v = rng.normal(size=robot.nv)
        a = rng.normal(size=robot.nv)
        tau = 10.0 * rng.normal(size=robot.nv)
        yield q, v, a, tau


def pin_mass_matrix(pair, qp):
    M = pair.pin.crba(pair.model, pair.data, qp)
    M = np.triu(M) + np.triu(M, 1).T  # pin fills the upper triangle
    return pair.mat_from_pin(M)


def test_dynamics_match_pinocchio(pair):
    pin, model, data, robot = pair.pin, pair.model, pair.data, pair.robot
    worst = {}
    for q, v, a, tau in states(pair):
        qp, vp, ap, taup = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a), pair.v_to_pin(tau)
        errs = {
            "A": close(robot.mass_matrix(q), pin_mass_matrix(pair, qp), "A"),
            "g": close(robot.gravity(q), pair.v_from_pin(pin.computeGeneralizedGravity(model, data, qp)), "g"),
        }
        g_pin = pair.v_from_pin(pin.computeGeneralizedGravity(model, data, qp))
        b_pin = pair.v_from_pin(pin.nonLinearEffects(model, data, qp, vp)) - g_pin
        errs["b"] = close(robot.coriolis_centrifugal(q, v), b_pin, "b")
        errs["rnea"] = close(robot.inverse_dynamics(q, v, a), pair.v_from_pin(pin.rnea(model, data, qp, vp, ap)), "inverse dynamics")
        errs["aba"] = close(robot.forward_dynamics(q, v, tau), pair.v_from_pin(pin.aba(model, data, qp, vp, taup)), "forward dynamics")
        for k, e in errs.items():
            worst[k] = max(worst.get(k, 0.0), e)
    print(f"\n{robot.name} (nv = {robot.nv}): worst relative errors over {STATES} states: "
          + ", ".join(f"{k} {e:.1e}" for k, e in worst.items()))


def test_external_forces_match_pinocchio(pair):
    """f_ext rows are [force, moment] in each body's axes at its origin: the
    same wrenches as Pinocchio's per-joint local `fext`."""
    pin, model, data, robot = pair.pin, pair.model, pair.data, pair.robot
    rng = np.random.default_rng(7)
    names = robot.body_names
    joint_of_body = [j for j, _kind, _parent, _child in robot.tree]
    assert len(joint_of_body) == len(names)
    for q, v, a, tau in list(states(pair, seed=3))[:20]:
        fext = rng.normal(size=(len(names), 6))
        fp = [pin.Force.Zero() for _ in range(model.njoints)]
        for b, jname in enumerate(joint_of_body):
            fp[model.getJointId(jname)] = pin.Force(fext[b, :3], fext[b, 3:])
        qp, vp, ap, taup = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a), pair.v_to_pin(tau)
        close(robot.inverse_dynamics(q, v, a, f_ext=fext), pair.v_from_pin(pin.rnea(model, data, qp, vp, ap, fp)), "rnea with f_ext")
        close(robot.forward_dynamics(q, v, tau, f_ext=fext), pair.v_from_pin(pin.aba(model, data, qp, vp, taup, fp)), "aba with f_ext")


def test_batches_match_pinocchio_and_the_loop(pair):
    pin, model, data, robot = pair.pin, pair.model, pair.data, pair.robot
    n = 16
    Q = robot.random_configuration(seed=11, n=n)
    rng = np.random.default_rng(5)
    V, Acc = rng.normal(size=(n, robot.nv)), rng.normal(size=(n, robot.nv))
    M, G, B = robot.mass_matrix(Q), robot.gravity(Q), robot.coriolis_centrifugal(Q, V)
    T, DDQ = robot.inverse_dynamics(Q, V, Acc), None
    DDQ = robot.forward_dynamics(Q, V, T)
    KE, PE = robot.kinetic_energy(Q, V), robot.potential_energy(Q)
    assert M.shape == (n, robot.nv, robot.nv) and G.shape == (n, robot.nv) and KE.shape == (n,)
    for k in range(n):
        qp = pair.q_to_pin(Q[k])
        close(M[k], pin_mass_matrix(pair, qp), "batched A")
        close(T[k], pair.v_from_pin(pin.rnea(model, data, qp, pair.v_to_pin(V[k]), pair.v_to_pin(Acc[k]))), "batched rnea")
        np.testing.assert_array_equal(G[k], robot.gravity(Q[k]))
        np.testing.assert_array_equal(B[k], robot.coriolis_centrifugal(Q[k], V[k]))
        close(DDQ[k], Acc[k], "batched forward(inverse(a))")
        close(KE[k], pin.computeKineticEnergy(model, data, qp, pair.v_to_pin(V[k])), "kinetic energy")
        close(PE[k], pin.computePotentialEnergy(model, data, qp), "potential energy")
