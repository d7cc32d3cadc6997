"""Slow reference: exact Kirchhoff natural frequencies of a thin annular plate, clamped at the
inner radius a and free at the outer radius b, with n nodal diameters.

    w = W(r) cos n theta,  W = A J_n(k r) + B Y_n(k r) + C I_n(k r) + D K_n(k r),
    k^4 = rho h omega^2 / D,  D = E h^3 / (12 (1 - nu^2))

Boundary conditions: r = a: W = 0, W' = 0; r = b (free): the radial moment and the Kirchhoff
effective shear vanish,

    M_r = 0:  W'' + nu (W'/r - n^2 W / r^2) = 0
    V_r = 0:  (lap_n W)' - (1 - nu) n^2 (W'/r^2 - W/r^3) = 0,    lap_n = d2/dr2 + (1/r) d/dr - n^2/r^2

with lap_n J_n(kr) = -k^2 J_n(kr) (also Y_n) and lap_n I_n(kr) = +k^2 I_n(kr) (also K_n). The
frequencies are the roots in k of the 4 x 4 determinant (columns scaled to unit max, which
does not move its roots), bracketed on a grid and refined by Brent's method.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq
from scipy.special import iv, ivp, jv, jvp, kv, kvp, yv, yvp


def _matrix(kb, n, a, b, nu):
    k = kb / b
    A = np.zeros((4, 4))
    for j, (f, fp, s) in enumerate(((jv, jvp, -1), (yv, yvp, -1), (iv, ivp, 1), (kv, kvp, 1))):
        A[0, j] = f(n, k * a)
        A[1, j] = k * fp(n, k * a, 1)
        x = k * b
        W, W1, W2 = f(n, x), k * fp(n, x, 1), k * k * fp(n, x, 2)
        A[2, j] = W2 + nu * (W1 / b - n * n * W / b ** 2)
        A[3, j] = s * k ** 3 * fp(n, x, 1) - (1 - nu) * n * n * (W1 / b ** 2 - W / b ** 3)
    return A / np.abs(A).max(axis=0)


def _det(kb, n, a, b, nu):
    return float(np.linalg.det(_matrix(kb, n, a, b, nu)))


def annular_plate_frequencies(n, a, b, h, E, nu, rho, count=2, kb_max=16.0, grid=800):
    """The first ``count`` frequencies [Hz] (0, 1, ... nodal circles) for n nodal diameters."""
    g = np.linspace(0.3, kb_max, grid)
    d = np.array([_det(x, n, a, b, nu) for x in g])
    roots = []
    for i in np.flatnonzero(d[:-1] * d[1:] < 0):
        r = brentq(_det, g[i], g[i + 1], args=(n, a, b, nu), xtol=1e-13)
        if abs(_det(r, n, a, b, nu)) < 1e-6:      # a root, not a jump
            roots.append(r)
        if len(roots) == count:
            break
    D = E * h ** 3 / (12 * (1 - nu ** 2))
    return [(kb / b) ** 2 * math.sqrt(D / (rho * h)) / (2 * math.pi) for kb in roots]
