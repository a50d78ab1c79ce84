"""Issue 14: a property-based fuzz test of the Python API (hypothesis). Over
the Robot methods, trajectories, controllers and the simulator, with valid and
junk arguments (None, bools, huge and negative ints, NaN, strings, arrays of
any shape and dtype):

* no process death: the search runs in a child process (with an address-space
  limit, so an oversized request fails instead of taking the machine);
* no PanicException, and no exception other than an opspace error, TypeError
  (a wrong Python type) or MemoryError (an oversized request);
* the same values give the same answers in any dtype (float32, int, big-endian)
  or layout (list, Fortran order, strided, negative strides, read-only).
"""

import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import opspace
from opspace import control, sim, trajectory

HERE = os.path.dirname(os.path.abspath(__file__))
SETTINGS = dict(deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck))
ROBOTS = {}


def robot(name):
    if name not in ROBOTS:
        ROBOTS[name] = opspace.models.load(name)
    return ROBOTS[name]


# --------------------------------------------------------------------------- junk


def _junk_array(shape, dtype):
    return np.full(shape, "a") if dtype == "U3" else np.ones(shape, dtype=dtype)


JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=4),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=9),
    st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
    st.tuples(st.sampled_from([(), (0,), (2,), (3,), (7,), (2, 2), (1, 7), (2, 0, 3)]),
              st.sampled_from(["f8", "f4", "i8", "?", "c16", "O", "U3", "M8[D]", ">f8"])).map(lambda t: _junk_array(*t)),
)


def vec(n):
    """A valid vector of n finite floats (sometimes a batch of 2), or junk."""
    one = st.lists(st.floats(-4, 4), min_size=n, max_size=n).map(np.array)
    two = st.lists(st.floats(-4, 4), min_size=2 * n, max_size=2 * n).map(lambda v: np.array(v).reshape(2, n))
    return st.one_of(one, one, two, JUNK)


def frame(r):
    return st.one_of(st.sampled_from(list(r.frame_names)), st.integers(-2, len(r.frame_names) + 1), JUNK)


def time_value():
    return st.one_of(st.floats(-1, 2), st.sampled_from([float("nan"), float("inf"), -float("inf")]), JUNK)


def calls(name):
    """(label, thunk) pairs for one robot: every entry point with drawn arguments."""
    r = robot(name)
    nq, nv = r.nq, r.nv

    @st.composite
    def draw(d):
        which = d(st.sampled_from(CALLS))
        return which, which(d, r, nq, nv)

    return draw()


def c_frame_pose(d, r, nq, nv):
    q, f = d(vec(nq)), d(frame(r))
    return lambda: r.frame_pose(q, f)


def c_jacobian(d, r, nq, nv):
    q, f = d(vec(nq)), d(frame(r))
    e = d(st.one_of(st.sampled_from(["world", "local"]), JUNK))
    p = d(st.one_of(st.none(), vec(3)))
    return lambda: r.jacobian(q, f, expressed=e, point=p)


def c_motion(d, r, nq, nv):
    q, v, f = d(vec(nq)), d(vec(nv)), d(frame(r))
    m = d(st.sampled_from(["jacobian_dot_times_v", "jacobian_dot", "frame_velocity"]))
    return lambda: getattr(r, m)(q, v, f)


def c_dynamics(d, r, nq, nv):
    q, v, a = d(vec(nq)), d(vec(nv)), d(vec(nv))
    m = d(st.sampled_from(["mass_matrix", "mass_matrix_inverse", "gravity", "potential_energy", "christoffel", "frame_poses"]))
    two = d(st.sampled_from(["coriolis_centrifugal", "kinetic_energy", "coriolis_matrix"]))
    three = d(st.sampled_from(["inverse_dynamics", "forward_dynamics"]))
    k = d(st.integers(1, 3))
    return [lambda: getattr(r, m)(q), lambda: getattr(r, two)(q, v), lambda: getattr(r, three)(q, v, a)][k - 1]


def c_integrate(d, r, nq, nv):
    q, v, dt = d(vec(nq)), d(vec(nv)), d(time_value())
    return lambda: r.integrate(q, v, dt)


def c_random(d, r, nq, nv):
    seed = d(st.one_of(st.integers(0, 5), st.integers(-(2**70), 2**70), JUNK))
    n = d(st.one_of(st.none(), st.integers(0, 5), st.integers(-(2**70), 2**70), JUNK))
    return lambda: r.random_configuration(seed=seed, n=n)


def c_opspace(d, r, nq, nv):
    q, v, f = d(vec(nq)), d(vec(nv)), d(frame(r))
    reg = d(st.one_of(st.sampled_from([None, "damped", "truncated"]), JUNK))
    return lambda: r.opspace_dynamics(q, v, f, regularization=reg)


def c_singular(d, r, nq, nv):
    q, f = d(vec(nq)), d(frame(r))
    task = d(st.one_of(st.sampled_from(["pose", "position", "orientation"]), JUNK))
    m = d(st.sampled_from(["singular_values", "manipulability", "singularity_analysis"]))
    return lambda: getattr(r, m)(q, f, task=task)


def c_ik(d, r, nq, nv):
    target = d(st.one_of(vec(3), JUNK))
    restarts = d(st.sampled_from([0, 1, -1, 2**64, True, None, 0.5]))
    iters = d(st.sampled_from([1, 5, -1, 2**64, 0]))
    return lambda: r.inverse_kinematics(target, "ee", restarts=restarts, max_iterations=iters)


def c_trajectory(d, r, nq, nv):
    x0, x1 = d(vec(2)), d(vec(2))
    duration, t0, t = d(time_value()), d(time_value()), d(time_value())
    return lambda: trajectory.min_jerk(x0, x1, duration, t0=t0).sample(t)


def c_controller(d, r, nq, nv):
    q, v, g = d(vec(nq)), d(vec(nv)), d(vec(nq))
    kp, t = d(st.one_of(st.floats(0, 100), JUNK)), d(time_value())
    return lambda: control.joint_pd(r, g, kp, 1.0).torque(t, q, v)


def c_simulate(d, r, nq, nv):
    q0 = d(vec(nq))
    duration = d(st.sampled_from([0.01, 0.0, -1.0, float("nan"), float("inf"), 1e300, "1", None]))
    dt = d(st.sampled_from([1e-3, 0.0, -1e-3, float("nan"), 1e-300, 2.0]))
    return lambda: sim.simulate(r, control.joint_pd(r, r.neutral(), 10.0, 1.0), q0=q0, duration=duration, dt=dt)


CALLS = [c_frame_pose, c_jacobian, c_motion, c_dynamics, c_integrate, c_random, c_opspace, c_singular, c_ik,
         c_trajectory, c_controller, c_simulate]
ALLOWED = (opspace.Error, TypeError, MemoryError)


def check_call(drawn):
    which, thunk = drawn
    try:
        thunk()
    except ALLOWED:
        pass
    except BaseException as e:  # PanicException is a BaseException
        raise AssertionError(f"{which.__name__}: {type(e).__module__}.{type(e).__name__}: {e}") from e


@settings(max_examples=300, **SETTINGS)
@given(calls("planar_2r"))
def fuzz_calls_2r(drawn):
    check_call(drawn)


@settings(max_examples=300, **SETTINGS)
@given(calls("panda"))
def fuzz_calls_panda(drawn):
    check_call(drawn)


# --------------------------------------------------------------------------- layouts

LAYOUTS = {
    "list": lambda a: a.tolist(),
    "float32": lambda a: a.astype(np.float32),
    "big_endian": lambda a: a.astype(">f8"),
    "fortran": lambda a: np.asfortranarray(a),
    "strided": lambda a: np.repeat(a, 2, axis=-1)[..., ::2],
    "reversed": lambda a: np.ascontiguousarray(a[..., ::-1])[..., ::-1],
    "read_only": lambda a: _read_only(a),
    "int64": lambda a: a.astype(np.int64),
}


def _read_only(a):
    b = a.copy()
    b.flags.writeable = False
    return b


METHODS = {
    "mass_matrix": lambda r, q, v: r.mass_matrix(q),
    "jacobian": lambda r, q, v: r.jacobian(q, "ee"),
    "frame_pose": lambda r, q, v: r.frame_pose(q, "ee"),
    "inverse_dynamics": lambda r, q, v: r.inverse_dynamics(q, v, v),
    "forward_dynamics": lambda r, q, v: r.forward_dynamics(q, v, v),
    "kinetic_energy": lambda r, q, v: r.kinetic_energy(q, v),
    "integrate": lambda r, q, v: r.integrate(q, v, 0.5),
    "opspace_dynamics": lambda r, q, v: r.opspace_dynamics(q, v, "ee", regularization="damped").Lambda,
    "manipulability": lambda r, q, v: r.manipulability(q, "ee"),
    "torque": lambda r, q, v: control.joint_pd(r, q, 10.0, 1.0).torque(0.0, q, v),
}


def outcome(f):
    try:
        return ("ok", np.asarray(f()))
    except opspace.Error as e:
        return ("error", type(e).__name__)


@st.composite
def layout_cases(d):
    name = d(st.sampled_from(["planar_2r", "panda"]))
    r = robot(name)
    batch = d(st.sampled_from([None, 3]))
    layout = d(st.sampled_from(sorted(LAYOUTS)))
    # float32-exact values (small integers for the int64 layout)
    values = st.integers(-3, 3).map(float) if layout == "int64" else st.floats(-3, 3, width=32).map(float)
    shape = lambda n: (n,) if batch is None else (batch, n)
    q = np.array(d(st.lists(values, min_size=int(np.prod(shape(r.nq))), max_size=int(np.prod(shape(r.nq)))))).reshape(shape(r.nq))
    v = np.array(d(st.lists(values, min_size=int(np.prod(shape(r.nv))), max_size=int(np.prod(shape(r.nv)))))).reshape(shape(r.nv))
    method = d(st.sampled_from(sorted(METHODS)))
    if method == "torque" and batch is not None:
        batch, q, v = None, q[0], v[0]
    return r, method, layout, q, v


@settings(max_examples=300, **SETTINGS)
@given(layout_cases())
def fuzz_layouts(case):
    r, method, layout, q, v = case
    f = METHODS[method]
    ref = outcome(lambda: f(r, q, v))
    got = outcome(lambda: f(r, LAYOUTS[layout](q), LAYOUTS[layout](v)))
    assert ref[0] == got[0], (method, layout, ref, got)
    if ref[0] == "ok":
        assert ref[1].shape == got[1].shape and np.array_equal(ref[1], got[1], equal_nan=True), (method, layout)
    else:
        assert ref[1] == got[1], (method, layout, ref, got)


# --------------------------------------------------------------------------- the tests (each search in a child)

CHILD = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
sys.path.insert(0, {here!r})
import test_reliability_fuzz as f
f.{name}()
print("OK")
"""


def run_search(name):
    try:
        r = subprocess.run([sys.executable, "-c", CHILD.format(here=HERE, name=name)], capture_output=True, text=True,
                           timeout=900, cwd=HERE)
    except subprocess.TimeoutExpired as e:
        pytest.fail(f"{name}: the child hung; stdout {e.stdout!r}")
    assert r.returncode == 0 and r.stdout.strip().endswith("OK"), f"{name}: exit code {r.returncode}\n{r.stdout[-3000:]}\n{r.stderr[-5000:]}"


@pytest.mark.parametrize("robot_name", ["2r", "panda"])
def test_fuzzed_calls_raise_only_opspace_errors(robot_name):
    run_search(f"fuzz_calls_{robot_name}")


def test_same_values_same_answers_in_any_dtype_or_layout():
    run_search("fuzz_layouts")
