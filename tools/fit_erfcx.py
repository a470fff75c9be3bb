#!/usr/bin/env python3
"""The coefficients of `gauss_erfc` in crates/brdfkit/src/lanes/poly.rs.

The scaled complementary error function erfcx(z) = exp(z^2) erfc(z) is written as t q(t) with
t = 1 / (1 + z/2), and q, a polynomial of degree 10, is fitted to erfcx(z) / t on t in (0, 1]
(z from infinity down to 0) by least squares with relative weights, reweighted towards the
minimax error. Prints the largest relative error and the coefficients, highest degree first.

    pip install numpy scipy
    python3 tools/fit_erfcx.py
"""

import numpy as np
from scipy.special import erfcx

DEGREE = 10

t = np.cos(np.linspace(0, np.pi, 6000)) * 0.5 + 0.5
t = t[t > 1e-7]
z = 2 * (1 - t) / t
q = erfcx(z) / t
w = 1 / np.abs(q)
V = np.vander(t, DEGREE + 1)
for _ in range(60):
    c, *_ = np.linalg.lstsq(V * w[:, None], q * w, rcond=None)
    r = (V @ c - q) / q
    w = w * (1 + 50 * np.abs(r) / np.abs(r).max())
print(f"largest relative error: {np.abs(r).max():.2e}")
print(",\n".join(f"{x:.10e}" for x in c))
