#!/usr/bin/env python3
"""Prints the backend names of the qb_backend enum in qbatch.h, in enum order, one a line.

The names are the enumerators' suffixes in lower case (QB_BACKEND_SSE41: sse41), as
qb_backend_name() spells them. --cpu prints only the CPU backends that a test can force
through QBATCH_BACKEND: all but AUTO (a choice, not a backend) and OPENCL. The enumerators'
count must equal QB_BACKEND_COUNT. tests/support/meson.build reads this at configure time.

usage: backends.py QBATCH_H [--cpu]
"""
import re
import sys


def backends(text):
    body = re.search(r"typedef\s+enum\s*\{([^}]*)\}\s*qb_backend\s*;", text)
    if not body:
        sys.exit("backends.py: no 'typedef enum { ... } qb_backend;' in the header")
    code = re.sub(r"/\*.*?\*/|//[^\n]*", "", body.group(1), flags=re.S)
    names = []
    for entry in filter(None, (e.strip() for e in code.split(","))):
        m = re.match(r"QB_BACKEND_(\w+)\s*(=|$)", entry)
        if not m:
            sys.exit(f"backends.py: unexpected enumerator '{entry}'")
        names.append(m.group(1))
    count = re.search(r"#define\s+QB_BACKEND_COUNT\s+(\d+)", text)
    if not count or int(count.group(1)) != len(names):
        found = count.group(1) if count else "missing"
        sys.exit(f"backends.py: QB_BACKEND_COUNT ({found}) differs from the {len(names)} enumerators {names}")
    if not names or names[0] != "AUTO":
        sys.exit("backends.py: the enum does not start with QB_BACKEND_AUTO")
    return [n.lower() for n in names]


def main():
    args = sys.argv[1:]
    cpu = "--cpu" in args
    paths = [a for a in args if a != "--cpu"]
    if len(paths) != 1:
        sys.exit(__doc__.strip().splitlines()[-1])
    with open(paths[0]) as f:
        names = backends(f.read())
    for n in names:
        if not cpu or n not in ("auto", "opencl"):
            print(n)


if __name__ == "__main__":
    main()
