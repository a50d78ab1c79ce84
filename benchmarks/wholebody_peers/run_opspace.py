"""opspace's whole-body controller on the shared Talos task of scene.py (opspace's own
venv). ``--impl rust`` (default): ``opspace.control.whole_body``; ``--impl prototype``:
the numpy prototype of prototype.py. Prints one JSON line."""
import argparse
import json

import numpy as np

import prototype as P
import scene as S


def main(duration, impl):
    # the one Talos set-up of opspace.wholebody (the demo's and the tests')
    from opspace import wholebody as W

    sc = W.talos()
    robot, plant, q0, h0 = sc.robot, sc.plant, sc.q0, sc.h0
    com_goal = robot.com(q0)  # the start CoM (scene.py)
    if impl == "prototype":
        z3 = np.zeros(3)
        tasks = [
            P.com_task(lambda t: (com_goal, z3, z3), *S.GAINS["com"]),
            P.position_task(robot, S.HAND, lambda t: S.circle(h0, t), *S.GAINS["hand"]),
            P.orientation_task(robot, S.TORSO, robot.frame_pose(q0, S.TORSO)[:3, :3], *S.GAINS["torso"]),
            P.orientation_task(robot, S.HAND, robot.frame_pose(q0, S.HAND)[:3, :3], *S.GAINS["hand_rot"]),
        ]
        ctl = P.WholeBody(robot, P.PinCom(robot, S.talos_urdf()), [P.Contact(f, "surface", half=S.HALF) for f in S.FEET], tasks, q0, *S.GAINS["posture"])

        def controller(t, bq, bv, qj, vj):
            return ctl.torque(t, np.concatenate([bq, qj]), np.concatenate([bv, vj]))

    elif impl == "rust":

        def controller(t, bq, bv, qj, vj):
            c = sc.settle if t < 0 else sc.track
            return c.torque(t, np.concatenate([bq, qj]), np.concatenate([bv, vj]))[6:]

    else:
        raise SystemExit(f"unknown --impl {impl}")

    log = S.run(controller, plant, q0[:7], q0[7:], duration, h0, com_goal)
    out = S.summarize(log, *S.GAINS["hand"])
    out["peer"] = f"opspace ({impl})"
    print(json.dumps(out))


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("duration", type=float, nargs="?", default=4.0)
    ap.add_argument("--impl", default="rust")
    a = ap.parse_args()
    main(a.duration, a.impl)
