"""Misuse and races: what a careless or concurrent caller can do to the binding must end in a
clear exception or the right result, never a crash, wrong bytes or a partly written out."""
import os
import subprocess
import sys
import threading

import numpy as np
import pytest

import qbatch
from conftest import random_unit


def test_out_of_lower_rank_refused():
    q = np.tile(np.float32([0, 0, 0, 1]), (3, 1))
    for bad in (np.array(0, np.float32), np.zeros(4, np.float32), np.zeros((1, 3, 4), np.float32)):
        with pytest.raises(ValueError, match="out: expected shape"):
            qbatch.slerp(q, q, 0.5, out=bad)


def test_byte_swapped_out_gets_values_not_bytes():
    q0, q1 = np.float32([0, 0, 0, 1]), np.float32([0, 0, 1, 0])
    want = qbatch.slerp(q0, q1, [0, 0.5, 1])
    o = np.zeros((3, 4), ">f4")
    assert qbatch.slerp(q0, q1, [0, 0.5, 1], out=o) is o
    np.testing.assert_array_equal(o.astype(np.float32), want)
    s = qbatch.Slerp([0, 1], [q0, q1])
    o2 = np.zeros((3, 4), ">f4")
    s([0, 0.5, 1], out=o2)
    np.testing.assert_array_equal(o2.astype(np.float32), want)


def test_slerp_keys_out_untouched_on_failure_and_overlap_safe():
    rng = np.random.default_rng(5)
    keys = random_unit(rng, 1000)
    times = np.arange(1000.0)
    s = qbatch.Slerp(times, keys)
    o = np.full((2000, 4), 7, np.float32)
    q = np.linspace(0, 999, 2000)
    q[1500] = 5000  # outside: nothing is computed, nothing written
    with pytest.raises(ValueError, match="element 1500"):
        s(q, out=o)
    assert (o == 7).all()
    # a tolerance below the keys' float32 rounding: the library's check fails half-way
    tight = qbatch.Context(unit_tolerance=1e-12)
    with pytest.raises(ValueError):
        s(np.linspace(0, 999, 2000), ctx=tight, out=o)
    assert (o == 7).all()
    # out= the keys themselves, queried in reverse: the result is as if out were separate
    s2 = qbatch.Slerp(times, keys)
    want = s2(times[::-1].copy())
    got = s2(times[::-1].copy(), out=s2.quats)
    np.testing.assert_array_equal(got, want)


def test_too_many_dimensions_refused():
    s = qbatch.Slerp([0.0, 1.0], [[0, 0, 0, 1], [0, 0, 1, 0]])
    with pytest.raises(ValueError, match="too many dimensions"):
        s(np.zeros((1,) * 32))
    with pytest.raises(ValueError):
        qbatch.quat_to_matrix(np.zeros((1,) * 31 + (4,), np.float32))


def test_context_is_not_reinitialised():
    c = qbatch.Context(backend="scalar")
    with pytest.raises(TypeError, match="already initialised"):
        c.__init__(backend="auto")
    assert c.backend == "scalar"
    u = qbatch.Context.__new__(qbatch.Context)
    with pytest.raises(TypeError, match="not initialised"):
        qbatch.slerp([0, 0, 0, 1], [0, 0, 0, 1], 0.5, ctx=u)


def test_tiny_unit_tolerance_refused():
    with pytest.raises(ValueError, match="unit_tolerance"):
        qbatch.Context(unit_tolerance=1e-50)


def test_concurrent_first_calls_make_one_context_each():
    """two threads making the first calls of a fresh process, on the default context and on a
    second accuracy: no crash, no SystemError, right results"""
    code = r"""
import threading, numpy as np, qbatch
q = np.tile(np.float32([0, 0, 0, 1]), (50000, 1)); errs = []
def run():
    try:
        for _ in range(20):
            assert (qbatch.slerp(q, q, 0.5) == q).all()
            assert (qbatch.slerp(q, q, 0.5, accuracy="fast") == q).all()
    except Exception as e:
        errs.append(repr(e))
ts = [threading.Thread(target=run) for _ in range(4)]
[t.start() for t in ts]; [t.join() for t in ts]
print(errs or "ok")
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "ok", (r.returncode, r.stdout, r.stderr[-500:])


@pytest.mark.skipif("opencl" not in qbatch.backends(), reason="no OpenCL device")
def test_concurrent_opencl_contexts():
    """OpenCL contexts created by two threads at once (the ICD's device listing is
    serialised in the library)"""
    code = r"""
import threading, qbatch
errs = []
def run():
    try:
        c = qbatch.Context(backend="opencl"); assert c.backend == "opencl"
    except Exception as e:
        errs.append(repr(e))
ts = [threading.Thread(target=run) for _ in range(3)]
[t.start() for t in ts]; [t.join() for t in ts]
print(errs or "ok")
"""
    for _ in range(3):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0 and r.stdout.strip() == "ok", (r.returncode, r.stdout, r.stderr[-500:])


def test_write_tum_bad_header_writes_nothing(tmp_path):
    p = tmp_path / "h.tum"
    with pytest.raises(UnicodeEncodeError):
        qbatch.write_tum(str(p), [1.0], [[0, 0, 0]], [[0, 0, 0, 1]], header="\udc80")
    assert not p.exists()


def test_messages_survive_non_utf8_text(tmp_path):
    p = tmp_path / "u.tum"
    p.write_bytes(b"1 0 0 0 0 0 0 1\nx" + "é".encode() * 40 + b"\n")
    with pytest.raises(ValueError) as e:
        qbatch.read_tum(str(p))
    assert f"{p}:2" in str(e.value)
    bad = os.fsencode(str(tmp_path)) + b"/missing\xff.tum"
    with pytest.raises(OSError) as e:
        qbatch.read_tum(bad)
    assert e.value.filename is not None


def test_tum_in_a_comma_locale(tmp_path):
    """numbers stay in the C format whatever locale the program set (where a comma-decimal
    locale is installed; else the test says so)"""
    import locale
    for name in ("de_DE.UTF-8", "fr_FR.UTF-8", "de_DE.utf8"):
        try:
            old = locale.setlocale(locale.LC_NUMERIC, name)
            break
        except locale.Error:
            continue
    else:
        pytest.skip("no comma-decimal locale installed")
    try:
        p = str(tmp_path / "l.tum")
        qbatch.write_tum(p, [1.5, 2.5], [[0.25, 0, 0], [0, 0, 0]], [[0, 0, 0, 1], [0, 0, 0, 1]])
        assert "1.500000 0.25 " in open(p).read()
        t, pos, _ = qbatch.read_tum(p)
        np.testing.assert_array_equal(t, [1.5, 2.5])
    finally:
        locale.setlocale(locale.LC_NUMERIC, old)
