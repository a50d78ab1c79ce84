"""The notes' RP arm: ⁰J, ¹J and Λ from robot.opspace_dynamics against the
notes' closed form ⁰Λ = [[m2 + m2' s1², −m2' s1 c1], [−m2' s1 c1, m2 + m2' c1²]].

The arm: q1 a rotation about z, q2 = d2 a translation along the rotated x axis,
x = (d2 c1, d2 s1). Parameters of the built-in model (crates/opspace/src/io/models.rs):
link 1 m1 = 2 kg with its centre of mass at l1 = 0.3 m, I1zz = 0.05 kg m²;
link 2 m2 = 1.5 kg, centre of mass at the tip, I2zz = 0.02 kg m². Then
m2' = (I1zz + I2zz + m1 l1²)/d2². (The notes write m2' = (I_221 + I_222 + m2 l2'²)/d2²:
the subscripts of the mass and length are a transcription error; the term is link 1's,
whose centre of mass does not move with d2.)

Λ is computed by the library from A (CRBA) and J through an LTDL factorization,
independently of the closed form; the example also checks the notes'
Λ = J⁻ᵀ A J⁻¹ with A = robot.mass_matrix.

    python examples/rp_arm_lambda.py [--quick] [--plot]
"""

import os

import numpy as np

import opspace
from _util import parse_args

M1, L1, I1ZZ = 2.0, 0.3, 0.05
M2, I2ZZ = 1.5, 0.02


def notes_lambda0(q1, d2):
    """The notes' ⁰Λ."""
    m2p = (I1ZZ + I2ZZ + M1 * L1**2) / d2**2
    s, c = np.sin(q1), np.cos(q1)
    return np.array([[M2 + m2p * s * s, -m2p * s * c], [-m2p * s * c, M2 + m2p * c * c]])


def notes_jacobians(q1, d2):
    """The notes' ⁰J = [[−d2 s1, c1], [d2 c1, s1]] and ¹J = [[0, 1], [d2, 0]]."""
    s, c = np.sin(q1), np.cos(q1)
    return np.array([[-d2 * s, c], [d2 * c, s]]), np.array([[0.0, 1.0], [d2, 0.0]])


def fmt(m):
    return "[" + "; ".join(" ".join(f"{x:9.5f}" for x in row) for row in m) + "]"


def main():
    args = parse_args(__doc__)
    robot = opspace.models.load("rp_arm")
    print(f"robot {robot.name}: nq = {robot.nq}, joints {robot.joint_names}, link masses {robot.body_masses}")
    configs = [(0.0, 0.5), (0.7, 0.8), (-1.2, 1.5), (2.5, 0.3)]
    if not args.quick:
        rng = np.random.default_rng(0)
        configs += [(rng.uniform(-3, 3), rng.uniform(0.2, 2.0)) for _ in range(20)]
    v = np.zeros(2)
    err_j0 = err_j1 = err_lam = err_lam1 = err_jaj = 0.0
    for k, (q1, d2) in enumerate(configs):
        q = np.array([q1, d2])
        J0 = robot.jacobian(q, "ee")[:2]  # world x, y rows
        J1 = robot.jacobian(q, "ee", expressed="local")[:2]  # link-1 axes (link 2 does not rotate relative to link 1)
        J0n, J1n = notes_jacobians(q1, d2)
        lam0 = robot.opspace_dynamics(q, v, J0).Lambda
        lam1 = robot.opspace_dynamics(q, v, J1).Lambda
        m2p = (I1ZZ + I2ZZ + M1 * L1**2) / d2**2
        lam1n = np.diag([M2, M2 + m2p])
        lam0n = notes_lambda0(q1, d2)
        A = robot.mass_matrix(q)
        Jinv = np.linalg.inv(J0)
        jaj = Jinv.T @ A @ Jinv
        err_j0 = max(err_j0, np.abs(J0 - J0n).max())
        err_j1 = max(err_j1, np.abs(J1 - J1n).max())
        err_lam = max(err_lam, np.abs(lam0 - lam0n).max() / np.abs(lam0n).max())
        err_lam1 = max(err_lam1, np.abs(lam1 - lam1n).max() / np.abs(lam1n).max())
        err_jaj = max(err_jaj, np.abs(jaj - lam0n).max() / np.abs(lam0n).max())
        if k < 4:
            print(f"\nq1 = {q1:+.3f} rad, d2 = {d2:.3f} m (m2' = {m2p:.5f} kg)")
            print(f"  ⁰J  library {fmt(J0)}   notes {fmt(J0n)}")
            print(f"  ¹J  library {fmt(J1)}   notes {fmt(J1n)}")
            print(f"  ¹Λ  library {fmt(lam1)}   notes {fmt(lam1n)}")
            print(f"  ⁰Λ  library {fmt(lam0)}   notes {fmt(lam0n)}")
            print(f"  ⁰Λ eigenvalues {np.linalg.eigvalsh(lam0)} = (m2, m2 + m2') = ({M2}, {M2 + m2p:.5f})")
    print(f"\nover {len(configs)} configurations:")
    print(f"max |⁰J - notes| = {err_j0:.3e}")
    print(f"max |¹J - notes| = {err_j1:.3e}")
    print(f"max relative |¹Λ - notes| = {err_lam1:.3e}")
    print(f"max relative |⁰Λ - notes| = {err_lam:.3e}")
    print(f"max relative |J⁻ᵀAJ⁻¹ - notes ⁰Λ| = {err_jaj:.3e}")
    assert err_j0 < 1e-12 and err_j1 < 1e-12, (err_j0, err_j1)
    assert err_lam < 1e-10 and err_lam1 < 1e-10 and err_jaj < 1e-10, (err_lam, err_lam1, err_jaj)

    if args.plot:
        from _util import figure

        d2s = np.linspace(0.2, 2.0, 100)
        lib = [robot.opspace_dynamics(np.array([0.0, d]), v, robot.jacobian(np.array([0.0, d]), "ee", expressed="local")[:2]).Lambda[1, 1] for d in d2s]
        figure(
            os.path.join(os.path.dirname(os.path.abspath(__file__)), "rp_arm_lambda.png"),
            [(d2s, lib, "¹Λ₂₂ library"), (d2s, M2 + (I1ZZ + I2ZZ + M1 * L1**2) / d2s**2, "m2 + m2' (notes)")],
            "d2 (m)",
            "kg",
            "RP arm: effective mass across the arm",
        )
    print("OK")


if __name__ == "__main__":
    main()
