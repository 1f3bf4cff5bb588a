#!/usr/bin/env python3
"""qbatch-bench command-line tests (TAP): option parsing, every report format (the JSON
checked against the fields Google Benchmark's compare.py reads), the --compare exit status,
bad input, --plot, calibration and busy samples, --ab. Tiny sizes and times only; no timing
thresholds (--ab's verdicts are statistical: see there).

usage: test_bench.py PATH/TO/qbatch-bench [PATH/TO/BUILD-DIRECTORY]
"""
import csv
import io
import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time

BENCH = sys.argv[1] if len(sys.argv) > 1 else "qbatch-bench"
# the meson build directory (for --ab BUILD BUILD): given, or the one the binary sits in
BUILD = sys.argv[2] if len(sys.argv) > 2 else os.path.dirname(os.path.dirname(os.path.abspath(BENCH)))
FAST = ["--min-time", "0.002", "--repeat", "2", "--no-roof", "--no-compare", "--no-progress"]
results = []


def run(args, env=None):
    e = dict(os.environ)
    e.update(env or {})
    p = subprocess.run([BENCH] + args, capture_output=True, text=True, env=e, timeout=120)
    return p.returncode, p.stdout, p.stderr


def check(name, cond, detail=""):
    results.append((name, bool(cond), detail))


def bad(name, args, *needles):
    """exit status 2, the message names the argument (and the choices), nothing written"""
    tmp = tempfile.mkdtemp()
    out = os.path.join(tmp, "report.txt")
    plot = os.path.join(tmp, "plots")
    rc, so, se = run(["--out", out, "--plot", plot] + args)
    ok = rc == 2 and all(n in se for n in needles) and not os.path.exists(out) and not os.path.exists(plot)
    check("bad input: " + name, ok, "rc=%d stderr=%r" % (rc, se[:300]))
    shutil.rmtree(tmp)


# ---- help, list, version ------------------------------------------------------------------
rc, so, se = run(["--help"])
check("--help exits 0 and shows usage and every option", rc == 0 and "usage: qbatch-bench" in so and
      all(o in so for o in ["--suite", "--op", "--backend", "--n", "--threads", "--accuracy", "--min-time",
                             "--repeat", "--seed", "--align", "--format", "--out", "--plot", "--compare", "--ab",
                             "--ab-pairs", "--ab-time", "--ab-wait"]))
rc, so, se = run(["--list"])
check("--list exits 0 and lists operations and backends", rc == 0 and "slerp" in so and "scalar" in so)
unavailable = [l.split()[0] for l in so.splitlines() if "unavailable:" in l]

# ---- --align and the ISA floor ----------------------------------------------------------------
simd = [b for b in ("sse41", "avx2", "avx512") if b not in unavailable]
rc, so, se = run(["--op", "rotate", "--backend", ",".join(simd) or "scalar", "--n", "4096", "--threads", "1",
                  "--min-time", "0.01", "--repeat", "3", "--no-roof", "--no-compare", "--align", "16"])
check("--align 16: exit 0, the header says 16-byte aligned", rc == 0 and "arrays 16-byte aligned" in so, se[:300])
if len(simd) >= 2:
    check("two or more SIMD backends: the ISA floor check is printed (PASS or the rows that miss it)",
          rc == 0 and "ISA floor" in so and ("PASS" in so or "miss it" in so), so[-600:])
else:
    check("the ISA floor check # SKIP fewer than two SIMD backends here", True)

# ---- Google Benchmark's flags -----------------------------------------------------------------
rc, so, se = run(["--benchmark_filter=rotate/avx2|rotate/sse41", "--benchmark_repetitions=3",
                  "--benchmark_min_time=0.01s", "--benchmark_format=console", "--n", "4096", "--threads", "1",
                  "--no-roof", "--no-compare"])
rows = [l.split()[0] + "/" + l.split()[2] for l in so.splitlines() if l.startswith("rotate ")]
check("--benchmark_filter, _repetitions, _min_time, _format: aliases of the native options",
      rc == 0 and "repeat 3" in so and "min-time 0.01" in so and rows and
      all(r.split("/")[1] in ("avx2", "sse41") for r in rows), so[-500:] + se[-300:])

# ---- bad input ------------------------------------------------------------------------------
bad("unknown option", ["--frobnicate"], "--frobnicate", "valid options")
bad("option without its value", ["--n"], "--n", "needs a value")
bad("bad number", ["--n", "12x"], "12x", "positive integer")
bad("zero size", ["--n", "0"], "'0'")
bad("negative min-time", ["--min-time", "-1"], "-1", "--min-time")
bad("bad repeat", ["--repeat", "zero"], "zero", "--repeat")
bad("unknown backend", ["--backend", "avx1024"], "avx1024", "valid backends", "avx512")
bad("unknown operation", ["--op", "slurp"], "slurp", "valid operations", "slerp")
bad("unknown suite", ["--suite", "huge"], "huge", "valid suites", "quick")
bad("unknown format", ["--format", "xml"], "xml", "valid formats", "json")
bad("unknown accuracy", ["--accuracy", "medium"], "medium", "valid accuracies", "high")
bad("empty list item", ["--op", "slerp,,rotate"], "slerp,,rotate")
bad("bad thread count", ["--threads", "many"], "many", "all")
bad("bad alignment", ["--align", "12"], "12", "--align")
bad("bad --benchmark_filter", ["--benchmark_filter", "slerp("], "slerp(", "--benchmark_filter")
# regcomp's tree grows exponentially with stacked or nested repeats: refused before it
bad("--benchmark_filter with stacked repeats", ["--benchmark_filter", "s" + "+" * 40 + "lerp"],
    "repetition directly after another")
# a bracket holding '[' and then ']' ends there: what follows is looked at
bad("--benchmark_filter with stacked repeats after a bracket holding '['",
    ["--benchmark_filter", "a[]b[]c" + "s" + "+" * 40], "repetition directly after another")
bad("--benchmark_filter with nested repeats", ["--benchmark_filter", "(" * 14 + "a+" + ")+" * 13 + ")"],
    "4096 times")
bad("--benchmark_filter matching nothing", ["--benchmark_filter", "^nothing$", "--no-roof"], "matches no row")
bad("--benchmark_min_time as an iteration count", ["--benchmark_min_time", "100x"], "iteration count")
bad("--plot into a missing folder, refused before any row", ["--plot", "/nonexistent/qbatch-plots"],
    "/nonexistent", "--plot")
bad("size too large for memory", ["--n", "90G", "--op", "slerp"], "too large for memory")
for b in unavailable:
    bad("unavailable backend %s names the reason" % b, ["--backend", b], "not available here:")
if not unavailable:
    check("unavailable backend # SKIP every backend is available here", True)

# ---- skinning suite -------------------------------------------------------------------------
rc, so, se = run(["--suite", "skinning", "--repeat", "1", "--min-time", "0.01"])
check("skinning suite: exit 0, every row reported", rc == 0 and "LBS 4 infl, positions + normals, SoA" in so
      and "local to model, 128 joints, 16 instances" in so, so + se)
# the DRAM block: each kernel's row, then its cache-resident ceiling on the same threads (the
# rate with memory free) and on one thread, both measured
ceil = re.findall(r"^  (LBS|DQS) +([0-9.]+) ns a vertex +([0-9.]+) GB/s.*one thread alone ([0-9.]+) ns.*"
                  r"the DRAM row at +([0-9]+) % of this rate", so, re.M)
check("skinning suite: the DRAM block gives LBS's and DQS's cache-resident ceilings",
      [c[0] for c in ceil] == ["LBS", "DQS"] and all(float(c[1]) > 0 and float(c[3]) > 0 for c in ceil), so)

# a long list of exact row names, as bench/ozz/run.sh gives it (about 700 characters): taken
names = ["blend %d joints x %d layers" % (j, l) for j in (64, 128) for l in (2, 4)]
long_filter = "^(" + "|".join(names + ["no row %03d of a long list" % k for k in range(24)]) + ")$"
rc, so, se = run(["--suite", "skinning", "--repeat", "3", "--min-time", "0.003", "--no-progress",
                  "--benchmark_filter", long_filter, "--backend", "scalar", "--format", "csv"])
check("--benchmark_filter of %d characters, a list of row names: its rows" % len(long_filter),
      len(long_filter) > 600 and rc == 0 and
      sorted(r["row"] for r in csv.DictReader(io.StringIO(so))) == sorted(names), so + se)

# the skinning suite's rows picked by --benchmark_filter (a regex over row names, or ROW/BACKEND),
# --backend, --threads, --repeat, --min-time; CSV and JSON forms; bad selections refused up front
SKF = ["--suite", "skinning", "--repeat", "3", "--min-time", "0.003", "--no-progress"]
rc, so, se = run(SKF + ["--benchmark_filter", "^blend (64|128) joints x 2(, joint weights on one)?( layers)?$",
                        "--backend", "scalar", "--format", "csv"])
rows = list(csv.DictReader(io.StringIO(so))) if rc == 0 else []
check("skinning suite --format csv: the header, the four picked rows (a comma in a name quoted), nothing else",
      rc == 0 and so.splitlines()[0] == "row,backend,unit,median,min,threads" and
      sorted(r["row"] for r in rows) == sorted(["blend 64 joints x 2 layers", "blend 128 joints x 2 layers",
                                                "blend 64 joints x 2, joint weights on one",
                                                "blend 128 joints x 2, joint weights on one"]) and
      all(r["backend"] == "scalar" and r["unit"] == "ns/joint" and r["threads"] == "1" and
          0 < float(r["min"]) <= float(r["median"]) for r in rows), so + se)
rc, so, se = run(SKF + ["--benchmark_filter", "local to model, 64 joints, 1 instance/(scalar|sse41)$", "--threads", "1,2",
                        "--format", "csv"])
rows = list(csv.DictReader(io.StringIO(so))) if rc == 0 else []
check("skinning suite: ROW/BACKEND filter and --threads 1,2: the 64-joint local to model row at each count",
      rc == 0 and len(rows) >= 2 and {r["backend"] for r in rows} <= {"scalar", "sse41"} and
      {r["threads"] for r in rows} == {"1", "2"} and
      all(r["row"] == "local to model, 64 joints, 1 instance" for r in rows), so + se)
tmp = tempfile.mkdtemp()
jpath = os.path.join(tmp, "skin.json")
rc, so, se = run(SKF + ["--benchmark_filter", "^palette", "--backend", "scalar", "--out", jpath])
doc = None
try:
    doc = json.load(open(jpath))
except Exception as ex:  # noqa: BLE001
    se += repr(ex)
check("skinning suite --out FILE.json: Google Benchmark's schema, one entry per row and backend",
      rc == 0 and doc and [b["name"] for b in doc["benchmarks"]] == ["palette matrices + DQ, 128 joints/scalar/threads:1"]
      and doc["benchmarks"][0]["real_time"] > 0 and doc["benchmarks"][0]["time_unit"] == "ns", se)
rc, so, se = run(SKF + ["--benchmark_filter", "^crowd frame", "--format", "csv"])
rows = list(csv.DictReader(io.StringIO(so))) if rc == 0 else []
check("skinning suite: the crowd frame row alone, in character-frames per second",
      rc == 0 and len(rows) == 1 and rows[0]["unit"] == "character-frames/s" and float(rows[0]["median"]) > 0, so + se)
out = os.path.join(tmp, "none.csv")
rc, so, se = run(SKF + ["--benchmark_filter", "no such row", "--out", out])
check("skinning suite: a filter that matches no row exits 2, names the rows, writes nothing",
      rc == 2 and "matches no row of the skinning suite" in se and not os.path.exists(out), se)
t0 = time.time()
rc, so, se = run(SKF + ["--out", os.path.join(tmp, "no", "dir", "x.csv")])
check("skinning suite: an --out in a missing folder exits 2 naming it, before any row runs",
      rc == 2 and "no/dir/x.csv" in se and time.time() - t0 < 5, se)
rc, so, se = run(SKF + ["--op", "slerp"])
check("skinning suite: --op is refused with the way to pick rows", rc == 2 and "--benchmark_filter" in se, se)
shutil.rmtree(tmp)

# ---- the skinning suite on a real character (the asset layer; skipped where it is not built) ----
ASSET = "/usr/share/assimp/models/glTF2/simple_skin/simple_skin.gltf"
rc, so, se = run(["--suite", "skinning", "--asset", ASSET, "--instances", "3", "--repeat", "1", "--min-time", "0.01"])
if "built without assimp" in se or not os.path.exists(ASSET):
    check("skinning suite --asset # SKIP no asset layer or no test model", True)
else:
    rows = [l.split() for l in so.splitlines() if l.split() and l.split()[0] in
            ("scalar", "sse41", "avx2", "avx512", "opencl")]
    # backend, instances, threads, sample, l2m, palette, lbs, dqs, frames/s, max diff
    check("skinning suite --asset: exit 0, rows for 1 and 3 instances, the scalar row first",
          rc == 0 and rows and rows[0][0] == "scalar" and {r[1] for r in rows} == {"1", "3"}, so + se)
    check("skinning suite --asset: times and rates positive, every backend within 1e-5 of scalar",
          all(float(r[3]) > 0 and float(r[6]) > 0 and float(r[8]) > 0 and float(r[9]) <= 1e-5 for r in rows), so)
    check("skinning suite --asset: the layout rows (partitioned, padded, synthetic)",
          re.search(r"^meshes\[0\] +10 +2 +[0-9.]+ +[0-9.]+ +[0-9.]+ +[0-9.]+x$", so, re.M) is not None, so)
    # its rows picked: --backend, --threads, --repeat, --min-time, --benchmark_filter on
    # pipeline/BACKEND/instances:N/threads:T and layouts/MESH
    rc, so, se = run(["--suite", "skinning", "--asset", ASSET, "--instances", "2", "--backend", "scalar",
                      "--threads", "2", "--repeat", "3", "--min-time", "0.005", "--benchmark_filter", "^pipeline/"])
    rows = [l.split() for l in so.splitlines() if l.split() and l.split()[0] in
            ("scalar", "sse41", "avx2", "avx512", "opencl")]
    check("skinning suite --asset --backend scalar --threads 2 --benchmark_filter ^pipeline/: those rows alone",
          rc == 0 and len(rows) == 2 and all(r[0] == "scalar" and r[2] == "2" for r in rows) and
          {r[1] for r in rows} == {"1", "2"} and "median of 3 samples" in so and "meshes[0]" not in so, so + se)
    rc, so, se = run(["--suite", "skinning", "--asset", ASSET, "--benchmark_filter", "^layouts/", "--repeat", "2",
                      "--min-time", "0.005"])
    check("skinning suite --asset --benchmark_filter ^layouts/: the layout rows, no pipeline row",
          rc == 0 and re.search(r"^meshes\[0\] ", so, re.M) and
          not re.search(r"^(scalar|sse41|avx2|avx512) ", so, re.M), so + se)
    for args, needle in ((["--benchmark_filter", "no such row"], "matches no row of the asset suite"),
                         (["--format", "csv"], "prints a table"), (["--op", "slerp"], "do not apply")):
        rc, so, se = run(["--suite", "skinning", "--asset", ASSET] + args)
        check("skinning suite --asset %s: exit 2 with the reason, nothing timed" % " ".join(args),
              rc == 2 and needle in se and "frames/s" not in so, se)
rc, so, se = run(["--suite", "skinning", "--asset", "/nonexistent.gltf"])
check("skinning suite --asset: a missing file exits 2 naming it", rc == 2 and "/nonexistent.gltf" in se, se)
rc, so, se = run(["--suite", "default", "--asset", ASSET])
check("--asset without --suite skinning exits 2", rc == 2, se)

# ---- isa suite: instruction rates at each width ----------------------------------------------
rc, so, se = run(["--suite", "isa"])
rows = {l.split()[0]: l.split()[1:] for l in so.splitlines() if l.split() and l.split()[0] in
        ("fma", "mul", "add", "shuffle", "sqrt", "div", "load", "store")}
check("isa suite: exit 0, a row per instruction with its width ratios",
      rc == 0 and len(rows) == 8 and all(len(v) == 8 for v in rows.values()), so + se)
# a measured ratio is a positive number, or '-' where the ISA is missing (SSE has no FMA)
check("isa suite: ratios are positive where measured",
      all(x == "-" or float(x) > 0 for v in rows.values() for x in v[6:]), so)

# its rows picked: --benchmark_filter on INSTR or INSTR/WIDTH, --backend widths, --repeat runs
best = "avx512" if "avx512" not in unavailable else "avx2" if "avx2" not in unavailable else "sse41"
rc, so, se = run(["--suite", "isa", "--benchmark_filter", "^(mul|div)$", "--backend", best, "--repeat", "2",
                  "--min-time", "0.01"])
rows = {l.split()[0]: l.split()[1:] for l in so.splitlines() if l.split() and l.split()[0] in
        ("fma", "mul", "add", "shuffle", "sqrt", "div", "load", "store")}
col = {"sse41": 0, "avx2": 1, "avx512": 2}[best]
check("isa suite --benchmark_filter ^(mul|div)$ --backend %s --repeat 2: those rows, that width alone" % best,
      rc == 0 and sorted(rows) == ["div", "mul"] and "best of 2 runs" in so and
      all(float(v[col]) > 0 and all(v[w] == "-" for w in range(3) if w != col) for v in rows.values()), so + se)
for args, needle in ((["--threads", "2"], "--threads does not apply"),
                     (["--benchmark_filter", "nothing"], "matches no row of --suite isa"),
                     (["--out", "x.csv"], "prints a table")):
    rc, so, se = run(["--suite", "isa"] + args)
    check("isa suite %s: exit 2 with the reason" % " ".join(args), rc == 2 and needle in se and not so, se)

# ---- formats ----------------------------------------------------------------------------------
sel = ["--op", "slerp,rotate", "--backend", "scalar,avx2,peer:lie", "--n", "256,1000", "--threads", "1"]
rc, so, se = run(FAST + sel + ["--format", "table"])
check("table: exit 0, units in the header, one block per size",
      rc == 0 and "ns/elem" in so and "Melem/s" in so and "GB/s" in so and so.count("== n = ") == 2, se)
check("table: machine, compiler, library and backends before the rows",
      all(k in so for k in ["machine ", "caches ", "compiler ", "library ", "sizes "]) and so.index("machine") < so.index("== n ="))

avx2 = "avx2" not in unavailable
rc, so, se = run(FAST + sel + ["--format", "csv"])
rows = list(csv.DictReader(io.StringIO(so)))
need = {"name", "operation", "accuracy", "backend", "n", "threads", "ns_per_elem", "melem_per_s",
        "speedup_vs_scalar", "bytes_per_elem", "gb_per_s", "max_abs_err_vs_scalar", "max_ulp_vs_scalar"}
backends = {"scalar", "peer:lie"} | ({"avx2"} if avx2 else set())
check("csv: header has the documented columns", rc == 0 and rows and need <= set(rows[0].keys()), so[:300])
# slerp high+fast and rotate, per backend that applies, per size (peer:lie: slerp high only)
# per size: slerp high (scalar, avx2, lie), slerp fast (scalar, avx2), rotate (scalar, avx2)
expect = 2 * (7 if avx2 else 4)
check("csv: filters combine (ops x accuracies x backends x sizes)", len(rows) == expect and
      {r["backend"] for r in rows} == backends and {r["n"] for r in rows} == {"256", "1000"},
      "%d rows, expected %d: %r" % (len(rows), expect, [r["name"] for r in rows]))
check("csv: every non-scalar row has a speedup and an error against scalar",
      all(r["speedup_vs_scalar"] and r["max_abs_err_vs_scalar"] for r in rows if r["backend"] != "scalar"))

rc, so, se = run(FAST + ["--op", "nlerp", "--backend", "scalar", "--accuracy", "fast", "--n=300", "--threads=1",
                         "--format=csv"])
rows = list(csv.DictReader(io.StringIO(so)))
check("--opt=value form, and ops without an accuracy choice survive --accuracy",
      rc == 0 and len(rows) == 1 and rows[0]["operation"] == "nlerp", so)
rc, so, se = run(FAST + ["--op", "slerp", "--backend", "scalar", "--accuracy", "fast", "--n", "300", "--threads", "1",
                         "--format", "csv"])
rows = list(csv.DictReader(io.StringIO(so)))
check("--accuracy fast keeps only slerp fast", rc == 0 and [r["accuracy"] for r in rows] == ["fast"], so)


def gbench_valid(doc):
    """the fields and types Google Benchmark's JSON reporter writes and compare.py reads"""
    errs = []
    if not isinstance(doc.get("context"), dict):
        errs.append("context")
    else:
        for k, t in [("date", str), ("host_name", str), ("executable", str), ("num_cpus", int),
                     ("mhz_per_cpu", (int, float)), ("caches", list), ("library_build_type", str)]:
            if not isinstance(doc["context"].get(k), t):
                errs.append("context." + k)
    b = doc.get("benchmarks")
    if not isinstance(b, list) or not b:
        return errs + ["benchmarks"]
    for x in b:
        for k, t in [("name", str), ("run_name", str), ("run_type", str), ("iterations", int),
                     ("real_time", (int, float)), ("cpu_time", (int, float)), ("time_unit", str),
                     ("items_per_second", (int, float)), ("bytes_per_second", (int, float)),
                     ("repetitions", int), ("threads", int), ("family_index", int),
                     ("per_family_instance_index", int)]:
            if not isinstance(x.get(k), t) or isinstance(x.get(k), bool):
                errs.append("%s.%s" % (x.get("name"), k))
        if x.get("time_unit") not in ("ns", "us", "ms", "s") or x.get("run_type") not in ("iteration", "aggregate"):
            errs.append("%s: time_unit/run_type" % x.get("name"))
    names = [x["name"] for x in b if "name" in x]
    if len(names) != len(set(names)):
        errs.append("duplicate names")
    return errs


tmp = tempfile.mkdtemp()
jpath = os.path.join(tmp, "run.json")
rc, so, se = run(FAST + sel + ["--out", jpath])
try:
    doc = json.load(open(jpath))
    errs = gbench_valid(doc)
except Exception as ex:  # noqa
    doc, errs = None, [repr(ex)]
check("json (--out FILE.json picks the format): Google Benchmark schema", rc == 0 and not errs and so == "",
      "rc=%d %r" % (rc, errs[:5]))
if doc:
    x = doc["benchmarks"][0]
    check("json: qbatch's own fields", all(k in x for k in ["qb_operation", "qb_backend", "qb_n", "qb_ns_per_elem",
                                                              "qb_speedup_vs_scalar", "qb_bytes_per_elem"]))

# Google Benchmark's own compare.py (Debian's libbenchmark-tools, with its numpy and scipy)
# reads two of these reports: where it is installed, it must accept them
COMPARE_PY = "/usr/share/benchmark/compare.py"
SYS_PY = "/usr/bin/python3"
if doc and os.path.exists(COMPARE_PY) and os.path.exists(SYS_PY):
    jpath2 = os.path.join(tmp, "run2.json")
    rc2, _, _ = run(FAST + sel + ["--out", jpath2])
    p = subprocess.run([SYS_PY, COMPARE_PY, "benchmarks", jpath, jpath2], capture_output=True, text=True,
                       timeout=120)
    check("json: Google Benchmark's compare.py reads two reports", rc2 == 0 and p.returncode == 0 and
          doc["benchmarks"][0]["name"] in p.stdout and "OVERALL_GEOMEAN" in p.stdout,
          "rc=%d %s %s" % (p.returncode, p.stdout[-300:], p.stderr[-300:]))
    # --benchmark_repetitions: one entry a sample and the four aggregates, which compare.py's
    # U test reads
    reps = ["--op", "rotate", "--backend", "scalar", "--n", "1024", "--threads", "1", "--no-roof", "--no-compare",
            "--benchmark_repetitions=9", "--benchmark_min_time=0.02s"]
    ja, jb = os.path.join(tmp, "rep_a.json"), os.path.join(tmp, "rep_b.json")
    rca, _, _ = run(reps + ["--benchmark_out", ja, "--benchmark_out_format", "json"])
    rcb, _, _ = run(reps + ["--out", jb])
    try:
        rep = json.load(open(ja))["benchmarks"]
    except Exception:  # noqa: BLE001 - reported below
        rep = []
    kinds = sorted(set((x["run_type"], x.get("aggregate_name", "")) for x in rep))
    check("--benchmark_repetitions: 9 iteration entries and mean, median, stddev, cv aggregates",
          rca == 0 and [x["repetition_index"] for x in rep if x["run_type"] == "iteration"] == list(range(9)) and
          kinds == [("aggregate", "cv"), ("aggregate", "mean"), ("aggregate", "median"), ("aggregate", "stddev"),
                    ("iteration", "")], str(kinds))
    p = subprocess.run([SYS_PY, COMPARE_PY, "benchmarks", ja, jb], capture_output=True, text=True, timeout=120)
    check("compare.py runs its U test on two reports with repetitions",
          rcb == 0 and p.returncode == 0 and "_pvalue" in p.stdout, p.stdout[-400:] + p.stderr[-300:])
else:
    results.append(("json: Google Benchmark's compare.py reads two reports # SKIP compare.py not installed",
                    True, ""))
    results.append(("compare.py's U test on repetitions # SKIP compare.py not installed", True, ""))

# roof and compact compare present in a full-featured JSON (small roof: min-time only)
rc, so, se = run(["--min-time", "0.002", "--repeat", "2", "--no-progress", "--op", "rotate", "--backend", "scalar",
                  "--n", "128", "--threads", "1", "--format", "json"])
try:
    doc = json.loads(so)
    ok = not gbench_valid(doc) and doc["qbatch_roof"].get("copy_gb_per_s") and doc["qbatch_compare"]
except Exception as ex:  # noqa
    ok = False
check("json: roof and compact compare sections; stdout is pure JSON", rc == 0 and ok, se[:300])

# ---- --compare exit status ------------------------------------------------------------------
cmp = ["--compare", "--n", "64", "--op", "rotate,slerp", "--backend", "scalar", "--no-progress"]
rc, so, se = run(cmp)
check("--compare: exit 0 when every bound holds, table with verdicts", rc == 0 and "PASS" in so and "FAIL" not in so,
      so[-400:] + se)
rc, so, se = run(cmp, env={"QBATCH_BENCH_BOUND_SCALE": "1e-9"})
check("--compare: exit 1 when a bound fails", rc == 1 and "FAIL" in so, "rc=%d" % rc)
rc, so, se = run(cmp + ["--format", "csv"])
rows = list(csv.DictReader(io.StringIO(so)))
check("--compare --format csv: one line per (op, backend, accuracy)",
      rc == 0 and len(rows) >= 3 and all(r["verdict"] in ("pass", "within", "exceeds") for r in rows), so[:300])

# ---- --plot -------------------------------------------------------------------------------------
pdir = os.path.join(tmp, "plots")
rc, so, se = run(FAST + ["--op", "rotate", "--backend", "scalar", "--n", "100,1000", "--threads", "1",
                         "--plot", pdir, "--format", "csv"])
files = sorted(os.listdir(pdir)) if os.path.isdir(pdir) else []
ok = rc == 0 and "rotate.dat" in files and "rotate.gp" in files
if shutil.which("gnuplot"):
    ok = ok and "rotate.png" in files and "rotate.svg" in files
check("--plot DIR: data and gnuplot script (and PNG/SVG when gnuplot is installed)", ok, repr(files) + se)
shutil.rmtree(tmp)

# ---- outputs that never lie: a failed write exits 2 naming the output, nothing partial left ----
small = ["--op", "rotate", "--backend", "scalar", "--n", "100", "--threads", "1", "--repeat", "1",
         "--min-time", "0.001", "--no-roof", "--no-compare", "--no-progress"]
if os.path.exists("/dev/full"):
    rc, so, se = run(small + ["--out", "/dev/full"])
    check("--out /dev/full: exit 2, 'qbatch-bench: /dev/full: reason'", rc == 2 and "/dev/full: No space left" in se, se)
keep = os.path.join(tempfile.mkdtemp(prefix="qbatch-bench-out-"), "report.csv")
open(keep, "w").write("old\n")
os.chmod(keep, 0o640)
rc, so, se = run(small + ["--out", keep])
st = os.stat(keep)
body = open(keep).read()
check("--out over an existing file: replaced by the whole CSV report", rc == 0 and body != "old\n" and
      "," in body.splitlines()[0] and len(body.splitlines()) >= 2, se + body[:200])
check("--out: permissions kept and nothing beside it", (st.st_mode & 0o777) == 0o640 and os.listdir(os.path.dirname(keep)) == ["report.csv"],
      "%o %r" % (st.st_mode & 0o777, os.listdir(os.path.dirname(keep))))
shutil.rmtree(os.path.dirname(keep))
rc, so, se = run(small + ["--plot", "/dev/null/plots"])
check("--plot into an impossible directory: exit 2 naming it", rc == 2 and "/dev/null/plots" in se, "rc=%d %s" % (rc, se))

# ---- calibration: the floor of calls per sample at any --min-time; busy samples taken again ----
rc, so, se = run(["--op", "slerp,rotate", "--backend", "scalar,avx2" if "avx2" not in unavailable else "scalar",
                  "--n", "1024", "--threads", "1", "--min-time", "0.0005", "--no-roof", "--no-compare", "--format",
                  "json"])
try:
    doc = json.loads(so)
    floor = doc["context"]["qb_calls_per_sample_floor"]
    cps = [(b["name"], b["qb_calls_per_sample"]) for b in doc["benchmarks"]]
except Exception as ex:  # noqa: BLE001 - reported below
    floor, cps, se = 0, [], se + repr(ex)
check("--min-time 0.0005: every row takes at least the floor of calls a sample (JSON qb_calls_per_sample)",
      rc == 0 and floor >= 10 and cps and all(k >= floor for _, k in cps), "floor %r: %r %s" % (floor, cps, se[-300:]))
rc, so, se = run(FAST + ["--op", "rotate", "--backend", "scalar", "--n", "256", "--threads", "1", "--format", "csv"])
rows = list(csv.DictReader(io.StringIO(so))) if rc == 0 else []
check("csv: samples_redone and busy_samples_kept columns", rows and all(r["samples_redone"].isdigit() and
      r["busy_samples_kept"].isdigit() for r in rows), so[:300])

ncpu = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 1
BUSY = "import os, sys\nos.sched_setaffinity(0, {int(sys.argv[1])})\nwhile True: pass\n"


def busy_core(cpu):
    """a process that keeps one core busy (the tests of the busy-core checks)"""
    p = subprocess.Popen([sys.executable, "-c", BUSY, str(cpu)])
    time.sleep(0.3)
    return p


if ncpu >= 2:
    # one-thread rows run on the first core; a loop on the last one makes every sample busy:
    # the row takes some again (at most half), then keeps the rest and says so
    cpus = sorted(os.sched_getaffinity(0))
    hog = busy_core(cpus[-1])
    try:
        rc, so, se = run(["--op", "rotate", "--backend", "scalar", "--n", "4096", "--threads", "1", "--min-time", "0.2",
                          "--repeat", "5", "--no-roof", "--no-compare", "--format", "json"])
    finally:
        hog.kill()
        hog.wait()
    try:
        b = json.loads(so)["benchmarks"][0]
    except Exception as ex:  # noqa: BLE001 - reported below
        b, se = {}, se + repr(ex)
    check("another core busy: samples taken again (at most half of them), the rest kept and counted",
          rc == 0 and b and 1 <= b["qb_samples_redone"] <= 3 and b["qb_samples_redone"] + b["qb_busy_samples_kept"] >= 3,
          "%r %s" % ({k: v for k, v in b.items() if "samples" in k}, se[-300:]))
    # the skinning suite's one-thread rows do the same (pinned to the first core here, the loop
    # on the last), and say how many samples they took again
    hog = busy_core(cpus[-1])
    try:
        p = subprocess.run([BENCH] + SKF + ["--benchmark_filter", "^blend 64 joints x 2 layers$", "--backend", "scalar",
                                            "--min-time", "0.2", "--repeat", "5"], capture_output=True, text=True,
                           timeout=120, preexec_fn=lambda: os.sched_setaffinity(0, {cpus[0]}))
    finally:
        hog.kill()
        hog.wait()
    m = re.search(r"note: (\d+) samples taken again because another core was over 10 % busy during them; (\d+) kept",
                  p.stdout)
    check("skinning suite, another core busy: samples taken again (at most half), the rest kept, a note says so",
          p.returncode == 0 and m and 1 <= int(m.group(1)) <= 2 and int(m.group(1)) + int(m.group(2)) >= 3,
          p.stdout[-600:] + p.stderr[-300:])
else:
    check("busy samples # SKIP one core only", True)
    check("skinning suite busy samples # SKIP one core only", True)

# ---- --check-inputs: the rows' contexts validate their inputs first; their cost through --ab ----
rc, so, se = run(FAST + ["--op", "rotate", "--backend", "scalar", "--n", "512", "--threads", "1", "--check-inputs", "on",
                         "--format", "csv"])
rows = list(csv.DictReader(io.StringIO(so))) if rc == 0 else []
check("--check-inputs on: the rows run on checking contexts", rc == 0 and len(rows) == 1 and
      float(rows[0]["ns_per_elem"]) > 0, so + se)
rc, so, se = run(FAST + ["--op", "rotate", "--check-inputs", "maybe"])
check("--check-inputs maybe: exit 2 naming the choices", rc == 2 and "on or off" in se, se)
rc, so, se = run(["--ab", "check:off", "check:on", "--op", "rotate", "--backend", "scalar", "--n", "512", "--threads", "1",
                  "--min-time", "0.005", "--repeat", "3", "--ab-pairs", "6", "--ab-wait", "0", "--format", "csv"])
rows = list(csv.DictReader(io.StringIO(so))) if rc == 0 else []
check("--ab check:off check:on: the row timed both ways, a ratio and a verdict", rc == 0 and len(rows) == 1 and
      float(rows[0]["a_median"]) > 0 and float(rows[0]["b_median"]) > 0 and
      rows[0]["verdict"] in ("faster", "slower", "no difference"), so + se[-400:])
rc, so, se = run(["--suite", "isa", "--check-inputs", "on"])
check("--suite isa --check-inputs: refused, it does not apply", rc == 2 and "--check-inputs" in se, se)

# ---- --ab A B: two builds or two settings timed alternately, per-pair ratios ---------------------
best = next((b for b in ("avx512", "avx2", "sse41") if b not in unavailable), None)
AB = ["--op", "rotate", "--n", "4096", "--min-time", "0.01", "--repeat", "3", "--ab-wait", "0.2"]
if best:
    rc, so, se = run(["--ab", "backend:scalar", "backend:" + best, "--ab-pairs", "6", "--format", "csv"] + AB)
    rows = list(csv.DictReader(io.StringIO(so))) if rc == 0 else []
    check("--ab backend:scalar backend:%s --format csv: one row, 6 pairs, 'faster', the interval above 1" % best,
          rc == 0 and len(rows) == 1 and rows[0]["row"] == "rotate/n:4096/threads:1" and rows[0]["pairs"] == "6" and
          rows[0]["verdict"] == "faster" and float(rows[0]["ci_low"]) > 1 and
          float(rows[0]["ratio_a_over_b"]) > float(rows[0]["ci_low"]), so + se[-500:])
    # the same setting on both sides. At 95 % a true no-difference still shows a verdict now and
    # then by design (1 run in 32 with 6 pairs, whose interval covers 96.9 %), so a second run is
    # allowed before the check fails (a real bias fails both)
    for attempt in range(2):
        rc, so, se = run(["--ab", "backend:" + best, "backend:" + best, "--ab-time", "0.1", "--format", "json"] + AB)
        try:
            doc = json.loads(so)
            r = doc["rows"][0]
            ok = (rc == 0 and len(doc["rows"]) == 1 and doc["pairs"] == 6 and r["pairs"] == 6 and
                  r["verdict"] == "no difference" and r["ci_low"] <= 1 <= r["ci_high"] and
                  len(r["a_values"]) == 6 and doc["a"]["spec"] == "backend:" + best and doc["ratio"] == "time_A / time_B")
        except Exception as ex:  # noqa: BLE001 - reported below
            ok, se = False, se + repr(ex)
        if ok:
            break
    check("--ab backend:%s backend:%s --ab-time 0.1 --format json: 6 pairs, 'no difference', 1 in the interval"
          % (best, best), ok, so[-800:] + se[-300:])
else:
    check("--ab backend:scalar backend:SIMD # SKIP no SIMD backend here", True)
    check("--ab backend:SIMD backend:SIMD # SKIP no SIMD backend here", True)

# a build directory against itself, while a loop keeps the first core busy: every idle check
# waits its bound and the report says so; the table and --out FILE.json
tmp = tempfile.mkdtemp()
jpath = os.path.join(tmp, "ab.json")
hog = busy_core(sorted(os.sched_getaffinity(0))[0]) if ncpu >= 2 else None
try:
    rc, so, se = run(["--ab", BUILD, BUILD, "--ab-pairs", "6", "--backend", "scalar"] + AB)
    rc2, so2, se2 = run(["--ab", BUILD, BUILD, "--ab-pairs", "6", "--backend", "scalar", "--ab-wait", "0",
                         "--out", jpath] + AB[:-2])
finally:
    if hog:
        hog.kill()
        hog.wait()
line = [l for l in so.splitlines() if l.startswith("rotate/scalar/n:4096/threads:1 ")]
check("--ab BUILD BUILD: the table, A and B the build's binary, the row with a verdict",
      rc == 0 and len(line) == 1 and line[0].split()[-1] in ("difference", "faster", "slower") and
      so.count(os.path.join(os.path.realpath(BUILD), "bench", "qbatch-bench")) == 2, so + se[-300:])
if hog:
    check("--ab: a busy core fails the idle check before every pair, which the table says",
          rc == 0 and "met before 0 of 6 pairs" in so and "never all under 10% busy" in so, so[-1500:])
try:
    doc = json.load(open(jpath))
    ok = rc2 == 0 and so2 == "" and doc["a"]["kind"] == "build" and doc["rows"][0]["pairs"] == 6
except Exception as ex:  # noqa: BLE001 - reported below
    ok, se2 = False, se2 + repr(ex)
check("--ab BUILD BUILD --ab-wait 0 --out FILE.json: the JSON report in the file, nothing on stdout", ok, so2 + se2[-300:])
shutil.rmtree(tmp)

# an installed prefix: PREFIX/bin/qbatch-bench with its library under PREFIX/lib/<multiarch>
# (the build's binary copied there finds no library by its run path, only by LD_LIBRARY_PATH)
libs = [f for f in os.listdir(os.path.join(BUILD, "src")) if re.match(r"libqbatch\.so(\.[0-9]+)*$", f)]
if libs and os.path.exists(os.path.join(BUILD, "bench", "qbatch-bench")):
    tmp = tempfile.mkdtemp()
    arch = (sysconfig.get_config_var("MULTIARCH") or "%s-linux-gnu" % os.uname().machine)
    os.makedirs(os.path.join(tmp, "bin"))
    os.makedirs(os.path.join(tmp, "lib", arch))
    shutil.copy(os.path.join(BUILD, "bench", "qbatch-bench"), os.path.join(tmp, "bin"))
    for f in libs:
        shutil.copy(os.path.join(BUILD, "src", f), os.path.join(tmp, "lib", arch, f))
    rc, so, se = run(["--ab", tmp, BUILD, "--ab-pairs", "6", "--backend", "scalar", "--ab-wait", "0", "--format",
                      "json"] + AB[:-2])
    try:
        doc = json.loads(so)
        ok = (rc == 0 and doc["a"]["kind"] == "prefix" and doc["b"]["kind"] == "build" and
              doc["a"]["ld_library_path"].split(":")[0] == os.path.join(tmp, "lib", arch) and doc["rows"][0]["pairs"] == 6)
    except Exception as ex:  # noqa: BLE001 - reported below
        ok, se = False, se + repr(ex)
    check("--ab PREFIX BUILD: an installed prefix, its library found under PREFIX/lib/%s" % arch, ok, so[:600] + se[-400:])
    shutil.rmtree(tmp)
else:
    check("--ab PREFIX BUILD # SKIP no shared library in the build", True)


def bad_ab(name, args, *needles, pair=None):
    """exit status 2, the message names the problem, no --out file; refused before any child runs
    (no pair named), or, where a child refuses (pair=1), stopped at the first pair"""
    d = tempfile.mkdtemp()
    out = os.path.join(d, "ab.csv")
    rc, so, se = run(["--out", out] + args)
    ok = rc == 2 and all(n in se for n in needles) and not os.path.exists(out) and os.listdir(d) == []
    ok = ok and (("in pair %d (" % pair) in se and ("in pair %d (" % (pair + 1)) not in se if pair else " in pair " not in se)
    check("--ab, bad input: " + name, ok, "rc=%d stderr=%r" % (rc, se[:400]))
    shutil.rmtree(d)


empty = tempfile.mkdtemp()
bad_ab("a missing directory", ["--ab", "/nonexistent/qb-build", BUILD], "A '/nonexistent/qb-build'", "No such file")
bad_ab("a directory without qbatch-bench", ["--ab", BUILD, empty], "B '%s'" % empty, "neither a build directory",
       "bin/qbatch-bench")
bad_ab("an unknown backend", ["--ab", "backend:avx1024", "backend:scalar"], "avx1024", "valid: scalar")
bad_ab("an unknown setting", ["--ab", "speed:fast", "speed:slow"], "speed:fast", "unknown setting", "accuracy:high")
bad_ab("an unknown accuracy", ["--ab", "accuracy:high", "accuracy:medium"], "medium", "accuracy:fast")
bad_ab("an unknown check setting", ["--ab", "check:off", "check:maybe"], "check:maybe", "check:on")
bad_ab("--check-inputs beside check: settings", ["--ab", "check:off", "check:on", "--check-inputs", "on"], "drop one")
bad_ab("a check: setting against a backend: one", ["--ab", "check:on", "backend:scalar"], "not alike")
bad_ab("a build against a setting", ["--ab", BUILD, "backend:scalar"], "not alike")
bad_ab("one value", ["--ab", "backend:scalar"], "two values")
bad_ab("--backend beside backend: settings", ["--ab", "backend:scalar", "backend:scalar", "--backend", "scalar"],
       "drop one")
bad_ab("too few pairs", ["--ab", "backend:scalar", "backend:scalar", "--ab-pairs", "3"], "--ab-pairs", "[6, 200]")
bad_ab("--ab-pairs without --ab", ["--ab-pairs", "10"], "go with --ab")
bad_ab("--out in a missing folder", ["--ab", "backend:scalar", "backend:scalar", "--out", "/nonexistent/dir/ab.csv"],
       "/nonexistent/dir/ab.csv")
bad_ab("a child refusing the options (a filter matching no row)",
       ["--ab", "backend:scalar", "backend:scalar", "--benchmark_filter", "^nothing$", "--ab-wait", "0"],
       "refused the options", "matches no row", pair=1)
for b in unavailable:
    bad_ab("an unavailable backend %s" % b, ["--ab", "backend:scalar", "backend:" + b], "not available here")
shutil.rmtree(empty)

# ---- TAP -------------------------------------------------------------------------------------------
print("1..%d" % len(results))
fails = 0
for i, (name, ok, detail) in enumerate(results, 1):
    print("%s %d - %s" % ("ok" if ok else "not ok", i, name))
    if not ok:
        fails += 1
        for line in str(detail).splitlines()[:20]:
            print("# " + line)
sys.exit(1 if fails else 0)
