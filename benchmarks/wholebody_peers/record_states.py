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

import scene as S


def main(out, duration):
    # the one Talos set-up of opspace.wholebody, with the hand's goal fixed at its start
    from opspace import wholebody as W

    os.makedirs(out, exist_ok=True)
    shutil.copy(S.talos_urdf(), os.path.join(out, "talos.urdf"))
    sc = W.talos()
    robot, q0, h0 = sc.robot, sc.q0, sc.h0
    c0 = robot.com(q0)
    R = lambda f: robot.frame_pose(q0, f)[:3, :3]  # noqa: E731
    c = W.talos_controller(robot, q0, dict(goal=h0))
    states = []

    def controller(t, bq, bv, qj, vj):
        q, v = np.concatenate([bq, qj]), np.concatenate([bv, vj])
        states.append(np.concatenate([[t], q, v]))
        return c.torque(t, q, v)[6:]

    S.run(controller, sc.plant, q0[:7], q0[7:], duration, h0, c0)
    np.savetxt(os.path.join(out, "states.txt"), np.array(states[::3]))
    with open(os.path.join(out, "setup.txt"), "w") as fh:
        for a in (q0, h0, c0, R(S.TORSO).ravel(), R(S.HAND).ravel()):
            fh.write(" ".join(repr(float(x)) for x in a) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]) if len(sys.argv) > 2 else 0.5)
