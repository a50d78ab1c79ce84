"""Plot helpers: the ideal second-order response and the figure of a log."""

import numpy as np
import pytest

from opspace import plots


@pytest.mark.parametrize("kp,kv", [(100.0, 20.0), (100.0, 4.0), (25.0, 30.0), (0.0, 3.0), (9.0, 0.0)])
def test_ideal_response_solves_the_closed_loop_equation(kp, kv):
    """ε̈ + k_v ε̇ + k_p ε = 0 by central differences, with the initial
    conditions, in every regime (critically, under-, over-damped, k_p = 0,
    undamped)."""
    t = np.linspace(0.0, 1.5, 30001)
    dt = t[1] - t[0]
    e0, de0 = np.array([0.3, -0.2]), np.array([-1.0, 0.5])
    e = plots.ideal_response(t, kp, kv, e0, de0)
    assert e.shape == (len(t), 2)
    assert np.allclose(e[0], e0, atol=1e-14)
    d1 = (e[2:] - e[:-2]) / (2 * dt)
    d2 = (e[2:] - 2 * e[1:-1] + e[:-2]) / dt**2
    assert np.allclose((e[1] - e[0]) / dt, de0, atol=5e-3 * max(1, kp, kv))
    resid = d2 + kv * d1 + kp * e[1:-1]
    scale = np.abs(d2).max() + kv * np.abs(d1).max() + kp * np.abs(e).max()
    assert np.abs(resid).max() < 1e-5 * scale


def test_ideal_response_is_continuous_across_critical_damping():
    """The three closed forms meet: just under, at and just over k_v = 2√k_p
    give the same curve."""
    t = np.linspace(0, 2, 400)
    kp = 64.0
    at = plots.ideal_response(t, kp, 16.0, [1.0], [0.0])
    for kv in (16.0 * (1 - 1e-6), 16.0 * (1 + 1e-6)):
        assert np.allclose(plots.ideal_response(t, kp, kv, [1.0], [0.0]), at, atol=1e-5)


def test_ideal_response_refuses_bad_gains():
    with pytest.raises(ValueError):
        plots.ideal_response([0, 1], -1.0, 2.0, [1.0])
    with pytest.raises(ValueError):
        plots.ideal_response([0, 1], 1.0, np.nan, [1.0])


def _log(n=500, with_force=False):
    t = np.linspace(0, 2, n)
    xd = np.stack([0.4 + 0.1 * t, 0.0 * t, 0.5 + 0 * t], 1)
    x = xd + plots.ideal_response(t, 100.0, 20.0, [0.05, -0.02, 0.01])
    log = {"t": t, "x": x, "x_d": xd, "q": np.stack([np.sin(t), np.cos(t)], 1), "tau": np.stack([t, -t], 1)}
    if with_force:
        log["contact_force"] = 10 * (1 - np.exp(-5 * t))
    return log


def test_plot_log_writes_the_named_panels(tmp_path):
    from PIL import Image

    path = tmp_path / "r.png"
    fig = plots.plot_log(_log(with_force=True), path, kp=100.0, kv=20.0, joint_names=["j1", "j2"], title="test")
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == ["Task error", "Joint torques", "Task position", "Joint positions", "Contact force"]
    img = np.asarray(Image.open(path).convert("L"))
    assert img.shape[0] > 300 and img.shape[1] > 600
    assert img.std() > 5  # something was drawn
    # the error panel holds the data and the dashed ideal response, which agree here
    ax = fig.axes[0]
    lines = ax.get_lines()
    solid = [l for l in lines if l.get_linestyle() == "-" and len(l.get_xdata()) == 500]
    dashed = [l for l in lines if l.get_linestyle() == "--"]
    assert len(solid) == 3 and len(dashed) == 3
    for s, d in zip(solid, dashed):
        assert np.allclose(s.get_ydata(), d.get_ydata(), atol=2e-3)


def test_plot_log_says_what_is_missing(tmp_path):
    log = {"t": np.linspace(0, 1, 10), "q": np.zeros((10, 2))}
    fig = plots.plot_log(log, tmp_path / "m.png", note="no data")
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == ["Task error", "Joint torques", "Task position", "Joint positions"]
    texts = [t.get_text() for ax in fig.axes[:3] for t in ax.texts]
    assert texts == ["no data", "no data", "no data"]
    with pytest.raises(ValueError, match="time"):
        plots.plot_log({"q": np.zeros((3, 1))})


def test_log_field_reads_mappings_and_objects():
    class Log:
        t = [0.0, 1.0]
        torque = [[1.0], [2.0]]

    assert plots.log_field(Log(), "tau").tolist() == [[1.0], [2.0]]
    assert plots.log_field({"xd": [1.0]}, "x_d").tolist() == [1.0]
    assert plots.log_field({}, "q") is None
