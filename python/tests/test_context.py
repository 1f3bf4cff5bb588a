"""The module and qbatch.Context: version, backend names and availability, resolution of
"auto" (and QBATCH_BACKEND), unavailable and unknown backends, accuracy and threads options,
the per-call accuracy override, bit-identical results whatever the thread count."""
import os
import subprocess
import sys

import numpy as np
import pytest

import qbatch
from conftest import ALL_BACKENDS, gen_interp, get_ctx, random_unit

CPU_ORDER = ("avx512", "avx2", "sse41", "scalar")


def test_version():
    assert qbatch.__version__ == "0.1.0"


def test_all_backends():
    assert qbatch.ALL_BACKENDS == ("scalar", "sse41", "avx2", "avx512", "opencl")
    assert ALL_BACKENDS == qbatch.ALL_BACKENDS


def test_backends_list():
    b = qbatch.backends()
    assert isinstance(b, list) and all(isinstance(x, str) for x in b)
    assert "scalar" in b
    assert set(b) <= set(qbatch.ALL_BACKENDS) and len(set(b)) == len(b)
    cpu = [x for x in b if x != "opencl"]
    assert cpu == [x for x in CPU_ORDER if x in cpu], f"not best CPU first: {b}"
    if "opencl" in b:
        assert b[-1] == "opencl", b


def test_exceptions():
    assert issubclass(qbatch.UnavailableError, RuntimeError)
    assert issubclass(qbatch.Error, RuntimeError)


def test_default_context():
    c = qbatch.Context()
    assert c.accuracy == "high" and c.threads == 1 and c.check_inputs is True
    env = os.environ.get("QBATCH_BACKEND")
    if env and env != "auto":
        assert c.backend == env
    else:
        assert c.backend == qbatch.backends()[0]
    assert repr(c).startswith("qbatch.Context(")


def test_context_per_backend(backend):
    c = get_ctx(backend)
    assert c.backend == backend and isinstance(c.backend, str)
    assert c.accuracy == "high"
    f = qbatch.Context(backend=backend, accuracy="fast", check_inputs=False)
    assert f.accuracy == "fast" and f.check_inputs is False and f.backend == backend


def test_unavailable_backends():
    missing = [b for b in qbatch.ALL_BACKENDS if b not in qbatch.backends()]
    if not missing:
        pytest.skip("every backend is available here")
    for b in missing:
        with pytest.raises(qbatch.UnavailableError) as ei:
            qbatch.Context(backend=b)
        assert str(ei.value).strip(), f"{b}: no reason given"


@pytest.mark.parametrize("name", ["frobnicate", "", "AVX2x", "sse4.1"])
def test_unknown_backend_name(name):
    with pytest.raises(ValueError) as ei:
        qbatch.Context(backend=name)
    assert not isinstance(ei.value, qbatch.UnavailableError)
    if name:
        assert name in str(ei.value), str(ei.value)


@pytest.mark.parametrize("kw", [{"accuracy": "medium"}, {"accuracy": ""}, {"threads": -2},
                                {"threads": -100}])
def test_bad_options(kw):
    with pytest.raises(ValueError):
        qbatch.Context(**kw)


def test_threads_option():
    assert qbatch.Context(threads=0).threads >= 1
    assert qbatch.Context(threads=-1).threads >= 1
    assert qbatch.Context(threads=2).threads == 2


def test_env_backend_override():
    """QBATCH_BACKEND picks the backend of "auto" (and of the module's default context)"""
    env = dict(os.environ, QBATCH_BACKEND="scalar")
    code = ("import qbatch, numpy as np\n"
            "print(qbatch.Context().backend, qbatch.Context(backend='auto').backend,"
            " qbatch.Context(backend='sse41').backend if 'sse41' in qbatch.backends() else 'sse41')\n")
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       timeout=60)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["scalar", "scalar", "sse41"], p.stdout


def test_accuracy_override(backend, rng):
    """accuracy= per call: 'fast' on a HIGH context gives the FAST context's bits and the other
    way round; the context keeps its own setting"""
    q0, q1, t = gen_interp(rng, "uniform", 3000, extrap=False)
    hi, fa = get_ctx(backend), get_ctx(backend, accuracy="fast")
    for fn in (qbatch.slerp, qbatch.nlerp):
        h, f = fn(q0, q1, t, ctx=hi), fn(q0, q1, t, ctx=fa)
        np.testing.assert_array_equal(fn(q0, q1, t, ctx=hi, accuracy="fast"), f)
        np.testing.assert_array_equal(fn(q0, q1, t, ctx=fa, accuracy="high"), h)
        np.testing.assert_array_equal(fn(q0, q1, t, ctx=hi, accuracy=None), h)
    assert hi.accuracy == "high" and fa.accuracy == "fast"


def test_thread_count_bit_identical(backend, rng):
    """results do not depend on the thread count (qbatch.h); big enough to be split"""
    if backend == "opencl":
        n = 4096
    else:
        n = 300_000
    q0, q1, t = gen_interp(rng, "uniform", n, extrap=True)
    q = random_unit(rng, n).astype(np.float32)
    p = rng.standard_normal((n, 3)).astype(np.float32)
    one = get_ctx(backend)
    two = get_ctx(backend, threads=2)
    np.testing.assert_array_equal(qbatch.slerp(q0, q1, t, ctx=two), qbatch.slerp(q0, q1, t, ctx=one))
    np.testing.assert_array_equal(qbatch.rotate(q, p, ctx=two), qbatch.rotate(q, p, ctx=one))


def test_readme_example(tmp_path, monkeypatch):
    """README.md's Python example runs as written (in a scratch directory)"""
    import os
    import re
    readme = os.path.join(os.path.dirname(__file__), "..", "..", "README.md")
    with open(readme) as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), re.S)
    assert blocks, "README.md has no python example"
    monkeypatch.chdir(tmp_path)
    scope = {}
    exec(compile(blocks[0], "README.md", "exec"), scope)
    assert scope["poses"].shape == (500, 4) and scope["q"].shape == (11, 4)
    np.testing.assert_array_equal(scope["t"], scope["stamps"])
