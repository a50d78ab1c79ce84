"""Motion in contact (the notes' unified motion and force control,
F = F_motion + F_contact): the Panda's flange presses on a compliant floor
with 15 N while it slides along the floor on a min-jerk trajectory.

The task is the flange position (x, y, z); z is the force direction (Ω̃ = the
selection of z), x, y are motion-controlled. The simulator measures the
contact force of a spring-damper plane (k = 2·10⁴ N/m, c = 200 N s/m); the
force loop is PI with velocity damping on the measured force.

    python examples/motion_in_contact.py [--quick] [--plot]
"""

import os

import numpy as np

import opspace
from opspace import control, sim, trajectory
from _util import parse_args


def main():
    args = parse_args(__doc__)
    robot = opspace.models.load("panda")
    q0 = np.array([0.0, 0.3, 0.0, -2.0, 0.0, 2.3, 0.8])
    p0 = robot.frame_pose(q0, "ee")[:3, 3]
    floor = p0[2] - 0.002
    f_d = 15.0
    T = 3.0 if args.quick else 4.0
    slide = trajectory.min_jerk([p0[0], p0[1], floor], [p0[0] + 0.1, p0[1] - 0.08, floor], duration=2.0, t0=0.5)
    task = control.task("ee", rows=[0, 1, 2], trajectory=slide, law="tracking", kp=400.0, kv=40.0)
    # the robot pushes down on the floor: F_d = (0, 0, −15) applied on the environment
    force = control.force(directions=[[0.0, 0.0, 1.0]], f_d=[0.0, 0.0, -f_d], kpf=1.0, kif=10.0, kvf=30.0, contact=0)
    ctl = control.operational_space(robot, [task], posture=control.posture(q=q0, kp=20.0, kv=8.0), force=force)
    log = sim.simulate(robot, ctl, q0=q0, duration=T, dt=1e-3, contacts=["ee"],
                       plane=sim.plane(point=[0.0, 0.0, floor], normal=[0.0, 0.0, 1.0], stiffness=2e4, damping=200.0))
    fn = log.contact_force[:, 0, 2]  # the floor's force on the robot, world z
    after = log.t >= 1.0
    f_err = np.abs(fn[after] - f_d).max()
    tang = np.linalg.norm((log.x - log.x_d)[:, :2], axis=1)
    t_err = tang[after].max()
    moved = np.linalg.norm(log.x[-1, :2] - p0[:2])
    print(f"Panda flange on a floor at z = {floor:.4f} m, desired normal force {f_d} N, slide of {np.hypot(0.1, 0.08):.4f} m along the floor")
    for t in (0.25, 0.5, 1.0, 1.5, 2.0, 2.5, T - 1e-3):
        i = min(np.searchsorted(log.t, t), len(log.t) - 1)
        print(f"  t = {log.t[i]:.3f} s: normal force {fn[i]:8.4f} N, tangential error {tang[i]:.2e} m, penetration {(floor - log.x[i, 2]) * 1e3:.3f} mm")
    print(f"max |f_n - f_d| after 1 s = {f_err:.3e} N")
    print(f"final |f_n - f_d| = {abs(fn[-1] - f_d):.3e} N")
    print(f"max tangential tracking error after 1 s = {t_err:.3e} m")
    print(f"distance slid = {moved:.4f} m")
    assert f_err < 0.05 and abs(fn[-1] - f_d) < 1e-2, (f_err, fn[-1])
    assert t_err < 1e-4 and moved > 0.12, (t_err, moved)

    if args.plot:
        from _util import figure

        figure(os.path.join(os.path.dirname(os.path.abspath(__file__)), "motion_in_contact.png"),
               [(log.t, fn, "normal force (N)"), (log.t, 1e4 * tang, "tangential error (0.1 mm)")],
               "t (s)", "", "Force and motion in contact")
    print("OK")


if __name__ == "__main__":
    main()
