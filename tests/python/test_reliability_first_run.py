"""Issue 14: the rough edges a first run hits: `opspace --version`, `opspace
info X | head`, a cp1252 console, the unknown-frame message, the
SingularityError hint, `opspace.viewer` after `import opspace`, the docs of
"world"/"local", the demo summary of a controller without decoupling, and
what type checkers see."""

import os
import subprocess
import sys

import numpy as np
import pytest

import opspace
from conftest import erd_urdf


def run_cli(*args, env=None, timeout=180):
    return subprocess.run([sys.executable, "-m", "opspace", *args], capture_output=True, timeout=timeout,
                          env=dict(os.environ, **(env or {})))


def test_version():
    r = run_cli("--version")
    assert r.returncode == 0, r.stderr
    assert r.stdout.decode().split() == ["opspace", opspace.__version__]


def test_a_closed_pipe_ends_quietly():
    # the reader goes away before opspace writes (as `| head` does after its lines)
    p = subprocess.Popen([sys.executable, "-m", "opspace", "info", erd_urdf("talos")], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    p.stdout.close()
    err = p.stderr.read().decode()
    p.wait(timeout=120)
    assert "Traceback" not in err and "BrokenPipe" not in err and "Exception ignored" not in err, err
    assert p.returncode in (0, 141), p.returncode  # 141 = 128 + SIGPIPE, as a shell tool


@pytest.mark.parametrize("args", [pytest.param(["demo", "--help"], id="help"),
                                  pytest.param(["demo", "--robot", "planar_2r", "--duration", "0.2"], id="demo"),
                                  pytest.param(["info", "panda"], id="info")])
def test_a_cp1252_console(tmp_path, args):
    if args[0] == "demo" and "--help" not in args:
        args = args + ["--out", str(tmp_path)]
    r = run_cli(*args, env={"PYTHONIOENCODING": "cp1252"})
    assert r.returncode == 0, r.stderr.decode("cp1252", "replace")[-2000:]
    r.stdout.decode("cp1252")  # what it wrote is cp1252 text


def test_an_unknown_frame_suggests_the_closest_names():
    talos = opspace.Robot.from_urdf(erd_urdf("talos"))
    assert len(", ".join(talos.frame_names)) > 2000  # the list the message used to carry
    with pytest.raises(opspace.FrameError) as e:
        talos.jacobian(talos.neutral(), "arm_left_7_lnk")
    msg = str(e.value)
    assert "did you mean 'arm_left_7_link'" in msg and len(msg) < 200, msg
    assert str(len(talos.frame_names)) in msg
    small = opspace.models.load("planar_2r")
    with pytest.raises(opspace.FrameError, match=r"did you mean 'ee'\?.*known frames: .*ee"):
        small.frame_pose(small.neutral(), "e")


def test_the_cli_suggests_the_closest_frame():
    r = run_cli("demo", "--urdf", erd_urdf("talos"), "--frame", "arm_left_7_lnk")
    err = r.stderr.decode()
    assert r.returncode == 2 and "did you mean 'arm_left_7_link'" in err, err


def test_singularity_error_suggests_the_python_argument():
    r = opspace.models.load("planar_2r")
    with pytest.raises(opspace.SingularityError) as e:
        r.opspace_dynamics([0.3, 0.0], [0.0, 0.0], "ee")
    assert 'regularization="damped"' in str(e.value), str(e.value)


def test_the_viewer_is_an_attribute_after_import():
    r = subprocess.run([sys.executable, "-c", "import opspace; print(opspace.viewer.show.__name__)"], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "show", r.stderr


def test_jacobian_doc_names_pinocchios_reference_frames():
    doc = opspace.Robot.jacobian.__doc__
    assert "LOCAL_WORLD_ALIGNED" in doc and "LOCAL" in doc.replace("LOCAL_WORLD_ALIGNED", ""), doc


def test_the_summary_of_a_controller_without_decoupling(tmp_path):
    r = run_cli("demo", "--robot", "planar_2r", "--controller", "jt-pd", "--duration", "0.5", "--out", str(tmp_path))
    out = r.stdout.decode()
    assert r.returncode == 0, r.stderr.decode()[-2000:]
    ideal = [line for line in out.splitlines() if "ideal response" in line]
    assert ideal and all("not expected" in line for line in ideal), out


MYPY_SNIPPET = """
import numpy as np
import opspace
robot = opspace.models.load("panda")
reveal_type(robot)
J = robot.jacobian(np.zeros(7), "ee", expressed="wrld")
"""


def test_type_checkers_see_robot_and_literal_expressed(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mypy", "--cache-dir", str(tmp_path / "cache"), "-c", MYPY_SNIPPET],
                       capture_output=True, text=True, timeout=300)
    out = r.stdout
    assert 'Revealed type is "opspace.Robot"' in out, out
    assert "wrld" in out and "expressed" in out and "error" in out, out


def _scene_commands(html_path):
    """The meshcat commands a self-contained animation HTML replays, decoded."""
    import base64
    import re

    import umsgpack

    with open(html_path, encoding="utf-8") as f:
        html = f.read()
    return [umsgpack.unpackb(base64.b64decode(b)) for b in re.findall(r'base64,([A-Za-z0-9+/=]+)"', html)]


def test_the_demo_animation_shows_the_target_and_loops(tmp_path):
    r = run_cli("demo", "--robot", "planar_2r", "--duration", "0.5", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr.decode()[-2000:]
    cmds = _scene_commands(tmp_path / "animation.html")
    (anim,) = [c for c in cmds if c["type"] == "set_animation"]
    assert anim["options"]["play"] and anim["options"]["repetitions"] >= 1e6, anim["options"]
    paths = [c["path"] for c in cmds if c["type"] == "set_object"]
    assert any("target" in p for p in paths) and any("desired_path" in p for p in paths), paths


# --------------------------------------------------------------------------- set-up on an externally managed Python

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_the_readme_sets_up_in_a_virtual_environment():
    """The README's set-up line creates .venv and installs with that venv's pip only (a bare
    `pip install` on a Debian system Python is refused: PEP 668, externally managed)."""
    text = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
    lines = [l.strip() for l in text.splitlines() if "pip install ." in l and not l.lstrip().startswith("#")]
    assert lines, "the README has no `pip install .` line"
    setup = lines[0]
    assert setup.startswith("python3 -m venv .venv &&"), setup
    for part in setup.split("&&")[1:]:
        cmd = part.split()
        if "pip" in " ".join(cmd):
            assert cmd[0] in (".venv/bin/pip", ".venv/bin/python"), setup
    assert "./scripts/test.sh" in text


def _stub(bindir, name, body):
    path = os.path.join(bindir, name)
    with open(path, "w") as f:
        f.write("#!/bin/sh\n" + body + "\n")
    os.chmod(path, 0o755)


def test_scripts_test_sh_runs_in_a_fresh_virtual_environment(tmp_path):
    """scripts/test.sh on a machine with an externally managed system Python: it creates the venv
    ($OPSPACE_VENV), installs into it with the venv's python only, runs cargo and pytest from it,
    and never calls the system pip (nor upgrades it). The tools are stubs that log their calls."""
    bindir, log = tmp_path / "bin", tmp_path / "calls.log"
    bindir.mkdir()
    venv = tmp_path / "venv"
    logline = f'echo "$(basename "$0") $*" >> {log}'
    # python3 -m venv DIR makes DIR/bin/python, itself a logging stub; any other python3 call
    # (python3 -m pip ...) would be the system interpreter and is logged as such
    _stub(bindir, "python3", logline + f'''
if [ "$1" = "-m" ] && [ "$2" = "venv" ]; then
  mkdir -p "$3/bin"; printf '#!/bin/sh\\necho "venv-python $*" >> {log}\\n' > "$3/bin/python"; chmod +x "$3/bin/python"
fi''')
    for tool in ("cargo", "pip", "pip3", "chromium", "apt-get"):
        _stub(bindir, tool, logline)
    env = {"PATH": f"{bindir}:/usr/bin:/bin", "OPSPACE_VENV": str(venv), "HOME": str(tmp_path)}
    r = subprocess.run(["bash", os.path.join(ROOT, "scripts", "test.sh")], capture_output=True, text=True,
                       env=env, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    calls = log.read_text().splitlines()
    print("\n".join(calls))
    assert calls[0] == f"python3 -m venv {venv}", calls
    assert f"venv-python -m pip install .[test]" in calls
    assert "cargo test --workspace" in calls
    assert calls[-1] == "venv-python -m pytest -q", calls
    system_pip = [c for c in calls if c.split()[0] in ("pip", "pip3") or c.startswith("python3 -m pip")]
    assert not system_pip, system_pip
    assert not any("--upgrade" in c or " -U " in c for c in calls), calls
