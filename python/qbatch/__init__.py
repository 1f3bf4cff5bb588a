"""qbatch: batch quaternion interpolation and rotation, from numpy.

Quaternions are scalar-last (x, y, z, w), as in scipy.spatial.transform; Hamilton product,
active rotations (p' = q p q̄). Every operation maps a batch of items: (..., 4) quaternions,
(..., 3) points, (..., 3, 3) matrices, (...) scalars, whose leading axes broadcast as numpy's
do. Inputs may be float32 or float64 with any strides (float32 C-contiguous arrays are read in
place, anything else is converted once); results are float32, or written into ``out=``. The
GIL is released while the C library runs. Errors raise ValueError (bad shapes, dtypes or input
elements; nothing is written to ``out``), MemoryError, or qbatch.Error.

    >>> import numpy as np, qbatch
    >>> q0 = np.array([0, 0, 0, 1], np.float32)
    >>> q1 = np.array([0, 0, 1, 0], np.float32)        # 180 degrees about z
    >>> qbatch.slerp(q0, q1, 0.5)                        # 90 degrees about z
    array([0.        , 0.        , 0.70710677, 0.70710677], dtype=float32)

Euler angles follow scipy's Rotation.from_euler / as_euler exactly (the 24 sequences, 'xyz'
extrinsic or 'XYZ' intrinsic, its angle ranges, third angle 0 at gimbal lock), in radians
unless degrees=True:

    >>> q = qbatch.euler_to_quat("ZYX", [0.3, -0.2, 1.0])  # Rotation.from_euler(...).as_quat()
    >>> qbatch.quat_to_euler("ZYX", q)                      # Rotation.from_quat(q).as_euler("ZYX")
    array([ 0.3       , -0.20000008,  0.99999994], dtype=float32)

Accuracy (float32, against exact arithmetic on the same inputs): slerp 'high' <= 3e-7 per
component for t in [-1, 2], 'fast' <= 1e-6 for t in [0, 1]; nlerp, quat_mul, normalize and the
conversions <= 3e-7; rotate <= 5e-7 |p|. The rotation vectors, interp_lie and the Euler
angles against scipy: docs/python.md ("Rotation vectors, Lie-group interpolation, Euler
angles").
"""
import numpy as _np

from ._qbatch import (  # noqa: F401  (the public names)
    Context, Error, UnavailableError, __version__, backends, slerp, nlerp, rotate, quat_mul,
    quat_to_matrix, matrix_to_quat, axis_angle_to_quat, normalize, conjugate, quat_to_rotvec,
    rotvec_to_quat, interp_lie, euler_to_quat, quat_to_euler, read_tum, write_tum)
from . import _qbatch

__all__ = ["Context", "Error", "UnavailableError", "ALL_BACKENDS", "backends", "slerp", "nlerp",
           "rotate", "quat_mul", "quat_to_matrix", "matrix_to_quat", "axis_angle_to_quat",
           "normalize", "conjugate", "quat_to_rotvec", "rotvec_to_quat", "interp_lie",
           "euler_to_quat", "quat_to_euler", "Slerp", "read_tum", "write_tum"]

#: Every backend name qbatch knows; backends() lists those this machine can run.
ALL_BACKENDS = ("scalar", "sse41", "avx2", "avx512", "opencl")



class Slerp:
    """Slerp(times, rotations): spherical interpolation between keyframe rotations.

    Like scipy.spatial.transform.Slerp: ``times`` (K,) strictly increasing (kept in float64,
    so epoch-second timestamps interpolate at the right fraction), ``rotations`` (K, 4)
    scalar-last quaternions or anything with ``.as_quat()`` (a scipy Rotation). Calling it at
    query times (M,) gives (M, 4) float32 quaternions along the shortest arc between
    consecutive keys; a query outside [times[0], times[-1]] raises ValueError.

    The keys are normalised (in double) and sign-aligned (each key negated where needed so
    that consecutive keys have dot >= 0), so the results are continuous in time. Sorted
    queries cost a walk, unsorted ones a binary search each.
    """

    def __init__(self, times, rotations, *, ctx=None):
        if hasattr(rotations, "as_quat"):
            rotations = rotations.as_quat()
        times = _np.array(times, dtype=_np.float64)
        q = _np.array(rotations, dtype=_np.float64)
        if times.ndim != 1 or times.size == 0:
            raise ValueError(f"Slerp: times: expected shape (K,) with K >= 1, got {times.shape}")
        if q.shape != (times.size, 4):
            raise ValueError(f"Slerp: rotations: expected shape ({times.size}, 4), got {q.shape}")
        bad = _np.flatnonzero(~_np.isfinite(times))
        if bad.size:
            raise ValueError(f"Slerp: times[{bad[0]}] = {times[bad[0]]} is not finite")
        bad = _np.flatnonzero(_np.diff(times) <= 0)
        if bad.size:
            i = bad[0] + 1
            raise ValueError(f"Slerp: times must increase strictly: times[{i}] = {times[i]!r} "
                             f"after times[{i - 1}] = {times[i - 1]!r}")
        norm = _np.sqrt(_np.einsum("ij,ij->i", q, q))
        bad = _np.flatnonzero(~(norm > 0) | ~_np.isfinite(norm))
        if bad.size:
            raise ValueError(f"Slerp: rotations[{bad[0]}] = {q[bad[0]]} is zero or not finite")
        q /= norm[:, None]
        # s_i = prod_{j <= i} sign(q_j . q_{j-1}): negating key i by s_i makes every
        # consecutive pair's dot non-negative (the dot with the already-flipped key j-1 is
        # s_{j-1} q_j . q_{j-1}).
        dots = _np.einsum("ij,ij->i", q[1:], q[:-1])
        sign = _np.cumprod(_np.where(dots < 0, -1.0, 1.0))
        q[1:] *= sign[:, None]
        self.times = times
        self.quats = _np.ascontiguousarray(q, dtype=_np.float32)
        self._ctx = ctx

    def __call__(self, times, *, ctx=None, out=None):
        """The interpolated rotations at ``times`` (any shape S): float32 S + (4,)."""
        return _qbatch._sample_keys(self.times, self.quats, times,
                                    ctx=ctx if ctx is not None else self._ctx, out=out)

    def __repr__(self):
        return (f"qbatch.Slerp({self.times.size} keys, "
                f"times [{self.times[0]!r}, {self.times[-1]!r}])")
