"""qbatch.read_tum / qbatch.write_tum (TUM RGB-D trajectories, the format qbatch-traj reads and
writes: 'timestamp tx ty tz qx qy qz qw', '#' comments, stamps with >= 6 decimals, 9
significant digits per field) and the round trip against qbatch-traj: the same resampling in
Python (qbatch.Slerp for the rotations, np.interp for the positions) written with write_tum
gives qbatch-traj's output line by line."""
import os
import re
import subprocess

import numpy as np
import pytest

import qbatch
from conftest import TRAJ, f64, qmul, random_dirs, random_unit, put_num

HEADER = "# timestamp tx ty tz qx qy qz qw"


def _poses(rng, n, t0=1305031102.175304):
    """n poses: 6-decimal epoch stamps (microsecond steps), positions of every magnitude,
    unit quaternions (double)"""
    steps = rng.integers(1000, 40000, n - 1)
    times = np.array([float("%.6f" % (t0 + u * 1e-6)) for u in np.concatenate([[0], np.cumsum(steps)])])
    pos = rng.standard_normal((n, 3)) * 10.0 ** rng.uniform(-6, 10, (n, 1))
    pos[::17] = 0
    q = random_unit(rng, n)
    return times, pos, q


def _read_lines(path):
    with open(path, "rb") as f:
        return f.read().decode().splitlines()


# ---- round trips ----------------------------------------------------------------------------

def test_write_read_round_trip(tmp_path, rng):
    n = 1000
    times, pos, q = _poses(rng, n)
    p = str(tmp_path / "a.tum")
    assert qbatch.write_tum(p, times, pos, q) is None
    t2, p2, q2 = qbatch.read_tum(p)
    assert t2.dtype == p2.dtype == q2.dtype == np.float64
    assert t2.shape == (n,) and p2.shape == (n, 3) and q2.shape == (n, 4)
    np.testing.assert_array_equal(t2, times)  # stamps read back as the same double
    # 9 significant digits: within half a unit of the 9th
    rel = np.abs(p2 - pos) / np.where(pos == 0, 1, np.abs(pos))
    assert np.all(rel <= 5.000001e-9), f"positions: max relative error {rel.max():.3e}"
    assert np.all(p2[pos == 0] == 0)
    np.testing.assert_allclose(np.linalg.norm(q2, axis=1), 1, atol=1e-15)
    assert np.max(np.abs(q2 - q)) <= 1e-8, f"quaternions: {np.max(np.abs(q2 - q)):.3e}"


def test_write_read_float32_values_exact(tmp_path, rng):
    """float32 values survive 9 significant digits exactly"""
    n = 500
    times, pos, q = _poses(rng, n)
    pos = pos.astype(np.float32)
    p = str(tmp_path / "b.tum")
    qbatch.write_tum(p, times, pos, q.astype(np.float32))
    t2, p2, q2 = qbatch.read_tum(p)
    np.testing.assert_array_equal(t2, times)
    np.testing.assert_array_equal(p2.astype(np.float32), pos)


def test_arbitrary_stamps_round_trip(tmp_path, rng):
    """stamps that are not 6-decimal numbers still read back as the same double (more
    decimals, or %.17g), and small stamps too"""
    n = 300
    times = np.sort(np.concatenate([1.3e9 + rng.uniform(0, 100, n // 2), rng.uniform(0, 1e-3, n // 2)]))
    times = np.unique(times)
    pos = rng.standard_normal((len(times), 3))
    q = random_unit(rng, len(times))
    p = str(tmp_path / "c.tum")
    qbatch.write_tum(p, times, pos, q)
    t2, _, _ = qbatch.read_tum(p)
    np.testing.assert_array_equal(t2, times)
    for line in _read_lines(p)[1:]:
        stamp = line.split()[0]
        if "e" not in stamp.lower():
            assert len(stamp.split(".")[1]) >= 6, stamp


def _byte_diff(a_path, b_path, skip_header=False):
    """None when equal, else a description: how many lines differ, in which columns, by how
    many units of the 9th significant digit"""
    a, b = open(a_path, "rb").read(), open(b_path, "rb").read()
    if a == b:
        return None
    la, lb = a.decode().splitlines(), b.decode().splitlines()
    first_line = 1
    if skip_header:
        la, lb, first_line = la[1:], lb[1:], 2
        if la == lb:
            return None
    if len(la) != len(lb):
        return f"{len(la)} lines against {len(lb)}"
    cols, ulps, first = np.zeros(8, int), 0.0, None
    nlines = 0
    for i, (x, y) in enumerate(zip(la, lb)):
        if x == y:
            continue
        nlines += 1
        first = first or (i + first_line, x, y)
        fx, fy = x.split(), y.split()
        for c, (u, v) in enumerate(zip(fx, fy)):
            if u != v:
                cols[min(c, 7)] += 1
                if c >= 1:
                    vu, vv = float(u), float(v)
                    unit = 10.0 ** (np.floor(np.log10(abs(vu))) - 8) if vu else 1e-300
                    ulps = max(ulps, abs(vu - vv) / unit)
    return (f"{nlines} of {len(la)} lines differ; differing fields per column "
            f"(t, x, y, z, qx, qy, qz, qw): {cols.tolist()}; up to {ulps:.0f} units of the 9th "
            f"significant digit; first: line {first[0]}: {first[1]!r} -> {first[2]!r}")


def test_write_read_write_bytes(tmp_path, rng):
    times, pos, q = _poses(rng, 800)
    a, b = str(tmp_path / "a.tum"), str(tmp_path / "b.tum")
    qbatch.write_tum(a, times, pos, q)
    qbatch.write_tum(b, *qbatch.read_tum(a))
    d = _byte_diff(a, b)
    assert d is None, d


def _format_like_traj(times, pos, q):
    return "".join("%.6f %s\n" % (t, " ".join(put_num(v) for v in list(p) + list(r)))
                   for t, p, r in zip(times, pos, q))


def test_format(tmp_path, rng):
    """the header, stamps with >= 6 decimals, 9 significant digits (qbatch-traj's put_num)"""
    times, pos, q = _poses(rng, 300)
    p = str(tmp_path / "f.tum")
    qbatch.write_tum(p, times, pos, q)
    lines = _read_lines(p)
    assert lines[0].startswith(HEADER), lines[0]
    assert all(not l.startswith("#") for l in lines[1:])
    assert len(lines) == 301
    expect = _format_like_traj(times, pos, q).splitlines()
    diff = [(a, b) for a, b in zip(lines[1:], expect) if a != b]
    assert not diff, f"{len(diff)} lines differ from qbatch-traj's format, e.g. {diff[:3]}"


def test_read_write_traj_format_bytes(tmp_path, rng):
    """a file in qbatch-traj's output format (6-decimal stamps, float32 quaternions at 9
    significant digits, the header write_tum writes) reads and writes back byte for byte"""
    times, pos, q = _poses(rng, 1000)
    q32 = q.astype(np.float32)
    h = str(tmp_path / "h.tum")
    qbatch.write_tum(h, times[:2], pos[:2], q[:2])
    header = _read_lines(h)[0]
    src = str(tmp_path / "in.tum")
    body = _format_like_traj(times, pos.astype(np.float32), q32)
    with open(src, "w") as f:
        f.write(header + "\n" + body)
    out = str(tmp_path / "out.tum")
    qbatch.write_tum(out, *qbatch.read_tum(src))
    d = _byte_diff(src, out)
    assert d is None, d


def test_comments_blank_lines_crlf_tabs(tmp_path):
    p = str(tmp_path / "c.tum")
    with open(p, "wb") as f:
        f.write(b"# a comment\n\n   \n1.5 1 2 3 0 0 0 1\r\n  # indented comment\n"
                b"2.25\t-1\t0.5\t0\t0\t0\t0.6\t0.8\n3 0 0 0 0 0 1 0")  # no final newline
    t, pos, q = qbatch.read_tum(p)
    np.testing.assert_array_equal(t, [1.5, 2.25, 3])
    np.testing.assert_array_equal(pos, [[1, 2, 3], [-1, 0.5, 0], [0, 0, 0]])
    np.testing.assert_allclose(q, [[0, 0, 0, 1], [0, 0, 0.6, 0.8], [0, 0, 1, 0]], atol=1e-16)


def test_near_unit_quaternion_kept_as_written(tmp_path):
    """within 1e-3 of unit length: returned as written (no warning), so that write_tum gives
    the file back; qbatch.Slerp normalises its keys; beyond 1e-3: ValueError naming the line"""
    import warnings
    p = str(tmp_path / "n.tum")
    with open(p, "w") as f:
        f.write("1.000000 0 0 0 0 0 0 1.0005\n2.000000 0 0 0 0.6 0 0 0.8\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        t, pos, q = qbatch.read_tum(p)
    np.testing.assert_array_equal(q[0], [0, 0, 0, 1.0005])
    np.testing.assert_allclose(qbatch.Slerp(t, q).quats[0], [0, 0, 0, 1], atol=1e-7)
    out = str(tmp_path / "o.tum")
    qbatch.write_tum(out, t, pos, q, header=None)
    assert open(out).read() == open(p).read()
    with open(p, "w") as f:
        f.write("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1.0011\n")
    with pytest.raises(ValueError, match=f"{p}:2"):
        qbatch.read_tum(p)


def test_empty_file(tmp_path):
    p = str(tmp_path / "e.tum")
    with open(p, "w") as f:
        f.write("# only a comment\n")
    try:
        t, pos, q = qbatch.read_tum(p)
    except ValueError as e:  # "no poses" is a fair answer too
        assert p in str(e)
        return
    assert t.shape == (0,) and pos.shape == (0, 3) and q.shape == (0, 4)


# ---- errors ---------------------------------------------------------------------------------

GOOD = ["# header", "1.000000 0 0 0 0 0 0 1", "2.000000 1 1 1 0 0 0 1"]
BAD_LINES = {
    "seven fields": "3.000000 1 2 3 0 0 0",
    "junk field": "3.000000 1 2 3 0 0 x 1",
    "junk after": "3.000000 1 2 3 0 0 0 1 extra",
    "no number": "hello world",
    "nan": "3.000000 1 nan 3 0 0 0 1",
    "inf": "3.000000 1 2 3 0 0 inf 1",
    "not increasing": "2.000000 1 2 3 0 0 0 1",
    "going back": "1.500000 1 2 3 0 0 0 1",
    "non-unit": "3.000000 1 2 3 0 0 0 1.1",
    "zero quaternion": "3.000000 1 2 3 0 0 0 0",
}


@pytest.mark.parametrize("case", list(BAD_LINES))
def test_read_errors_name_path_and_line(tmp_path, case):
    p = str(tmp_path / "bad file.tum")
    with open(p, "w") as f:
        f.write("\n".join(GOOD + ["", BAD_LINES[case], "4.000000 0 0 0 0 0 0 1"]) + "\n")
    with pytest.raises(ValueError) as ei:
        qbatch.read_tum(p)
    msg = str(ei.value)
    assert p in msg, f"path not in: {msg}"
    assert re.search(r"(?<![\d.])5(?![\d.])", msg.replace(p, "")), f"line 5 not in: {msg}"


def test_read_missing_file(tmp_path):
    p = str(tmp_path / "nope" / "missing.tum")
    with pytest.raises(OSError) as ei:
        qbatch.read_tum(p)
    assert isinstance(ei.value, FileNotFoundError) or "missing.tum" in str(ei.value)


def test_read_directory(tmp_path):
    with pytest.raises(OSError):
        qbatch.read_tum(str(tmp_path))


def test_write_errors(tmp_path, rng):
    times, pos, q = _poses(rng, 10)
    p = str(tmp_path / "w.tum")
    for args in ((times[:9], pos, q), (times, pos[:, :2], q), (times, pos, q[:, :3]), (times, pos, q[:9])):
        with pytest.raises(ValueError):
            qbatch.write_tum(p, *args)
        assert not os.path.exists(p)
    with pytest.raises(OSError):
        qbatch.write_tum(str(tmp_path / "no dir" / "w.tum"), times, pos, q)


# ---- against qbatch-traj ----------------------------------------------------------------------

def _traj():
    if not TRAJ:
        pytest.skip("QBATCH_TRAJ is not set")
    if not os.access(TRAJ, os.X_OK):
        pytest.skip(f"QBATCH_TRAJ={TRAJ} is not an executable")
    return TRAJ


def _constant_rate_trajectory(rng, n, t0=1305031102.175304):
    """a constant angular velocity (1.7 rad/s about a fixed axis) and a helix, stamps 10-40 ms
    apart on the microsecond grid, written with 6 decimals; some quaternions negated"""
    steps = rng.integers(10000, 40000, n - 1)
    us = np.concatenate([[0], np.cumsum(steps)])
    times = np.array([float("%.6f" % (t0 + u * 1e-6)) for u in us])
    rel = us * 1e-6
    axis = random_dirs(rng, 1)[0]
    h = 1.7 * rel / 2
    q = qmul(random_unit(rng, 1)[0], np.concatenate([np.outer(np.sin(h), axis), np.cos(h)[:, None]], 1))
    q *= rng.choice([-1.0, 1.0], n, p=[0.2, 0.8])[:, None]
    pos = np.stack([2 * np.cos(rel), 2 * np.sin(rel), 0.3 * rel + 10], axis=1)
    lines = ["# timestamp tx ty tz qx qy qz qw (test input)"]
    lines += ["%.6f %s" % (t, " ".join("%.9f" % v for v in list(p) + list(r)))
              for t, p, r in zip(times, pos, q)]
    return times, us, "\n".join(lines) + "\n"


def _compare_to_traj(out_lines, py_lines):
    """line by line: stamps as text, positions exactly or within 1e-6, quaternions up to sign
    exactly or within 1e-6; returns counts for the report"""
    assert len(out_lines) == len(py_lines), (len(out_lines), len(py_lines))
    stats = {"lines": 0, "identical": 0, "negated": 0, "pos_max": 0.0, "quat_max": 0.0}
    bad = []
    for i, (a, b) in enumerate(zip(out_lines, py_lines)):
        stats["lines"] += 1
        if a == b:
            stats["identical"] += 1
            continue
        fa, fb = a.split(), b.split()
        if fa[0] != fb[0] or len(fa) != 8 or len(fb) != 8:
            bad.append((i, a, b))
            continue
        va, vb = np.array(fa[1:], float), np.array(fb[1:], float)
        dp = float(np.max(np.abs(va[:3] - vb[:3])))
        dq = min(float(np.max(np.abs(va[3:] - vb[3:]))), float(np.max(np.abs(va[3:] + vb[3:]))))
        if float(np.max(np.abs(va[3:] + vb[3:]))) == dq and dq < 1e-6:
            stats["negated"] += 1
        stats["pos_max"] = max(stats["pos_max"], dp)
        stats["quat_max"] = max(stats["quat_max"], dq)
        if dp > 1e-6 or dq > 1e-6:
            bad.append((i, a, b))
    assert not bad, f"{len(bad)} lines differ beyond 1e-6: {bad[:3]}; {stats}"
    return stats


def _python_resample(in_path, query):
    times, pos, quats = qbatch.read_tum(in_path)
    s = qbatch.Slerp(times, quats)
    qo = s(query)
    po = np.stack([np.interp(query, times, pos[:, c]) for c in range(3)], axis=1)
    return po, qo


def test_traj_round_trip_sorted(tmp_path, rng):
    traj = _traj()
    n = 3000
    times, us, text = _constant_rate_trajectory(rng, n)
    src, qf, out, py = (str(tmp_path / x) for x in ("in.tum", "q.txt", "out.tum", "py.tum"))
    with open(src, "w") as f:
        f.write(text)
    # queries: both ends, a few hundred keys exactly, the rest on the microsecond grid
    qus = np.unique(np.concatenate([[us[0], us[-1]], rng.choice(us, 300),
                                    rng.integers(us[0], us[-1] + 1, 4000)]))
    stamps = ["%.6f" % (1305031102.175304 + u * 1e-6) for u in qus]
    query = np.array([float(s) for s in stamps])
    with open(qf, "w") as f:
        f.write("\n".join(stamps) + "\n")
    r = subprocess.run([traj, src, "--at", qf, "-o", out], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    po, qo = _python_resample(src, query)
    qbatch.write_tum(py, query, po, qo)
    a, b = _read_lines(out), _read_lines(py)
    assert a[0].startswith(HEADER) and b[0].startswith(HEADER)
    assert [l.split()[0] for l in b[1:]] == stamps, "write_tum's stamps differ from the query text"
    _compare_to_traj(a[1:], b[1:])


def test_traj_round_trip_unsorted(tmp_path, rng):
    """unsorted --at times (qbatch-traj's binary search) against Slerp on the same order"""
    traj = _traj()
    n = 1000
    times, us, text = _constant_rate_trajectory(rng, n)
    src, qf, out = (str(tmp_path / x) for x in ("in.tum", "q.txt", "out.tum"))
    with open(src, "w") as f:
        f.write(text)
    qus = rng.permutation(np.concatenate([[us[0], us[-1]], rng.integers(us[0], us[-1] + 1, 2000)]))
    stamps = ["%.6f" % (1305031102.175304 + u * 1e-6) for u in qus]
    query = np.array([float(s) for s in stamps])
    with open(qf, "w") as f:
        f.write("\n".join(stamps) + "\n")
    r = subprocess.run([traj, src, "--at", qf, "-o", out], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    po, qo = _python_resample(src, query)
    py_lines = ["%s %s" % (s, " ".join(put_num(v) for v in list(p) + list(q)))
                for s, p, q in zip(stamps, po, f64(qo))]
    _compare_to_traj(_read_lines(out)[1:], py_lines)


def test_traj_output_reads_back(tmp_path, rng):
    """qbatch-traj's output through read_tum and write_tum: the lines after the header come
    back byte for byte"""
    traj = _traj()
    times, us, text = _constant_rate_trajectory(rng, 500)
    src, out, again = (str(tmp_path / x) for x in ("in.tum", "out.tum", "again.tum"))
    with open(src, "w") as f:
        f.write(text)
    r = subprocess.run([traj, src, "--rate", "97", "-o", out], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    qbatch.write_tum(again, *qbatch.read_tum(out))
    d = _byte_diff(out, again, skip_header=True)
    assert d is None, d
