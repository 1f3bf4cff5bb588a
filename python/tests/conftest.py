"""pytest configuration of qbatch's Python tests.

1. TAP on stdout. meson's `python` test is counted per test case by tests/count_results.py,
   which reads TAP lines from the test's stdout (`^(ok|not ok)\\b`, `# SKIP`). Each test case
   gives one line when its setup, call and teardown are over:
       ok N - NODEID                     passed
       not ok N - NODEID                 failed in setup, call or teardown (or xpassed strict)
       ok N - NODEID # SKIP REASON       skipped (pytest.skip, a skip mark, or an xfail)
   a collection error gives `not ok N - PATH (collection error)`, and the session ends with
   the plan `1..N`. The lines go through pytest's terminal reporter (outside the capture, at
   the start of a line, flushed at once, so a crash keeps what was written), or straight to
   sys.__stdout__ when the terminal plugin is off.
2. The `backend` fixture: every name of qbatch.ALL_BACKENDS, skipped (pytest.skip, with the
   reason) where qbatch.backends() lacks it; contexts are cached per configuration.
3. Shared helpers imported by the test modules (`from conftest import ...`): double-precision
   references (the library's bounds are against exact maths on the same float32 inputs),
   random data generators with fixed seeds, and error measures.
"""
import os
import sys
import zlib

import numpy as np
import pytest

try:
    import qbatch
    _IMPORT_ERROR = None
except Exception as exc:  # noqa: BLE001 - every test module imports qbatch itself and fails
    qbatch = None
    _IMPORT_ERROR = exc

# ------------------------------------------------------------------------------------------
# TAP reporting


class _TapReporter:
    def __init__(self, config):
        self.config = config
        self.count = 0
        self.reports = {}

    # -- output
    def _emit(self, line):
        line = line.replace("\r", " ").replace("\n", " ")
        tr = self.config.pluginmanager.get_plugin("terminalreporter")
        if tr is not None:
            # in -q mode the progress dots are not followed by a newline (ensure_newline()
            # only knows about file names): start a line of our own
            tr.ensure_newline()
            pending = getattr(getattr(tr, "_tw", None), "width_of_current_line", 1)
            tr.write("\n" if pending else "")
            tr.write(line + "\n", flush=True)
        else:
            sys.__stdout__.write("\n" + line + "\n")
        sys.__stdout__.flush()

    @staticmethod
    def _clean_id(nodeid):
        # count_results.py reads everything after the first '#' as a directive
        return nodeid.replace("#", "%23")

    @staticmethod
    def _skip_reason(rep):
        if hasattr(rep, "wasxfail"):
            return "xfail: " + (rep.wasxfail or "expected failure")
        lr = rep.longrepr
        if isinstance(lr, tuple) and len(lr) == 3:
            reason = str(lr[2])
        else:
            reason = str(lr)
        if reason.startswith("Skipped: "):
            reason = reason[len("Skipped: "):]
        return reason or "skipped"

    # -- hooks
    def pytest_runtest_logreport(self, report):
        self.reports.setdefault(report.nodeid, []).append(report)

    @pytest.hookimpl(trylast=True)
    def pytest_runtest_logfinish(self, nodeid, location):
        reps = self.reports.pop(nodeid, [])
        self.count += 1
        n, name = self.count, self._clean_id(nodeid)
        failed = [r for r in reps if r.failed]
        skipped = [r for r in reps if r.skipped]
        if failed or not reps:
            whens = ",".join(r.when for r in failed) or "no report"
            self._emit(f"not ok {n} - {name} (failed in {whens})")
        elif skipped:
            self._emit(f"ok {n} - {name} # SKIP {self._skip_reason(skipped[0])}")
        else:
            self._emit(f"ok {n} - {name}")

    def pytest_collectreport(self, report):
        if report.failed:
            self.count += 1
            self._emit(f"not ok {self.count} - {self._clean_id(report.nodeid or 'collection')} "
                       "(collection error)")

    @pytest.hookimpl(trylast=True)
    def pytest_sessionfinish(self, session, exitstatus):
        for nodeid in list(self.reports):  # started but never finished (interrupted)
            self.count += 1
            self._emit(f"not ok {self.count} - {self._clean_id(nodeid)} (no result)")
        self.reports.clear()
        self._emit(f"1..{self.count}")


def pytest_configure(config):
    if not hasattr(config, "workerinput"):  # not inside an xdist worker
        config.pluginmanager.register(_TapReporter(config), "qbatch-tap")


# ------------------------------------------------------------------------------------------
# backends and contexts

ALL_BACKENDS = tuple(getattr(qbatch, "ALL_BACKENDS", ("scalar", "sse41", "avx2", "avx512", "opencl")))
SEED = 20250117

_contexts = {}


def available():
    return list(qbatch.backends())


def get_ctx(backend, accuracy="high", check_inputs=True, threads=1):
    """A cached qbatch.Context (OpenCL contexts are costly to build)."""
    key = (backend, accuracy, check_inputs, threads)
    if key not in _contexts:
        _contexts[key] = qbatch.Context(backend=backend, accuracy=accuracy, threads=threads,
                                        check_inputs=check_inputs)
    return _contexts[key]


def size_for(backend, n_cpu, n_cl=2048):
    """Element counts: OpenCL runs on PoCL's CPU device, keep it modest there."""
    return min(n_cpu, n_cl) if backend == "opencl" else n_cpu


@pytest.fixture(params=ALL_BACKENDS)
def backend(request):
    name = request.param
    if qbatch is None:
        pytest.fail(f"import qbatch failed: {_IMPORT_ERROR!r}")
    have = available()
    if name not in have:
        pytest.skip(f"backend {name} is not available here (qbatch.backends() = {have})")
    return name


@pytest.fixture
def ctx(backend):
    return get_ctx(backend)


@pytest.fixture
def rng(request):
    """numpy's default_rng with a fixed seed per test case (the same data on every run)."""
    return np.random.default_rng([SEED, zlib.crc32(request.node.name.encode())])


# ------------------------------------------------------------------------------------------
# double-precision references (inputs: the float32 arrays the library sees)

def f64(a):
    return np.asarray(a, dtype=np.float64)


def unit(q):
    q = f64(q)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def qmul(a, b):
    """Hamilton product of scalar-last quaternions, in double."""
    a, b = f64(a), f64(b)
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + bw * ax + ay * bz - az * by,
                     aw * by + bw * ay + az * bx - ax * bz,
                     aw * bz + bw * az + ax * by - ay * bx,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def qconj(q):
    q = f64(q).copy()
    q[..., :3] *= -1
    return q


def qdot(a, b):
    return np.einsum("...i,...i->...", f64(a), f64(b))


def slerp_ref(q0, q1, t, flip=False):
    """slerp in double, q0 (q0^-1 q1')^t with the power through the axis-angle (the C tests'
    oracle route); q1' = -q1 where dot < 0 (shortest arc), the other arc with flip=True."""
    a, b, t = unit(q0), unit(q1), f64(t)
    d = qdot(a, b)
    neg = (d < 0) != bool(flip)
    b = np.where(neg[..., None], -b, b)
    r = qmul(qconj(a), b)
    vn = np.linalg.norm(r[..., :3], axis=-1)
    phi = np.arctan2(vn, r[..., 3])
    k = np.where(vn > 0, phi / np.where(vn > 0, vn, 1.0), 1.0 / r[..., 3])
    s = t * k * np.sinc(t * phi / np.pi)
    e = np.concatenate([s[..., None] * r[..., :3], np.cos(t * phi)[..., None]], axis=-1)
    return qmul(a, e)


def nlerp_ref(q0, q1, t, flip=False):
    a, b, t = unit(q0), unit(q1), f64(t)
    d = qdot(a, b)
    sg = np.where((d < 0) != bool(flip), -1.0, 1.0)
    o = (1 - t)[..., None] * a + (t * sg)[..., None] * b
    return unit(o)


def either_arc(q0, q1):
    """where the library may take either arc: |dot| < 1e-6 (pyapi.md)"""
    return np.abs(qdot(unit(q0), unit(q1))) < 1e-6


def sign_align(q, ref):
    """q with each row negated where that brings it nearer ref (q and -q: the same rotation)"""
    q = f64(q)
    return np.where((qdot(q, ref) < 0)[..., None], -q, q)


def err_rows(got, ref):
    """max |got - ref| per row (last axis)"""
    return np.max(np.abs(f64(got) - f64(ref)), axis=-1)


def check_bound(err, bound, what, details=None):
    """assert max(err) <= bound, naming the worst element and its numbers on failure"""
    err = np.asarray(err, dtype=np.float64).ravel()
    if err.size == 0:
        return 0.0
    i = int(np.argmax(np.where(np.isnan(err), np.inf, err)))
    worst = float(err[i])
    extra = f"; {details(i)}" if details is not None and not worst <= bound else ""
    n_over = int(np.count_nonzero(~(err <= bound)))
    assert worst <= bound, (f"{what}: max error {worst:.3e} > bound {bound:.1e} at element {i} "
                            f"({n_over} of {err.size} over){extra}")
    return worst


# ------------------------------------------------------------------------------------------
# data

def random_unit(rng, n):
    q = rng.standard_normal((n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def random_dirs(rng, n):
    v = rng.standard_normal((n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def near_rotation(rng, q0, angle):
    """q0 (rotation by angle about a random axis), double"""
    h = f64(angle) / 2
    ax = random_dirs(rng, len(q0))
    e = np.concatenate([ax * np.sin(h)[:, None], np.cos(h)[:, None]], axis=1)
    return qmul(q0, e)


INTERP_CLASSES = ("uniform", "identical", "opposite", "near-identical", "near-opposite", "dot0",
                  "t-ends")


def gen_interp(rng, cls, n, extrap):
    """(q0, q1, t) float32 for one of INTERP_CLASSES (the C tests' classes); t uniform in
    [-1, 2] with extrap, else [0, 1); t in {0, 1} for t-ends."""
    q0 = random_unit(rng, n)
    if cls == "uniform" or cls == "t-ends":
        q1 = random_unit(rng, n)
    elif cls == "identical":
        q1 = q0.copy()
    elif cls == "opposite":
        q1 = -q0
    elif cls in ("near-identical", "near-opposite"):
        q1 = near_rotation(rng, q0, 10.0 ** rng.uniform(-7, -2, n))
        if cls == "near-opposite":
            q1 = -q1
    elif cls == "dot0":
        v = random_unit(rng, n)
        v -= qdot(v, q0)[:, None] * q0
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        eps = 10.0 ** rng.uniform(-8, -3, n) * rng.choice([-1.0, 1.0], n)
        q1 = v * np.sqrt(1 - eps * eps)[:, None] + eps[:, None] * q0
    else:
        raise ValueError(cls)
    if cls == "t-ends":
        t = rng.integers(0, 2, n).astype(np.float64)
    else:
        t = rng.uniform(-1, 2, n) if extrap else rng.uniform(0, 1, n)
    return q0.astype(np.float32), q1.astype(np.float32), t.astype(np.float32)


def quat_matrix(q):
    """rotation matrix of unit quaternions, double (row-major, active)"""
    x, y, z, w = np.moveaxis(f64(q), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


MATRIX_CLASSES = ("uniform", "identity", "half-turn", "axis-half-turn", "near-half-turn")


def special_quats(rng, cls, n):
    """unit quaternions (double) with structure, as in tests/support/qbt.c"""
    q = random_unit(rng, n)
    if cls == "identity":
        q[:] = (0, 0, 0, 1)
    elif cls in ("half-turn", "near-half-turn"):
        w = 10.0 ** rng.uniform(-6, -2, n) if cls == "near-half-turn" else np.zeros(n)
        v = random_dirs(rng, n)
        q = np.concatenate([v * np.sqrt(1 - w * w)[:, None], w[:, None]], axis=1)
    elif cls == "axis-half-turn":
        q[:] = 0
        q[np.arange(n), rng.integers(0, 3, n)] = 1
    return q


# ------------------------------------------------------------------------------------------
# the TUM format as qbatch-traj writes it (tools/qbatch-traj.c, put_num)

def put_num(v):
    """v with 9 significant digits, fixed notation for 1e-4 <= |v| < 1e9, trailing zeros
    dropped, else %.9g (qbatch-traj's put_num)"""
    v = float(v)
    if v == 0:
        return "0"
    a = abs(v)
    if not (1e-4 <= a < 1e9):
        return "%.9g" % v
    e = 0
    if a >= 1:
        while e < 8 and a >= 10.0 ** (e + 1):
            e += 1
    else:
        e = -1
        while e > -4 and a * 10.0 ** (-e) < 1:
            e -= 1
    dec = 8 - e
    m = int(a * 10.0 ** dec + 0.5)
    ip, fp = divmod(m, 10 ** dec)
    s = ("-" if v < 0 else "") + str(ip)
    if fp:
        s += "." + str(fp).rjust(dec, "0").rstrip("0")
    return s


TRAJ = os.environ.get("QBATCH_TRAJ")
