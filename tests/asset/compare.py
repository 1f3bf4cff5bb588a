#!/usr/bin/env python3
"""Compares two qbatch-anim CSV outputs (or one against asset-oracle's).

usage: compare.py sample A.csv B.csv --tol X [--lin-rel R] [--duration D]
       compare.py skin A.csv B.csv --pos-tol X --normal-deg D

sample: rows are matched by (time, name): the distinct times of A and B, in increasing order,
  must agree within 1e-6 s (relative beyond 1 s; both clamped to [0, D] first with
  --duration, for a writer that prints the clamped time), and each time must have the same
  names in both (a name repeated at one time is matched by its occurrence). Every entry must
  be within X; with --lin-rel the 3x3 part must also be within R x max(1, largest |entry| of
  that 3x3 in A) (a tolerance scaled to the rotation and scale, not to the skeleton's size).
skin: rows are matched by vertex; the same vertex set in both; positions within X (Euclidean
  distance), normals within D degrees, and a normal present in both or in neither.

Prints the largest errors, where they are, and exits 0 within tolerance, 1 beyond it, 2 on a
header or row-set mismatch, an unparsable or non-finite number, or a usage error.
"""
import argparse
import csv
import math
import sys

SAMPLE_HEADER = ['time', 'joint', 'name'] + [f'm{r}{c}' for r in range(3) for c in range(4)]
SKIN_HEADER = ['vertex', 'x', 'y', 'z', 'nx', 'ny', 'nz']


class Mismatch(Exception):
    pass


def num(text, where):
    try:
        v = float(text)
    except ValueError:
        raise Mismatch(f'{where}: {text!r} is not a number') from None
    if not math.isfinite(v):
        raise Mismatch(f'{where}: {text!r} is not finite')
    return v


def read(path, header):
    try:
        with open(path, newline='') as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise Mismatch(f'{path}: {e.strerror}') from None
    if not rows or rows[0] != header:
        got = ','.join(rows[0]) if rows else '(empty file)'
        raise Mismatch(f'{path}: header is {got!r}, expected {",".join(header)!r}')
    body = []
    for i, r in enumerate(rows[1:], 2):
        if len(r) != len(header):
            raise Mismatch(f'{path}:{i}: {len(r)} fields, expected {len(header)}')
        body.append((i, r))
    return body


def sample_rows(path, duration):
    """{(time index, name, occurrence): (line, time, 12 floats)}, with the sorted times"""
    rows = []
    for line, r in read(path, SAMPLE_HEADER):
        t = num(r[0], f'{path}:{line}')
        if duration is not None:
            t = min(max(t, 0.0), duration)
        num(r[1], f'{path}:{line}')
        rows.append((line, t, r[2], [num(x, f'{path}:{line}') for x in r[3:]]))
    times = sorted({t for _, t, _, _ in rows})
    # merge times closer than the matching tolerance: one printed time, two roundings
    groups = []
    for t in times:
        if groups and same_time(groups[-1][0], t):
            groups[-1].append(t)
        else:
            groups.append([t])
    index = {t: k for k, g in enumerate(groups) for t in g}
    out, seen = {}, {}
    for line, t, name, m in rows:
        k = (index[t], name)
        seen[k] = seen.get(k, 0) + 1
        out[k + (seen[k],)] = (line, t, m)
    return out, [g[0] for g in groups]


def same_time(a, b):
    return abs(a - b) <= 1e-6 * max(1.0, abs(a), abs(b))


def cmp_sample(a_path, b_path, tol, lin_rel, duration):
    a, at = sample_rows(a_path, duration)
    b, bt = sample_rows(b_path, duration)
    if len(at) != len(bt) or not all(same_time(x, y) for x, y in zip(at, bt)):
        raise Mismatch(f'times differ: {a_path} has {fmt_list(at)}, {b_path} has {fmt_list(bt)}')
    only_a, only_b = sorted(set(a) - set(b)), sorted(set(b) - set(a))
    if only_a or only_b:
        def show(keys, ts):
            return ', '.join(f'{k[1]!r} at t={ts[k[0]]:g}' for k in keys[:5]) + (' ...' if len(keys) > 5 else '')
        msg = []
        if only_a:
            msg.append(f'{len(only_a)} rows only in {a_path}: {show(only_a, at)}')
        if only_b:
            msg.append(f'{len(only_b)} rows only in {b_path}: {show(only_b, bt)}')
        raise Mismatch('; '.join(msg))
    worst_t = worst_l = worst_r = (0.0, None)
    for k, (line, t, ma) in a.items():
        mb = b[k][2]
        big = max(1.0, max(abs(ma[r * 4 + c]) for r in range(3) for c in range(3)))
        for e in range(12):
            d = abs(ma[e] - mb[e])
            where = (t, k[1], SAMPLE_HEADER[3 + e], line, b[k][0])
            if e % 4 == 3:
                worst_t = max(worst_t, (d, where), key=lambda x: x[0])
            else:
                worst_l = max(worst_l, (d, where), key=lambda x: x[0])
                worst_r = max(worst_r, (d / big, where), key=lambda x: x[0])
    print(f'sample: {len(a)} rows, {len(at)} times')
    report('translation |error|', worst_t, tol)
    report('3x3 |error|', worst_l, tol)
    ok = worst_t[0] <= tol and worst_l[0] <= tol
    if lin_rel is not None:
        report('3x3 |error| / max(1, |A|)', worst_r, lin_rel)
        ok = ok and worst_r[0] <= lin_rel
    return ok


def report(what, worst, tol):
    d, where = worst
    verdict = 'ok' if d <= tol else 'BEYOND TOLERANCE'
    at = ''
    if where is not None:
        if len(where) == 5:
            at = f' at t={where[0]:.9g} {where[1]!r} {where[2]} (lines {where[3]}, {where[4]})'
        else:
            at = f' at vertex {where[0]} (lines {where[1]}, {where[2]})'
    print(f'  max {what} {d:.3g} (tol {tol:.3g}){at}: {verdict}')


def fmt_list(ts):
    return '[' + ', '.join(f'{t:.9g}' for t in ts[:8]) + (' ...' if len(ts) > 8 else '') + ']'


def skin_rows(path):
    out = {}
    for line, r in read(path, SKIN_HEADER):
        where = f'{path}:{line}'
        v = r[0]
        if not v.isdigit():
            raise Mismatch(f'{where}: vertex {v!r} is not an index')
        if int(v) in out:
            raise Mismatch(f'{where}: vertex {v} twice')
        p = [num(x, where) for x in r[1:4]]
        if all(x == '' for x in r[4:]):
            n = None
        else:
            n = [num(x, where) for x in r[4:]]
        out[int(v)] = (line, p, n)
    return out


def angle_deg(a, b):
    # atan2(|a x b|, a . b): accurate for small angles, where acos of the dot is not
    c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    return math.degrees(math.atan2(math.sqrt(sum(x * x for x in c)), sum(x * y for x, y in zip(a, b))))


def cmp_skin(a_path, b_path, pos_tol, normal_deg):
    a, b = skin_rows(a_path), skin_rows(b_path)
    only_a, only_b = sorted(set(a) - set(b)), sorted(set(b) - set(a))
    if only_a or only_b:
        raise Mismatch(f'vertex sets differ: {len(only_a)} only in {a_path} {only_a[:5]}, '
                       f'{len(only_b)} only in {b_path} {only_b[:5]}')
    worst_p = worst_n = (0.0, None)
    for v in sorted(a):
        la, pa, na = a[v]
        lb, pb, nb = b[v]
        d = math.sqrt(sum((x - y) ** 2 for x, y in zip(pa, pb)))
        worst_p = max(worst_p, (d, (v, la, lb)), key=lambda x: x[0])
        if (na is None) != (nb is None):
            raise Mismatch(f'vertex {v}: a normal in only one file (lines {la}, {lb})')
        if na is not None:
            if min(sum(x * x for x in na), sum(x * x for x in nb)) == 0:
                raise Mismatch(f'vertex {v}: zero normal (lines {la}, {lb})')
            worst_n = max(worst_n, (angle_deg(na, nb), (v, la, lb)), key=lambda x: x[0])
    print(f'skin: {len(a)} vertices')
    report('position error', worst_p, pos_tol)
    report('normal angle (degrees)', worst_n, normal_deg)
    return worst_p[0] <= pos_tol and worst_n[0] <= normal_deg


def main():
    p = argparse.ArgumentParser(description='compare qbatch-anim CSV outputs')
    sub = p.add_subparsers(dest='cmd', required=True)
    s = sub.add_parser('sample')
    s.add_argument('a')
    s.add_argument('b')
    s.add_argument('--tol', type=float, required=True)
    s.add_argument('--lin-rel', type=float)
    s.add_argument('--duration', type=float)
    k = sub.add_parser('skin')
    k.add_argument('a')
    k.add_argument('b')
    k.add_argument('--pos-tol', type=float, required=True)
    k.add_argument('--normal-deg', type=float, required=True)
    args = p.parse_args()
    try:
        if args.cmd == 'sample':
            ok = cmp_sample(args.a, args.b, args.tol, args.lin_rel, args.duration)
        else:
            ok = cmp_skin(args.a, args.b, args.pos_tol, args.normal_deg)
    except Mismatch as e:
        print(f'compare.py {args.cmd}: {e}')
        sys.exit(2)
    sys.exit(0 if ok else 1)


if __name__ == '__main__':
    main()
