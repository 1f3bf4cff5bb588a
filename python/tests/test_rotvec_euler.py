"""conjugate, the rotation vectors (quat_to_rotvec, rotvec_to_quat), interp_lie and the Euler
angles (euler_to_quat, quat_to_euler) on every backend against scipy.spatial.transform (float64,
on the same float32 inputs), for all 24 Euler sequences, extrinsic and intrinsic.

The bounds are the margins measured against scipy 1.10 (about 1.3 to 2x the largest error seen
over 10^5 to 4*10^5 random elements a case on scalar, sse41, avx2 and PoCL's OpenCL; the scalar
backend, which computes in double, is within 1.2e-7 everywhere):

    euler_to_quat            <= 3e-7 per component, scipy's sign, |angle| up to 2.5e4
    quat_to_euler            <= 5e-7 per angle (first and third compared modulo 2 pi), where the
                             second angle is more than 1e-6 from gimbal lock; exact locks
                             (second angle 0 or pi, +-pi/2 Tait-Bryan) the same, third angle 0;
                             near lock the rotation of the angles is within 3e-7 of q's
    quat_to_rotvec           <= 3e-7 |rotvec| per component (relative: also at tiny angles)
    rotvec_to_quat           <= 2e-7 + 8e-8 |rotvec| (the SIMD and OpenCL kernels form |rotvec|
                             in float, one rounding of |rotvec| / 2 in the angle), up to sign;
                             w = cos(|rotvec| / 2) with the same bound
    interp_lie               <= 4e-7 against scipy's Slerp (t in [0, 1]), up to sign;
                             <= 7e-7 against slerp in double for t in [-1, 2]
    conjugate                exact; scipy's inv() (which normalises) within 2e-7, up to sign

QBATCH_ERRORS_JSON=FILE writes the largest error of every check per backend to FILE.
"""
import json
import os
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

import qbatch
from conftest import (INTERP_CLASSES, check_bound, either_arc, err_rows, f64, gen_interp,
                      get_ctx, random_dirs, random_unit, sign_align, size_for, slerp_ref, unit)

N = 10000  # per case on the CPU backends (OpenCL: size_for's 2048)

TAIT_BRYAN = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"]
PROPER = ["xyx", "xzx", "yxy", "yzy", "zxz", "zyz"]
SEQS = TAIT_BRYAN + PROPER + [s.upper() for s in TAIT_BRYAN + PROPER]

EULER_TO_QUAT = 3e-7
TO_EULER = 5e-7
TO_EULER_ROT = 3e-7
LOCK_MARGIN = 1e-6  # angles are compared where the second is further than this from lock
ROTVEC_REL = 3e-7
EXP_ABS, EXP_REL = 2e-7, 8e-8
LIE_SLERP = 4e-7
LIE_EXTRAP = 7e-7
CONJ_SCIPY = 2e-7

# ------------------------------------------------------------------------------------------
# the largest errors seen, per check and backend (QBATCH_ERRORS_JSON)

_WORST = {}


def _record(key, backend, value):
    k = f"{key} [{backend}]"
    _WORST[k] = max(_WORST.get(k, 0.0), float(value))


def _check(err, bound, what, backend, key, details=None, shown=None):
    """check_bound, and the largest of `shown` (default: err) kept under key"""
    worst = check_bound(err, bound, what, details)
    _record(key, backend, worst if shown is None else np.max(shown, initial=0.0))
    return worst


@pytest.fixture(scope="module", autouse=True)
def _errors_report():
    yield
    path = os.environ.get("QBATCH_ERRORS_JSON")
    if path:
        with open(path, "w") as f:
            json.dump(dict(sorted(_WORST.items())), f, indent=1)


# ------------------------------------------------------------------------------------------
# helpers

def _proper(seq):
    return seq[0].lower() == seq[2].lower()


def _wrap(d):
    """angle differences into [-pi, pi) (pi and -pi are the same first or third angle)"""
    return (f64(d) + np.pi) % (2 * np.pi) - np.pi


def _angle_err(got, ref):
    """per element: the largest of |first|, |second|, |third| differences, the first and third
    modulo 2 pi"""
    d = f64(got) - f64(ref)
    return np.max(np.abs(np.stack([_wrap(d[:, 0]), d[:, 1], _wrap(d[:, 2])], axis=1)), axis=1)


def _scipy_euler(seq, q, degrees=False):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Gimbal lock detected")
        return Rotation.from_quat(f64(q)).as_euler(seq, degrees=degrees)


def _lock_distance(seq, angles):
    """how far the second angle lies from gimbal lock (radians)"""
    b = f64(angles)[:, 1]
    return np.minimum(b, np.pi - b) if _proper(seq) else np.pi / 2 - np.abs(b)


def _check_ranges(seq, ang):
    """scipy's ranges: first and third in [-pi, pi], second in [0, pi] (proper) or
    [-pi/2, pi/2] (Tait-Bryan); float32's pi is just above pi"""
    pi = np.float32(np.pi)
    assert np.all(np.abs(ang[:, [0, 2]]) <= pi), "first or third angle outside [-pi, pi]"
    if _proper(seq):
        assert np.all((ang[:, 1] >= 0) & (ang[:, 1] <= pi)), "second angle outside [0, pi]"
    else:
        assert np.all(np.abs(ang[:, 1]) <= np.float32(np.pi / 2)), "second angle outside [-pi/2, pi/2]"


def _extrinsic_axes(seq):
    """(i, j, k) as axis indices of the extrinsic reading: an intrinsic sequence is the
    extrinsic one reversed (R = R_I(a) R_J(b) R_K(c) = extrinsic 'kji' with (c, b, a))"""
    s = seq if seq.islower() else seq.lower()[::-1]
    return ["xyz".index(ch) for ch in s]


def _lock_quats(rng, seq, n):
    """float32 unit quaternions exactly at gimbal lock for seq (the zero and equal components
    exact in float32), half at each end of the second angle's range, random signs.

    Extrinsic axes (i, j, k), e = eps_ijk. Proper (i, j, i): the second angle 0 is a rotation
    about e_i alone, pi one about an axis in the (e_j, e_k) plane. Tait-Bryan, the second angle
    s pi/2 (s = +-1) and the third 0: q_j(s pi/2) q_i(a) has w = u, q_i = v, q_j = s u and
    q_k = -e s v, (u, v) = (cos, sin)(a/2) / sqrt 2."""
    i, j, k = _extrinsic_axes(seq)
    k3 = 3 - i - j
    e = 1.0 if (i, j, k3) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1.0
    half = rng.uniform(-np.pi, np.pi, n) / 2
    top = rng.integers(0, 2, n).astype(bool)
    q = np.zeros((n, 4), np.float32)
    if _proper(seq):
        c, s = np.cos(half).astype(np.float32), np.sin(half).astype(np.float32)
        q[:, 3] = np.where(top, 0, c)
        q[:, i] = np.where(top, 0, s)
        q[:, j] = np.where(top, c, 0)
        q[:, k3] = np.where(top, s, 0)
    else:
        u = (np.cos(half) / np.sqrt(2)).astype(np.float32)
        v = (np.sin(half) / np.sqrt(2)).astype(np.float32)
        sg = np.where(top, np.float32(1), np.float32(-1))
        q[:, 3] = u
        q[:, j] = sg * u
        q[:, i] = v
        q[:, k3] = np.float32(-e) * sg * v
    q *= rng.choice(np.float32([-1, 1]), n)[:, None]
    return q


# ------------------------------------------------------------------------------------------
# Euler angles

@pytest.mark.parametrize("cls", ("ranges", "wide"))
@pytest.mark.parametrize("seq", SEQS)
def test_euler_to_quat(backend, seq, cls, rng):
    """angles in as_euler's ranges, or any in [-2.5e4, 2.5e4]: scipy's from_euler, its sign
    included"""
    n = size_for(backend, N)
    if cls == "ranges":
        a = rng.uniform(-np.pi, np.pi, (n, 3))
        a[:, 1] = rng.uniform(0, np.pi, n) if _proper(seq) else rng.uniform(-np.pi / 2, np.pi / 2, n)
    else:
        a = rng.uniform(-2.5e4, 2.5e4, (n, 3)) * 10.0 ** rng.uniform(-4, 0, (n, 1))
    a = a.astype(np.float32)
    out = qbatch.euler_to_quat(seq, a, ctx=get_ctx(backend))
    assert out.dtype == np.float32 and out.shape == (n, 4)
    ref = Rotation.from_euler(seq, f64(a)).as_quat()
    _check(err_rows(out, ref), EULER_TO_QUAT, f"euler_to_quat {seq} [{cls}]", backend,
           "euler_to_quat", lambda i: f"angles={a[i].tolist()} out={out[i].tolist()} ref={ref[i].tolist()}")


@pytest.mark.parametrize("cls", ("uniform", "near-lock", "gimbal-lock"))
@pytest.mark.parametrize("seq", SEQS)
def test_quat_to_euler(backend, seq, cls, rng):
    """uniform: random unit quaternions (and their negatives); near-lock: the second angle
    within 10^-8 to 10^-1 of either end of its range (where the two libraries may decide lock
    differently, the rotations are compared); gimbal-lock: exactly at lock, where scipy warns
    and sets the third angle to 0 (qbatch too, without the warning)"""
    n = size_for(backend, N)
    if cls == "uniform":
        q = random_unit(rng, n).astype(np.float32)
    elif cls == "near-lock":
        a = rng.uniform(-np.pi, np.pi, (n, 3))
        d = 10.0 ** rng.uniform(-8, -1, n)
        top = rng.integers(0, 2, n).astype(bool)
        if _proper(seq):
            a[:, 1] = np.where(top, np.pi - d, d)
        else:
            a[:, 1] = np.where(top, np.pi / 2 - d, d - np.pi / 2)
        q = (Rotation.from_euler(seq, a).as_quat() * rng.choice([-1, 1], n)[:, None]).astype(np.float32)
    else:
        q = _lock_quats(rng, seq, n)
    ang = qbatch.quat_to_euler(seq, q, ctx=get_ctx(backend))
    assert ang.dtype == np.float32 and ang.shape == (n, 3)
    _check_ranges(seq, ang)
    ref = _scipy_euler(seq, q)
    err = _angle_err(ang, ref)

    def details(i):
        return f"q={q[i].tolist()} angles={ang[i].tolist()} scipy={ref[i].tolist()}"

    if cls == "gimbal-lock":
        assert np.all(_lock_distance(seq, ref) < 1e-7), "the generator missed the lock"
        assert np.all(ref[:, 2] == 0)
        bad = np.flatnonzero(ang[:, 2] != 0)
        assert bad.size == 0, f"third angle not 0 at lock: {details(bad[0])}"
        _check(err, TO_EULER, f"quat_to_euler {seq} [lock]", backend, "quat_to_euler lock", details)
    else:
        far = _lock_distance(seq, ref) > LOCK_MARGIN
        _check(err[far], TO_EULER, f"quat_to_euler {seq} [{cls}]", backend, "quat_to_euler",
               lambda i: details(np.flatnonzero(far)[i]))
    # everywhere: the angles give q's rotation back
    back = Rotation.from_euler(seq, f64(ang)).as_quat()
    _check(err_rows(sign_align(back, q), unit(q)), TO_EULER_ROT,
           f"quat_to_euler {seq} [{cls}]: from_euler(angles) against q (up to sign)", backend,
           "quat_to_euler rotation", lambda i: details(i) + f" back={back[i].tolist()}")


def test_euler_round_trip(backend, rng):
    """angles in the ranges, away from lock: quat_to_euler(euler_to_quat(angles)) gives them
    back (first and third modulo 2 pi)"""
    c = get_ctx(backend)
    n = size_for(backend, 2000)
    for seq in SEQS:
        a = rng.uniform(-np.pi, np.pi, (n, 3))
        a[:, 1] = rng.uniform(0.01, np.pi - 0.01, n) if _proper(seq) else rng.uniform(-1.56, 1.56, n)
        a = a.astype(np.float32)
        back = qbatch.quat_to_euler(seq, qbatch.euler_to_quat(seq, a, ctx=c), ctx=c)
        # 1e-6 over 1e-2 rad from lock: the first and third angle's conditioning
        check_bound(_angle_err(back, a), 2e-5, f"round trip {seq}")


def test_degrees(backend, rng):
    """degrees=True: scipy's degrees=True, both ways, every sequence"""
    c = get_ctx(backend)
    n = size_for(backend, 2000)
    for seq in SEQS:
        d = rng.uniform(-180, 180, (n, 3))
        d[:, 1] = rng.uniform(0, 180, n) if _proper(seq) else rng.uniform(-90, 90, n)
        out = qbatch.euler_to_quat(seq, d, degrees=True, ctx=c)
        ref = Rotation.from_euler(seq, d, degrees=True).as_quat()
        # (against scipy on the float64 degrees: the radians' rounding to float32 included)
        _check(err_rows(out, ref), EULER_TO_QUAT, f"euler_to_quat {seq} degrees", backend,
               "euler_to_quat degrees")
        q = random_unit(rng, n).astype(np.float32)
        ang = qbatch.quat_to_euler(seq, q, degrees=True, ctx=c)
        ref = _scipy_euler(seq, q, degrees=True)
        far = _lock_distance(seq, np.radians(ref)) > LOCK_MARGIN
        dd = f64(ang) - ref
        dd[:, [0, 2]] = (dd[:, [0, 2]] + 180) % 360 - 180
        check_bound(np.max(np.abs(dd), axis=1)[far], np.degrees(TO_EULER), f"quat_to_euler {seq} degrees")
        # the same as radians converted (positional degrees, as scipy's signature has it)
        np.testing.assert_allclose(qbatch.quat_to_euler(seq, q, True, ctx=c),
                                   np.degrees(qbatch.quat_to_euler(seq, q, ctx=c)), rtol=2e-7, atol=1e-5)


def test_euler_out_and_degrees():
    """out= float32 (written in place) and float64 (scaled to degrees in double), batches of
    any shape, one item without batch axes"""
    q = np.array([[[0, 0, np.sqrt(0.5), np.sqrt(0.5)]] * 3] * 2, np.float32)  # (2, 3, 4)
    o32 = np.empty((2, 3, 3), np.float32)
    assert qbatch.quat_to_euler("zyx", q, degrees=True, out=o32) is o32
    np.testing.assert_allclose(o32, np.broadcast_to([90, 0, 0], (2, 3, 3)), atol=1e-5)
    o64 = np.empty((2, 3, 3), np.float64)
    assert qbatch.quat_to_euler("ZYX", q, degrees=True, out=o64) is o64
    np.testing.assert_allclose(o64, np.broadcast_to([90, 0, 0], (2, 3, 3)), atol=1e-5)
    one = qbatch.euler_to_quat("xyz", [90, 0, 0], degrees=True)
    assert one.shape == (4,)
    np.testing.assert_allclose(one, [np.sqrt(0.5), 0, 0, np.sqrt(0.5)], atol=3e-7)
    qo = np.empty(4, np.float64)
    assert qbatch.euler_to_quat("xyz", np.radians([90, 0, 0]), out=qo) is qo
    np.testing.assert_allclose(qo, one, atol=3e-7)


BAD_SEQS = ["", "x", "xy", "xyzx", "xxy", "xyy", "xYz", "XyZ", "abc", "xyw", "XXY", "123", "xyz ",
            " xyz", "é"]


@pytest.mark.parametrize("seq", BAD_SEQS)
def test_bad_seq(seq):
    """ValueError with the library's message (naming the function and the sequence), for
    every batch size, before the arrays are looked at; out untouched"""
    out = np.full((5, 4), 7.0, np.float32)
    for fn, arr, name in ((qbatch.euler_to_quat, np.zeros((5, 3)), "qb_quat_from_euler"),
                          (qbatch.quat_to_euler, np.tile([0.0, 0, 0, 1], (5, 1)), "qb_quat_to_euler")):
        for a in (arr, arr[:0], arr[:, :2]):
            with pytest.raises(ValueError) as ei:
                fn(seq, a)
            msg = str(ei.value)
            assert name in msg and f'seq "{seq}"' in msg and "is not an Euler sequence" in msg, msg
    with pytest.raises(ValueError):
        qbatch.euler_to_quat(seq, np.zeros((5, 3)), out=out)
    assert np.all(out == 7.0)


def test_seq_type():
    with pytest.raises(TypeError):
        qbatch.euler_to_quat(b"xyz", [0, 0, 0])
    with pytest.raises(TypeError):
        qbatch.quat_to_euler(None, [0, 0, 0, 1])
    with pytest.raises(ValueError):  # an embedded NUL
        qbatch.euler_to_quat("xy\0z", [0, 0, 0])


def test_euler_conventions(backend):
    """'xyz' is R = Rz(c) Ry(b) Rx(a) about the fixed axes; 'XYZ' is R = Rx(a) Ry(b) Rz(c)"""
    c = get_ctx(backend)
    a = np.array([0.3, -0.7, 1.1], np.float32)
    rx, ry, rz = (Rotation.from_rotvec(np.eye(3)[k] * f64(a[k])) for k in range(3))
    np.testing.assert_allclose(qbatch.quat_to_matrix(qbatch.euler_to_quat("xyz", a, ctx=c)),
                               (rz * ry * rx).as_matrix(), atol=5e-7)
    np.testing.assert_allclose(qbatch.quat_to_matrix(qbatch.euler_to_quat("XYZ", a, ctx=c)),
                               (rx * ry * rz).as_matrix(), atol=5e-7)


# ------------------------------------------------------------------------------------------
# rotation vectors

def _small_rotations(rng, n, lo, hi):
    ang = 10.0 ** rng.uniform(lo, hi, n)
    ax = random_dirs(rng, n)
    return np.concatenate([ax * np.sin(ang / 2)[:, None], np.cos(ang / 2)[:, None]], axis=1)


@pytest.mark.parametrize("cls", ("uniform", "identity", "small", "near-half-turn", "half-turn"))
def test_quat_to_rotvec(backend, cls, rng):
    """scipy's as_rotvec (angle in [0, pi], q and -q alike), relative to |rotvec|; at an exact
    half turn (w = 0) both axis directions describe the rotation: either is accepted"""
    n = size_for(backend, N)
    if cls == "uniform":
        q = random_unit(rng, n)
    elif cls == "identity":
        q = np.tile([0.0, 0, 0, 1], (n, 1))
    elif cls == "small":
        q = _small_rotations(rng, n, -12, -1)
    else:
        w = 10.0 ** rng.uniform(-8, -2, n) if cls == "near-half-turn" else np.zeros(n)
        q = np.concatenate([random_dirs(rng, n) * np.sqrt(1 - w * w)[:, None], w[:, None]], axis=1)
    q = (q * rng.choice([-1, 1], n)[:, None]).astype(np.float32)
    out = qbatch.quat_to_rotvec(q, ctx=get_ctx(backend))
    assert out.dtype == np.float32 and out.shape == (n, 3)
    ref = Rotation.from_quat(f64(q)).as_rotvec()
    err = err_rows(out, ref)
    if cls == "half-turn":
        err = np.minimum(err, err_rows(out, -ref))
    if cls == "identity":
        assert np.all(out == 0)
    scale = np.linalg.norm(ref, axis=1)
    _check(err - ROTVEC_REL * scale, 0.0, f"quat_to_rotvec [{cls}]: error - {ROTVEC_REL:.0e} |rotvec|",
           backend, "quat_to_rotvec, error / |rotvec|",
           lambda i: f"q={q[i].tolist()} out={out[i].tolist()} ref={ref[i].tolist()}",
           shown=err[scale > 0] / scale[scale > 0])
    _record("quat_to_rotvec, absolute", backend, np.max(err))


def test_quat_to_rotvec_any_length(backend, rng):
    """without input checks any non-zero length gives the rotation of q / |q|"""
    n = size_for(backend, 2000)
    q = random_unit(rng, n).astype(np.float32)
    ref = qbatch.quat_to_rotvec(q, ctx=get_ctx(backend))
    for s in (1e-3, 0.5, 7.0, 1e3):
        out = qbatch.quat_to_rotvec(q * np.float32(s), ctx=get_ctx(backend, check_inputs=False))
        check_bound(err_rows(out, ref) - ROTVEC_REL * np.linalg.norm(f64(ref), axis=1), 3e-7,
                    f"quat_to_rotvec of {s} q")


@pytest.mark.parametrize("cls", ("ball", "wide", "large", "tiny", "zero"))
def test_rotvec_to_quat(backend, cls, rng):
    """scipy's from_rotvec up to sign: |rotvec| in [0, pi] (ball), [0, 4 pi] (wide), [0, 2.5e4]
    (large), 10^-12 to 10^-2 (tiny), 0; and qbatch's own sign, w = cos(|rotvec| / 2)"""
    n = size_for(backend, N)
    d = random_dirs(rng, n)
    length = {"ball": lambda: rng.uniform(0, np.pi, n), "wide": lambda: rng.uniform(0, 4 * np.pi, n),
              "large": lambda: 10.0 ** rng.uniform(0, np.log10(2.5e4), n),
              "tiny": lambda: 10.0 ** rng.uniform(-12, -2, n), "zero": lambda: np.zeros(n)}[cls]()
    r = (d * length[:, None]).astype(np.float32)
    out = qbatch.rotvec_to_quat(r, ctx=get_ctx(backend))
    assert out.dtype == np.float32 and out.shape == (n, 4)
    ref = Rotation.from_rotvec(f64(r)).as_quat()
    a = np.linalg.norm(f64(r), axis=1)
    bound = EXP_ABS + EXP_REL * a

    def details(i):
        return f"rotvec={r[i].tolist()} |rotvec|={a[i]!r} out={out[i].tolist()} ref={ref[i].tolist()}"

    err = err_rows(out, sign_align(ref, out))
    _check(err - bound, 0.0, f"rotvec_to_quat [{cls}] vs scipy (up to sign): error - bound", backend,
           f"rotvec_to_quat [{cls}]", details, shown=err)
    werr = np.abs(f64(out[:, 3]) - np.cos(a / 2))
    _check(werr - bound, 0.0, f"rotvec_to_quat [{cls}]: w = cos(|r| / 2)", backend,
           f"rotvec_to_quat w = cos(|r|/2) [{cls}]", details, shown=werr)
    _record("rotvec_to_quat, (error - 2e-7) / |rotvec|", backend,
            np.max((err - EXP_ABS)[a > 0] / a[a > 0], initial=0.0))
    if cls == "zero":
        np.testing.assert_array_equal(out, np.tile(np.float32([0, 0, 0, 1]), (n, 1)))


def test_rotvec_round_trip(backend, rng):
    n = size_for(backend, 4000)
    r = (random_dirs(rng, n) * rng.uniform(0, 3.1, n)[:, None]).astype(np.float32)
    back = qbatch.quat_to_rotvec(qbatch.rotvec_to_quat(r, ctx=get_ctx(backend)), ctx=get_ctx(backend))
    check_bound(err_rows(back, r), 2e-6, "quat_to_rotvec(rotvec_to_quat(r))")


# ------------------------------------------------------------------------------------------
# interp_lie and conjugate

def test_interp_lie_vs_scipy_slerp(backend, rng):
    """scipy's Slerp over one chain of keys q0[0], q1[0], q0[1], q1[1], ... queried at 2 i + t[i]
    (one Slerp object for every pair), t in [0, 1]; q1's sign random (both take the shorter
    arc), pairs with |dot| < 1e-6 left out (there either arc is right)"""
    n = size_for(backend, N)
    q0, q1 = random_unit(rng, n).astype(np.float32), random_unit(rng, n).astype(np.float32)
    t = rng.uniform(0, 1, n).astype(np.float32)
    t[:10] = [0, 1] * 5
    keep = ~either_arc(q0, q1)
    out = qbatch.interp_lie(q0, q1, t, ctx=get_ctx(backend))
    assert out.dtype == np.float32 and out.shape == (n, 4)
    keys = np.empty((2 * n, 4))
    keys[0::2], keys[1::2] = f64(q0), f64(q1)
    ref = Slerp(np.arange(2.0 * n), Rotation.from_quat(keys))(2 * np.arange(n) + f64(t)).as_quat()
    _check(err_rows(out, sign_align(ref, out))[keep], LIE_SLERP, "interp_lie vs scipy Slerp (up to sign)",
           backend, "interp_lie vs Slerp")
    # the shorter arc: the same result for -q1
    np.testing.assert_array_equal(qbatch.interp_lie(q0, -q1, t, ctx=get_ctx(backend)), out)


@pytest.mark.parametrize("cls", INTERP_CLASSES)
def test_interp_lie(backend, cls, rng):
    """slerp's curve (slerp in double along the shorter arc, t in [-1, 2]); where
    |dot(q0, q1)| < 1e-6 either arc is accepted; the sign: slerp's up to sign"""
    n = size_for(backend, N)
    q0, q1, t = gen_interp(rng, cls, n, extrap=True)
    out = qbatch.interp_lie(q0, q1, t, ctx=get_ctx(backend))
    ref = slerp_ref(q0, q1, t)
    err = err_rows(out, sign_align(ref, out))
    amb = either_arc(q0, q1)
    if amb.any():
        alt = slerp_ref(q0, q1, t, flip=True)
        err = np.where(amb, np.minimum(err, err_rows(out, sign_align(alt, out))), err)
    _check(err, LIE_EXTRAP, f"interp_lie [{cls}]", backend, "interp_lie vs slerp in double, t in [-1, 2]",
           lambda i: f"q0={q0[i].tolist()} q1={q1[i].tolist()} t={float(t[i])!r} out={out[i].tolist()}")
    check_bound(np.abs(np.linalg.norm(f64(out), axis=1) - 1), LIE_EXTRAP,
                f"interp_lie [{cls}]: | |out| - 1 |")


def test_conjugate(backend, rng):
    """exactly (-x, -y, -z, w), for any length; scipy's inv() on unit quaternions"""
    n = size_for(backend, N)
    q = (random_unit(rng, n) * 10.0 ** rng.uniform(-3, 3, (n, 1))).astype(np.float32)
    out = qbatch.conjugate(q, ctx=get_ctx(backend))
    assert out.dtype == np.float32 and out.shape == (n, 4)
    np.testing.assert_array_equal(out, q * np.float32([-1, -1, -1, 1]))
    u = random_unit(rng, n).astype(np.float32)
    out = qbatch.conjugate(u, ctx=get_ctx(backend))
    ref = Rotation.from_quat(f64(u)).inv().as_quat()  # scipy 1.10: (x, y, z, -w), the same rotation
    _check(err_rows(out, sign_align(ref, out)), CONJ_SCIPY, "conjugate vs scipy inv() (up to sign)", backend,
           "conjugate vs inv()")
    # the inverse: q q̄ = identity
    np.testing.assert_allclose(qbatch.quat_mul(u, out, ctx=get_ctx(backend)),
                               np.tile([0, 0, 0, 1], (n, 1)), atol=3e-7)
