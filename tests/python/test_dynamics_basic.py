"""Dynamics from Python on built-in models: the notes' RP-arm closed forms,
identities between the methods, finite differences, batching and errors."""

import numpy as np
import pytest

import opspace

M1, L1, I1ZZ, M2, I2ZZ = 2.0, 0.3, 0.05, 1.5, 0.02  # io::models::rp_arm


def test_rp_arm_closed_forms():
    """A = diag(I1zz + m1 l1² + I2zz + m2 d2², m2); b = (2 m2 d2 q̇1 ḋ2, −m2 d2 q̇1²);
    b_112 = b_121 = m2 d2, b_211 = −m2 d2; C(q) = [[0, 0], [−m2 d2, 0]], B(q) = [[2 m2 d2], [0]];
    the default gravity (−z) is orthogonal to the plane: g = 0."""
    robot = opspace.models.load("rp_arm")
    for q1, d2, w1, w2 in [(0.3, 0.7, 0.5, -1.0), (-1.2, 1.5, 2.0, 0.3)]:
        q, v = np.array([q1, d2]), np.array([w1, w2])
        np.testing.assert_allclose(robot.mass_matrix(q), np.diag([I1ZZ + M1 * L1**2 + I2ZZ + M2 * d2**2, M2]), atol=1e-14)
        np.testing.assert_allclose(robot.coriolis_centrifugal(q, v), [2 * M2 * d2 * w1 * w2, -M2 * d2 * w1**2], atol=1e-13)
        chr_ = robot.christoffel(q)
        expect = np.zeros((2, 2, 2))
        expect[0, 0, 1] = expect[0, 1, 0] = M2 * d2
        expect[1, 0, 0] = -M2 * d2
        np.testing.assert_allclose(chr_, expect, atol=1e-13)
        np.testing.assert_allclose(robot.christoffel_c(q), [[0, 0], [-M2 * d2, 0]], atol=1e-13)
        np.testing.assert_allclose(robot.christoffel_b(q), [[2 * M2 * d2], [0]], atol=1e-13)
        np.testing.assert_allclose(robot.gravity(q), [0, 0], atol=1e-14)


def test_identities_on_panda():
    robot = opspace.models.load("panda")
    rng = np.random.default_rng(0)
    for k in range(10):
        q = robot.random_configuration(seed=k)
        v, a = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
        A, b, g = robot.mass_matrix(q), robot.coriolis_centrifugal(q, v), robot.gravity(q)
        tau = robot.inverse_dynamics(q, v, a)
        np.testing.assert_allclose(tau, A @ a + b + g, atol=1e-10)
        np.testing.assert_allclose(robot.forward_dynamics(q, v, tau), a, atol=1e-9)
        np.testing.assert_allclose(robot.mass_matrix_inverse(q) @ A, np.eye(robot.nv), atol=1e-9)
        np.testing.assert_allclose(robot.mass_matrix_explicit(q), A, atol=1e-12)
        np.testing.assert_allclose(robot.gravity_explicit(q), g, atol=1e-12)
        assert abs(robot.kinetic_energy(q, v) - 0.5 * v @ A @ v) < 1e-12
        B3 = robot.christoffel(q)
        np.testing.assert_allclose(np.einsum("ijk,j,k->i", B3, v, v), b, atol=1e-10)
        notes = robot.christoffel_c(q) @ (v * v) + robot.christoffel_b(q) @ robot.pair_products(v)
        np.testing.assert_allclose(notes, b, atol=1e-10)
        C = robot.coriolis_matrix(q, v)
        np.testing.assert_allclose(C @ v, b, atol=1e-10)
        # Ȧ − 2C skew-symmetric, Ȧ = Σ_k ∂A/∂q_k q̇_k
        Adot = np.einsum("kij,k->ij", robot.mass_matrix_derivatives(q), v)
        N = Adot - 2 * C
        np.testing.assert_allclose(N + N.T, 0, atol=1e-10)
        # g = ∂V/∂q by central differences
        h = 1e-6
        dV = [(robot.potential_energy(q + h * e) - robot.potential_energy(q - h * e)) / (2 * h) for e in np.eye(robot.nv)]
        np.testing.assert_allclose(g, dV, atol=1e-6)


def test_errors_are_specific():
    robot = opspace.models.load("panda")
    q, v = robot.neutral(), np.zeros(robot.nv)
    with pytest.raises(opspace.ShapeError, match=r"q: expected shape \(7,\) or \(N, 7\), got \(6,\)"):
        robot.mass_matrix(q[:6])
    with pytest.raises(opspace.ShapeError):
        robot.inverse_dynamics(q, v, np.zeros(8))
    with pytest.raises(opspace.ShapeError, match="same length"):
        robot.coriolis_centrifugal(np.tile(q, (3, 1)), np.zeros((4, robot.nv)))
    with pytest.raises(opspace.ShapeError):
        robot.forward_dynamics(np.tile(q, (3, 1)), v, v)  # a batch and a single input
    bad = q.copy()
    bad[3] = np.nan
    with pytest.raises(opspace.NonFiniteError, match="index 3"):
        robot.gravity(bad)
    with pytest.raises(opspace.NonFiniteError):
        robot.forward_dynamics(q, v, np.full(robot.nv, np.inf))
    with pytest.raises(opspace.NonFiniteError, match="batch item 1"):
        Q = np.tile(q, (3, 1))
        Q[1, 0] = np.nan
        robot.mass_matrix(Q)
    with pytest.raises(opspace.ShapeError, match="f_ext"):
        robot.inverse_dynamics(q, v, v, f_ext=np.zeros((3, 6)))
    with pytest.raises(opspace.NonFiniteError, match="f_ext: non-finite value NaN at index 16"):
        f = np.zeros((len(robot.body_names), 6))
        f[2, 4] = np.nan
        robot.inverse_dynamics(q, v, v, f_ext=f)
    with pytest.raises(opspace.InvalidArgumentError):
        robot.kinetic_energy(q, "not an array")


def test_singular_mass_matrix_is_reported():
    xml = """<robot name="tip"><link name="base"/><link name="l1"><inertial><mass value="1"/>
    <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link><link name="tip"/>
    <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <joint name="j2" type="prismatic"><parent link="l1"/><child link="tip"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""
    robot = opspace.Robot.from_urdf_string(xml)
    with pytest.raises(opspace.SingularityError):
        robot.forward_dynamics(robot.neutral(), np.zeros(2), np.zeros(2))
    with pytest.raises(opspace.SingularityError):
        robot.mass_matrix_inverse(robot.neutral())
