"""Issues 12 and 14: batches read their inputs where numpy holds them (any layout),
write their outputs once (fresh, or the caller's `out=`), refuse an output that does
not fit with a MemoryError, and robots, trajectories and controllers pickle."""

import copy
import os
import pickle
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import opspace
from opspace import control, trajectory
from conftest import erd_urdf


@pytest.fixture(scope="module")
def panda():
    return opspace.models.load("panda")


#: (method, extra arguments after q, per-item output shape for the Panda)
CASES = [
    ("jacobian", ("ee",), (6, 7)),
    ("mass_matrix", (), (7, 7)),
    ("frame_pose", ("ee",), (4, 4)),
    ("gravity", (), (7,)),
    ("potential_energy", (), ()),
]


@pytest.mark.parametrize("name, extra, shape", CASES)
def test_out_receives_the_batch_and_is_returned(panda, name, extra, shape):
    Q = panda.random_configuration(seed=5, n=50)
    f = getattr(panda, name)
    ref = f(Q, *extra)
    out = np.full((50,) + shape, np.nan)
    got = f(Q, *extra, out=out)
    assert got is out
    assert np.array_equal(out, ref)
    # every item is the single call's answer (the robot's own workspace, another path)
    for k in (0, 17, 49):
        assert np.array_equal(out[k], f(Q[k], *extra))
    # a single item into a preallocated array
    one = np.full(shape, np.nan)
    assert f(Q[17], *extra, out=one) is one and np.array_equal(one, ref[17])


def test_a_bad_out_is_refused_by_name(panda):
    Q = panda.random_configuration(seed=6, n=10)
    V = np.ones((10, 7))
    with pytest.raises(opspace.ShapeError, match=r"out: expected shape \(10, 7, 7\), got \(10, 7\)"):
        panda.mass_matrix(Q, out=np.empty((10, 7)))
    for bad, why in [(np.empty((10, 7, 7), dtype=np.float32), "float64"),
                     (np.empty((10, 7, 14))[:, :, ::2], "C-contiguous"),
                     (np.broadcast_to(np.empty((7, 7)), (10, 7, 7)), "writeable")]:
        with pytest.raises(opspace.InvalidArgumentError, match=why):
            panda.mass_matrix(Q, out=bad)
    before = Q.copy()
    with pytest.raises(opspace.InvalidArgumentError, match="shares memory with an input"):
        panda.integrate(Q, V, out=Q)
    assert np.array_equal(Q, before)


@pytest.mark.parametrize("layout", ["fortran", "reversed", "every_other_row", "every_other_column", "broadcast", "readonly"])
def test_batches_read_any_layout_in_place(panda, layout):
    Q = panda.random_configuration(seed=7, n=40)
    V = np.linspace(-1, 1, 40 * 7).reshape(40, 7)
    if layout == "fortran":
        Qx, Vx, Qr, Vr = np.asfortranarray(Q), np.asfortranarray(V), Q, V
    elif layout == "reversed":
        Qx, Vx, Qr, Vr = Q[::-1], V[::-1], Q[::-1].copy(), V[::-1].copy()
    elif layout == "every_other_row":
        Qx, Vx, Qr, Vr = Q[::2], V[::2], Q[::2].copy(), V[::2].copy()
    elif layout == "every_other_column":
        wide = np.repeat(Q, 2, axis=1)  # columns 0, 2, 4, ... are Q's
        Qx, Vx, Qr, Vr = wide[:, ::2], V, Q, V
    elif layout == "broadcast":
        Qx, Vx = np.broadcast_to(Q[3], (40, 7)), V
        Qr, Vr = np.tile(Q[3], (40, 1)), V
    else:
        Qx, Vx = Q.copy(), V.copy()
        Qx.flags.writeable = Vx.flags.writeable = False
        Qr, Vr = Q, V
    assert np.array_equal(panda.jacobian(Qx, "ee"), panda.jacobian(Qr, "ee"))
    assert np.array_equal(panda.coriolis_centrifugal(Qx, Vx), panda.coriolis_centrifugal(Qr, Vr))
    assert np.array_equal(panda.integrate(Qx, Vx, 0.01), panda.integrate(Qr, Vr, 0.01))
    # single items too
    assert np.array_equal(panda.mass_matrix(Qx[5]), panda.mass_matrix(Qr[5]))


def test_outputs_that_do_not_fit_are_memory_errors():
    # the inputs take no memory (a view of one row, read in place); the outputs would take
    # 2 TB or overflow the size type: a MemoryError naming the shape, and the process lives on
    code = textwrap.dedent("""
        import resource
        import numpy as np
        import opspace
        resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
        robot = opspace.models.load("panda")
        q = robot.neutral()
        for n, call in [(10**9, "frame_poses"), (2**56, "mass_matrix"), (2**56 + 1, "jacobian")]:
            Q = np.lib.stride_tricks.as_strided(q, shape=(n, 7), strides=(0, 8))
            try:
                getattr(robot, call)(Q) if call != "jacobian" else robot.jacobian(Q, "ee")
            except MemoryError as e:
                assert str(n) in str(e), e
                print(call, "MemoryError:", e)
            else:
                raise AssertionError(call)
        print(robot.mass_matrix(q).shape)
        print("OK")
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip().endswith("OK"), (r.returncode, r.stdout, r.stderr[-3000:])


# --------------------------------------------------------------------------- pickling


def robots(tmp_path):
    """Robots from every constructor, and one edited after construction."""
    path = tmp_path / "ur5.urdf"
    shutil.copy(erd_urdf("ur5"), path)
    from_file = opspace.Robot.from_urdf(str(path))
    xml = open(erd_urdf("panda")).read()
    edited = opspace.Robot.from_urdf_string(xml, floating_base=True)
    placement = np.eye(4)
    placement[:3, 3] = [0.0, 0.0, 0.1]
    edited.add_frame("tool_tip", "panda_hand_tcp", placement)
    edited.armature = np.linspace(0.0, 0.3, edited.nv)
    rows = [{"type": "revolute", "a": 0.3, "alpha": 0.0, "d": 0.0, "theta": 0.0, "mass": 1.0},
            {"type": "prismatic", "a": 0.0, "alpha": 0.5, "d": 0.2, "theta": 0.1, "mass": 0.5}]
    return {
        "builtin": opspace.models.load("puma560"),
        "urdf_file": from_file,
        "urdf_string_edited": edited,
        "dh": opspace.Robot.from_dh(rows, convention="modified", name="two"),
        "mjcf": opspace.Robot.from_mjcf_string(
            "<mujoco><worldbody><body name='a'><joint name='j' type='hinge' axis='0 1 0'/>"
            "<geom type='capsule' size='0.05' fromto='0 0 0 0 0 -0.5' mass='1'/></body></worldbody></mujoco>"),
    }


def test_robots_pickle_as_their_construction(tmp_path):
    made = robots(tmp_path)
    os.remove(tmp_path / "ur5.urdf")  # the pickle holds the document, not the path
    for name, r in made.items():
        r2 = pickle.loads(pickle.dumps(r))
        assert type(r2) is type(r), name
        assert r2.frame_names == r.frame_names and r2.nq == r.nq, name
        assert np.array_equal(r2.armature, r.armature), name
        Q = r.random_configuration(seed=8, n=5)
        assert np.array_equal(r2.mass_matrix(Q), r.mass_matrix(Q)), name
        frame = r.frame_names[-1]
        assert np.array_equal(r2.frame_poses(Q), r.frame_poses(Q)), name
        assert np.array_equal(r2.jacobian(Q, frame), r.jacobian(Q, frame)), name
        assert getattr(r2, "_source", None) == getattr(r, "_source", None), name
        assert np.array_equal(copy.deepcopy(r).gravity(Q), r.gravity(Q)), name


def test_trajectories_and_controllers_pickle(panda):
    q0 = panda.neutral()
    x0 = panda.frame_pose(q0, "ee")[:3, 3]
    x = np.array(x0)
    tr = trajectory.min_jerk(x, x + [0.05, 0.0, -0.05], duration=1.0)
    x[:] = 0.0  # the trajectory keeps its values, not the caller's array
    ori = trajectory.slerp(np.eye(3), np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]]), duration=2.0)
    for t in (tr, ori, trajectory.constant([1.0, 2.0]), trajectory.sinusoid([0.0, 1.0], [0.1, 0.2], 3.0, phase=[0.0, 1.0])):
        t2 = pickle.loads(pickle.dumps(t))
        for s in (0.0, 0.37, 5.0):
            for a, b in zip(t.sample(s), t2.sample(s)):
                assert np.array_equal(a, b)
    assert np.array_equal(tr.sample(0.0)[0], x0)
    controllers = [
        control.joint_pd(panda, q0, 10.0, 2.0),
        control.operational_space(panda, [control.task("ee", trajectory=tr, law="tracking", kp=400, kv=40)],
                                  posture=control.posture(q0)),
        control.computed_torque(panda, trajectory.min_jerk(q0, q0 + 0.1, duration=1.0), 100.0, 20.0),
    ]
    q, v = panda.random_configuration(seed=9), np.linspace(-0.5, 0.5, 7)
    for c in controllers:
        fresh = pickle.loads(pickle.dumps(c))  # both before their first tick: the same state
        assert np.array_equal(fresh.torque(0.3, q, v), c.torque(0.3, q, v)), repr(c)


def test_whole_body_controller_pickles():
    r = opspace.Robot.from_urdf(erd_urdf("solo12"), floating_base=True)
    q, v = r.neutral(), np.linspace(-0.1, 0.1, r.nv)
    c = control.whole_body(r, [control.contact(f) for f in ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]],
                           [control.com_task(goal=r.com(q) + [0.0, 0.0, 0.01])])
    c2 = pickle.loads(pickle.dumps(c))
    assert type(c2) is type(c)
    assert np.array_equal(c2.torque(0.0, q, v), c.torque(0.0, q, v))


@pytest.mark.parametrize("name, extra, shape", [("mass_matrix", (), (7, 7)), ("gravity", (), (7,))])
def test_a_large_out_is_the_same_numbers(panda, name, extra, shape):
    """A batch `out=` of 8 MB or more (of small items: ordinary stores; items of 1 KB or more
    are streamed, test_batch_memory.py): the same numbers, bit for bit, as the fresh batch and
    as the single calls."""
    n = (8 << 20) // (8 * int(np.prod(shape))) + 3
    Q = panda.random_configuration(seed=6, n=n)
    f = getattr(panda, name)
    out = np.full((n,) + shape, np.nan)
    assert f(Q, *extra, out=out) is out
    assert np.array_equal(out, f(Q, *extra))
    for k in (0, 1, n // 2, n - 2, n - 1):
        assert np.array_equal(out[k], f(Q[k], *extra))
