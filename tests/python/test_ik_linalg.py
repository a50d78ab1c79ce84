"""opspace.linalg: the generalized inverses against numpy and their identities,
the SR inverse's limits, the singularity report of a matrix, and bad input."""

import numpy as np
import pytest

import opspace
import opspace.linalg as la


def rank_r(rng, m, n, r):
    return rng.normal(size=(m, r)) @ rng.normal(size=(r, n)) if r else np.zeros((m, n))


def spd(rng, s):
    L = rng.normal(size=(s, s))
    return L @ L.T + 0.5 * np.eye(s)


def test_pinv_matches_numpy_and_penrose_conditions_for_every_shape_and_rank():
    rng = np.random.default_rng(0)
    for m in range(1, 8):
        for n in range(1, 8):
            for r in range(0, min(m, n) + 1):
                A = rank_r(rng, m, n, r)
                X = la.pinv(A)
                assert X.shape == (n, m)
                assert la.rank(A) == r
                np.testing.assert_allclose(X, np.linalg.pinv(A, rcond=1e-10), atol=1e-9 * (1 + np.abs(X).max()))
                assert np.all(la.penrose_residuals(A, X) < 1e-11), (m, n, r)


def test_left_right_and_weighted_inverses():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(3, 7))
    np.testing.assert_allclose(A @ la.right_inverse(A), np.eye(3), atol=1e-12)
    np.testing.assert_allclose(la.left_inverse(A.T) @ A.T, np.eye(3), atol=1e-12)
    W = spd(rng, 7)
    X = la.weighted_inverse(A, W)
    Wi = np.linalg.inv(W)
    np.testing.assert_allclose(X, Wi @ A.T @ np.linalg.inv(A @ Wi @ A.T), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(A @ X, np.eye(3), atol=1e-10)
    np.testing.assert_allclose(A @ X @ A, A, atol=1e-10)
    Wt = spd(rng, 7)
    Y = la.weighted_left_inverse(A.T, Wt)
    np.testing.assert_allclose(Y @ A.T, np.eye(3), atol=1e-10)
    # the weighted inverse is a generalized inverse but not the Moore–Penrose one
    res = la.penrose_residuals(A, X)
    assert res[0] < 1e-12 and res[3] > 1e-3
    # rank-deficient
    with pytest.raises(opspace.SingularityError):
        la.right_inverse(rank_r(rng, 3, 7, 2))


def test_weight_not_spd_and_negative_damping_are_refused():
    rng = np.random.default_rng(2)
    A = rng.normal(size=(3, 5))
    W = np.eye(5)
    W[2, 2] = -1.0
    with pytest.raises(opspace.InvalidArgumentError, match="positive definite"):
        la.weighted_inverse(A, W)
    W = np.eye(5)
    W[0, 1] = 0.3
    with pytest.raises(opspace.InvalidArgumentError, match="symmetric"):
        la.weighted_right_inverse(A, W)
    with pytest.raises(ValueError):  # InvalidArgumentError is a ValueError
        la.sr_inverse(A, k=-0.1)
    with pytest.raises(opspace.InvalidArgumentError):
        la.sr_inverse(A, k_max=0.1, epsilon=-1.0)
    with pytest.raises(opspace.InvalidArgumentError):
        la.sr_inverse(A)  # neither k nor (k_max, epsilon)
    with pytest.raises(opspace.NonFiniteError):
        la.pinv([[1.0, np.nan]])
    with pytest.raises(opspace.ShapeError):
        la.penrose_residuals(A, A)


def test_sr_inverse_tends_to_the_pseudo_inverse_and_stays_bounded():
    rng = np.random.default_rng(3)
    J = rng.normal(size=(6, 7))
    P = np.linalg.pinv(J)
    d = [np.linalg.norm(la.sr_inverse(J, k=k) - P) for k in (1e-2, 1e-4, 1e-6, 1e-8)]
    assert all(a > b for a, b in zip(d, d[1:])) and d[-1] < 1e-5
    # Jᵀ(JJᵀ + kI)⁻¹ by numpy
    k = 0.1
    np.testing.assert_allclose(la.sr_inverse(J, k=k), J.T @ np.linalg.inv(J @ J.T + k * np.eye(6)), rtol=1e-10, atol=1e-12)
    # at a singularity: ‖J*‖ ≤ 1/(2√k), and undamped it is refused
    S = rank_r(rng, 6, 7, 5)
    for k in (1e-2, 1e-6):
        assert np.linalg.norm(la.sr_inverse(S, k=k), 2) <= 1 / (2 * np.sqrt(k)) * (1 + 1e-9)
    with pytest.raises(opspace.SingularityError):
        la.sr_inverse(S, k=0.0)
    # adaptive: full damping at the singularity, none far from it
    X, k_applied = la.sr_inverse(S, k_max=0.04, epsilon=0.1, return_damping=True)
    assert abs(k_applied - 0.04) < 1e-12
    X, k_applied = la.sr_inverse(J + 5 * np.eye(6, 7), k_max=0.04, epsilon=0.1, return_damping=True)
    assert k_applied == 0.0
    np.testing.assert_allclose(X, np.linalg.pinv(J + 5 * np.eye(6, 7)), atol=1e-12)
    # weighted SR with W = I is the SR inverse
    np.testing.assert_allclose(la.sr_inverse(J, k=0.01, W=np.eye(7)), la.sr_inverse(J, k=0.01), atol=1e-12)


def test_nullspace_projector_and_general_solution():
    rng = np.random.default_rng(4)
    J = rng.normal(size=(6, 7))
    N = la.nullspace_projector(J)
    np.testing.assert_allclose(J @ N, 0, atol=1e-12)
    np.testing.assert_allclose(N @ N, N, atol=1e-12)
    dx = rng.normal(size=6)
    dq0 = rng.normal(size=7)
    dq = la.general_solution(J, dx, dq0)
    np.testing.assert_allclose(J @ dq, dx, atol=1e-10)
    np.testing.assert_allclose(dq, np.linalg.pinv(J) @ dx + N @ dq0, atol=1e-10)


def test_svd_and_the_report_of_a_matrix():
    rng = np.random.default_rng(5)
    J = rank_r(rng, 6, 7, 5)
    U, s, V = la.svd(J)
    np.testing.assert_allclose(U @ np.diag(s) @ V[:, :6].T, J, atol=1e-12)
    np.testing.assert_allclose(s, np.linalg.svd(J, compute_uv=False), atol=1e-12)
    r = la.analyze(J)
    assert r["rank"] == 5 and r["singular"] and len([d for d in r["lost"] if not d["structural"]]) == 1
    u = r["lost"][0]["direction"]
    np.testing.assert_allclose(u @ J, 0, atol=1e-12)
    # a translation-only lost direction is named as such
    J = np.zeros((6, 6))
    J[[1, 2, 3, 4, 5], [0, 1, 2, 3, 4]] = 1.0
    r = la.analyze(J)
    assert r["lost"][0]["description"] == "translation along (+1.000, +0.000, +0.000)"
    assert la.manipulability(J) == 0.0 and np.isinf(la.condition_number(J))
    r = la.analyze(J[:3, :3], rows=["vx", "vy", "wz"])
    assert r["lost"][0]["description"] == "translation along (+1.000, +0.000, +0.000)"
    with pytest.raises(opspace.InvalidArgumentError):
        la.analyze(J, rows="nonsense")
