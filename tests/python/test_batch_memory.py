"""Issue 12: a fresh batch output of 4 MB or more lives in a mapping of the bindings
(crates/opspace-py/src/outbuf.rs) that goes back, MADV_FREE'd, to a bounded set of spares
when the array is freed, and serves a later batch (written with non-temporal stores when it
is 8 MB or more). These tests check that such outputs hold exactly the numbers of the other
paths, are ordinary arrays, are never shared while held, and that what is kept is bounded."""

import gc
import os
import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import opspace
from opspace import _core

linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the mapped outputs are Linux only")


@pytest.fixture(scope="module")
def panda():
    return opspace.models.load("panda")


def n_for(nbytes, shape):
    return nbytes // (8 * int(np.prod(shape))) + 3  # (+3: items straddle 16-byte boundaries)


#: (method, extra arguments after q, per-item output shape for the Panda, bytes of the batch)
CASES = [
    ("mass_matrix", (), (7, 7), 5 << 20),  # mapped, ordinary stores
    ("mass_matrix", (), (7, 7), 9 << 20),  # mapped, streamed when a spare serves it
    ("gravity", (), (7,), 9 << 20),  # (items under 1 KB: ordinary stores)
    ("jacobian", ("ee",), (6, 7), 9 << 20),
]


@pytest.mark.parametrize("name, extra, shape, nbytes", CASES)
def test_mapped_outputs_are_the_numbers_of_out_and_of_single_calls(panda, name, extra, shape, nbytes):
    n = n_for(nbytes, shape)
    Q = panda.random_configuration(seed=3, n=n)
    f = getattr(panda, name)
    out = np.full((n,) + shape, np.nan)
    f(Q, *extra, out=out)
    for _ in range(3):  # the first from a new mapping, the next ones (most likely) from a spare
        a = f(Q, *extra)
        assert a.shape == (n,) + shape and a.dtype == np.float64
        assert a.flags.c_contiguous and a.flags.writeable and a.flags.aligned
        assert np.array_equal(a, out)
        for k in (0, 1, n // 2, n - 2, n - 1):
            assert np.array_equal(a[k], f(Q[k], *extra))
        del a


@linux
def test_a_held_output_is_never_reused(panda):
    n = n_for(6 << 20, (7, 7))
    Q1 = panda.random_configuration(seed=1, n=n)
    Q2 = panda.random_configuration(seed=2, n=n)
    a = panda.mass_matrix(Q1)
    keep = a.copy()
    view = a[5:9]  # a view keeps the array (and its mapping) alive after `a` is dropped
    del a
    gc.collect()
    b = panda.mass_matrix(Q2)
    c = panda.mass_matrix(Q2)
    assert np.array_equal(view, keep[5:9])
    assert np.array_equal(b, c) and not np.shares_memory(b, c) and not np.shares_memory(b, view)
    assert np.array_equal(b[7], panda.mass_matrix(Q2[7]))


@linux
def test_a_dropped_output_serves_the_next_batch(panda):
    n = n_for(6 << 20, (7, 7))
    Q = panda.random_configuration(seed=4, n=n)
    a = panda.mass_matrix(Q)
    ptr = a.ctypes.data
    del a
    assert _core._spare_output_bytes() >= n * 49 * 8
    b = panda.mass_matrix(Q[::-1])  # (a different batch into the same memory)
    assert b.ctypes.data == ptr
    assert np.array_equal(b[0], panda.mass_matrix(Q[-1]))


@linux
def test_what_is_kept_is_bounded_and_given_to_the_kernel():
    # outputs of many sizes made and dropped: at most two mappings are kept (the address space
    # grows by no more), and their pages are MADV_FREE'd (LazyFree: the kernel's to take back)
    code = textwrap.dedent("""
        import numpy as np, opspace
        from opspace import _core
        robot = opspace.models.load("panda")
        q = robot.neutral()
        def smaps():
            d = {}
            for line in open("/proc/self/smaps_rollup"):
                k, _, v = line.partition(":")
                if v.strip().endswith("kB"):
                    d[k] = int(v.split()[0]) << 10
            return d
        def vm_size():
            for line in open("/proc/self/status"):
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) << 10
        Q = np.lib.stride_tricks.as_strided(q, shape=(200000, 7), strides=(0, 8))
        robot.mass_matrix(Q[:20000])
        base_size, base = vm_size(), smaps()
        biggest = 0
        for mb in list(range(5, 60, 3)) * 2:
            n = (mb << 20) // (49 * 8)
            a = robot.mass_matrix(Q[:n])
            a[n - 1, 6, 6] = 1.0
            biggest = max(biggest, a.nbytes)
            del a
        kept = _core._spare_output_bytes()
        assert 0 < kept <= 2 * (biggest + (4 << 20)), (kept, biggest)
        grown = vm_size() - base_size
        assert grown <= kept + (16 << 20), (grown, kept)
        now = smaps()
        held = (now["Rss"] - now.get("LazyFree", 0)) - (base["Rss"] - base.get("LazyFree", 0))
        assert held <= 32 << 20, (held, now.get("LazyFree"))
        print("OK", kept >> 20, grown >> 20, held >> 20)
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip().startswith("OK"), (r.returncode, r.stdout, r.stderr[-3000:])


def test_mapped_outputs_outlive_the_robot_pickle_and_copy():
    robot = opspace.models.load("panda")
    n = n_for(5 << 20, (7, 7))
    Q = robot.random_configuration(seed=5, n=n)
    a = robot.mass_matrix(Q)
    first = robot.mass_matrix(Q[0])
    del robot
    gc.collect()
    assert np.array_equal(a[0], first)
    b = pickle.loads(pickle.dumps(a))
    assert np.array_equal(a, b) and not np.shares_memory(a, b)
    a[:] = 0.0  # (writeable)
    assert not np.array_equal(a, b)


def test_a_failed_batch_gives_its_output_back_and_the_next_is_right(panda):
    n = n_for(6 << 20, (7, 7))
    Q = panda.random_configuration(seed=7, n=n)
    Q[n - 10, 3] = np.nan
    with pytest.raises(opspace.NonFiniteError, match=f"batch item {n - 10}"):
        panda.mass_matrix(Q)
    Q[n - 10, 3] = 0.1
    a = panda.mass_matrix(Q)
    assert np.array_equal(a[n - 10], panda.mass_matrix(Q[n - 10]))
    assert np.array_equal(a[n - 1], panda.mass_matrix(Q[n - 1]))


@linux
def test_a_forked_child_uses_and_frees_mapped_outputs():
    code = textwrap.dedent("""
        import os, numpy as np, opspace
        robot = opspace.models.load("panda")
        Q = robot.random_configuration(seed=8, n=20000)
        a = robot.mass_matrix(Q)
        ref = a[123].copy()
        del a
        pid = os.fork()
        if pid == 0:
            ok = True
            for _ in range(3):
                b = robot.mass_matrix(Q)
                ok &= bool(np.array_equal(b[123], ref))
                del b
            os._exit(0 if ok else 3)
        _, status = os.waitpid(pid, 0)
        assert os.waitstatus_to_exitcode(status) == 0
        c = robot.mass_matrix(Q)
        assert np.array_equal(c[123], ref)
        print("OK")
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip().endswith("OK"), (r.returncode, r.stdout, r.stderr[-3000:])


def test_outputs_alive_at_exit_are_freed_quietly():
    # arrays over mappings still held when the interpreter shuts down (module globals, a cycle
    # collected at exit, a spare): their destructors run during finalization without a crash
    code = textwrap.dedent("""
        import numpy as np, opspace
        robot = opspace.models.load("panda")
        Q = robot.random_configuration(seed=9, n=20000)
        kept = robot.mass_matrix(Q)
        spare = robot.mass_matrix(Q); del spare
        class Cycle:
            pass
        c = Cycle(); c.self = c; c.a = robot.jacobian(Q, "ee")
        print("OK", kept.shape)
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip().startswith("OK"), (r.returncode, r.stdout, r.stderr[-3000:])


def test_free_flyer_mass_matrices_streamed_from_the_workspace_are_exact():
    # Talos (free flyer, nv = 38): 11.5 KB per item, copied (streamed, once a spare serves the
    # batch or into out=) straight from the CRBA workspace: the same bits as the single calls
    from conftest import erd_urdf

    talos = opspace.Robot.from_urdf(erd_urdf("talos"), floating_base=True)
    n = n_for(9 << 20, (talos.nv, talos.nv))
    Q = talos.random_configuration(seed=10, n=n)
    out = np.full((n, talos.nv, talos.nv), np.nan)
    talos.mass_matrix(Q, out=out)
    for _ in range(2):
        a = talos.mass_matrix(Q)
        assert np.array_equal(a, out)
        del a
    for k in (0, 1, n // 2, n - 1):
        single = talos.mass_matrix(Q[k])
        assert np.array_equal(out[k], single) and np.array_equal(single, single.T)


@linux
def test_an_output_above_the_spare_limit_is_unmapped_when_dropped(panda):
    # (257 MB of frame poses from one row read 2 million times in place: no input memory)
    q = panda.neutral()
    n = (257 << 20) // (16 * 8)
    Q = np.lib.stride_tricks.as_strided(q, shape=(n, 7), strides=(0, 8))
    before = _core._spare_output_bytes()
    a = panda.frame_pose(Q, "ee")
    assert np.array_equal(a[n - 1], panda.frame_pose(q, "ee"))
    del a
    assert _core._spare_output_bytes() <= before


def test_streamed_items_of_an_odd_length_are_exact():
    # a floating-base Panda: A is nv x nv with nv odd, items of 1 KB or more of an odd number of
    # floats, so every other item starts off a 16-byte boundary (stream_copy's scalar head and
    # tail): out= (streamed) and a spare-served fresh batch (streamed) equal the single calls
    from conftest import erd_urdf

    robot = opspace.Robot.from_urdf(erd_urdf("panda"), floating_base=True)
    nv = robot.nv
    assert nv % 2 == 1 and nv * nv * 8 >= 1024
    n = n_for(9 << 20, (nv, nv))
    Q = robot.random_configuration(seed=11, n=n)
    out = np.full((n, nv, nv), np.nan)
    robot.mass_matrix(Q, out=out)
    for _ in range(2):
        a = robot.mass_matrix(Q)
        assert np.array_equal(a, out)
        del a
    for k in (0, 1, 2, n // 2, n - 2, n - 1):
        assert np.array_equal(out[k], robot.mass_matrix(Q[k]))
