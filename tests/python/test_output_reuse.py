"""A robot hands out the array of a single call's result again once its caller dropped it
(batch.rs, OutputCache): no one may ever see a result change. Results held in any way (a
variable, a view, a memoryview, a weak reference, a container) keep their values; a result
changed in place (shape, dtype, flags) and dropped is not handed out as it is; every result is
a fresh-looking C-contiguous, writeable, owning float64 array with the right values."""

import gc
import threading
import warnings
import weakref

import numpy as np
import pytest

import opspace


@pytest.fixture(scope="module")
def panda():
    return opspace.models.load("panda")


def states(robot, n=6):
    return [robot.random_configuration(seed=k) for k in range(n)]


def fresh_looking(a, shape):
    assert type(a) is np.ndarray and a.dtype == np.float64 and a.shape == shape
    assert a.flags.c_contiguous and a.flags.writeable and a.flags.owndata and a.flags.aligned and a.base is None


def test_held_results_keep_their_values(panda):
    qs = states(panda)
    f = panda.frame_names[-1]
    held = [(q, panda.jacobian(q, f), panda.mass_matrix(q), panda.gravity(q), panda.frame_pose(q, f)) for q in qs]
    copies = [tuple(x.copy() for x in h[1:]) for h in held]
    for _ in range(3):  # many more calls of the same shapes, results dropped or kept
        for q in qs[::-1]:
            panda.jacobian(q, f)
            panda.mass_matrix_inverse(q)
            panda.mass_matrix(q)
            panda.gravity(q)
            panda.frame_pose(q, f)
    for h, c in zip(held, copies):
        for a, b in zip(h[1:], c):
            assert np.array_equal(a, b)


def test_the_usual_loop_gets_right_values(panda):
    """`J = robot.jacobian(q, f)` in a loop: the previous J is still bound during the call."""
    qs = states(panda, 20)
    f = panda.frame_names[-1]
    fresh = [panda.jacobian(q, f).copy() for q in qs]
    keep = []
    J = None
    for k, q in enumerate(qs):
        J = panda.jacobian(q, f)
        if k % 3 == 0:
            keep.append((k, J))
        fresh_looking(J, (6, panda.nv))
        assert np.array_equal(J, fresh[k])
    for k, J in keep:
        assert np.array_equal(J, fresh[k])


def test_views_memoryviews_weakrefs_and_containers_are_not_reused(panda):
    q0, q1 = states(panda, 2)
    A0 = panda.mass_matrix(q0).copy()
    view = panda.mass_matrix(q0)[2:, 1]  # only a view survives (it holds its base)
    mv = memoryview(panda.mass_matrix(q0))
    a = panda.mass_matrix(q0)
    w = weakref.ref(a)
    del a
    box = [panda.mass_matrix(q0)]
    for _ in range(30):
        panda.mass_matrix(q1)
    assert np.array_equal(view, A0[2:, 1])
    assert np.array_equal(np.asarray(mv), A0)
    assert w() is None or np.array_equal(w(), A0)
    assert np.array_equal(box[0], A0)


def test_results_changed_in_place_are_not_handed_out_as_they_are(panda):
    q = states(panda, 1)[0]
    A = panda.mass_matrix(q).copy()
    nv = panda.nv
    for change in ("shape", "dtype", "readonly", "strides"):
        for _ in range(3):
            a = panda.mass_matrix(q)
            if change == "shape":
                a.shape = (nv * nv,)
            elif change == "dtype":
                a.dtype = np.int64
            elif change == "readonly":
                a.flags.writeable = False
            else:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", DeprecationWarning)  # (numpy 2.4 deprecates it; it still works)
                    a.strides = (8, 8 * nv)  # (its transpose in place)
            del a
            gc.collect()
            b = panda.mass_matrix(q)
            fresh_looking(b, (nv, nv))
            assert np.array_equal(b, A)
            del b


def test_a_dropped_result_is_handed_out_again(panda):
    """What the cache is for: the array of a dropped result serves the next call of its shape."""
    q0, q1 = states(panda, 2)
    f = panda.frame_names[-1]
    a = panda.jacobian(q0, f)
    i = id(a)
    del a
    b = panda.jacobian(q1, f)
    assert id(b) == i
    assert np.array_equal(b, panda.jacobian(q1, f).copy())


def test_out_argument_is_untouched_by_the_cache(panda):
    q0, q1 = states(panda, 2)
    out = np.empty((panda.nv, panda.nv))
    r = panda.mass_matrix(q0, out=out)
    assert r is out
    keep = out.copy()
    del r
    panda.mass_matrix(q1)
    assert np.array_equal(out, keep)


def test_threads_sharing_a_robot_see_their_own_results(panda):
    f = panda.frame_names[-1]
    qs = states(panda, 8)
    expect = [panda.jacobian(q, f).copy() for q in qs]
    bad = []

    def work(k):
        held = []
        for r in range(300):
            i = (k + r) % len(qs)
            J = panda.jacobian(qs[i], f)
            if r % 7 == 0:
                held.append((i, J))
            if not np.array_equal(J, expect[i]):
                bad.append((k, r))
        bad.extend((k, i) for i, J in held if not np.array_equal(J, expect[i]))

    ts = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert not bad


def test_controller_torques_held_keep_their_values(panda):
    """Controller.torque reuses its dropped results the same way (control.rs): a torque still
    held keeps its value while later ticks run, and each tick's value is the tick's own."""
    from opspace import control

    c = control.operational_space(panda, [control.task("ee", goal=panda.frame_pose(panda.neutral(), "ee")[:3, 3] + 0.05, kp=100, kv=20)])
    qs, v = states(panda, 8), np.full(panda.nv, 0.1)
    fresh = [c.torque(0.0, q, v).copy() for q in qs]  # (the controller keeps no state between ticks)
    held = []
    for k, q in enumerate(qs):
        tau = c.torque(0.0, q, v)
        fresh_looking(tau, (panda.nv,))
        assert np.array_equal(tau, fresh[k])
        if k % 2:
            held.append((k, tau))
        c.torque(0.0, qs[0], v)  # dropped at once: its array is reused
    for k, tau in held:
        assert np.array_equal(tau, fresh[k])
