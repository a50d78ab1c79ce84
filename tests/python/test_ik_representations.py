"""opspace.representations: E and E⁻¹/E⁺ are inverses, E maps the world angular
velocity to the coordinate rates (finite differences along a rotation trajectory),
Ė by finite differences, the angular errors, and errors at the singularities."""

import numpy as np
import pytest

import opspace
import opspace.representations as rep

ROTATIONS = ["direction_cosines", "euler_zxz", "euler_zyz", "rpy", "quaternion"]
POSITIONS = ["cartesian", "cylindrical", "spherical"]


def expm(w):
    a = np.linalg.norm(w)
    if a == 0:
        return np.eye(3)
    k = w / a
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def coords(R, r, near=None):
    x = rep.rotation_coordinates(R, r)
    if near is not None and r == "quaternion" and x @ near < 0:
        x = -x
    return x


def regular(r, x):
    if r in ("euler_zxz", "euler_zyz"):
        return abs(np.sin(x[1])) > 0.2
    if r == "rpy":
        return abs(np.cos(x[1])) > 0.2
    return True


@pytest.mark.parametrize("r", ROTATIONS)
def test_rotation_E_maps_world_omega_to_rates_and_E_dot_matches_finite_differences(r):
    rng = np.random.default_rng(10)
    h = 1e-6
    checked = 0
    while checked < 20:
        R0 = expm(rng.normal(size=3))
        w1, w2 = rng.normal(size=3), rng.normal(size=3)

        def R(t):
            return expm(w1 * t) @ expm(w2 * t) @ R0

        omega = w1 + w2  # at t = 0 (world axes)
        x = coords(R(0.0), r)
        if not regular(r, x):
            continue
        xd_fd = (coords(R(h), r, x) - coords(R(-h), r, x)) / (2 * h)
        E = rep.rotation_E(x, r)
        np.testing.assert_allclose(E @ omega, xd_fd, atol=1e-7)
        np.testing.assert_allclose(rep.rotation_E_plus(x, r) @ xd_fd, omega, atol=1e-7)
        np.testing.assert_allclose(rep.rotation_E_plus(x, r) @ E, np.eye(3), atol=1e-12)
        # Ė: E along the trajectory, whose rates at t = 0 are E ω
        Ed_fd = (rep.rotation_E(coords(R(h), r, x), r) - rep.rotation_E(coords(R(-h), r, x), r)) / (2 * h)
        np.testing.assert_allclose(rep.rotation_E_dot(x, E @ omega, r), Ed_fd, atol=1e-6)
        np.testing.assert_allclose(rep.rotation_matrix(x, r), R(0.0), atol=1e-13)
        checked += 1


@pytest.mark.parametrize("p", POSITIONS)
def test_position_E_and_inverse_and_finite_differences(p):
    rng = np.random.default_rng(11)
    h = 1e-6
    for _ in range(20):
        p0 = rng.uniform([0.3, 0.3, -1], [1, 1, 1]) * rng.choice([-1, 1], size=3)
        v = rng.normal(size=3)
        x = rep.position_coordinates(p0, p)
        np.testing.assert_allclose(rep.position_E(x, p) @ rep.position_E_inv(x, p), np.eye(3), atol=1e-12)
        xd = (rep.position_coordinates(p0 + h * v, p) - rep.position_coordinates(p0 - h * v, p)) / (2 * h)
        np.testing.assert_allclose(rep.position_E(x, p) @ v, xd, atol=1e-7)
        Ed = (rep.position_E(rep.position_coordinates(p0 + h * v, p), p) - rep.position_E(rep.position_coordinates(p0 - h * v, p), p)) / (2 * h)
        np.testing.assert_allclose(rep.position_E_dot(x, xd, p), Ed, atol=1e-6)
        np.testing.assert_allclose(rep.position_point(x, p), p0, atol=1e-14)


def test_task_E_is_block_diagonal_and_its_plus_is_a_left_inverse():
    T = np.eye(4)
    T[:3, :3] = expm(np.array([0.3, -0.2, 0.5]))
    T[:3, 3] = [0.4, 0.3, 0.2]
    for p in POSITIONS:
        for r in ROTATIONS + [None]:
            x = rep.task_coordinates(T, position=p, rotation=r)
            E = rep.task_E(x, position=p, rotation=r)
            Ep = rep.task_E_plus(x, position=p, rotation=r)
            m0 = 6 if r else 3
            np.testing.assert_allclose(Ep @ E, np.eye(m0), atol=1e-12)
            np.testing.assert_allclose(E[:3, :3], rep.position_E(x[:3], p), atol=1e-15)


def test_angular_errors_are_the_rotation_vector_for_small_rotations():
    rng = np.random.default_rng(12)
    Rd = expm(rng.normal(size=3))
    d = rng.normal(size=3)
    d *= 1e-4 / np.linalg.norm(d)
    R = expm(d) @ Rd
    np.testing.assert_allclose(rep.rotation_vector_error(R, Rd), d, atol=1e-14)
    np.testing.assert_allclose(rep.direction_cosine_error(R, Rd), d, atol=1e-12)
    q, qd = rep.rotation_coordinates(R, "quaternion"), rep.rotation_coordinates(Rd, "quaternion")
    np.testing.assert_allclose(rep.quaternion_error(q, qd), d, atol=1e-12)


def test_representations_at_their_singularities_and_bad_input():
    with pytest.raises(opspace.SingularityError):
        rep.position_E([0.0, 0.3, 0.5], "cylindrical")  # ρ = 0
    with pytest.raises(opspace.SingularityError):
        rep.position_E([1.0, 0.3, 0.0], "spherical")  # sin φ = 0
    with pytest.raises(opspace.SingularityError):
        rep.rotation_E([0.2, 0.0, 0.4], "euler_zxz")  # sin θ = 0
    with pytest.raises(opspace.SingularityError):
        rep.rotation_E([0.2, np.pi / 2, 0.4], "rpy")  # cos pitch = 0
    with pytest.raises(opspace.InvalidArgumentError, match="unit norm"):
        rep.rotation_E([1.0, 0.2, 0.0, 0.0], "quaternion")
    with pytest.raises(opspace.InvalidArgumentError):
        rep.rotation_coordinates(2 * np.eye(3), "rpy")
    with pytest.raises(opspace.InvalidArgumentError):
        rep.position_E([1.0, 0.0, 0.0], "polar")
    with pytest.raises(opspace.NonFiniteError):
        rep.position_E([np.nan, 0.0, 0.0], "cylindrical")
    with pytest.raises(opspace.ShapeError):
        rep.rotation_E([0.1, 0.2], "euler_zyz")
