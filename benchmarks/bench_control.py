"""One whole operational-space control tick for Panda from Python, side by side
in one run: opspace's built-in controller (Λ, μ, p, J̄, N and Γ = JᵀF + NᵀΓ₀ in
Rust, one call) against the same tick built with Pinocchio and numpy. Also
robot.opspace_dynamics per call, and the simulator's real-time factor.

    python benchmarks/bench_control.py

Times are the best of several repeats of many calls (the least disturbed on a
shared machine)."""

import timeit

import numpy as np
import pinocchio as pin

import opspace
from opspace import control, sim

import os, sys
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python"))
from conftest import erd_urdf  # noqa: E402


def best(f, number=2000, repeat=15):
    return min(timeit.repeat(f, number=number, repeat=repeat)) / number * 1e6


def main():
    urdf = erd_urdf("panda")
    full = pin.buildModelFromUrdf(urdf)
    model = pin.buildReducedModel(full, [8, 9], pin.neutral(full))
    data = model.createData()
    fid = model.getFrameId("panda_link8")
    # opspace: the built-in Panda (the same kinematics and 7 joints as the reduced URDF)
    robot = opspace.models.load("panda")
    rng = np.random.default_rng(0)
    q = np.array([0.2, -0.4, 0.1, -2.0, 0.2, 1.8, 0.5])
    v = rng.normal(size=7) * 0.3
    kp, kv = 100.0, 20.0
    T0 = robot.frame_pose(q, "ee")
    goal = T0[:3, 3] + [0.05, 0.0, -0.05]
    q_post = q.copy()

    # --- Pinocchio + numpy tick: A, b, g, J, J̇q̇, A⁻¹, Λ, J̄, μ, p, N, F, Γ
    xg = goal.copy()
    Rg = T0[:3, :3]
    I7 = np.eye(7)

    def pin_tick():
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        nle = pin.nonLinearEffects(model, data, q, v)
        g = pin.computeGeneralizedGravity(model, data, q)
        pin.forwardKinematics(model, data, q, v, np.zeros(7))
        pin.updateFramePlacements(model, data)
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        a = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        h = np.concatenate([a.linear, a.angular])
        Minv = np.linalg.inv(M)
        Lam = np.linalg.inv(J @ Minv @ J.T)
        Jbar = Minv @ J.T @ Lam
        mu = Jbar.T @ (nle - g) - Lam @ h
        p = Jbar.T @ g
        N = I7 - Jbar @ J
        X = data.oMf[fid]
        xdot = J @ v
        e = np.concatenate([X.translation - xg, pin.log3(X.rotation @ Rg.T)])
        Fs = -kv * xdot - kp * e
        F = Lam @ Fs + mu + p
        G0 = M @ (-10.0 * (q - q_post) - 5.0 * v) + nle
        return J.T @ F + N.T @ G0

    c = control.operational_space(
        robot,
        [control.task("ee", orientation="quaternion", goal=goal, orientation_goal=T0[:3, :3], kp=kp, kv=kv)],
        posture=control.posture(q=q_post, kp=10.0, kv=5.0),
    )

    def ours_tick():
        return c.torque(0.0, q, v)

    t_pin = best(pin_tick, number=500)
    t_ours = best(ours_tick)
    t_dyn = best(lambda: robot.opspace_dynamics(q, v, "ee"))
    print(f"control tick, Panda, from Python: pin + numpy {t_pin:.2f} us, opspace {t_ours:.2f} us, ratio {t_pin / t_ours:.1f}x")
    print(f"robot.opspace_dynamics(q, v, 'ee') (Λ, μ, p, J̄, N): {t_dyn:.2f} us per call")
    Q = robot.random_configuration(seed=1, n=1000)
    V = rng.normal(size=(1000, 7))
    t_batch = best(lambda: robot.opspace_dynamics(Q, V, "ee"), number=5, repeat=5) / 1000
    print(f"robot.opspace_dynamics batch of 1000: {t_batch:.2f} us per item")
    t = timeit.default_timer()
    sim.simulate(robot, c, q0=q, duration=5.0, dt=1e-3)
    wall = timeit.default_timer() - t
    print(f"simulator, Panda, RK4 at 1 kHz with the full controller: 5 s in {wall:.3f} s, real-time factor {5.0 / wall:.0f}")


if __name__ == "__main__":
    main()
