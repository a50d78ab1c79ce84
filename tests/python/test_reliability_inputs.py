"""Issue 14: lossy input is refused with a typed opspace error that names the
argument, instead of being read as something else (complex parts dropped,
masks ignored, dates read as numbers, NaN times, negative integers as
OverflowError, True as frame 1, a scalar as a vector of one)."""

import warnings

import numpy as np
import pytest

import opspace
from opspace import control, trajectory

XF = "issue 14: lossy input accepted"


@pytest.fixture(scope="module")
def panda():
    return opspace.models.load("panda")


@pytest.fixture(scope="module")
def one_dof():
    return opspace.Robot.from_dh([[0.5, 0.0, 0.0, 0.0]])


def expect(cls, f, *needles):
    """f() raises `cls` (an opspace error) naming each needle, and warns nothing."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(cls) as e:
            f()
    assert not caught, [str(w.message) for w in caught]
    assert isinstance(e.value, opspace.Error)
    for n in needles:
        assert n in str(e.value), f"{n!r} not in {str(e.value)!r}"
    return e.value


Q = np.array([0.1, -0.3, 0.2, -1.5, 0.1, 1.2, 0.3])


# (name, call on the panda robot, expected class, words the message contains)
ARRAYS = [
    ("complex", lambda r: r.mass_matrix(Q + 0.5j), opspace.InvalidArgumentError, ["q", "complex"]),
    ("complex_batch", lambda r: r.jacobian(np.stack([Q, Q]) * (1 + 1j), "ee"), opspace.InvalidArgumentError, ["q", "complex"]),
    ("masked", lambda r: r.mass_matrix(np.ma.array(Q, mask=[1, 0, 0, 0, 0, 0, 0])), opspace.InvalidArgumentError, ["q", "mask"]),
    ("datetime64", lambda r: r.mass_matrix(np.arange(7).astype("datetime64[D]")), opspace.InvalidArgumentError, ["q", "datetime64"]),
    ("timedelta64", lambda r: r.gravity(np.arange(7).astype("timedelta64[s]")), opspace.InvalidArgumentError, ["q", "timedelta64"]),
]


@pytest.mark.parametrize("name,call,cls,needles", ARRAYS, ids=[a[0] for a in ARRAYS])
def test_lossy_arrays_are_refused(panda, name, call, cls, needles):
    expect(cls, lambda: call(panda), *needles)


NON_FINITE = [
    ("integrate_dt_nan", lambda r: r.integrate(Q, np.zeros(7), dt=float("nan")), "dt"),
    ("integrate_dt_inf", lambda r: r.integrate(Q, np.zeros(7), dt=float("inf")), "dt"),
    ("sample_inf", lambda r: trajectory.min_jerk([0.0, 0.0], [1.0, 1.0], 1.0).sample(float("inf")), "t"),
    ("sample_nan", lambda r: trajectory.sinusoid([0.0], [1.0], 2.0).sample(float("nan")), "t"),
    ("orientation_sample_nan", lambda r: trajectory.slerp(np.eye(3), np.eye(3), 1.0).sample(float("nan")), "t"),
    ("slerp_t0_nan", lambda r: trajectory.slerp(np.eye(3), np.eye(3), 1.0, t0=float("nan")), "t0"),
    ("torque_t_nan", lambda r: control.joint_pd(r, Q, 10.0, 1.0).torque(float("nan"), Q, np.zeros(7)), "t"),
]


@pytest.mark.parametrize("name,call,needle", NON_FINITE, ids=[a[0] for a in NON_FINITE])
def test_non_finite_times_are_refused(panda, name, call, needle):
    expect(opspace.NonFiniteError, lambda: call(panda), needle)


INTEGERS = [
    ("seed_negative", lambda r: r.random_configuration(seed=-1), "seed"),
    ("seed_huge", lambda r: r.random_configuration(seed=2**64), "seed"),
    ("n_negative", lambda r: r.random_configuration(n=-1), "n"),
    ("n_huge", lambda r: r.random_configuration(n=2**64), "n"),
    ("restarts_negative", lambda r: r.inverse_kinematics(np.eye(4), "ee", restarts=-1), "restarts"),
    ("max_iterations_negative", lambda r: r.inverse_kinematics(np.eye(4), "ee", max_iterations=-1), "max_iterations"),
    ("ik_seed_huge", lambda r: r.inverse_kinematics(np.eye(4), "ee", seed=2**70), "seed"),
]


@pytest.mark.parametrize("name,call,needle", INTEGERS, ids=[a[0] for a in INTEGERS])
def test_negative_or_huge_integers_are_invalid_arguments(panda, name, call, needle):
    expect(opspace.InvalidArgumentError, lambda: call(panda), needle)


def test_out_of_range_frame_indices_are_typed_errors(panda):
    for f in (-1, 2**70, len(panda.frame_names)):
        expect(opspace.Error, lambda: panda.frame_pose(Q, f), "frame")


@pytest.mark.parametrize("frame", [True, False, np.True_])
def test_a_bool_is_not_a_frame(panda, frame):
    expect(opspace.InvalidArgumentError, lambda: panda.frame_pose(Q, frame), "frame", "bool")


@pytest.mark.parametrize("scalar", [0.3, np.float32(0.3), np.array(0.3, dtype=np.float32), 1])
def test_a_scalar_is_not_a_vector_of_one(one_dof, panda, scalar):
    expect(opspace.ShapeError, lambda: one_dof.mass_matrix(scalar), "q", "got ()")
    e = expect(opspace.ShapeError, lambda: panda.mass_matrix(scalar), "q", "got ()")
    assert "(1,)" not in str(e)
