"""Speed of qbatch's Python binding against scipy.spatial.transform, and its call overhead.

    python -m qbatch.bench [--n N] [--keys K] [--repeat R] [--backend NAME]
                           [--no-check-inputs] [--json FILE] [--quick] [--check]

What it measures, in one process on one thread (qbatch.Context(threads=1), which validates
every input element as a default Context does; scipy's Rotation loops are single-threaded),
on float32 inputs drawn from numpy's default_rng with a fixed seed (random unit quaternions,
t uniform in [0, 1), points standard normal), N = 10^6 by default:

1. slerp: qbatch.slerp(q0, q1, t) on N pairs against the fastest of a few scipy expressions of
   the same element-wise slerp (scipy has none built in; each is timed, the fastest is the
   figure and is named); a pure-numpy slerp in double is shown for information. Floor 50x.
2. Slerp: qbatch.Slerp(times, keys) over K = 10^4 keys called at N sorted times, against
   scipy.spatial.transform.Slerp; both built outside the timing, the call timed. Floor 20x.
3. rotate: qbatch.rotate(q, p) on N points against Rotation.apply(p) with the Rotation built
   outside the timing (the floor's comparison, the stricter one; floor 20x), and against
   Rotation.from_quat(q).apply(p) and Rotation.from_quat(q) alone, for information.
4. overhead: the time of one 16-element qbatch.slerp and qbatch.rotate call, the timing loop's
   own cost included. Floor < 5 us.

How: every contender runs once first, as warm-up and as a check that its result agrees with
qbatch's to 1e-5 (quaternions up to sign; points relative to |p|), so no wrong code is timed.
Then R runs, each timing every contender once in turn with time.perf_counter (the 16-element
calls in batches of about 5 ms, per call), so that each run's ratio compares contenders under
the same load on a noisy machine. Reported: the median time of each contender and the median
of the per-run ratios (scipy time / qbatch time), against the floor.
"""
import argparse
import datetime
import gc
import json
import os
import platform
import statistics
import sys
import time

import numpy as np
import scipy
from scipy.spatial.transform import Rotation, Slerp

import qbatch

SEED = 20261217
TOL = 1e-5
# The library may take either arc when |dot(q0, q1)| < 1e-6; such pairs are left out of the
# check, with a margin for the float32 rounding of the dot product.
EITHER_ARC = 1e-5
SMALL = 16  # elements of an overhead call
BATCH_S = 0.005  # a batch of overhead calls lasts about this long: far above the clock's grain


class Disagree(Exception):
    pass


def unit_quats(rng, n):
    q = rng.standard_normal((n, 4))
    return (q / np.linalg.norm(q, axis=1, keepdims=True)).astype(np.float32)


def numpy_slerp(q0, q1, t):
    """slerp in float64 with numpy alone, shortest arc: the textbook formula"""
    a, b, t = q0.astype(np.float64), q1.astype(np.float64), t.astype(np.float64)[:, None]
    d = np.einsum("ij,ij->i", a, b)[:, None]
    b = np.where(d < 0, -b, b)
    theta = np.arccos(np.minimum(np.abs(d), 1.0))
    s = np.sin(theta)
    near = s < 1e-6  # the weights tend to 1 - t and t; keep the division away from 0
    s = np.where(near, 1.0, s)
    w0 = np.where(near, 1 - t, np.sin((1 - t) * theta) / s)
    w1 = np.where(near, t, np.sin(t * theta) / s)
    return w0 * a + w1 * b


def as_array(x):
    return x.as_quat() if isinstance(x, Rotation) else np.asarray(x, np.float64)


def check(what, got, want, sign=True, skip=None, scale=None):
    """Raise Disagree unless got and want agree to TOL in every component: quaternions up to
    sign, per element; scale divides each element's error (|p| for points); skip: elements
    left out"""
    got, want = as_array(got).reshape(len(want), -1), as_array(want).reshape(len(want), -1)
    err = np.abs(got - want).max(axis=1)
    if sign:
        err = np.minimum(err, np.abs(got + want).max(axis=1))
    if scale is not None:
        err = err / scale
    if skip is not None:
        err[skip] = 0
    i = int(np.argmax(err))
    if err[i] > TOL:
        raise Disagree(f"{what}: element {i} differs by {err[i]:.3g} (tolerance {TOL:g}): "
                       f"{got[i]} against {want[i]}")


def warm(contenders):
    """One call of each contender (name -> callable): the warm-up, and the results to check"""
    return {name: f() for name, f in contenders.items()}


def timed(contenders, repeat, small=False):
    """Per-run seconds per call of each contender: repeat runs, each timing every contender
    once in turn; small: each run times a batch of calls lasting about BATCH_S"""
    number = dict.fromkeys(contenders, 1)
    if small:
        for name, f in contenders.items():
            t0 = time.perf_counter()
            for _ in range(10):
                f()
            number[name] = max(1, int(BATCH_S * 10 / (time.perf_counter() - t0)))
    runs = {name: [] for name in contenders}
    gc_was_on = gc.isenabled()
    gc.disable()  # as timeit does: a collection set off by one contender is not charged to another
    try:
        for _ in range(repeat):
            for name, f in contenders.items():
                k = number[name]
                t0 = time.perf_counter()
                for _ in range(k):
                    f()
                runs[name].append((time.perf_counter() - t0) / k)
    finally:
        if gc_was_on:
            gc.enable()
    return runs


def fastest(runs, names):
    return min(names, key=lambda name: statistics.median(runs[name]))


def row(operation, ours=None, theirs=None, floor=None, note=""):
    """A result: ours, theirs: per-run seconds of qbatch and of the comparator, from the same
    runs; floor: ("x", r) for a ratio of at least r, ("us", u) for qbatch under u us"""
    r = {"operation": operation, "note": note,
         "qbatch_s": statistics.median(ours) if ours else None,
         "scipy_s": statistics.median(theirs) if theirs else None,
         "ratio": None if not (ours and theirs) else statistics.median(
             b / a for a, b in zip(ours, theirs)),
         "floor": None, "pass": None, "qbatch_runs": ours, "scipy_runs": theirs}
    if floor:
        kind, value = floor
        r["floor"] = f">= {value:g}x" if kind == "x" else f"< {value:g} us"
        r["pass"] = r["ratio"] >= value if kind == "x" else r["qbatch_s"] < value * 1e-6
    return r


# scipy has no element-wise slerp: these are ways to write one, each timed (the fastest is the
# figure). Their inputs are Rotations built outside the timing and their results Rotations, so
# only the maths is timed.
SLERP_WAYS = {
    "rotvec": "r0 * from_rotvec((r0.inv() * r1).as_rotvec() * t)",
    # Rotation's product is slow in scipy 1.10 (its two are over half of "rotvec"'s time);
    # numpy's matmul of the matrices is not
    "matrices": "from_matrix(m0 @ from_rotvec(from_matrix(m0^T @ m1).as_rotvec() * t).as_matrix()),"
                " m = r.as_matrix()",
    "Slerp": "Slerp(arange(2n), [q0[0], q1[0], q0[1], ...])(2 arange(n) + t)",
}


def slerp_ways(r0, r1, q0, q1, t):
    """SLERP_WAYS' callables"""
    n, tt = len(t), t[:, None]
    keys = Rotation.from_quat(np.stack([q0, q1], axis=1).reshape(-1, 4))
    at = 2.0 * np.arange(n) + t  # between keys 2i and 2i + 1

    def matrices():
        m0 = r0.as_matrix()
        d = Rotation.from_matrix(np.swapaxes(m0, 1, 2) @ r1.as_matrix())
        return Rotation.from_matrix(m0 @ Rotation.from_rotvec(d.as_rotvec() * tt).as_matrix())

    return {"rotvec": lambda: r0 * Rotation.from_rotvec((r0.inv() * r1).as_rotvec() * tt),
            "matrices": matrices,
            "Slerp": lambda: Slerp(np.arange(2.0 * n), keys)(at)}


def bench_slerp(ctx, rng, n, repeat, ways):
    """The slerp rows; ways: filled with each scipy way's median time, per row"""
    q0, q1, t = unit_quats(rng, n), unit_quats(rng, n), rng.random(n, dtype=np.float32)
    skip = np.abs(np.einsum("ij,ij->i", q0.astype(np.float64), q1)) < EITHER_ARC
    rows = []
    for m, label in ((n, f"slerp, {n:,} pairs"), (SMALL, f"slerp, {SMALL} pairs, per call")):
        a, b, u = q0[:m], q1[:m], t[:m]
        scipy_ways = slerp_ways(Rotation.from_quat(a), Rotation.from_quat(b), a, b, u)
        contenders = {"qbatch": lambda: qbatch.slerp(a, b, u, ctx=ctx), **scipy_ways}
        if m == n:
            contenders["numpy, double"] = lambda: numpy_slerp(a, b, u)
        out = warm(contenders)
        for name in contenders:
            check(f"slerp: {name}", out[name], out["qbatch"], skip=skip[:m])
        runs = timed(contenders, repeat if m == n else 5 * repeat, small=m < n)
        best = fastest(runs, scipy_ways)
        ways[label] = {name: statistics.median(runs[name]) for name in scipy_ways}
        floor = ("x", 50) if m == n else ("us", 5)
        rows.append(row(label, runs["qbatch"], runs[best], floor, f"scipy: {best} (below)"))
        if m == n:
            rows.append(row(f"slerp, {n:,} pairs, vs numpy in double", runs["qbatch"],
                            runs["numpy, double"], note="information: numpy_slerp(), float64"))
    return rows


def bench_keyed(ctx, rng, n, k, repeat):
    times = np.cumsum(rng.uniform(0.5, 1.5, k))  # strictly increasing, unevenly spaced
    keys = unit_quats(rng, k)
    at = np.sort(rng.uniform(times[0], times[-1], n))
    ours, theirs = qbatch.Slerp(times, keys, ctx=ctx), Slerp(times, Rotation.from_quat(keys))
    span = np.clip(np.searchsorted(times, at, side="right") - 1, 0, k - 2)
    dots = np.einsum("ij,ij->i", keys[:-1].astype(np.float64), keys[1:])
    skip = (np.abs(dots) < EITHER_ARC)[span]
    contenders = {"qbatch": lambda: ours(at), "scipy": lambda: theirs(at)}
    out = warm(contenders)
    check("Slerp: scipy", out["scipy"], out["qbatch"], skip=skip)
    runs = timed(contenders, repeat)
    return [row(f"Slerp, {k:,} keys, {n:,} times", runs["qbatch"], runs["scipy"], ("x", 20),
                "scipy: Slerp(times, keys)(at), both built outside the timing")]


def bench_rotate(ctx, rng, n, repeat):
    q, p = unit_quats(rng, n), rng.standard_normal((n, 3)).astype(np.float32)
    scale = np.maximum(1.0, np.linalg.norm(p, axis=1))
    rows = []
    for m in (n, SMALL):
        a, v = q[:m], p[:m]
        r = Rotation.from_quat(a)
        contenders = {"qbatch": lambda: qbatch.rotate(a, v, ctx=ctx), "apply": lambda: r.apply(v)}
        if m == n:
            contenders["from_quat + apply"] = lambda: Rotation.from_quat(a).apply(v)
            contenders["from_quat"] = lambda: Rotation.from_quat(a)
        out = warm(contenders)
        for name in ("apply", "from_quat + apply")[: 2 if m == n else 1]:
            check(f"rotate: scipy {name}", out[name], out["qbatch"], sign=False, scale=scale[:m])
        runs = timed(contenders, repeat if m == n else 5 * repeat, small=m < n)
        if m == n:
            rows += [row(f"rotate, {n:,} points", runs["qbatch"], runs["apply"], ("x", 20),
                         "scipy: r.apply(p), r = Rotation.from_quat(q) built outside the timing"),
                     row(f"rotate, {n:,} points, with from_quat", runs["qbatch"],
                         runs["from_quat + apply"], note="scipy: Rotation.from_quat(q).apply(p)"),
                     row("  of which Rotation.from_quat(q)", None, runs["from_quat"],
                         note="scipy's construction alone")]
        else:
            rows.append(row(f"rotate, {SMALL} points, per call", runs["qbatch"], runs["apply"],
                            ("us", 5), "scipy: r.apply(p), r built outside the timing"))
    return rows


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine(ctx):
    return {"cpu": cpu_model(), "cpus": os.cpu_count(), "qbatch": qbatch.__version__,
            "backend": ctx.backend, "accuracy": ctx.accuracy, "threads": ctx.threads,
            "check_inputs": ctx.check_inputs, "numpy": np.__version__, "scipy": scipy.__version__,
            "python": platform.python_version(),
            "date": datetime.datetime.now().isoformat(timespec="seconds")}


def seconds(s):
    if s is None:
        return "-"
    for unit, f in (("s", 1), ("ms", 1e3), ("us", 1e6)):
        if s * f >= 1:
            return f"{s * f:.3g} {unit}"
    return f"{s * 1e9:.3g} ns"


def print_row(r):
    ratio = "-" if r["ratio"] is None else f"{r['ratio']:.3g}x"
    verdict = {True: "pass", False: "FAIL", None: "-"}[r["pass"]]
    print(f"{r['operation']:<42} {seconds(r['qbatch_s']):>9} {seconds(r['scipy_s']):>9} "
          f"{ratio:>7} {r['floor'] or '-':>9} {verdict:>6}  {r['note']}", flush=True)


def arguments(argv):
    p = argparse.ArgumentParser(
        prog="python -m qbatch.bench", formatter_class=argparse.RawDescriptionHelpFormatter,
        description=__doc__.split("\n\n", 1)[0] + "\n\n" + __doc__.split("\n\n", 2)[2],
        epilog="exit status: 0; 1 when a result disagrees with scipy's (nothing wrong is\n"
               "timed) or, with --check, when a floor is missed; 2 on a bad option or an\n"
               "unavailable backend")
    p.add_argument("--n", type=int, metavar="N",
                   help="elements per call: pairs, query times, points (default 1000000)")
    p.add_argument("--keys", type=int, metavar="K",
                   help="keys of the Slerp comparison (default 10000)")
    p.add_argument("--repeat", type=int, metavar="R",
                   help="timed runs; the medians are reported (default 7)")
    p.add_argument("--backend", default="auto", choices=("auto",) + tuple(qbatch.ALL_BACKENDS),
                   help="qbatch's backend (default auto: the best CPU path, or QBATCH_BACKEND)")
    p.add_argument("--no-check-inputs", dest="check_inputs", action="store_false",
                   help="qbatch.Context(check_inputs=False): skip qbatch's validation of every "
                        "input element (default: validated, as in a default Context)")
    p.add_argument("--json", metavar="FILE",
                   help="also write the results, each run's times included, as JSON")
    p.add_argument("--quick", action="store_true",
                   help="a smoke test: N = 10000, K = 100, R = 3, a couple of seconds "
                        "(options given win)")
    p.add_argument("--check", action="store_true", help="exit 1 when a floor is missed")
    a = p.parse_args(argv)
    for name, full, quick in (("n", 10**6, 10**4), ("keys", 10**4, 100), ("repeat", 7, 3)):
        if getattr(a, name) is None:
            setattr(a, name, quick if a.quick else full)
    if a.n < SMALL or a.keys < 2 or a.repeat < 1:
        p.error(f"need --n >= {SMALL}, --keys >= 2 and --repeat >= 1")
    return a


def main(argv=None):
    a = arguments(argv)
    try:
        ctx = qbatch.Context(backend=a.backend, threads=1, check_inputs=a.check_inputs)
    except qbatch.UnavailableError as e:
        print(f"python -m qbatch.bench: backend {a.backend}: {e}", file=sys.stderr)
        return 2
    m = machine(ctx)
    print(f"machine: {m['cpu']} ({m['cpus']} CPUs); qbatch {m['qbatch']}, backend {m['backend']}, "
          f"accuracy {m['accuracy']}, threads {m['threads']}, check_inputs {m['check_inputs']}; "
          f"numpy {m['numpy']}, scipy {m['scipy']}, python {m['python']}; {m['date']}")
    print(f"float32 inputs, seed {SEED}; median of {a.repeat} runs (per-call rows: {5 * a.repeat} "
          f"batches); ratio = scipy / qbatch, per run\n")
    print(f"{'operation':<42} {'qbatch':>9} {'scipy':>9} {'ratio':>7} {'floor':>9} {'result':>6}")
    rng = np.random.default_rng(SEED)
    rows, ways = [], {}
    try:
        for bench in (lambda: bench_slerp(ctx, rng, a.n, a.repeat, ways),
                      lambda: bench_keyed(ctx, rng, a.n, a.keys, a.repeat),
                      lambda: bench_rotate(ctx, rng, a.n, a.repeat)):
            for r in bench():
                print_row(r)
                rows.append(r)
    except Disagree as e:
        print(f"python -m qbatch.bench: results disagree, so not timed: {e}", file=sys.stderr)
        return 1
    print("\nscipy's slerp expressions, median times (the fastest is the figure):")
    for label, times in ways.items():
        print(f"  {label}: " + ", ".join(f"{name} {seconds(s)}" for name, s in times.items()))
    for name, expression in SLERP_WAYS.items():
        print(f"  {name + ':':<9} {expression}")
    if a.json:
        with open(a.json, "w") as f:
            options = {"n": a.n, "keys": a.keys, "repeat": a.repeat,
                       "check_inputs": a.check_inputs, "seed": SEED}
            json.dump({"machine": m, "options": options, "rows": rows,
                       "scipy_slerp_medians": ways, "scipy_slerp_expressions": SLERP_WAYS},
                      f, indent=1)
            f.write("\n")
    missed = [r["operation"] for r in rows if r["pass"] is False]
    if missed:
        print(f"\nfloor missed: {'; '.join(missed)}")
    return 1 if missed and a.check else 0


if __name__ == "__main__":
    sys.exit(main())
