#!/usr/bin/env python3
"""The coefficients of `beckmann_phi` in crates/brdfkit/src/microfacet.rs.

Beckmann's Smith term in the form the masking code uses is 2 A(w) = 2 |cos| + s phi(a), with
s = sqrt(ax^2 x^2 + ay^2 y^2), a = |cos| / s and

    phi(a) = exp(-a^2) / sqrt(pi) - a erfc(a),

a smooth function falling from 1/sqrt(pi) at a = 0 to below 1e-7 at a = 3.5. In f32 lanes it is
a rational function P(a) / Q(a) of degrees (6, 6) on [0, 3.5] (0 beyond), fitted here by
linearised least squares (P - phi Q, divided by the last Q; Sanathanan & Koerner 1963),
reweighted towards the minimax error (Lawson 1961). Prints the largest error of the fit in
exact arithmetic and evaluated in f32 (absolute, and relative to 2 A), and the coefficients of P
and Q, highest degree first, Q's constant term 1.

    pip install numpy
    python3 tools/fit_beckmann_phi.py
"""

import math

import numpy as np

M, N, A_MAX = 6, 6, 3.5

a = np.linspace(0.0, A_MAX, 8000)
phi = np.exp(-a * a) / math.sqrt(math.pi) - a * np.array([math.erfc(x) for x in a])

q_prev = np.ones_like(a)
w = np.ones_like(a)
for _ in range(40):
    V = np.hstack([np.vander(a, M + 1, increasing=True), -phi[:, None] * np.vander(a, N + 1, increasing=True)[:, 1:]])
    s = w / q_prev
    c, *_ = np.linalg.lstsq(V * s[:, None], phi * s, rcond=None)
    p = c[: M + 1]
    q = np.concatenate([[1.0], c[M + 1 :]])
    q_prev = np.polyval(q[::-1], a)
    err = np.polyval(p[::-1], a) / q_prev - phi
    w = w * np.sqrt(np.abs(err) / np.abs(err).max())
    w = w / w.max()
assert q_prev.min() > 0.5, "the denominator must stay away from zero on the range"


def horner32(coeffs_low_first, x):
    acc = np.float32(coeffs_low_first[-1])
    for k in coeffs_low_first[::-1][1:]:
        acc = (acc * x + np.float32(k)).astype(np.float32)
    return acc


x32 = a.astype(np.float32)
v32 = (horner32(p, x32) / horner32(q, x32)).astype(np.float64)
print(f"largest error of the fit: {np.abs(err).max():.2e}")
print(f"evaluated in f32: {np.abs(v32 - phi).max():.2e} absolute, {(np.abs(v32 - phi) / (2 * a + phi)).max():.2e} of 2 A")
print(f"phi({A_MAX}) = {math.exp(-A_MAX**2) / math.sqrt(math.pi) - A_MAX * math.erfc(A_MAX):.2e}")
print("P:", ",\n".join(f"{x:.10e}" for x in p[::-1]))
print("Q:", ",\n".join(f"{x:.10e}" for x in q[::-1]))
