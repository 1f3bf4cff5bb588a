"""The binding's array handling: shapes, dtypes (float32, float64, ints), strides (views,
Fortran order, transposed, reversed), numpy broadcasting of the batch axes, out=, argument
and input-element errors (nothing written to out), reading float32 C-contiguous inputs in
place, float32 results, and the GIL released during a call.

Results are bit-identical for a backend whatever the element's position (qbatch.h), so an
input in any layout must give exactly the bits of its C-contiguous float32 copy."""
import functools
import re
import threading
import tracemalloc

import numpy as np
import pytest

import qbatch
from conftest import get_ctx, quat_matrix, random_dirs, random_unit


def _quats(rng, shape):
    return random_unit(rng, int(np.prod(shape))).reshape(tuple(shape) + (4,)).astype(np.float32)


def _points(rng, shape):
    return rng.standard_normal(tuple(shape) + (3,)).astype(np.float32)


def _ts(rng, shape):
    return rng.uniform(0, 1, shape).astype(np.float32)


def _mats(rng, shape):
    q = random_unit(rng, int(np.prod(shape)))
    return quat_matrix(q).reshape(tuple(shape) + (3, 3)).astype(np.float32)


def _axes(rng, shape):
    return (random_dirs(rng, int(np.prod(shape))) * 3).reshape(tuple(shape) + (3,)).astype(np.float32)


def _angles(rng, shape):
    return rng.uniform(-4, 4, shape).astype(np.float32)


def _rotvecs(rng, shape):
    return (rng.standard_normal(tuple(shape) + (3,)) * 2).astype(np.float32)


def _euler(rng, shape):
    return rng.uniform(-4, 4, tuple(shape) + (3,)).astype(np.float32)


# name: (function, [(argument name, generator, item shape)], result item shape)
OPS = {
    "slerp": (qbatch.slerp, [("q0", _quats, (4,)), ("q1", _quats, (4,)), ("t", _ts, ())], (4,)),
    "nlerp": (qbatch.nlerp, [("q0", _quats, (4,)), ("q1", _quats, (4,)), ("t", _ts, ())], (4,)),
    "rotate": (qbatch.rotate, [("q", _quats, (4,)), ("points", _points, (3,))], (3,)),
    "quat_mul": (qbatch.quat_mul, [("a", _quats, (4,)), ("b", _quats, (4,))], (4,)),
    "quat_to_matrix": (qbatch.quat_to_matrix, [("q", _quats, (4,))], (3, 3)),
    "matrix_to_quat": (qbatch.matrix_to_quat, [("m", _mats, (3, 3))], (4,)),
    "axis_angle_to_quat": (qbatch.axis_angle_to_quat, [("axis", _axes, (3,)), ("angle", _angles, ())], (4,)),
    "normalize": (qbatch.normalize, [("q", _quats, (4,))], (4,)),
    "conjugate": (qbatch.conjugate, [("q", _quats, (4,))], (4,)),
    "quat_to_rotvec": (qbatch.quat_to_rotvec, [("q", _quats, (4,))], (3,)),
    "rotvec_to_quat": (qbatch.rotvec_to_quat, [("rotvec", _rotvecs, (3,))], (4,)),
    "interp_lie": (qbatch.interp_lie, [("q0", _quats, (4,)), ("q1", _quats, (4,)), ("t", _ts, ())], (4,)),
    # the Euler conversions with their sequence bound (one intrinsic, one extrinsic)
    "euler_to_quat": (functools.partial(qbatch.euler_to_quat, "ZXY"), [("angles", _euler, (3,))], (4,)),
    "quat_to_euler": (functools.partial(qbatch.quat_to_euler, "zyz"), [("q", _quats, (4,))], (3,)),
}
OP_NAMES = list(OPS)
N = 1000


def _args(rng, op, shape=(N,)):
    return [gen(rng, shape) for _, gen, _ in OPS[op][1]]


def _call(op, *args, **kw):
    return OPS[op][0](*args, **kw)


def _contig(a):
    return np.ascontiguousarray(a, dtype=np.float32)


# ---- shapes and dtypes ----------------------------------------------------------------------

@pytest.mark.parametrize("op", OP_NAMES)
def test_result_shape_dtype(op, rng):
    args = _args(rng, op)
    out = _call(op, *args)
    assert isinstance(out, np.ndarray)
    assert out.dtype == np.float32
    assert out.shape == (N,) + OPS[op][2]
    assert np.all(np.isfinite(out))


@pytest.mark.parametrize("op", OP_NAMES)
def test_nd_batch(op, rng):
    """(A, B, ...) batches: the result is the flat batch's, reshaped"""
    args = _args(rng, op, (7, 13))
    out = _call(op, *args)
    assert out.shape == (7, 13) + OPS[op][2] and out.dtype == np.float32
    flat = _call(op, *[a.reshape((91,) + a.shape[2:]) for a in args])
    np.testing.assert_array_equal(out.reshape(flat.shape), flat)


@pytest.mark.parametrize("op", OP_NAMES)
def test_empty(op, rng):
    out = _call(op, *_args(rng, op, (0,)))
    assert out.shape == (0,) + OPS[op][2] and out.dtype == np.float32


@pytest.mark.parametrize("op", OP_NAMES)
def test_single_item(op, rng):
    """no batch axes at all: (4,) quaternions, () scalars"""
    args = _args(rng, op, (1,))
    out = _call(op, *[a[0] for a in args])
    assert out.shape == OPS[op][2] and out.dtype == np.float32
    np.testing.assert_array_equal(out, _call(op, *args)[0])


@pytest.mark.parametrize("op", OP_NAMES)
def test_float64_input(op, rng):
    """float64 is converted to float32 (rounded) first: the float32 copy's bits; float32 out"""
    args = _args(rng, op)
    ref = _call(op, *args)
    # float64 values that round to the float32 inputs (not exactly representable)
    a64 = [a.astype(np.float64) * (1 + 1e-9) for a in args]
    assert all(np.array_equal(a.astype(np.float32), b) for a, b in zip(a64, args))
    out = _call(op, *a64)
    assert out.dtype == np.float32
    np.testing.assert_array_equal(out, ref)


INT_INPUTS = {
    "slerp": ([[0, 0, 0, 1], [1, 0, 0, 0]], [[0, 0, 1, 0], [0, 1, 0, 0]], [0, 1]),
    "nlerp": ([[0, 0, 0, 1], [1, 0, 0, 0]], [[0, 0, 1, 0], [0, 1, 0, 0]], [1, 0]),
    "rotate": ([[0, 0, 0, 1], [1, 0, 0, 0]], [[1, 2, 3], [-4, 5, 6]]),
    "quat_mul": ([[0, 0, 0, 1], [1, 0, 0, 0]], [[0, 1, 0, 0], [0, 0, 0, -1]]),
    "quat_to_matrix": ([[0, 0, 0, 1], [0, 1, 0, 0]],),
    "matrix_to_quat": ([[[1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, -1, 0], [1, 0, 0], [0, 0, 1]]],),
    "axis_angle_to_quat": ([[0, 0, 2], [1, 0, 0]], [3, -1]),
    "normalize": ([[0, 0, 0, 2], [1, -1, 1, -1]],),
    "conjugate": ([[0, 0, 0, 1], [1, 0, 0, 0]],),
    "quat_to_rotvec": ([[0, 0, 0, 1], [0, 1, 0, 0]],),
    "rotvec_to_quat": ([[0, 0, 2], [1, 0, 0]],),
    "interp_lie": ([[0, 0, 0, 1], [1, 0, 0, 0]], [[0, 0, 1, 0], [0, 1, 0, 0]], [0, 1]),
    "euler_to_quat": ([[0, 1, 2], [-1, 3, 0]],),
    "quat_to_euler": ([[0, 0, 0, 1], [0, 1, 0, 0]],),
}


@pytest.mark.parametrize("dtype", [np.int32, np.int64])
@pytest.mark.parametrize("op", OP_NAMES)
def test_int_input(op, dtype):
    args = [np.array(a, dtype=dtype) for a in INT_INPUTS[op]]
    out = _call(op, *args)
    assert out.dtype == np.float32
    np.testing.assert_array_equal(out, _call(op, *[a.astype(np.float32) for a in args]))


@pytest.mark.parametrize("op", OP_NAMES)
def test_python_lists(op):
    args = [np.array(a).tolist() for a in INT_INPUTS[op]]
    out = _call(op, *args)
    np.testing.assert_array_equal(out, _call(op, *[np.array(a, np.float32) for a in args]))


@pytest.mark.parametrize("op", OP_NAMES)
def test_bad_dtype(op, rng):
    """complex, string or object arrays: ValueError naming the argument"""
    args = _args(rng, op, (4,))
    name = OPS[op][1][0][0]
    for bad in (args[0].astype(np.complex64), args[0].astype(str)):
        with pytest.raises((ValueError, TypeError)) as ei:
            _call(op, bad, *args[1:])
        assert ei.type is ValueError, f"{bad.dtype}: {ei.type.__name__}: {ei.value}"
        assert name in str(ei.value), str(ei.value)


# ---- strides ------------------------------------------------------------------------------

def _layouts(a):
    """views of the values of a in other layouts: name -> array equal to a"""
    out = {}
    big = np.empty((2 * a.shape[0],) + a.shape[1:], a.dtype)
    big[::2] = a
    big[1::2] = np.nan
    out["step2"] = big[::2]
    r = np.ascontiguousarray(a[::-1])
    out["reversed"] = r[::-1]
    if a.ndim >= 2:
        out["fortran"] = np.asfortranarray(a)
        tr = np.ascontiguousarray(np.moveaxis(a, 0, -1))  # (..., N) stored, viewed as (N, ...)
        out["transposed"] = np.moveaxis(tr, -1, 0)
        wide = np.full(a.shape[:-1] + (a.shape[-1] + 3,), np.nan, a.dtype)
        wide[..., 1:1 + a.shape[-1]] = a
        out["column-slice"] = wide[..., 1:1 + a.shape[-1]]
    for k, v in out.items():
        assert np.array_equal(v, a) and (k == "reversed" or not v.flags.c_contiguous or a.shape[0] <= 1), k
    return out


LAYOUTS = ["step2", "reversed", "fortran", "transposed", "column-slice"]


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("op", OP_NAMES)
def test_strided(op, layout, rng):
    args = _args(rng, op)
    ref = _call(op, *args)
    for k in range(len(args)):
        lay = _layouts(args[k])
        if layout not in lay:
            continue
        view = lay[layout]
        for dt in (np.float32, np.float64):
            v = view if dt is np.float32 else _layouts(args[k].astype(np.float64))[layout]
            got = _call(op, *args[:k], v, *args[k + 1:])
            np.testing.assert_array_equal(got, ref, err_msg=f"{OPS[op][1][k][0]} {layout} {np.dtype(dt)}")


def test_strided_every_backend(backend, rng):
    """the layouts again on each backend (slerp and rotate)"""
    c = get_ctx(backend)
    q0, q1, t = _quats(rng, (500,)), _quats(rng, (500,)), _ts(rng, (500,))
    ref = qbatch.slerp(q0, q1, t, ctx=c)
    for name, v in _layouts(q0).items():
        np.testing.assert_array_equal(qbatch.slerp(v, q1, t, ctx=c), ref, err_msg=name)
    p = _points(rng, (500,))
    ref = qbatch.rotate(q0, p, ctx=c)
    for name, v in _layouts(p).items():
        np.testing.assert_array_equal(qbatch.rotate(q0, v, ctx=c), ref, err_msg=name)


# ---- broadcasting -------------------------------------------------------------------------

def _explicit(args, shapes):
    """broadcast by hand: every argument materialised at the common batch shape"""
    items = [a.shape[a.ndim - len(s):] if len(s) else () for a, s in zip(args, shapes)]
    batch = np.broadcast_shapes(*[a.shape[:a.ndim - len(it)] for a, it in zip(args, items)])
    return [np.ascontiguousarray(np.broadcast_to(a, batch + it)) for a, it in zip(args, items)], batch


BROADCASTS = {
    "slerp t scalar": ("slerp", [(50,), (50,), ()]),
    "slerp q0 single": ("slerp", [(), (50,), (50,)]),
    "slerp q0 and t single": ("slerp", [(), (50,), ()]),
    "slerp (A,B) with (B,)": ("slerp", [(6, 50), (50,), (50,)]),
    "slerp (A,1) with (B,)": ("slerp", [(6, 1), (50,), (6, 50)]),
    "nlerp t scalar": ("nlerp", [(50,), (50,), ()]),
    "rotate q single": ("rotate", [(), (50,)]),
    "rotate points single": ("rotate", [(50,), ()]),
    "rotate (A,B) with (B,)": ("rotate", [(6, 50), (50,)]),
    "quat_mul a single": ("quat_mul", [(), (50,)]),
    "quat_mul (A,1) with (B,)": ("quat_mul", [(6, 1), (50,)]),
    "axis_angle axis single": ("axis_angle_to_quat", [(), (50,)]),
    "axis_angle angle scalar": ("axis_angle_to_quat", [(50,), ()]),
    "interp_lie t scalar": ("interp_lie", [(50,), (50,), ()]),
    "interp_lie q0 single, (A,1) with (B,)": ("interp_lie", [(), (6, 1), (50,)]),
}


@pytest.mark.parametrize("case", list(BROADCASTS))
def test_broadcast(case, rng):
    op, shapes = BROADCASTS[case]
    args = [gen(rng, s) for (_, gen, _), s in zip(OPS[op][1], shapes)]
    full, batch = _explicit(args, [it for _, _, it in OPS[op][1]])
    out = _call(op, *args)
    assert out.shape == batch + OPS[op][2] and out.dtype == np.float32
    np.testing.assert_array_equal(out, _call(op, *full))


def test_broadcast_python_scalar_t(rng):
    q0, q1 = _quats(rng, (40,)), _quats(rng, (40,))
    ref = qbatch.slerp(q0, q1, np.full(40, 0.25, np.float32))
    for t in (0.25, np.float32(0.25), np.float64(0.25), np.array(0.25)):
        np.testing.assert_array_equal(qbatch.slerp(q0, q1, t), ref)


def test_broadcast_every_backend(backend, rng):
    c = get_ctx(backend)
    q0, q1 = _quats(rng, ()), _quats(rng, (5, 64))
    t = _ts(rng, (64,))
    out = qbatch.slerp(q0, q1, t, ctx=c)
    full, _ = _explicit([q0, q1, t], [(4,), (4,), ()])
    assert out.shape == (5, 64, 4)
    np.testing.assert_array_equal(out, qbatch.slerp(*full, ctx=c))


@pytest.mark.parametrize("op", ["slerp", "rotate", "quat_mul", "axis_angle_to_quat"])
def test_mismatched_batch(op, rng):
    """N against N + 1 (and (A, B) against (C,)): ValueError"""
    specs = OPS[op][1]
    for shapes in ([(10,), (11,)], [(3, 10), (4,)]):
        args = [gen(rng, shapes[min(i, 1)]) for i, (_, gen, _) in enumerate(specs)]
        with pytest.raises(ValueError):
            _call(op, *args)


# ---- argument errors ----------------------------------------------------------------------

def _wrong_item(a, rng):
    """the same batch with a wrong last dimension (or a scalar given an item axis)"""
    if a.ndim == 1:  # a scalar argument (t, angle): give it an extra axis of 2
        return np.stack([a, a], axis=-1)
    if a.shape[-2:] == (3, 3):
        return np.zeros(a.shape[:-2] + (3, 4), np.float32)
    return np.zeros(a.shape[:-1] + (a.shape[-1] + 1,), np.float32)


@pytest.mark.parametrize("op", OP_NAMES)
def test_wrong_last_dimension(op, rng):
    args = _args(rng, op, (10,))
    for k, (name, _, item) in enumerate(OPS[op][1]):
        bad = _wrong_item(args[k], rng)
        with pytest.raises(ValueError) as ei:
            _call(op, *args[:k], bad, *args[k + 1:])
        assert name in str(ei.value), f"{name}: {ei.value}"
    if OPS[op][1][0][2] == (4,):  # (N, 3) quaternions in particular
        with pytest.raises(ValueError):
            _call(op, args[0][:, :3], *args[1:])


# ---- out= ----------------------------------------------------------------------------------

@pytest.mark.parametrize("op", OP_NAMES)
def test_out_float32(op, rng):
    args = _args(rng, op)
    ref = _call(op, *args)
    out = np.full(ref.shape, 7.0, np.float32)
    r = _call(op, *args, out=out)
    assert r is out
    np.testing.assert_array_equal(out, ref)


@pytest.mark.parametrize("op", OP_NAMES)
def test_out_float64(op, rng):
    """float64 out is accepted: the float32 result cast into it"""
    args = _args(rng, op)
    ref = _call(op, *args)
    out = np.full(ref.shape, 7.0, np.float64)
    r = _call(op, *args, out=out)
    assert r is out
    np.testing.assert_array_equal(out, ref.astype(np.float64))


def test_out_broadcast_shape(rng):
    q0, q1 = _quats(rng, ()), _quats(rng, (4, 30))
    ref = qbatch.slerp(q0, q1, 0.3)
    out = np.zeros((4, 30, 4), np.float32)
    assert qbatch.slerp(q0, q1, 0.3, out=out) is out
    np.testing.assert_array_equal(out, ref)
    with pytest.raises(ValueError):
        qbatch.slerp(q0, q1, 0.3, out=np.zeros((120, 4), np.float32))


def _bad_outs(shape):
    ro = np.full(shape, 7.0, np.float32)
    ro.flags.writeable = False
    return {
        "short": np.full((shape[0] - 1,) + shape[1:], 7.0, np.float32),
        "long": np.full((shape[0] + 1,) + shape[1:], 7.0, np.float32),
        "flat": np.full((int(np.prod(shape)),), 7.0, np.float32),
        "extra axis": np.full((1,) + shape, 7.0, np.float32),
        "int32": np.full(shape, 7, np.int32),
        "float16": np.full(shape, 7.0, np.float16),
        "complex64": np.full(shape, 7.0, np.complex64),
        "read-only": ro,
    }


@pytest.mark.parametrize("kind", list(_bad_outs((4, 4))))
@pytest.mark.parametrize("op", OP_NAMES)
def test_out_bad(op, kind, rng):
    args = _args(rng, op, (8,))
    shape = (8,) + OPS[op][2]
    out = _bad_outs(shape)[kind]
    before = out.copy()
    with pytest.raises(ValueError) as ei:
        _call(op, *args, out=out)
    assert "out" in str(ei.value), str(ei.value)
    np.testing.assert_array_equal(out, before)


def test_out_not_an_array(rng):
    """a list as out: refused (TypeError, as numpy's ufuncs do, or ValueError), naming out"""
    q = _quats(rng, (4,))
    out = [[0.0] * 4] * 4
    with pytest.raises((ValueError, TypeError)) as ei:
        qbatch.normalize(q, out=out)
    assert "out" in str(ei.value), str(ei.value)


def test_out_strided(rng):
    """a writeable float32 out of the exact shape but not contiguous: either written
    correctly (and nothing around it touched) or refused with ValueError, untouched"""
    q0, q1, t = _quats(rng, (50,)), _quats(rng, (50,)), _ts(rng, (50,))
    ref = qbatch.slerp(q0, q1, t)
    base = np.full((100, 4), 7.0, np.float32)
    view = base[::2]
    try:
        r = qbatch.slerp(q0, q1, t, out=view)
    except ValueError:
        assert np.all(base == 7.0)
        return
    assert r is view or np.shares_memory(r, view)
    np.testing.assert_array_equal(view, ref)
    assert np.all(base[1::2] == 7.0)


# ---- input elements (check_inputs) --------------------------------------------------------

# op -> (argument index, corrupt(array, i) -> None), for a non-unit / bad element
NONUNIT = {
    "slerp": (1, lambda a, i: a.__setitem__(i, a[i] * 1.01)),
    "nlerp": (0, lambda a, i: a.__setitem__(i, a[i] * 0.99)),
    "rotate": (0, lambda a, i: a.__setitem__(i, a[i] * 1.01)),
    "quat_mul": (1, lambda a, i: a.__setitem__(i, a[i] * 1.01)),
    "quat_to_matrix": (0, lambda a, i: a.__setitem__(i, a[i] * 1.01)),
    "matrix_to_quat": (0, lambda a, i: a.__setitem__(i, a[i] * 1.01)),  # not orthonormal
    "axis_angle_to_quat": (0, lambda a, i: a.__setitem__(i, 0)),        # a zero axis
    "normalize": (0, lambda a, i: a.__setitem__(i, 0)),                 # a zero quaternion
    "conjugate": (0, lambda a, i: a.__setitem__(i, 0)),                 # a zero quaternion
    "quat_to_rotvec": (0, lambda a, i: a.__setitem__(i, a[i] * 1.01)),
    "rotvec_to_quat": (0, lambda a, i: a.__setitem__(i, np.inf)),       # any finite one is fine
    "interp_lie": (0, lambda a, i: a.__setitem__(i, a[i] * 0.99)),
    "euler_to_quat": (0, lambda a, i: a.__setitem__(i, np.nan)),        # any finite one is fine
    "quat_to_euler": (0, lambda a, i: a.__setitem__(i, a[i] * 1.01)),
}


def _assert_names_element(msg, i):
    assert re.search(rf"(?<![\d.]){i}(?![\d.])", msg), f"element {i} not named in: {msg}"


@pytest.mark.parametrize("op", OP_NAMES)
def test_nonfinite_input(op, rng):
    """a NaN / inf in any argument, check_inputs=True: ValueError naming the element; out
    untouched; check_inputs=False: no error, the other elements as without it"""
    n = 40
    args = _args(rng, op, (n,))
    clean = _call(op, *args)
    for k in range(len(args)):
        for bad_val, i in ((np.nan, 17), (np.inf, 3), (-np.inf, n - 1)):
            a = [x.copy() for x in args]
            a[k].reshape(n, -1)[i, -1] = bad_val
            out = np.full(clean.shape, 7.0, np.float32)
            with pytest.raises(ValueError) as ei:
                _call(op, *a, out=out)
            _assert_names_element(str(ei.value), i)
            assert np.all(out == 7.0), f"{OPS[op][1][k][0]}[{i}] = {bad_val}: out was written"
            r = _call(op, *a, ctx=get_ctx(qbatch.Context().backend, check_inputs=False))
            ok = np.ones(n, bool)
            ok[i] = False
            np.testing.assert_array_equal(r[ok], clean[ok])


@pytest.mark.parametrize("op", OP_NAMES)
def test_nonunit_input(op, rng):
    n = 40
    args = _args(rng, op, (n,))
    k, corrupt = NONUNIT[op]
    clean = _call(op, *args)
    a = [x.copy() for x in args]
    corrupt(a[k], 29)
    out = np.full(clean.shape, 7.0, np.float32)
    with pytest.raises(ValueError) as ei:
        _call(op, *a, out=out)
    _assert_names_element(str(ei.value), 29)
    assert np.all(out == 7.0), "out was written"
    r = _call(op, *a, ctx=get_ctx(qbatch.Context().backend, check_inputs=False))
    ok = np.arange(n) != 29
    np.testing.assert_array_equal(r[ok], clean[ok])


@pytest.mark.parametrize("with_out", [False, True], ids=["no-out", "out"])
@pytest.mark.parametrize("op", OP_NAMES)
def test_bad_element_far_in(op, with_out, rng):
    """a bad element far into a big call (past the binding's pieces and chunks): its own
    index is named, and nothing is written to out"""
    n = 20000
    args = _args(rng, op, (n,))
    k, corrupt = NONUNIT[op]
    for i in (12345, n - 1):
        a = [x.copy() for x in args]
        corrupt(a[k], i)
        out = np.full((n,) + OPS[op][2], 7.0, np.float32) if with_out else None
        with pytest.raises(ValueError) as ei:
            _call(op, *a, out=out)
        _assert_names_element(str(ei.value), i)
        if with_out:
            assert np.all(out == 7.0), f"out written before the bad element {i} was found"


@pytest.mark.parametrize("op", ["slerp", "rotate", "quat_mul", "normalize"])
def test_bad_element_threads(op, rng):
    """the same with a two-thread context (other piece sizes)"""
    n = 150_000
    c = get_ctx(qbatch.Context().backend, threads=2)
    args = _args(rng, op, (n,))
    k, corrupt = NONUNIT[op]
    corrupt(args[k], 140_001)
    out = np.full((n,) + OPS[op][2], 7.0, np.float32)
    with pytest.raises(ValueError) as ei:
        _call(op, *args, ctx=c, out=out)
    _assert_names_element(str(ei.value), 140_001)
    assert np.all(out == 7.0)


def test_normalize_accepts_non_unit(rng):
    q = _quats(rng, (10,)) * 5
    out = qbatch.normalize(q)
    np.testing.assert_allclose(np.linalg.norm(out.astype(np.float64), axis=1), 1, atol=3e-7)


def test_check_inputs_on_every_backend(backend, rng):
    """the element check before anything is written, on each backend"""
    c = get_ctx(backend)
    q0, q1, t = _quats(rng, (300,)), _quats(rng, (300,)), _ts(rng, (300,))
    q0[123] *= 1.5
    out = np.full((300, 4), 7.0, np.float32)
    with pytest.raises(ValueError) as ei:
        qbatch.slerp(q0, q1, t, ctx=c, out=out)
    _assert_names_element(str(ei.value), 123)
    assert np.all(out == 7.0)


def test_bad_accuracy_argument(rng):
    q0, q1, t = _quats(rng, (4,)), _quats(rng, (4,)), _ts(rng, (4,))
    for fn in (qbatch.slerp, qbatch.nlerp):
        with pytest.raises(ValueError):
            fn(q0, q1, t, accuracy="medium")
        assert fn(q0, q1, t, accuracy="fast").shape == (4, 4)
        np.testing.assert_array_equal(fn(q0, q1, t, accuracy="high"), fn(q0, q1, t))


# ---- no copies, in place ------------------------------------------------------------------

def test_rotate_in_place(rng):
    """out= the points array itself: float32 C-contiguous input read in place"""
    q, p = _quats(rng, (1000,)), _points(rng, (1000,))
    ref = qbatch.rotate(q, p)
    r = qbatch.rotate(q, p, out=p)
    assert r is p
    np.testing.assert_array_equal(p, ref)


def test_slerp_in_place(rng):
    q0, q1, t = _quats(rng, (1000,)), _quats(rng, (1000,)), _ts(rng, (1000,))
    ref = qbatch.slerp(q0, q1, t)
    assert qbatch.slerp(q0, q1, t, out=q0) is q0
    np.testing.assert_array_equal(q0, ref)
    q = _quats(rng, (1000,)) * 3
    ref = qbatch.normalize(q)
    assert qbatch.normalize(q, out=q) is q
    np.testing.assert_array_equal(q, ref)


@pytest.mark.parametrize("op", ["slerp", "rotate", "quat_mul", "normalize"])
def test_out_overlapping_input(op, rng):
    """out partially overlapping an input: the result of the inputs as they were (numpy's rule)"""
    n = 3000
    args = _args(rng, op, (n + 1,))
    first = args[0]
    ref = _call(op, *[a[:-1] for a in args])
    if OPS[op][2] == first.shape[1:]:
        out = first[1:]
        r = _call(op, first[:-1], *[a[:-1] for a in args[1:]], out=out)
        np.testing.assert_array_equal(r, ref)
        np.testing.assert_array_equal(first[1:], ref)


def test_float32_contiguous_not_copied(rng):
    """traced allocations during a call with out= given: float32 C-contiguous inputs add
    nothing near the inputs' size, float64 ones must be converted (which validates the
    measure: numpy's buffers are traced)"""
    n = 500_000
    q, p = _quats(rng, (n,)), _points(rng, (n,))
    out = np.empty((n, 3), np.float32)
    qbatch.rotate(q[:10], p[:10])  # warm up

    def peak(*args):
        tracemalloc.start()
        try:
            qbatch.rotate(*args, out=out)
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    conv = peak(q.astype(np.float64), p.astype(np.float64))
    direct = peak(q, p)
    if conv < p.nbytes:
        pytest.skip(f"tracemalloc does not see the conversion buffers here (peak {conv} B)")
    assert direct < p.nbytes // 4, (f"float32 C-contiguous rotate allocated {direct} B at peak "
                                    f"(points are {p.nbytes} B, the float64 call {conv} B)")


# ---- the GIL ----------------------------------------------------------------------------------

def test_threads_gil_released(rng):
    """two threads calling slerp on big arrays at once both finish, with the single-thread
    results (no timing asserted)"""
    n = 1_000_000
    data = [(_quats(rng, (n,)), _quats(rng, (n,)), rng.uniform(-1, 2, n).astype(np.float32))
            for _ in range(2)]
    ref = [qbatch.slerp(*d) for d in data]
    results, errors = [None, None], []

    def work(k):
        try:
            r = None
            for _ in range(3):
                r = qbatch.slerp(*data[k])
            results[k] = r
        except BaseException as e:  # noqa: BLE001
            errors.append(e)

    th = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for x in th:
        x.start()
    for x in th:
        x.join(120)
    assert not any(x.is_alive() for x in th), "a thread did not finish"
    assert not errors, errors
    for k in range(2):
        np.testing.assert_array_equal(results[k], ref[k])


def test_threads_shared_context(rng):
    """one context used from two threads at once (different data)"""
    c = qbatch.Context(threads=1)
    n = 200_000
    data = [(_quats(rng, (n,)), _points(rng, (n,))) for _ in range(2)]
    ref = [qbatch.rotate(*d, ctx=c) for d in data]
    res = [None, None]
    th = [threading.Thread(target=lambda k=k: res.__setitem__(k, qbatch.rotate(*data[k], ctx=c)))
          for k in range(2)]
    for x in th:
        x.start()
    for x in th:
        x.join(120)
    for k in range(2):
        np.testing.assert_array_equal(res[k], ref[k])
