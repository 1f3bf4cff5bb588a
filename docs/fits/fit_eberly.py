#!/usr/bin/env python3
"""Fits the FAST slerp coefficients of src/poly.h (Debian's python3-numpy and python3-scipy).

Eberly ("A Fast and Accurate Algorithm for Computing SLERP", 2011) writes
    f(s, x) = sin(s A) / sin(A) = s (1 + b1 (1 + b2 (1 + ... (1 + bn)))),  x = cos A,
    b_k = (u_k s^2 - v_k)(x - 1),  u_k = 1 / (k (2k + 1)),  v_k = k / (2k + 1)  (Taylor),
and scales the last term by a fitted mu. Here all 2n coefficients are fitted instead, for the
weight the kernels use, f(s, x) / (2x) with s in [0, 2] and A in [0, pi/4] (interpolation from
the midpoint), by least squares reweighted towards the largest errors (a minimax fit).
Prints the largest error on a finer grid and the coefficients, u_1, v_1, u_2, v_2, ...
"""
import numpy as np
from scipy.optimize import least_squares


def weight(a, t):
    th = 2 * a
    safe = np.where(th < 1e-12, 1.0, np.sin(th))
    return np.where(th < 1e-12, t, np.sin(t * th) / safe)


def model(p, n, s, x):
    acc = np.ones_like(x)
    for k in range(n, 0, -1):
        acc = 1 + (p[2 * k - 2] * s * s - p[2 * k - 1]) * (x - 1) * acc
    return s * acc / (2 * x)


def grid(na, nt):
    a, t = np.meshgrid(np.linspace(0, np.pi / 4, na), np.linspace(0, 1, nt))
    return a.ravel(), t.ravel()


def fit(n):
    a, t = grid(121, 81)
    f = weight(a, t)
    p = np.array([c for k in range(1, n + 1) for c in (1 / (k * (2 * k + 1)), k / (2 * k + 1))])
    w = np.ones_like(f)
    for _ in range(60):
        p = least_squares(lambda p: w * (model(p, n, 2 * t, np.cos(a)) - f), p,
                          xtol=1e-15, ftol=1e-15, gtol=1e-15).x
        e = np.abs(model(p, n, 2 * t, np.cos(a)) - f)
        w = w * (1 + 5 * (e / e.max()) ** 2)
        w /= w.mean()
    a, t = grid(700, 401)
    return p, np.abs(model(p, n, 2 * t, np.cos(a)) - weight(a, t)).max()


if __name__ == "__main__":
    for n in (3, 4, 5):
        p, err = fit(n)
        print("n = %d: max error %.3e" % (n, err))
        print("   ", ", ".join("%.9e" % c for c in p))
