"""`opspace info`, `opspace demo` and `opspace bench`: what they print and write,
checked against the model, the URDF text and Pinocchio."""

import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import opspace
from conftest import erd_urdf


def run(*args):
    r = subprocess.run([sys.executable, "-m", "opspace", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return r


@pytest.mark.parametrize("name", ["planar_2r", "rp_arm", "puma560", "stanford_arm", "panda"])
def test_info_of_a_builtin_lists_its_tree_masses_and_frames(name):
    robot = opspace.models.load(name)
    out = run("info", name).stdout
    first = out.splitlines()[0]
    assert f"nq = {robot.nq}, nv = {robot.nv}" in first
    assert f"{robot.total_mass:.4f} kg" in first
    for j, kind, parent, child in robot.tree:
        line = next(l for l in out.splitlines() if f"<- {j} (" in l)
        assert line.strip().startswith(f"- {child}") and kind in line
    masses = [float(m) for m in re.findall(r"<- .*? mass ([0-9.]+) kg", out)]
    assert np.allclose(masses, robot.body_masses, atol=1e-4)
    frames_part = out.split("frames (")[1]
    for f in robot.frame_names:
        assert re.search(rf"^\s+{re.escape(f)}\s", frames_part, re.M), f


def test_info_of_a_urdf_agrees_with_the_urdf_and_pinocchio():
    import pinocchio as pin

    path = erd_urdf("panda")
    out = run("info", path).stdout
    root = ET.parse(path).getroot()
    urdf_mass = sum(float(m.get("value")) for m in root.iter("mass"))
    moving = [j.get("name") for j in root.iter("joint") if j.get("type") != "fixed"]
    model = pin.buildModelFromUrdf(path)
    first = out.splitlines()[0]
    assert f"nq = {model.nq}, nv = {model.nv}" in first
    assert f"total mass {urdf_mass:.4f} kg" in first
    for j in moving:
        assert f"<- {j} (" in out
    # the tree's nesting is the URDF's: each child listed deeper than its parent link
    depth = {}
    for line in out.splitlines():
        m = re.match(r"^(\s*)- (\S+)\s+<- (\S+)", line)
        if m:
            depth[m.group(2)] = len(m.group(1))
    for j in root.iter("joint"):
        if j.get("type") == "fixed":
            continue
        parent, child = j.find("parent").get("link"), j.find("child").get("link")
        if parent in depth:
            assert depth[child] > depth[parent]
    for link in root.iter("link"):
        assert link.get("name") in out


def _departure(stdout):
    m = re.search(r"departure of the error from the ideal response.*?: ([0-9.]+) mm", stdout)
    return float(m.group(1))


def test_demo_writes_plots_animation_log_and_summary(tmp_path):
    """The default controller (dynamic decoupling, perfect estimates): the task
    error in the demo's own log follows ε̈ + k_v ε̇ + k_p ε = 0 from its start."""
    from opspace import cli, plots

    out = tmp_path / "o"
    r = run("demo", "--robot", "planar_2r", "--duration", "1.5", "--out", str(out))
    s = r.stdout
    assert "summary:" in s and "tracking error" in s and "real-time factor" in s
    rtf = float(re.search(r"real-time factor: ([0-9.]+)", s).group(1))
    assert rtf > 0
    from PIL import Image

    png = out / "responses.png"
    img = np.asarray(Image.open(png).convert("L"))
    assert img.shape[0] > 300 and img.std() > 5
    html = out / "animation.html"
    assert html.stat().st_size > 100_000
    assert str(html) in s
    assert "100.0%" in r.stderr  # the progress bar reached the end
    # the log: t, q, v, tau (2 each) and the task rows x, y with their desired values
    with open(out / "log.csv") as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(out / "log.csv", delimiter=",", skiprows=1)
    assert header[0] == "t" and header[-4:] == ["x_x", "x_y", "xd_x", "xd_y"]
    assert data.shape == (1500, len(header))
    t, x, xd = data[:, 0], data[:, -4:-2], data[:, -2:]
    assert np.allclose(np.diff(t), 1e-3)
    err = x - xd
    ideal = plots.ideal_response(t, cli.DEMO_KP, cli.DEMO_KV, err[0], 0.0)  # starts at rest, x_d at rest
    e0 = np.linalg.norm(err[0])
    assert e0 > 0.01  # the demo starts off the trajectory on purpose
    assert np.max(np.linalg.norm(err - ideal, axis=1)) < 0.01 * e0
    assert _departure(s) < 0.01 * 1e3 * e0


def test_demo_without_decoupling_departs_from_the_ideal_response(tmp_path):
    """Γ = JᵀF with a PD force (no Λ̂, μ̂): the error no longer follows the
    ideal second-order response, by far more than the decoupled one."""
    dec = _departure(run("demo", "--robot", "planar_2r", "--duration", "1.5", "--out", str(tmp_path / "a")).stdout)
    pd = _departure(run("demo", "--robot", "planar_2r", "--duration", "1.5", "--controller", "jt-pd", "--out", str(tmp_path / "b")).stdout)
    assert pd > 10 * dec, (pd, dec)


def test_demo_with_velocity_saturation(tmp_path):
    out = tmp_path / "o"
    run("demo", "--robot", "panda", "--duration", "2", "--controller", "saturated", "--out", str(out))
    data = np.loadtxt(out / "log.csv", delimiter=",", skiprows=1)
    x = data[:, -6:-3]
    speed = np.linalg.norm(np.diff(x, axis=0), axis=1) / 1e-3
    assert speed.max() < 0.25 * 1.1  # V_max = 0.25 m/s, with the PD's lag


def test_demo_with_a_urdf_and_frame(tmp_path):
    out = tmp_path / "o"
    run("demo", "--urdf", erd_urdf("ur5"), "--frame", "tool0", "--duration", "0.2", "--out", str(out))
    assert (out / "responses.png").exists() and (out / "animation.html").exists()


def _range(cell):
    lo, hi = cell.strip("()").split("-")
    return float(lo), float(hi)


def test_bench_agrees_with_pinocchio_and_prints_ratios():
    out = run("bench", "--quick", "--robots", "panda").stdout
    # the per-call rows: label, opspace µs, pin µs, ratio, (range over rounds), max |diff|
    rows = [l.split() for l in out.splitlines() if l.startswith("panda") and l.split()[-2].startswith("(")]
    labels = [" ".join(r[1:-5]) for r in rows]
    assert labels == ["frame pose (4×4)", "frame Jacobian", "mass matrix", "inverse dynamics", "forward dynamics", "gravity g(q)"]
    for row in rows:
        t_o, t_p, ratio = (float(x) for x in row[-5:-2])
        lo, hi = _range(row[-2])
        assert t_o > 0 and t_p > 0
        assert lo - 0.006 <= ratio <= hi + 0.006  # the median over the rounds, printed to two decimals
        assert float(row[-1]) < 1e-8  # same model, same inputs: the results agree with Pinocchio
    # the simulator against MuJoCo's mj_step, both integrators, with opspace's real-time factor
    sims = [l.split() for l in out.splitlines() if l.startswith("  euler") or l.startswith("  rk4")]
    assert [s[0] for s in sims] == ["euler", "rk4"]
    for s in sims:
        us_o, us_m, ratio = (float(x) for x in s[1:4])
        lo, hi = _range(s[4])
        assert us_o > 0 and us_m > 0 and lo - 0.006 <= ratio <= hi + 0.006
        assert np.isclose(float(s[5]), 1e3 / us_o, rtol=0.05, atol=1)  # 1 ms per step / its wall-clock time
