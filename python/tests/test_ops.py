"""Every operation on every backend against exact maths in double on the same float32 inputs
(and scipy.spatial.transform), within the C library's documented bounds (pyapi.md):

    slerp HIGH <= 3e-7 per component and | |out| - 1 | <= 3e-7 for t in [-1, 2];
    slerp FAST <= 1e-6 for t in [0, 1]; nlerp <= 3e-7; rotate <= 5e-7 |p| per component;
    quat_mul, quat_to_matrix, matrix_to_quat (vs the exact quaternion), normalize <= 3e-7;
    axis_angle_to_quat <= 3e-7 for |angle| <= 1e4.
    Where |dot(q0, q1)| < 1e-6 either arc may be taken (both references are accepted there).
"""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import qbatch
from conftest import (INTERP_CLASSES, MATRIX_CLASSES, check_bound, either_arc, err_rows, f64,
                      gen_interp, get_ctx, nlerp_ref, qmul, quat_matrix, random_dirs,
                      random_unit, sign_align, size_for, slerp_ref, special_quats, unit)

N = 10000  # per case on the CPU backends (OpenCL: size_for's 2048)


def _interp_check(out, q0, q1, t, ref_fn, bound, what, norm_bound=None):
    assert out.dtype == np.float32 and out.shape == q0.shape
    ref = ref_fn(q0, q1, t)
    err = err_rows(out, ref)
    amb = either_arc(q0, q1)
    if amb.any():
        err = np.where(amb, np.minimum(err, err_rows(out, ref_fn(q0, q1, t, flip=True))), err)

    def details(i):
        return (f"q0={q0[i].tolist()} q1={q1[i].tolist()} t={float(t[i])!r} "
                f"dot={float(np.dot(unit(q0[i]), unit(q1[i]))):.3e} out={out[i].tolist()} "
                f"ref={ref[i].tolist()}")

    check_bound(err, bound, what, details)
    if norm_bound is not None:
        nerr = np.abs(np.linalg.norm(f64(out), axis=1) - 1)
        check_bound(nerr, norm_bound, what + ": | |out| - 1 |",
                    lambda i: f"out={out[i].tolist()}")


@pytest.mark.parametrize("cls", INTERP_CLASSES)
def test_slerp_high(backend, cls, rng):
    n = size_for(backend, N)
    q0, q1, t = gen_interp(rng, cls, n, extrap=True)
    out = qbatch.slerp(q0, q1, t, ctx=get_ctx(backend))
    _interp_check(out, q0, q1, t, slerp_ref, 3e-7, f"slerp high [{cls}]", norm_bound=3e-7)


@pytest.mark.parametrize("cls", INTERP_CLASSES)
def test_slerp_fast(backend, cls, rng):
    """FAST through the context and per call (accuracy='fast' on a HIGH context): the same
    bits, <= 1e-6 for t in [0, 1]"""
    n = size_for(backend, N)
    q0, q1, t = gen_interp(rng, cls, n, extrap=False)
    out = qbatch.slerp(q0, q1, t, ctx=get_ctx(backend, accuracy="fast"))
    _interp_check(out, q0, q1, t, slerp_ref, 1e-6, f"slerp fast [{cls}]")
    over = qbatch.slerp(q0, q1, t, ctx=get_ctx(backend), accuracy="fast")
    np.testing.assert_array_equal(over, out)


@pytest.mark.parametrize("cls", INTERP_CLASSES)
def test_nlerp(backend, cls, rng):
    n = size_for(backend, N)
    q0, q1, t = gen_interp(rng, cls, n, extrap=False)
    out = qbatch.nlerp(q0, q1, t, ctx=get_ctx(backend))
    _interp_check(out, q0, q1, t, nlerp_ref, 3e-7, f"nlerp [{cls}]")


def test_slerp_vs_scipy(backend, rng):
    """the element-wise slerp as scipy composes it: r0 * exp(t log(r0^-1 r1)), up to sign"""
    n = size_for(backend, N)
    q0, q1, t = gen_interp(rng, "uniform", n, extrap=True)
    keep = ~either_arc(q0, q1)
    q0, q1, t = q0[keep], q1[keep], t[keep]
    r0, r1 = Rotation.from_quat(f64(q0)), Rotation.from_quat(f64(q1))
    ref = (r0 * Rotation.from_rotvec(f64(t)[:, None] * (r0.inv() * r1).as_rotvec())).as_quat()
    out = qbatch.slerp(q0, q1, t, ctx=get_ctx(backend))
    check_bound(err_rows(out, sign_align(ref, out)), 3e-7, "slerp vs scipy (up to sign)")


ROTATE_CLASSES = ("uniform", "identity", "half-turn")


@pytest.mark.parametrize("cls", ROTATE_CLASSES)
def test_rotate(backend, cls, rng):
    n = size_for(backend, N)
    q = random_unit(rng, n)
    if cls == "identity":
        q[:] = (0, 0, 0, 1)
    elif cls == "half-turn":
        q = np.concatenate([random_dirs(rng, n), np.zeros((n, 1))], axis=1)
    p = random_dirs(rng, n) * (10.0 ** rng.uniform(-3, 3, n))[:, None]
    q, p = q.astype(np.float32), p.astype(np.float32)
    out = qbatch.rotate(q, p, ctx=get_ctx(backend))
    assert out.dtype == np.float32 and out.shape == (n, 3)
    ref = Rotation.from_quat(f64(q)).apply(f64(p))
    rel = err_rows(out, ref) / np.linalg.norm(f64(p), axis=1)
    check_bound(rel, 5e-7, f"rotate [{cls}] (per component, relative to |p|)",
                lambda i: f"q={q[i].tolist()} p={p[i].tolist()} out={out[i].tolist()} ref={ref[i].tolist()}")


@pytest.mark.parametrize("cls", ("uniform", "identity", "inverse"))
def test_quat_mul(backend, cls, rng):
    n = size_for(backend, N)
    a = random_unit(rng, n)
    b = random_unit(rng, n)
    if cls == "identity":
        b[:] = (0, 0, 0, 1)
    elif cls == "inverse":
        b = a * (-1, -1, -1, 1)
    a, b = a.astype(np.float32), b.astype(np.float32)
    out = qbatch.quat_mul(a, b, ctx=get_ctx(backend))
    assert out.dtype == np.float32 and out.shape == (n, 4)
    ref = qmul(a, b)  # exact Hamilton product of the float32 inputs, sign fixed
    check_bound(err_rows(out, ref), 3e-7, f"quat_mul [{cls}]",
                lambda i: f"a={a[i].tolist()} b={b[i].tolist()} out={out[i].tolist()}")
    # the convention: R(ab) = R(a) R(b), scipy's composition a * b
    sc = (Rotation.from_quat(f64(a)) * Rotation.from_quat(f64(b))).as_quat()
    check_bound(err_rows(out, sign_align(sc, out)), 3e-7, f"quat_mul [{cls}] vs scipy (up to sign)")


@pytest.mark.parametrize("cls", MATRIX_CLASSES)
def test_quat_to_matrix(backend, cls, rng):
    n = size_for(backend, N)
    q = special_quats(rng, cls, n).astype(np.float32)
    out = qbatch.quat_to_matrix(q, ctx=get_ctx(backend))
    assert out.dtype == np.float32 and out.shape == (n, 3, 3)
    ref = Rotation.from_quat(f64(q)).as_matrix()
    check_bound(np.max(np.abs(f64(out) - ref), axis=(1, 2)), 3e-7, f"quat_to_matrix [{cls}]",
                lambda i: f"q={q[i].tolist()} out={out[i].tolist()}")


def _canonical(q):
    """w >= 0; where w == 0 the largest of |x|, |y|, |z| positive (the library's rule)"""
    q = f64(q).copy()
    big = np.take_along_axis(q[:, :3], np.argmax(np.abs(q[:, :3]), axis=1)[:, None], 1)[:, 0]
    neg = (q[:, 3] < 0) | ((q[:, 3] == 0) & (big < 0))
    q[neg] *= -1
    return q


@pytest.mark.parametrize("cls", MATRIX_CLASSES)
def test_matrix_to_quat(backend, cls, rng):
    """exact rotation matrices (double) rounded to float32; against the exact quaternion the
    matrix came from, with w >= 0; and scipy's from_matrix up to sign"""
    n = size_for(backend, N)
    qe = special_quats(rng, cls, n)
    m = quat_matrix(qe).astype(np.float32)
    out = qbatch.matrix_to_quat(m, ctx=get_ctx(backend))
    assert out.dtype == np.float32 and out.shape == (n, 4)
    assert np.all(out[:, 3] >= 0), f"w < 0 at elements {np.flatnonzero(out[:, 3] < 0)[:10]}"
    zero_w = out[:, 3] == 0
    if zero_w.any():
        o = out[zero_w]
        big = np.take_along_axis(o[:, :3], np.argmax(np.abs(o[:, :3]), axis=1)[:, None], 1)
        assert np.all(big > 0), "w == 0 but the largest of x, y, z is negative"
    ref = _canonical(qe)
    check_bound(err_rows(out, ref), 3e-7, f"matrix_to_quat [{cls}] vs the exact quaternion",
                lambda i: f"q={qe[i].tolist()} out={out[i].tolist()}")
    sc = Rotation.from_matrix(f64(m)).as_quat()
    dev = float(np.max(err_rows(sign_align(sc, qe), qe)))  # scipy's own distance from exact
    check_bound(err_rows(out, sign_align(sc, out)), 3e-7 + dev,
                f"matrix_to_quat [{cls}] vs scipy from_matrix (up to sign; scipy itself {dev:.2e} off)")


@pytest.mark.parametrize("cls", ("uniform", "large-angle", "zero-angle"))
def test_axis_angle_to_quat(backend, cls, rng):
    """axes of any length (normalised by the library), angles up to 1e4 rad; scipy's
    from_rotvec on the unit axis times the angle, sign included"""
    n = size_for(backend, N)
    axis = (random_dirs(rng, n) * (10.0 ** rng.uniform(-3, 3, n))[:, None]).astype(np.float32)
    if cls == "uniform":
        angle = rng.uniform(-4 * np.pi, 4 * np.pi, n)
    elif cls == "large-angle":
        angle = rng.uniform(-1e4, 1e4, n)
    else:
        angle = np.zeros(n)
    angle = angle.astype(np.float32)
    out = qbatch.axis_angle_to_quat(axis, angle, ctx=get_ctx(backend))
    assert out.dtype == np.float32 and out.shape == (n, 4)
    u = unit(axis)
    h = f64(angle) / 2
    ref = np.concatenate([u * np.sin(h)[:, None], np.cos(h)[:, None]], axis=1)
    check_bound(err_rows(out, ref), 3e-7, f"axis_angle_to_quat [{cls}]",
                lambda i: f"axis={axis[i].tolist()} angle={float(angle[i])!r} out={out[i].tolist()} ref={ref[i].tolist()}")
    sc = Rotation.from_rotvec(u * f64(angle)[:, None]).as_quat()
    check_bound(err_rows(out, sc), 3e-7 + 1e-12 * np.abs(f64(angle)).max(),
                f"axis_angle_to_quat [{cls}] vs scipy from_rotvec")


@pytest.mark.parametrize("cls", ("near-unit", "wide-scale"))
def test_normalize(backend, cls, rng):
    n = size_for(backend, N)
    q = random_unit(rng, n)
    r = 1 + rng.uniform(-1e-3, 1e-3, n) if cls == "near-unit" else 10.0 ** rng.uniform(-15, 15, n)
    q = (q * r[:, None]).astype(np.float32)
    out = qbatch.normalize(q, ctx=get_ctx(backend))
    assert out.dtype == np.float32 and out.shape == (n, 4)
    ref = unit(q)
    check_bound(err_rows(out, ref), 3e-7, f"normalize [{cls}]",
                lambda i: f"q={q[i].tolist()} out={out[i].tolist()}")
    sc = Rotation.from_quat(f64(q)).as_quat()
    check_bound(err_rows(out, sc), 3e-7, f"normalize [{cls}] vs scipy from_quat")


def test_conventions(backend):
    """scalar-last, Hamilton (i j = k), active rotations (p' = q p q̄)"""
    c = get_ctx(backend)
    s = np.float32(np.sqrt(0.5))
    qz90 = np.array([[0, 0, s, s]], np.float32)
    np.testing.assert_allclose(qbatch.rotate(qz90, np.array([[1, 0, 0]], np.float32), ctx=c),
                               [[0, 1, 0]], atol=5e-7)
    i, j = np.array([[1, 0, 0, 0]], np.float32), np.array([[0, 1, 0, 0]], np.float32)
    np.testing.assert_allclose(qbatch.quat_mul(i, j, ctx=c), [[0, 0, 1, 0]], atol=3e-7)
    np.testing.assert_allclose(qbatch.quat_to_matrix(qz90, ctx=c),
                               [[[0, -1, 0], [1, 0, 0], [0, 0, 1]]], atol=3e-7)
    np.testing.assert_allclose(
        qbatch.axis_angle_to_quat(np.array([[0, 0, 2]], np.float32), np.array([np.pi / 2], np.float32), ctx=c),
        qz90, atol=3e-7)
    ident = np.array([[0, 0, 0, 1]], np.float32)
    np.testing.assert_allclose(qbatch.slerp(ident, np.array([[0, 0, 1, 0]], np.float32),
                                            np.array([0.5], np.float32), ctx=c), qz90, atol=3e-7)
