"""Headless Chromium for the viewer tests: screenshots of HTML files and
pixel counts. Chromium is Debian's package ``chromium`` (apt-get install -y
chromium); the tests fail, not skip, without it."""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile

import numpy as np

WIDTH, HEIGHT = 800, 600


def chromium_path():
    for name in ("chromium", "chromium-browser"):
        p = shutil.which(name)
        if p:
            return p
    raise AssertionError("headless Chromium is needed for the browser tests: apt-get install -y chromium")


def screenshot(html_path, png_path, budget_ms=5000):
    """Render a local HTML file in headless Chromium with the network cut off
    (every host name unresolvable), and return the screenshot as an (H, W, 3)
    uint8 array."""
    html_path = os.path.abspath(html_path)
    png_path = os.path.abspath(png_path)
    # Headless Chromium with --virtual-time-budget occasionally stalls (no CPU used)
    # on a loaded machine; such a stall is retried with a fresh profile. A page that
    # renders wrongly still fails the pixel checks of the callers.
    r = None
    for attempt in range(3):
        with tempfile.TemporaryDirectory(prefix="opspace-chromium-") as profile:
            cmd = [
                chromium_path(),
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--enable-unsafe-swiftshader",
                "--disable-background-networking",
                "--disable-quic",
                "--no-first-run",
                "--disable-component-update",
                "--disable-sync",
                "--host-resolver-rules=MAP * ~NOTFOUND",
                f"--user-data-dir={profile}",
                f"--screenshot={png_path}",
                f"--window-size={WIDTH},{HEIGHT}",
                f"--virtual-time-budget={budget_ms}",
                "file://" + html_path,
            ]
            try:
                r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=180)
                break
            except subprocess.TimeoutExpired:
                if attempt == 2:
                    raise
    assert r is not None
    assert os.path.exists(png_path), f"chromium wrote no screenshot (exit {r.returncode}): {r.stderr.decode()[-2000:]}"
    from PIL import Image

    return np.asarray(Image.open(png_path).convert("RGB"))


def robot_mask(img, rgb, tol_ratio=0.18, min_level=40):
    """Pixels of the robot's material colour under any lighting: the same
    chromaticity (channel ratios) as rgb, and not too dark to tell."""
    img = img.astype(float)
    s = img.sum(axis=2)
    ref = np.asarray(rgb, dtype=float)
    ref = ref / ref.sum()
    chroma = img / np.maximum(s, 1.0)[..., None]
    close = np.abs(chroma - ref).max(axis=2) < tol_ratio * ref.max()
    return close & (img.max(axis=2) >= min_level)


def project(points, cam, width=WIDTH, height=HEIGHT, fov_deg=75.0, target=(0.0, 0.0, 0.0)):
    """Pixel coordinates (x right, y down) of world points seen by a
    perspective camera at cam looking at target with z up (meshcat's camera:
    three.js, vertical field of view 75 degrees)."""
    cam = np.asarray(cam, dtype=float)
    f = np.asarray(target, dtype=float) - cam
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    d = np.atleast_2d(points) - cam
    z = d @ f
    th = np.tan(np.radians(fov_deg) / 2)
    xn = (d @ r) / (z * th * width / height)
    yn = (d @ u) / (z * th)
    return np.stack([(xn + 1) / 2 * width, (1 - yn) / 2 * height], axis=1)
