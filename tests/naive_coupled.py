"""Slow reference for the coupled contact: the nonlinear equations of a mass-normalized modal base
with the Hertz normal contact (loss of contact allowed) and saturated constant friction, integrated
by scipy's DOP853 (independent of the library's eigenvalue analysis).

    q'' + 2 xi w q' + w^2 q = -(mu0 t + n) N(u_n),   u_n = n . q,
    N(u_n) = C_H max(delta_r + u_n, 0)^(3/2),       C_H = N0 / delta0^(3/2),

the rail's position delta_r chosen so that N = N0 at the static point (the model's normal load is
the load at equilibrium). Returns t, u_n - u_n,st and the normal force.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp


def integrate(freq_hz, zeta, t_dir, n_dir, mu0, n0, delta0, duration, q0_scale=1e-9, max_step=None, law=None,
              q0=None, sample=None):
    """``law``: None for the saturated constant friction -mu0 N along t; else a function (w, N) -> F [N]
    of the lateral contact velocity w = t . q' and the normal load, the lateral force along t (the model's
    law, evaluated by the caller), with F_st = law(0, N0) in the static point. ``q0``: the initial
    displacement from the static point (default q0_scale in every mode); ``sample``: the output step."""
    if law is not None:
        return _integrate_law(freq_hz, zeta, t_dir, n_dir, n0, delta0, duration, law, q0, max_step, sample)
    w = 2 * np.pi * np.asarray(freq_hz, float)
    t_dir, n_dir = np.asarray(t_dir, float), np.asarray(n_dir, float)
    zeta = np.asarray(zeta, float)
    drive = mu0 * t_dir + n_dir
    q_st = -drive * n0 / w ** 2                       # linear modal statics under N0
    u_st = float(n_dir @ q_st)
    delta_r = delta0 - u_st
    c_h = n0 / delta0 ** 1.5

    def normal(u):
        d = delta_r + u
        return c_h * d ** 1.5 if d > 0 else 0.0

    def rhs(_, y):
        m = len(w)
        q, v = y[:m], y[m:]
        force = -drive * normal(float(n_dir @ q))
        return np.concatenate([v, force - 2 * zeta * w * v - w ** 2 * q])

    y0 = np.concatenate([q_st + q0_scale * np.ones_like(q_st), np.zeros_like(q_st)])
    step = max_step or 1.0 / (40 * max(freq_hz))
    sol = solve_ivp(rhs, (0.0, duration), y0, method="DOP853", rtol=1e-11, atol=1e-16, max_step=step,
                    dense_output=False, t_eval=np.arange(0.0, duration, step))
    q = sol.y[:len(w)]
    u = n_dir @ q - u_st
    force = np.array([normal(float(n_dir @ q[:, k])) for k in range(q.shape[1])])
    return sol.t, u, force


def growth_and_frequency(t, u):
    """(growth rate [1/s], frequency [Hz]) of a growing oscillation: a straight line through the
    log of its peaks over the second half, and the mean spacing of those peaks."""
    a = np.abs(u)
    k = np.flatnonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:])) + 1
    k = k[t[k] > 0.5 * t[-1]]
    slope = np.polyfit(t[k], np.log(a[k]), 1)[0]
    up = np.flatnonzero((u[:-1] < 0) & (u[1:] >= 0))
    up = up[t[up] > 0.5 * t[-1]]
    tz = t[up] - u[up] * (t[up + 1] - t[up]) / (u[up + 1] - u[up])
    return float(slope), float((len(tz) - 1) / (tz[-1] - tz[0]))


def _integrate_law(freq_hz, zeta, t_dir, n_dir, n0, delta0, duration, law, q0, max_step, sample):
    """The same equations with a general lateral law F(w, N) along t:
        q'' + 2 xi w q' + w^2 q = t F(t.q', N) - n N,  returns t, e = n.(q - q_st), N and t.q'."""
    w = 2 * np.pi * np.asarray(freq_hz, float)
    t_dir, n_dir = np.asarray(t_dir, float), np.asarray(n_dir, float)
    zeta = np.asarray(zeta, float)
    m = len(w)
    q_st = (t_dir * law(0.0, n0) - n_dir * n0) / w ** 2
    u_st = float(n_dir @ q_st)
    delta_r = delta0 - u_st
    c_h = n0 / delta0 ** 1.5

    def normal(u):
        d = delta_r + u
        return c_h * d ** 1.5 if d > 0 else 0.0

    def rhs(_, y):
        q, v = y[:m], y[m:]
        nl = normal(float(n_dir @ q))
        f = t_dir * (law(float(t_dir @ v), nl) if nl > 0 else 0.0) - n_dir * nl
        return np.concatenate([v, f - 2 * zeta * w * v - w ** 2 * q])

    y0 = np.concatenate([q_st + np.asarray(q0, float), np.zeros(m)])
    step = max_step or 1.0 / (40 * max(freq_hz))
    out = sample or step
    sol = solve_ivp(rhs, (0.0, duration), y0, method="DOP853", rtol=1e-11, atol=1e-16, max_step=step,
                    t_eval=np.arange(1, int(round(duration / out)) + 1) * out)
    q, v = sol.y[:m], sol.y[m:]
    e = n_dir @ q - u_st
    nl = np.array([normal(float(x)) for x in n_dir @ q])
    return sol.t, e, nl, t_dir @ v
