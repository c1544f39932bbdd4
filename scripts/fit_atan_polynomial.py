#!/usr/bin/python3
"""The polynomial behind polyAtan2Pair in bake/runtime/tclip.cpp: atan(t) = t * g(t^2) on [0, 1], g of degree 13
in s = t^2, fitted by weighted least squares at 4000 Chebyshev nodes of s (weight ~ t, so that the error of
atan itself is what is minimized). Prints the coefficients (lowest degree first) and the largest error of
t * g(t^2) against atan(t) over 200,001 points. Needs numpy (Debian's python3-numpy)."""
import numpy as np
from numpy.polynomial import chebyshev as C, polynomial as P

DEGREE = 13
n = 4000
x = np.cos(np.pi * (np.arange(n) + 0.5) / n)  # Chebyshev nodes on [-1, 1]
s = (x + 1) / 2
g = np.arctan(np.sqrt(s)) / np.sqrt(s)
cheb = C.chebfit(x, g, DEGREE, w=np.sqrt(s) + 1e-3)
coeffs = np.zeros(1)
for k, a in enumerate(C.cheb2poly(cheb)):  # in x; substitute x = 2 s - 1
    coeffs = P.polyadd(coeffs, a * P.polypow([-1, 2], k))
t = np.linspace(0, 1, 200001)
err = np.max(np.abs(t * P.polyval(t * t, coeffs) - np.arctan(t)))
print(",\n".join("%.17g" % c for c in coeffs))
print(f"largest |t g(t^2) - atan t| on [0, 1]: {err:.2g}")
