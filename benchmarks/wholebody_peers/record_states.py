"""Records the states of the Talos task of scene.py (opspace's controller in the MuJoCo
loop) for profiling the Rust tick without Python:

    python benchmarks/wholebody_peers/record_states.py DIR [duration]
    cargo build --release --example wholebody_tick
    valgrind --tool=callgrind target/release/examples/wholebody_tick DIR 5

DIR gets talos.urdf (grippers welded), setup.txt (q0, hand start, CoM goal, torso and
hand rotations, one per line) and states.txt (t, q, v of every third tick, one per line);
crates/opspace/examples/wholebody_tick.rs builds the same controller as run_opspace.py
(with the hand's goal fixed at its start) and runs it over the states."""
import os
import shutil
import sys

import numpy as np

import opspace
import scene as S
from opspace import control


def main(out, duration):
    os.makedirs(out, exist_ok=True)
    urdf = S.talos_urdf()
    shutil.copy(urdf, os.path.join(out, "talos.urdf"))
    robot = opspace.Robot.from_urdf(urdf, floating_base=True)
    names = list(robot.joint_names)[1:]
    plant = S.MujocoTalos(urdf, names)
    start = S.start_joints()
    q0 = robot.neutral()
    q0[7:] = [start.get(n, 0.0) for n in names]
    q0[2] = -min(robot.frame_pose(q0, f)[2, 3] for f in S.FEET)
    h0 = robot.frame_pose(q0, S.HAND)[:3, 3].copy()
    c0 = robot.com(q0)
    R = lambda f: robot.frame_pose(q0, f)[:3, :3]  # noqa: E731
    g = S.GAINS
    ts = [
        control.com_task(goal=c0, kp=g["com"][0], kv=g["com"][1]),
        control.task(S.HAND, law="tracking", kp=g["hand"][0], kv=g["hand"][1], goal=h0),
        control.task(S.TORSO, rows=(), orientation="quaternion", orientation_goal=R(S.TORSO), kp=g["torso"][0], kv=g["torso"][1]),
        control.task(S.HAND, rows=(), orientation="quaternion", orientation_goal=R(S.HAND), kp=g["hand_rot"][0], kv=g["hand_rot"][1]),
    ]
    cs = [control.contact(f, kind="surface", friction=S.MU, size=S.HALF) for f in S.FEET]
    margins = dict(min_normal_fraction=0.1, friction=0.7, cop=0.7, moment_length=0.05)
    c = control.whole_body(robot, cs, ts, posture=control.posture(q=q0, kp=g["posture"][0], kv=g["posture"][1]), internal_forces=margins)
    states = []

    def controller(t, bq, bv, qj, vj):
        q, v = np.concatenate([bq, qj]), np.concatenate([bv, vj])
        states.append(np.concatenate([[t], q, v]))
        return c.torque(t, q, v)[6:]

    S.run(controller, plant, q0[:7], q0[7:], duration, h0, c0)
    np.savetxt(os.path.join(out, "states.txt"), np.array(states[::3]))
    with open(os.path.join(out, "setup.txt"), "w") as fh:
        for a in (q0, h0, c0, R(S.TORSO).ravel(), R(S.HAND).ravel()):
            fh.write(" ".join(repr(float(x)) for x in a) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]) if len(sys.argv) > 2 else 0.5)
