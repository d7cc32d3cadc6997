"""Slow reference of one step of the Hermite-hold scheme (core/common/sq_hermite.c), written from
its module doc with plain Python floats, one mode after another, and the step's scalar equation
solved by scipy's brentq instead of the core's safeguarded Newton:

    x' = E x + Phi (cF0 F + cD0 Fd + cF1 F' + cD1 Fd')        (per mode, the coefficient rows)
    w' = Phi . v',   F' = -N mu(s0 + w' inv_v),   D = dF/dw
    Fd' = D (S F' - L(x')),  L(x) = sum Phi (k q + c v) / m   (the force rate at the step's end)

Fd' is linear in F' and Fd' once w' is fixed, so r(w') = w' - Phi . v'(w') is one scalar
function; its root is bracketed by |F| <= N mu0. The coefficients are the core's
(``_kernel.coefficients``, checked against scipy in test_hermite.py); everything else is here."""
import math

import numpy as np
from scipy.optimize import brentq

from naive import naive_mu
from squeal_model import _kernel


def law(s, kf, mu0, kappa, lam):
    """mu (tests/naive.py) and dmu/ds of the creep law, differentiated here by hand: mu is odd in s, so
    dmu/ds = dmu/dr at r = |s|; mu_sat' = -mu0 lam exp(-kappa/r) kappa/r^2, and in the creep zone
    (x = kf r / mu_sat < 3) dmu/dr = mu_sat' f + mu_sat (1 - x/3)^2 x',  x' = kf / mu_sat - kf r mu_sat' / mu_sat^2."""
    mu = naive_mu(s, kf, 1.0, mu0, kappa, lam)
    r = abs(s)
    if r == 0.0:
        return mu, kf
    mu_sat = mu0 * (1 - lam * math.exp(-kappa / r))
    dsat = -mu0 * lam * math.exp(-kappa / r) * kappa / r ** 2
    x = kf * r / mu_sat
    if x >= 3.0:
        return mu, dsat
    f = x - x ** 2 / 3 + x ** 3 / 27
    dx = kf / mu_sat - kf * r * dsat / mu_sat ** 2
    return mu, dsat * f + mu_sat * (1 - x / 3) ** 2 * dx


def hermite_run(m, c, k, phi, h, q, v, nsteps, s0, inv_v, load, f22, mu0, kappa, lam):
    """(Q, V, w, F, Fd) after nsteps steps from (q, v), the force rate taken from the state at the start."""
    coef, _, _ = _kernel.coefficients("hermite", m, c, k, phi, h)
    n = len(m)
    row = lambda r, i: float(coef[r, i])  # noqa: E731
    kf = f22 / load
    q, v = [float(x) for x in q], [float(x) for x in v]
    S = sum(phi[i] ** 2 / m[i] for i in range(n))

    def L(qq, vv):
        return sum(phi[i] * (k[i] * qq[i] + c[i] * vv[i]) / m[i] for i in range(n))

    def force(w):
        mu, dmu = law(s0 + w * inv_v, kf, mu0, kappa, lam)
        return -load * mu, -load * dmu * inv_v

    w = sum(phi[i] * v[i] for i in range(n))
    F, D = force(w)
    Fd = D * (S * F - L(q, v))
    for _ in range(nsteps):
        # the new state as a function of (F', Fd'): base + F' a + Fd' b, per mode
        base_q = [row(0, i) * q[i] + row(1, i) * v[i] + row(4, i) * F + row(12, i) * Fd for i in range(n)]
        base_v = [row(2, i) * q[i] + row(3, i) * v[i] + row(6, i) * F + row(14, i) * Fd for i in range(n)]
        aq, av = [row(5, i) for i in range(n)], [row(7, i) for i in range(n)]
        bq, bv = [row(13, i) for i in range(n)], [row(15, i) for i in range(n)]

        def end_values(wn):
            Fn, Dn = force(wn)
            # Fd' = Dn (S Fn - L(base) - Fn L(a) - Fd' L(b))
            Fdn = Dn * (S * Fn - L(base_q, base_v) - Fn * L(aq, av)) / (1.0 + Dn * L(bq, bv))
            return Fn, Fdn

        def residual(wn):
            Fn, Fdn = end_values(wn)
            return wn - sum(phi[i] * (base_v[i] + av[i] * Fn + bv[i] * Fdn) for i in range(n))

        c0 = sum(phi[i] * base_v[i] for i in range(n))
        Gb = sum(phi[i] * av[i] for i in range(n))
        B = abs(Gb) * load * mu0 * 2.0 + 1e-9
        while residual(c0 - B) > 0.0 or residual(c0 + B) < 0.0:
            B *= 2.0
        wn = brentq(residual, c0 - B, c0 + B, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)
        Fn, Fdn = end_values(wn)
        q = [base_q[i] + aq[i] * Fn + bq[i] * Fdn for i in range(n)]
        v = [base_v[i] + av[i] * Fn + bv[i] * Fdn for i in range(n)]
        w, F, Fd = wn, Fn, Fdn
    return np.array(q), np.array(v), w, F, Fd
