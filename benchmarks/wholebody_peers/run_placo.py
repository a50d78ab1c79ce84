"""PlaCo's DynamicsSolver (task-space inverse dynamics QP with unilateral planar contacts
and friction, on Pinocchio 3.8) on the shared Talos task of scene.py. Runs in its own
virtual environment (``/work/venv-placo``: placo, mujoco, numpy); prints one JSON line.

PlaCo has no strict priorities among soft tasks: CoM, hand, torso and hand orientation get weight 1 and the
posture 1e-3 (a regularization, as in PlaCo's examples); the feet are hard frame tasks
with planar contacts (0.21 × 0.13 m, μ = 0.7). Torque regularization is off (see below)."""
import json
import sys

import numpy as np
import placo

import scene as S


def main(duration):
    urdf = S.talos_urdf()
    robot = placo.RobotWrapper(urdf, placo.Flags.ignore_collisions)
    names = [n for n in robot.joint_names()]
    plant = S.MujocoTalos(urdf, names)
    start = S.start_joints()
    qj0 = np.array([start.get(n, 0.0) for n in names])
    qoff = np.array([robot.get_joint_offset(n) for n in names])
    voff = np.array([robot.get_joint_v_offset(n) for n in names])

    def set_robot(bq, bv, qj, vj):
        q = np.zeros(robot.model.nq)
        q[:3] = bq[:3]
        q[3:7] = [bq[4], bq[5], bq[6], bq[3]]  # Pinocchio: (x, y, z, w)
        q[qoff] = qj
        v = np.zeros(robot.model.nv)
        v[:6] = bv
        v[voff] = vj
        robot.state.q = q
        robot.state.qd = v
        robot.update_kinematics()

    base = np.array([0, 0, 0, 1, 0, 0, 0.0])
    set_robot(base, np.zeros(6), qj0, 0 * qj0)
    z = min(robot.get_T_world_frame(f)[2, 3] for f in S.FEET)
    base[2] = -z
    set_robot(base, np.zeros(6), qj0, 0 * qj0)
    feet = [robot.get_T_world_frame(f)[:3, 3] for f in S.FEET]
    com_goal = robot.com_world().copy()  # the start CoM (scene.py)
    h0 = robot.get_T_world_frame(S.HAND)[:3, 3].copy()

    solver = placo.DynamicsSolver(robot)
    solver.dt = S.DT
    solver.mask_fbase(False)
    # PlaCo's default torque regularization (1e-3) trades task accelerations for torque:
    # on Talos standing it leaves the base accelerating at 0.2-0.4 m/s² and the robot sags
    # to the floor within a second. Off here (the posture regularizes the problem).
    solver.torque_cost = 0.0
    for f in S.FEET:
        ft = solver.add_frame_task(f, robot.get_T_world_frame(f))
        ft.configure(f, "hard", 1.0, 1.0)
        c = solver.add_planar_contact(ft)
        c.length, c.width, c.mu = 2 * S.HALF[0], 2 * S.HALF[1], S.MU
    com = solver.add_com_task(com_goal)
    com.configure("com", "soft", 1.0)
    com.kp, com.kd = S.GAINS["com"]
    hand = solver.add_position_task(S.HAND, h0)
    hand.configure("hand", "soft", 1.0)
    hand.kp, hand.kd = S.GAINS["hand"]
    torso = solver.add_orientation_task(S.TORSO, robot.get_T_world_frame(S.TORSO)[:3, :3])
    torso.configure("torso", "soft", 1.0)
    torso.kp, torso.kd = S.GAINS["torso"]
    hand_rot = solver.add_orientation_task(S.HAND, robot.get_T_world_frame(S.HAND)[:3, :3])
    hand_rot.configure("hand_rot", "soft", 1.0)
    hand_rot.kp, hand_rot.kd = S.GAINS["hand_rot"]
    posture = solver.add_joints_task()
    posture.set_joints({n: float(v) for n, v in zip(names, qj0)})
    posture.configure("posture", "soft", 1e-3)
    posture.kp, posture.kd = S.GAINS["posture"]

    def controller(t, bq, bv, qj, vj):
        set_robot(bq, bv, qj, vj)
        xd, vd, ad = S.circle(h0, t)
        hand.target_world, hand.dtarget_world, hand.ddtarget_world = xd, vd, ad
        res = solver.solve(False)
        return np.asarray(res.tau)[voff]

    log = S.run(controller, plant, base, qj0, duration, h0, com_goal)
    out = S.summarize(log, *S.GAINS["hand"])
    from importlib.metadata import version

    out["peer"] = "placo " + version("placo")
    print(json.dumps(out))


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 4.0)
