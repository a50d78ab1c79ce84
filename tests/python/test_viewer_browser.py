"""The viewer's HTML opened in headless Chromium (Debian's package chromium),
offline: the robot's pixels are there, where the camera model says, and
nowhere when the robot is taken out of the same scene."""

import os
import subprocess
import sys

import numpy as np
import pytest

import opspace
from opspace import viewer
from browser import project, robot_mask, screenshot
from conftest import erd_urdf

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def _empty_scene_like(v, path):
    """The same page (camera, grid, lights) with the robot deleted."""
    v.vis["opspace"].delete()
    return v.save_html(path)


def test_demo_html_renders_the_robot(tmp_path):
    """The demo's own HTML (the animation of the default robot) shows the
    robot: the screenshot is not blank and has robot-coloured pixels, which
    the same scene without the robot has not."""
    out = tmp_path / "demo"
    r = subprocess.run(
        [sys.executable, "-m", "opspace", "demo", "--duration", "1", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    html = out / "animation.html"
    img = screenshot(html, tmp_path / "demo.png")
    assert img.shape == (600, 800, 3)
    assert img.reshape(-1, 3).std(axis=0).max() > 10, "blank screenshot"
    n_robot = robot_mask(img, viewer.ROBOT_COLOR).sum()

    robot = opspace.models.load(viewer_default_robot())
    empty = _empty_scene_like(viewer.Viewer(robot), tmp_path / "empty.html")
    img0 = screenshot(empty, tmp_path / "empty.png")
    n_empty = robot_mask(img0, viewer.ROBOT_COLOR).sum()
    assert n_robot > 500, n_robot
    assert n_empty < 50, n_empty
    # the robot covers what the empty scene showed there
    assert (np.abs(img.astype(int) - img0.astype(int)).sum(axis=2) > 60).sum() > 500


def viewer_default_robot():
    from opspace import cli

    return cli.DEFAULT_ROBOT


@pytest.mark.parametrize("q1", [0.0, np.pi / 2, -0.9])
def test_robot_pixels_sit_where_the_camera_projects_the_arm(tmp_path, q1):
    """The planar 2R arm, straight, at three angles: its pixels lie along the
    projection (three.js camera: 75 degrees, looking at the origin) of the
    segment from its base to its tip and reach both ends, so poses reach
    the browser and the camera is where the viewer says."""
    robot = opspace.models.load("planar_2r")
    q = np.array([q1, 0.0])
    v = viewer.Viewer(robot)
    v.display(q)
    img = screenshot(v.save_html(tmp_path / "arm.html"), tmp_path / "arm.png")
    m = robot_mask(img, viewer.ROBOT_COLOR)
    assert m.sum() > 400, m.sum()
    ys, xs = np.nonzero(m)
    pix = np.stack([xs, ys], 1).astype(float)
    tip = robot.frame_pose(q, "ee")[:3, 3]
    base = robot.frame_pose(q, "joint1")[:3, 3]
    a, b = project(np.stack([base, tip]), v.camera_position)
    ab = b - a
    s = np.clip(((pix - a) @ ab) / (ab @ ab), 0.0, 1.0)
    dist = np.linalg.norm(pix - (a + s[:, None] * ab), axis=1)
    assert np.quantile(dist, 0.98) < 12, np.quantile(dist, 0.98)
    # and the pixels stretch from one projected end to the other
    for e in (a, b):
        assert np.min(np.linalg.norm(pix - e, axis=1)) < 15


def test_urdf_meshes_render(tmp_path):
    """example-robot-data's Panda: its DAE visual meshes load in the browser
    (drawn here in the robot colour to find them)."""
    robot = opspace.Robot.from_urdf(erd_urdf("panda"))
    v = viewer.Viewer(robot, color=viewer.ROBOT_COLOR)
    v.display(robot.neutral())
    img = screenshot(v.save_html(tmp_path / "panda.html"), tmp_path / "panda.png")
    assert robot_mask(img, viewer.ROBOT_COLOR).sum() > 3000
    empty = _empty_scene_like(v, tmp_path / "panda_empty.html")
    assert robot_mask(screenshot(empty, tmp_path / "panda_empty.png"), viewer.ROBOT_COLOR).sum() < 50


def test_stl_meshes_render(tmp_path):
    """example-robot-data's double pendulum: STL visual meshes."""
    robot = opspace.Robot.from_urdf(erd_urdf("double_pendulum_description/urdf/double_pendulum.urdf"))
    assert any(x["type"] == "mesh" and str(x["path"]).lower().endswith(".stl") for x in robot.visuals)
    v = viewer.Viewer(robot, color=viewer.ROBOT_COLOR)
    v.display(robot.neutral())
    img = screenshot(v.save_html(tmp_path / "dp.html"), tmp_path / "dp.png")
    assert robot_mask(img, viewer.ROBOT_COLOR).sum() > 800
