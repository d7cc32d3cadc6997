"""Slow, obviously correct reference implementations for the tests.

Everything here is written straight from ../shared/model-spec.md, independently of the
library: the friction law from its formulas, and textbook Newmark (gamma = 1/2,
beta = 1/4) on the *relative* equations of motion,

    M q_dd + C q_d + K q = -Phi^T N (mu(s) - mu_st),   s = alpha + Phi q_d / V,

with the full n-dimensional Newton iteration on the unknown acceleration (no scalar
reduction) and a dense linear solve per iteration.
"""
import math

import numpy as np


def naive_mu(s, f22, N, mu0=0.3, kappa=0.05, lam=0.2):
    if s == 0.0:
        return 0.0
    mu_sat = mu0 * (1 - lam * math.exp(-kappa / abs(s)))
    x = f22 * abs(s) / (mu_sat * N)
    f = x - x ** 2 / 3 + x ** 3 / 27 if x < 3 else 1.0
    return math.copysign(mu_sat * f, s)


def naive_dmu(s, f22, N, h=1e-9, **kw):
    return (naive_mu(s + h, f22, N, **kw) - naive_mu(s - h, f22, N, **kw)) / (2 * h)


def naive_mu_combined(eta, xi, phi, f11, f22, f23, N, mu0=0.3, kappa=0.05, lam=0.2):
    """-F_y / N of the combined Shen-Hedrick-Elkins law, from its formulas: Kalker's linear forces
    F'x = -f11 xi, F'y = -f22 eta - f23 phi, saturated by the cubic with mu_sat of r = |(xi, eta)|."""
    px, py = -f11 * xi, -f22 * eta - f23 * phi
    fp = math.hypot(px, py)
    if fp == 0.0:
        return 0.0
    r = math.hypot(xi, eta)
    mu_sat = mu0 * (1 - lam * math.exp(-kappa / r)) if r > 0 else mu0
    u = fp / (mu_sat * N)
    F = mu_sat * N * (u - u ** 2 / 3 + u ** 3 / 27) if u < 3 else mu_sat * N
    return -(F * py / fp) / N


def naive_newmark(m, c, k, phi, q0, v0, alpha, V, N, f22, dt, n_steps, mu0=0.3, kappa=0.05, lam=0.2, law=None):
    """Return (u_dot history, u history) of the relative motion, n_steps + 1 samples; ``law``: mu(s)
    (default the lateral law of f22, N, mu0, kappa, lam)."""
    M, C, K = np.diag(m), np.diag(c), np.diag(k)
    if law is None:
        def law(s):
            return naive_mu(s, f22, N, mu0, kappa, lam)
    mu_st = law(alpha)

    def force(v):
        s = alpha + float(phi @ v) / V
        return -phi * N * (law(s) - mu_st)

    def dforce_dv(v):
        s = alpha + float(phi @ v) / V
        d = (law(s + 1e-10) - law(s - 1e-10)) / 2e-10
        return -np.outer(phi, phi) * N * d / V

    q, v = np.array(q0, float), np.array(v0, float)
    a = np.linalg.solve(M, force(v) - C @ v - K @ q)
    ud, u = [float(phi @ v)], [float(phi @ q)]
    beta, gamma = 0.25, 0.5
    for _ in range(n_steps):
        a_new = a.copy()
        for _it in range(50):
            v_new = v + dt * ((1 - gamma) * a + gamma * a_new)
            q_new = q + dt * v + dt * dt * ((0.5 - beta) * a + beta * a_new)
            R = M @ a_new + C @ v_new + K @ q_new - force(v_new)
            J = M + gamma * dt * (C - dforce_dv(v_new)) + beta * dt * dt * K
            da = np.linalg.solve(J, -R)
            a_new = a_new + da
            if np.max(np.abs(da)) <= 1e-14 * (np.max(np.abs(a_new)) + 1e-30):
                break
        v_new = v + dt * ((1 - gamma) * a + gamma * a_new)
        q_new = q + dt * v + dt * dt * ((0.5 - beta) * a + beta * a_new)
        q, v, a = q_new, v_new, a_new
        ud.append(float(phi @ v))
        u.append(float(phi @ q))
    return np.array(ud), np.array(u)
