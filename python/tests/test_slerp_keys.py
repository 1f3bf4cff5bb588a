"""qbatch.Slerp (keyframe interpolation, times kept in float64) against scipy's Slerp and a
double-precision reference: 10^3..10^4 keys, sorted and unsorted queries, queries exactly at
the keys and at both ends, epoch-second stamps (~1.3e9 s, microsecond steps), range errors.

Bound: the slerp bound (3e-7 per component). The reference uses the fraction in double; the
library rounds it to float32 (relative 2^-24), which moves the result by at most
phi * 2^-25 for a quaternion arc phi between keys (< 0.8 here: < 2.4e-8), inside the bound's
margin for the keys used here."""
import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from scipy.spatial.transform import Slerp as ScipySlerp

import qbatch
from conftest import (check_bound, err_rows, f64, get_ctx, near_rotation, qdot, random_unit, sign_align,
                      size_for, slerp_ref)

BOUND = 3e-7


def _keys(rng, k, max_angle=1.5, flip=True):
    """a random walk of k unit quaternions (steps up to max_angle rad of rotation), float32,
    with random signs (q and -q: the same rotation) where flip"""
    q = np.empty((k, 4))
    q[0] = random_unit(rng, 1)[0]
    steps = rng.uniform(0, max_angle, k - 1)
    for i in range(1, k):  # sequential: each key from the one before
        q[i] = near_rotation(rng, q[i - 1:i], steps[i - 1:i])[0]
    if flip:
        q *= rng.choice([-1.0, 1.0], k)[:, None]
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return q.astype(np.float32)


def _aligned(keys):
    """keys normalised in double and sign-aligned (consecutive dots >= 0), as Slerp keeps them"""
    q = f64(keys) / np.linalg.norm(f64(keys), axis=1, keepdims=True)
    for i in range(1, len(q)):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    return q


def _reference(times, keys, query):
    """double: the segment of each query, its fraction in double relative to the first stamp,
    slerp between the sign-aligned keys (float32-rounded as the library holds them)"""
    times = f64(times)
    k = np.clip(np.searchsorted(times, query, side="right") - 1, 0, len(times) - 2)
    rel = times - times[0]
    frac = ((query - times[0]) - rel[k]) / (rel[k + 1] - rel[k])
    q = _aligned(keys).astype(np.float32)
    return slerp_ref(q[k], q[k + 1], frac), k, frac


def _scipy(times, keys, query):
    return ScipySlerp(f64(times), Rotation.from_quat(f64(keys)))(query).as_quat()


def _compare(out, times, keys, query, what):
    assert out.dtype == np.float32 and out.shape == (len(query), 4)
    ref, k, frac = _reference(times, keys, query)
    check_bound(err_rows(out, ref), BOUND, f"{what} vs double reference (sign-aligned keys)",
                lambda i: f"query={query[i]!r} segment={k[i]} frac={frac[i]!r} out={out[i].tolist()} ref={ref[i].tolist()}")
    sc = _scipy(times, keys, query)
    check_bound(err_rows(out, sign_align(sc, out)), BOUND, f"{what} vs scipy Slerp (up to sign)")


@pytest.mark.parametrize("k", [1000, 10000])
def test_vs_scipy_sorted_and_unsorted(k, rng):
    keys = _keys(rng, k)
    times = np.cumsum(rng.uniform(0.01, 1.0, k)) + rng.uniform(-100, 100)
    s = qbatch.Slerp(times, keys)
    query = np.sort(rng.uniform(times[0], times[-1], 20000))
    out = s(query)
    _compare(out, times, keys, query, f"Slerp K={k} sorted")
    # continuity: sorted queries in the same or adjacent segments (an arc of at most 2 x 0.75
    # rad) never jump to the other sign
    seg = np.searchsorted(times, query, side="right")
    near = np.diff(seg) <= 1
    assert np.all(qdot(out[1:], out[:-1])[near] > 0), "a sign jump between neighbouring queries"
    perm = rng.permutation(len(query))
    np.testing.assert_array_equal(s(query[perm]), out[perm])


def test_queries_at_keys_and_ends(rng):
    k = 2000
    keys = _keys(rng, k)
    times = np.cumsum(rng.uniform(0.001, 0.1, k))
    s = qbatch.Slerp(times, keys)
    query = np.concatenate([times, [times[0], times[-1]], times[::-1]])
    out = s(query)
    aligned = _aligned(keys)
    idx = np.concatenate([np.arange(k), [0, k - 1], np.arange(k)[::-1]])
    check_bound(err_rows(out, aligned[idx]), BOUND, "Slerp at the keys (the aligned key, sign included)")
    check_bound(err_rows(out, sign_align(f64(keys)[idx], out)), BOUND, "Slerp at the keys (the key, up to sign)")
    _compare(out, times, keys, query, "Slerp at the keys")


def test_attributes(rng):
    k = 1000
    keys = _keys(rng, k)
    times = 1.3e9 + np.cumsum(rng.integers(1, 5000, k)) * 1e-6
    s = qbatch.Slerp(times, keys)
    assert s.times.dtype == np.float64 and s.times.shape == (k,)
    np.testing.assert_array_equal(s.times, times)
    assert s.quats.dtype == np.float32 and s.quats.shape == (k, 4)
    assert np.all(qdot(s.quats[1:], s.quats[:-1]) >= 0), "keys are not sign-aligned"
    check_bound(err_rows(s.quats, sign_align(f64(keys), s.quats)), BOUND, "Slerp.quats against +-keys")


def test_rotation_input(rng):
    k = 500
    keys = _keys(rng, k)
    times = np.arange(k, dtype=np.float64)
    r = Rotation.from_quat(f64(keys))
    q = np.linspace(0, k - 1, 3001)
    np.testing.assert_array_equal(qbatch.Slerp(times, r)(q), qbatch.Slerp(times, r.as_quat())(q))
    _compare(qbatch.Slerp(times, r)(q), times, keys, q, "Slerp from a Rotation")


def test_float64_and_unnormalised_keys(rng):
    """keys in double, not unit: normalised in double first"""
    k = 1000
    keys = _keys(rng, k)
    times = np.arange(k) * 0.5
    scale = rng.uniform(0.5, 2.0, k)[:, None]
    q = np.linspace(0, times[-1], 5000)
    a = qbatch.Slerp(times, f64(keys) * scale)(q)
    _compare(a, times, keys, q, "Slerp from non-unit keys")


def test_epoch_stamps(rng):
    """stamps ~1.3e9 s with microsecond steps (1-3 ms apart) and a fast rotation (up to 1 rad a
    key): a fraction computed in float32, or from absolute stamps in float, is visibly off"""
    k = 5000
    keys = _keys(rng, k, max_angle=1.0)
    t0 = 1305031102.175304
    steps_us = rng.integers(1000, 3000, k - 1)
    times = np.array([float("%.6f" % (t0 + s * 1e-6)) for s in np.concatenate([[0], np.cumsum(steps_us)])])
    assert np.all(np.diff(times) > 0)
    s = qbatch.Slerp(times, keys)
    # queries on the microsecond grid, written with 6 decimals as TUM stamps are
    span_us = int(round((times[-1] - times[0]) * 1e6))
    q_us = np.sort(rng.integers(0, span_us + 1, 20000))
    query = np.array([float("%.6f" % (t0 + u * 1e-6)) for u in q_us])
    query = np.clip(query, times[0], times[-1])
    out = s(query)
    _compare(out, times, keys, query, "Slerp on epoch stamps")
    # and one query strictly inside each of the first 200 segments, at a known fraction
    mid = times[:200] + 0.25 * (times[1:201] - times[:200])
    ref, k_, frac = _reference(times, keys, mid)
    np.testing.assert_array_equal(k_, np.arange(200))
    # (a quarter of the way, rounded to a double at 1.3e9 s: 2.4e-7 s apart, ~1e-4 of a segment)
    assert np.all(np.abs(frac - 0.25) < 1e-3)
    check_bound(err_rows(s(mid), ref), BOUND, "Slerp at a quarter of each epoch segment")


def test_query_shapes(rng):
    keys = _keys(rng, 50)
    times = np.arange(50.0)
    s = qbatch.Slerp(times, keys)
    q = rng.uniform(0, 49, (6, 7))
    out = s(q)
    assert out.shape == (6, 7, 4) and out.dtype == np.float32
    np.testing.assert_array_equal(out.reshape(42, 4), s(q.ravel()))
    np.testing.assert_array_equal(s(q.ravel().tolist()), s(q.ravel()))
    assert s(np.float64(3.5)).shape == (4,)
    np.testing.assert_array_equal(qbatch.Slerp(np.arange(50), keys)(np.array([1, 7, 30])),
                                  s(np.array([1.0, 7.0, 30.0])))
    buf = np.zeros((42, 4), np.float32)
    assert s(q.ravel(), out=buf) is buf
    np.testing.assert_array_equal(buf, s(q.ravel()))


def test_query_outside_range(rng):
    keys = _keys(rng, 100)
    times = 1.3e9 + np.arange(100) * 0.01
    s = qbatch.Slerp(times, keys)
    ok = np.linspace(times[0], times[-1], 50)
    for i, bad in ((7, times[0] - 1e-6), (0, times[-1] + 1e-6), (49, np.nextafter(times[-1], np.inf)),
                   (12, np.nextafter(times[0], -np.inf)), (3, np.nan), (5, np.inf)):
        q = ok.copy()
        q[i] = bad
        out = np.full((50, 4), 7.0, np.float32)
        with pytest.raises(ValueError) as ei:
            s(q, out=out)
        assert re.search(rf"(?<![\d.]){i}(?![\d.])", str(ei.value)), f"element {i} not named: {ei.value}"
        assert np.all(out == 7.0), "out written on error"


@pytest.mark.parametrize("case", ["not increasing", "equal times", "nan time", "shape", "length",
                                  "zero key", "nan key", "empty"])
def test_bad_keys(case, rng):
    k = 20
    keys = f64(_keys(rng, k))
    times = np.arange(k, dtype=np.float64)
    if case == "not increasing":
        times[10], times[11] = times[11], times[10]
    elif case == "equal times":
        times[5] = times[4]
    elif case == "nan time":
        times[3] = np.nan
    elif case == "shape":
        keys = keys[:, :3]
    elif case == "length":
        keys = keys[:-1]
    elif case == "zero key":
        keys[6] = 0
    elif case == "nan key":
        keys[2, 1] = np.nan
    elif case == "empty":
        times, keys = times[:0], keys[:0]
    with pytest.raises(ValueError):
        qbatch.Slerp(times, keys)


def test_hard_neighbours(rng):
    """consecutive keys identical, opposite (the same rotation: no motion), nearly identical"""
    base = random_unit(rng, 1)[0]
    near = near_rotation(rng, base[None], np.array([1e-6]))[0]
    keys = np.array([base, base, -base, near, -near, base]).astype(np.float32)
    times = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    s = qbatch.Slerp(times, keys)
    q = np.linspace(0, 5, 501)
    out = s(q)
    _compare(out, times, keys, q, "Slerp over identical / opposite / near keys")
    check_bound(err_rows(out, sign_align(np.broadcast_to(f64(base), out.shape), out)), 1e-6 + BOUND,
                "Slerp stays at the one rotation (keys within 1e-6 rad)")


def test_every_backend(backend, rng):
    """Slerp(..., ctx=) and s(..., ctx=) on each backend"""
    k = 1000
    keys = _keys(rng, k)
    times = 1.3e9 + np.cumsum(rng.integers(1000, 3000, k)) * 1e-6
    query = rng.uniform(times[0], times[-1], size_for(backend, 20000))
    c = get_ctx(backend)
    out = qbatch.Slerp(times, keys, ctx=c)(query)
    _compare(out, times, keys, query, f"Slerp on {backend}")
    np.testing.assert_array_equal(qbatch.Slerp(times, keys)(query, ctx=c), out)
