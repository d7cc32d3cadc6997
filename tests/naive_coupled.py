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


def integrate_on_rail(freq_hz, zeta, t_dir, n_dir, n0, delta0, duration, law, rails, q0, max_step, sample):
    """The equations of _integrate_law with the rail under the contact (core/common/sq_normal.h, "On a
    rail"), written from the rail's state-space form (track/blocks.py's BlockStates: x' = a x + b p,
    v = c x + d p, u = cu x): ``rails`` a list of (t_d, n_d, states) per direction, the contact frame's
    components. The rail takes p_d = -(t_d F + n_d P), P = -(N - N0); the creepage takes the relative
    w = t . q' - sum t_d v_d (through the feedthroughs an implicit equation in w, solved by brentq at
    every evaluation), Hertz the relative e = n . q - sum n_d u_d. The rail starts at rest under the
    static lateral force (x = -a^-1 b p), N = N0 there. Returns t, e (from the static point), N and the
    wheel's t . q'."""
    from scipy.optimize import brentq
    w = 2 * np.pi * np.asarray(freq_hz, float)
    t_dir, n_dir = np.asarray(t_dir, float), np.asarray(n_dir, float)
    zeta = np.asarray(zeta, float)
    m = len(w)
    f_st = law(0.0, n0)
    q_st = (t_dir * f_st - n_dir * n0) / w ** 2
    sizes = [s.n_states for _, _, s in rails]
    x_st = [-np.linalg.solve(s.a, s.b * (-td * f_st)) for td, _, s in rails]
    e_st = float(n_dir @ q_st) - sum(nd * float(s.cu @ x) for (_, nd, s), x in zip(rails, x_st))
    delta_r = delta0 - e_st
    c_h = n0 / delta0 ** 1.5
    ftt = sum(td * td * s.d for td, _, s in rails)
    ftn = sum(td * nd * s.d for td, nd, s in rails)

    def normal(e):
        d = delta_r + e
        return c_h * d ** 1.5 if d > 0 else 0.0

    def split(y):   # the states are integrated as deviations from the static point (rtol then acts on them)
        xs, o = [], 2 * m
        for k, x0 in zip(sizes, x_st):
            xs.append(x0 + y[o:o + k])
            o += k
        return q_st + y[:m], y[m:2 * m], xs

    def contact(y):
        q, v, xs = split(y)
        e = float(n_dir @ q) - sum(nd * float(s.cu @ x) for (_, nd, s), x in zip(rails, xs))
        nl = normal(e)
        P = -(nl - n0)
        c0 = float(t_dir @ v) - sum(td * float(s.c @ x) for (td, _, s), x in zip(rails, xs)) + ftn * P
        if nl > 0 and ftt > 0:
            bound = 2.0 * nl + 1.0
            wr = brentq(lambda x: x - c0 - ftt * law(x, nl), c0 - ftt * bound, c0 + ftt * bound, xtol=1e-16, rtol=1e-15)
        else:
            wr = c0
        F = law(wr, nl) if nl > 0 else 0.0
        return q, v, xs, e, nl, P, F

    def rhs(_, y):
        q, v, xs, e, nl, P, F = contact(y)
        f = t_dir * F - n_dir * nl
        out = [v, f - 2 * zeta * w * v - w ** 2 * q]
        for (td, nd, s), x in zip(rails, xs):
            out.append(s.a @ x + s.b * (-(td * F + nd * P)))
        return np.concatenate(out)

    y0 = np.concatenate([np.asarray(q0, float), np.zeros(m)] + [np.zeros(k) for k in sizes])
    step = max_step or 1.0 / (40 * max(freq_hz))
    out = sample or step
    sol = solve_ivp(rhs, (0.0, duration), y0, method="DOP853", rtol=1e-11, atol=1e-16, max_step=step,
                    t_eval=np.arange(1, int(round(duration / out)) + 1) * out)
    es, nls, ws = [], [], []
    for k in range(sol.y.shape[1]):
        q, v, xs, e, nl, P, F = contact(sol.y[:, k])
        es.append(e - e_st)
        nls.append(nl)
        ws.append(float(t_dir @ v))
    return sol.t, np.array(es), np.array(nls), np.array(ws)
