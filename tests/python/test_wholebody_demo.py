"""`opspace demo --robot talos` and `--robot solo12` (short runs): the command prints the
issue's numbers within their bounds, writes the plots, the log and the animation, the log's
MuJoCo forces carry the robot's weight, the animation draws the target and the desired path
and renders the robot in headless Chromium (Debian's chromium, offline)."""

import re
import subprocess
import sys

import numpy as np
import pytest

import opspace
from browser import screenshot
from opspace import viewer
from opspace import wholebody as W
from opspace.wholebody import demo
from test_reliability_first_run import _scene_commands

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def _demo(robot, out, duration):
    r = subprocess.run([sys.executable, "-m", "opspace", "demo", "--robot", robot, "--duration", str(duration), "--out", str(out)],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    return r


def _number(pattern, text):
    m = re.search(pattern, text)
    assert m, f"{pattern!r} not in\n{text}"
    return [float(x) for x in m.groups()]


def _grey(img):
    """Pixels of low chroma that are not near-black: the robot's white and grey shells (the
    background is a blue gradient)."""
    a = img.astype(int)
    return (a.max(axis=2) - a.min(axis=2) < 30) & (a.max(axis=2) > 60)


def _renders_the_robot(robot, out, tmp_path):
    """The demo's animation against the same scene (same camera, from the log's q, the same
    floor) with the robot, its path and its target taken out: the robot's grey shells are
    there, and only there."""
    img = screenshot(out / "animation.html", tmp_path / "demo.png", budget_ms=8000)
    assert img.shape == (600, 800, 3) and img.reshape(-1, 3).std(axis=0).max() > 10, "blank screenshot"
    head = open(out / "log.csv").readline().strip().split(",")
    Q = np.loadtxt(out / "log.csv", delimiter=",", skiprows=1)[:, [head.index(f"q_{i}") for i in range(robot.nq)]]
    v = viewer.Viewer(robot)
    demo.add_floor(v)
    v.set_camera(Q[:: max(len(Q) // 30, 1)])
    v.vis["opspace"].delete()
    img0 = screenshot(v.save_html(tmp_path / "empty.html"), tmp_path / "empty.png", budget_ms=8000)
    robot_px = np.abs(img.astype(int) - img0.astype(int)).sum(axis=2) > 60
    assert robot_px.sum() > 3000, robot_px.sum()
    assert (robot_px & _grey(img)).sum() > 1000 and (robot_px & _grey(img0)).sum() < 0.1 * robot_px.sum()


def test_talos_demo_prints_the_issue_numbers_and_writes_plots_log_and_animation(tmp_path):
    out = tmp_path / "talos"
    r = _demo("talos", out, 0.6)
    s = r.stdout
    print(s)
    assert "simulating [" in r.stderr and "100.0%" in r.stderr  # progress
    (dev,) = _number(r"base height: max deviation ([0-9.]+) cm", s)
    (slip,) = _number(r"foot slip: max ([0-9.]+) mm", s)
    left, right = _number(r"min: left (-?[0-9.]+) N, right (-?[0-9.]+) N", s)
    e0, hand = _number(r"\|ε₀\| = ([0-9.]+) cm, max \|ε − ε_ideal\| / \|ε₀\| before the push = ([0-9.]+) %", s)
    fmean, fmax = _number(r"measured force per foot: mean ([0-9.]+) %, max ([0-9.]+) %", s)
    (inside,) = _number(r"at least (-?[0-9.]+) cm inside the support polygon", s)
    assert inside > 0.0
    assert dev < 2.0 and slip < 1.0 and min(left, right) > 0.0 and hand < 2.0 and fmax < 5.0 and abs(e0 - 5.0) < 0.1
    for f in ("responses.png", "animation.html", "log.csv"):
        assert (out / f).stat().st_size > 1000, f
    # MuJoCo's measured forces carry the weight: Σ f_z = M (g + c̈_z), c̈_z small while the CoM is held
    head = open(out / "log.csv").readline().strip().split(",")
    data = np.loadtxt(out / "log.csv", delimiter=",", skiprows=1)
    fz = data[:, [head.index("f0_meas_z"), head.index("f1_meas_z")]].sum(axis=1)
    robot = W.talos().robot
    weight = robot.total_mass * 9.81
    assert np.abs(fz[data[:, 0] < 0.3] / weight - 1.0).max() < 0.02
    cmds = _scene_commands(out / "animation.html")
    (anim,) = [c for c in cmds if c["type"] == "set_animation"]
    assert anim["options"]["repetitions"] >= 1e6
    paths = [c["path"] for c in cmds if c["type"] == "set_object"]
    assert any("target" in p for p in paths) and any("desired_path" in p for p in paths), paths
    assert any("target" in a["path"] for a in anim["animations"]), "the target does not move with x_d(t)"
    _renders_the_robot(robot, out, tmp_path)


def test_solo12_demo_prints_the_issue_numbers_and_renders(tmp_path):
    out = tmp_path / "solo"
    s = _demo("solo12", out, 0.5).stdout
    print(s)
    h, rot = _number(r"height error max ([0-9.]+) mm, orientation error max ([0-9.]+) mrad", s)
    (slip,) = _number(r"foot slip: max ([0-9.]+) mm", s)
    margins = _number(r"FL_FOOT (-?[0-9.]+) N, FR_FOOT (-?[0-9.]+) N, HL_FOOT (-?[0-9.]+) N, HR_FOOT (-?[0-9.]+) N", s)
    (fmax,) = _number(r"measured force per foot: mean [0-9.]+ %, max ([0-9.]+) %", s)
    (inside,) = _number(r"at least (-?[0-9.]+) cm inside the support polygon", s)
    assert inside > 0.0
    assert h < 1.0 and rot < 10.0 and slip < 1.0 and min(margins) > 0.0 and fmax < 5.0
    for f in ("responses.png", "animation.html", "log.csv"):
        assert (out / f).stat().st_size > 1000, f
    _renders_the_robot(W.solo12().robot, out, tmp_path)


@pytest.mark.parametrize("extra, match", [(["--controller", "jt-pd"], "do not apply"), (["--frame", "base_link"], "do not apply"),
                                          (["--engine", "builtin"], "do not apply"), (["--balance-inertia"], "do not apply")])
def test_whole_body_demo_refuses_fixed_base_options(tmp_path, extra, match):
    r = subprocess.run([sys.executable, "-m", "opspace", "demo", "--robot", "talos", *extra, "--out", str(tmp_path)],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
    assert r.returncode == 2 and match in r.stderr and "Traceback" not in r.stderr, r.stderr
