#!/usr/bin/env python3
"""Counts test cases from meson's test logs and prints 'N passed, N failed, N skipped'.

Each meson test is a cmocka group (or a TAP producer: 'ok', 'not ok', '# SKIP'): its cases are read from cmocka's report ('[ RUN      ]'
followed by '[       OK ]', '[  FAILED  ]', '[  SKIPPED ]' or '[  ERROR   ]'). A case that
started but never reported (a crash, a sanitizer abort) counts as failed; a test that meson
marks SKIP (exit status 77: its backend is not on this machine) counts as one skipped; any
other test without cases counts once by its meson result, and a test that meson marks failed
with none of its cases failed (a non-zero exit after the cases) counts one failure more.
Exit status: 1 if anything failed.

usage: count_results.py BUILD_DIR [BUILD_DIR ...]
"""
import json
import os
import re
import sys

TAP = re.compile(r"^(ok|not ok)\b[^#]*(#\s*(SKIP|TODO)\b)?", re.I)
STATUS = re.compile(r"^\[\s*(OK|FAILED|SKIPPED|ERROR)\s*\]\s+(\S+)")
RUN = re.compile(r"^\[ RUN\s*\]\s+(\S+)")


def count(log_path):
    passed = failed = skipped = 0
    failures = []
    with open(log_path) as f:
        for line in f:
            t = json.loads(line)
            out = (t.get("stdout") or "").splitlines()
            current, cases, failed_before = None, 0, failed
            tap = [TAP.match(l) for l in out if TAP.match(l)]
            if tap and not any(RUN.match(l) for l in out):  # a TAP producer (plain scripts)
                for m in tap:
                    if m.group(3) and m.group(3).upper() == "SKIP":
                        skipped += 1
                    elif m.group(1) == "ok":
                        passed += 1
                    else:
                        failed += 1
                        failures.append(f"{t['name']}: {m.group(0)}")
                if t.get("result") not in ("OK", "SKIP") and failed == failed_before:
                    failed += 1
                    failures.append(f"{t['name']}: {t.get('result')} (exit status {t.get('returncode')})")
                continue
            for l in out:
                m = RUN.match(l)
                if m:
                    if current:  # previous case never reported
                        failed += 1
                        failures.append(f"{t['name']}: {current} (no result)")
                    current, cases = m.group(1), cases + 1
                    continue
                m = STATUS.match(l)
                if m and current and m.group(2) == current:
                    s = m.group(1)
                    if s == "OK":
                        passed += 1
                    elif s == "SKIPPED":
                        skipped += 1
                    else:
                        failed += 1
                        failures.append(f"{t['name']}: {current}")
                    current = None
            if current:
                failed += 1
                failures.append(f"{t['name']}: {current} (crashed)")
            if cases == 0:
                r = t.get("result")
                if r == "SKIP":
                    skipped += 1
                elif r == "OK":
                    passed += 1
                else:
                    failed += 1
                    failures.append(f"{t['name']}: {r}")
            elif t.get("result") not in ("OK", "SKIP") and failed == failed_before:
                failed += 1
                failures.append(f"{t['name']}: {t.get('result')} (exit status {t.get('returncode')})")
    return passed, failed, skipped, failures


def main():
    total = [0, 0, 0]
    allf = []
    for d in sys.argv[1:]:
        p = os.path.join(d, "meson-logs", "testlog.json")
        if not os.path.exists(p):
            print(f"no test log in {d}", file=sys.stderr)
            total[1] += 1
            continue
        a, b, c, f = count(p)
        total = [total[0] + a, total[1] + b, total[2] + c]
        allf += [f"{d}: {x}" for x in f]
    for f in allf:
        print("FAILED:", f)
    print(f"{total[0]} passed, {total[1]} failed, {total[2]} skipped")
    return 1 if total[1] else 0


if __name__ == "__main__":
    sys.exit(main())
