"""The TAP lines of conftest.py, as tests/count_results.py counts them: a pytest run in a
subprocess over a sample of outcomes (pass, fail, skip, skip in a fixture, error in setup,
error in teardown, a collection error, a '#' in a test id), its stdout read with the
counter's own code."""
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
COUNTER = os.path.join(HERE, "..", "..", "tests", "count_results.py")
TAP = re.compile(r"^(ok|not ok)\b[^#]*(#\s*(SKIP|TODO)\b)?", re.I)

SAMPLE = '''
import pytest

@pytest.fixture
def skipping():
    pytest.skip("no such device")

@pytest.fixture
def broken_setup():
    raise RuntimeError("setup failed")

@pytest.fixture
def broken_teardown():
    yield 1
    raise RuntimeError("teardown failed")

def test_pass():
    print("ok this line is captured, not TAP")

def test_fail():
    assert 1 == 2

def test_skip():
    pytest.skip("skipped on purpose")

def test_skip_in_fixture(skipping):
    pass

def test_setup_error(broken_setup):
    pass

def test_teardown_error(broken_teardown):
    pass

@pytest.mark.parametrize("x", ["a#b"])
def test_hash_in_id(x):
    pass
'''


def _counter():
    if not os.path.exists(COUNTER):
        pytest.skip(f"{COUNTER} is not here")
    spec = importlib.util.spec_from_file_location("count_results", COUNTER)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _run(directory):
    shutil.copy(os.path.join(HERE, "conftest.py"), directory / "conftest.py")
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    p = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(directory)],
                       cwd=str(directory), env=env, capture_output=True, text=True, timeout=120)
    lines = p.stdout.splitlines()
    tap = [l for l in lines if TAP.match(l)]
    plan = [l for l in lines if re.match(r"^1\.\.\d+$", l)]
    assert plan == [f"1..{len(tap)}"], p.stdout
    numbers = [int(re.match(r"^(?:ok|not ok) (\d+)", l).group(1)) for l in tap]
    assert numbers == list(range(1, len(tap) + 1)), tap
    return p, tap


def _counted(counter, directory, p):
    """what count_results.py makes of the output, from a meson test log line"""
    log = directory / "meson-logs"
    log.mkdir()
    (log / "testlog.json").write_text(json.dumps({"name": "python", "stdout": p.stdout,
                                                  "result": "FAIL" if p.returncode else "OK",
                                                  "returncode": p.returncode}) + "\n")
    passed, failed, skipped, _ = counter.count(str(log / "testlog.json"))
    return passed, failed, skipped


def test_tap_lines(tmp_path):
    counter = _counter()
    (tmp_path / "test_sample.py").write_text(SAMPLE)
    p, tap = _run(tmp_path)
    assert len(tap) == 7, p.stdout
    by = {re.sub(r"^(ok|not ok) \d+ - ", "", l).split(" ")[0]: l for l in tap}

    def line(name):
        hits = [l for k, l in by.items() if k.endswith(name)]
        assert len(hits) == 1, (name, tap)
        return hits[0]

    assert line("test_pass").startswith("ok ") and "#" not in line("test_pass")
    assert line("test_fail").startswith("not ok ")
    assert re.search(r"^ok .*# SKIP skipped on purpose$", line("::test_skip"))
    assert re.search(r"^ok .*# SKIP no such device$", line("test_skip_in_fixture"))
    assert line("test_setup_error").startswith("not ok ")
    assert line("test_teardown_error").startswith("not ok ")
    assert line("test_hash_in_id[a%23b]").startswith("ok ") and "# SKIP" not in line("test_hash_in_id[a%23b]")
    assert _counted(counter, tmp_path, p) == (2, 3, 2), p.stdout


def test_tap_collection_error(tmp_path):
    """a module that fails to import: pytest stops before running anything; that is one
    'not ok' (and the run fails)"""
    counter = _counter()
    (tmp_path / "test_fine.py").write_text("def test_a():\n    pass\n")
    (tmp_path / "test_broken.py").write_text("import no_such_module_qbatch\n")
    p, tap = _run(tmp_path)
    assert p.returncode != 0
    assert any(l.startswith("not ok ") and "test_broken.py" in l for l in tap), p.stdout
    passed, failed, skipped = _counted(counter, tmp_path, p)
    assert failed >= 1, p.stdout
