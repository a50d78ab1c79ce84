"""Bad command-line input: one clear line on stderr, exit code 2, never a traceback."""

import subprocess
import sys

import pytest

from conftest import erd_urdf


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "opspace", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, timeout=120, cwd=cwd)


def _bad_urdf(tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text("<robot name='x'><link name='a'></robot>")
    return str(p)


CASES = [
    (["info", "no_such_robot"], "no_such_robot"),
    (["info", "/no/such/file.urdf"], "no such URDF file"),
    (["info", "missing.urdf"], "no such URDF file"),
    (["info", "BAD"], "line"),  # malformed XML: the loader's message names the line
    (["info"], "model"),
    ([], "required"),
    (["frobnicate"], "invalid choice"),
    (["demo", "--robot", "no_such_robot"], "no_such_robot"),
    (["demo", "--urdf", "/no/such/robot.urdf", "--frame", "ee"], "no such URDF file"),
    (["demo", "--urdf", "PANDA"], "--frame"),
    (["demo", "--urdf", "PANDA", "--frame", "no_such_frame"], "no_such_frame"),
    (["demo", "--robot", "planar_2r", "--frame", "no_such_frame"], "no_such_frame"),
    (["demo", "--robot", "planar_2r", "--urdf", "PANDA"], "not allowed with"),
    (["demo", "--duration", "-1"], "positive"),
    (["demo", "--duration", "nan"], "positive"),
    (["demo", "--duration", "soon"], "number of seconds"),
    (["demo", "--controller", "magic"], "invalid choice"),
    (["demo", "--bogus"], "unrecognized arguments"),
    (["bench", "--robots", "r2d2"], "r2d2"),
    (["info", "panda", "--floating-base"], "floating"),
    (["demo", "--robot", "panda", "--floating-base"], "floating"),
]


@pytest.mark.parametrize("args,needle", CASES, ids=[" ".join(a) or "(none)" for a, _ in CASES])
def test_bad_input_gives_one_line_and_exit_2(tmp_path, args, needle):
    args = [
        erd_urdf("panda") if a == "PANDA" else _bad_urdf(tmp_path) if a == "BAD" else a
        for a in args
    ]
    r = run(*args, "--out", str(tmp_path / "o")) if args[:1] == ["demo"] and "--bogus" not in args else run(*args)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert lines[0].startswith("opspace")
    assert "error" in lines[0]
    assert needle in lines[0], lines[0]
    # nothing half-done on stdout for input refused before any work
    if args[:1] != ["demo"]:
        assert r.stdout == ""


def test_help_is_not_an_error():
    r = run("--help")
    assert r.returncode == 0 and "info" in r.stdout and "demo" in r.stdout and "bench" in r.stdout
    r = run("demo", "--help")
    assert r.returncode == 0 and "--controller" in r.stdout and "--urdf" in r.stdout
