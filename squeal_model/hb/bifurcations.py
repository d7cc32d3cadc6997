"""Bifurcations of a branch of HB cycles, from Hill's Floquet multipliers.

Test functions between two branch points (the multipliers mu of :mod:`.hill`, the trivial
one left out):

    period doubling:  the count of real mu < -1 changes;  tau = log|mu| of the real negative
                      multiplier nearest the unit circle;
    Neimark-Sacker:   the count of complex pairs with |mu| > 1 changes;  tau = log|mu| of the
                      complex multiplier nearest the circle;
    fold:             the p component of the continuation's tangent changes sign
                      (:mod:`.continuation`).

A crossing is located by regula falsi (Illinois) on tau: HB solves at fixed p from the cycle
interpolated between the two points, Hill at each (``refine_crossing``).

Hopf: at a branch's zero-amplitude end the balance is re-solved for (x, omega, p) with
Im W_1 held at eps (1e-7 m/s), p(eps) = p_H + O(eps^2) (``locate_hopf``); the stability
analysis's crossing xi_eq = 0 (Brent on :func:`squeal_model.stability`) is ``hopf_crossing``.
"""
from __future__ import annotations

import numpy as np

from ..parameters import ModelParameters
from .newton import HBError, newton
from .periodic import HBCycle, _System, solve_cycle

__all__ = ["PARAMETERS", "hopf_crossing", "locate_hopf", "refine_crossing", "count_outside", "test_function",
           "crossing_multiplier", "illinois",
           "safe_stability", "params_at", "value_of"]

# parameter -> (ModelParameters field, unit, validated range)
PARAMETERS = {"angle_of_attack": ("angle_of_attack", "rad", (-0.1, 0.1)), "speed": ("speed", "m/s", (0.0, 100.0)),
              "normal_load": ("normal_load", "N", (0.0, 1e6)), "mu0": ("mu0", "-", (0.0, 2.0)),
              "lam": ("lam", "-", (0.0, 1.0)),
              "contact_position": ("contact_position", "m", (-1.0, 1.0))}   # within the base's phi table


def source_of(cycle: HBCycle):
    """The base a cycle's balance is solved on: its source base with the phi table where it has
    one (its ``base`` is that at its contact position), else its base."""
    return cycle.source_base if cycle.source_base is not None else cycle.base


def moving_systems(cycle: HBCycle, parameter: str):
    """(base, reuse receptance?) of the balance along ``parameter``: the contact position moves phi,
    so each value gets the source base's phi there and its own receptance; any other parameter
    keeps the cycle's base and its receptance."""
    if parameter == "contact_position":
        return source_of(cycle), False
    return cycle.base, True


def params_at(params: ModelParameters, name: str, value: float) -> ModelParameters:
    return params.replace(**{PARAMETERS[name][0]: float(value)})


def value_of(params: ModelParameters, name: str) -> float:
    f = PARAMETERS[name][0]
    for g in (params.operating, params.friction, params.contact):
        if hasattr(g, f):
            return float(getattr(g, f))
    raise KeyError(name)


def _mode_stability(base, params: ModelParameters, rail=None):
    """The stability analysis per mode (frequency_hz, damping_ratio): the paper's on the rigid rail,
    on a rail (its blocks, track/blocks.py) the wheel's modes with the rail's states
    (physics/track_coupling.stability_on_track on the blocks' own state space)."""
    if rail is None:
        from .. import stability
        return stability(base, params)
    from ..physics.track_coupling import stability_on_track
    return stability_on_track(base, params, rail.state_space())


def hopf_crossing(base, params: ModelParameters, name: str, mode: int, lo: float, hi: float, rail=None):
    """Parameter value in [lo, hi] where the stability analysis's xi_eq of ``mode`` crosses
    zero (Brent), or None when it does not change sign there; ``rail``: on that rail's blocks."""
    from scipy.optimize import brentq

    def xi(v):
        return float(_mode_stability(base, params_at(params, name, v), rail).damping_ratio[mode])

    a, b = xi(lo), xi(hi)
    if np.sign(a) == np.sign(b):
        return None
    return brentq(xi, lo, hi, xtol=1e-14 * max(abs(lo), abs(hi)), rtol=1e-13)


def test_function(cycle, kind: int, rank: int = 1) -> float:
    """log|mu| of the ``rank``-th largest non-trivial multiplier among the real negative ones
    (kind 0) or the complex pairs (kind 1, one per pair): the test function of the crossing
    that changes the count outside the unit circle from rank - 1 to rank."""
    return crossing_multiplier(cycle.floquet, cycle.hill.trivial, kind, rank)[0]


def crossing_multiplier(mult, trivial: int, kind: int, rank: int = 1):
    """(tau, mu): log|mu| and mu of the ``rank``-th largest of ``mult`` but the ``trivial`` one among the
    real negative multipliers (kind 0) or the complex pairs (kind 1, the one of positive imaginary part);
    (-inf, None) when there are fewer: test_function's, for any multipliers (Hill's, a monodromy's)."""
    m = np.delete(np.asarray(mult), trivial)
    real = np.abs(m.imag) <= 1e-9 * np.abs(m)
    sel = m[real & (m.real < 0)] if kind == 0 else m[~real & (m.imag > 0)]
    if len(sel) < rank:
        return -np.inf, None
    k = np.argsort(np.log(np.abs(sel)))[::-1][rank - 1]
    return float(np.log(np.abs(sel[k]))), complex(sel[k])


def safe_stability(c):
    """Hill's multipliers of c, or (floquet None, floquet_max nan) when Hill's Newton fails:
    the point's stability is then unknown, the branch goes on."""
    from .hill import with_stability
    try:
        with_stability(c)
    except HBError as exc:
        c.floquet, c.floquet_max, c.hill = None, float("nan"), None
        c.stability_error = str(exc)
    return c


def count_outside(mult, trivial):
    m = np.delete(mult, trivial)
    real = np.abs(m.imag) <= 1e-9 * np.abs(m)
    return int(np.sum(real & (m.real < -1.0))), int(np.sum(~real & (np.abs(m) > 1.0)) // 2)


def locate_hopf(cycle: HBCycle, parameter: str, lo: float, hi: float, eps: float = 1e-7, sign: float | None = None,
                shift: float = 0.0):
    """The Hopf point at the zero-amplitude end of a branch: the HB equations solved for
    (x, omega, p) with the first harmonic's amplitude held at Im W_1 = eps sign [m/s] (tiny),
    p(eps) = p_H + O(eps^2) (Newton from ``cycle`` scaled down). Returns the bifurcation dict."""
    H = cycle.harmonics
    params0 = cycle.params
    base, reuse = moving_systems(cycle, parameter)
    sgn = (np.sign(cycle.W[0].imag) or 1.0) if sign is None else sign
    x0 = cycle.x * (eps / abs(cycle.W[0].imag))
    proto = _System(base, params0, H, cycle.samples, rail=cycle.rail)
    ys = np.concatenate([np.full(2 * H, eps), [cycle.omega], [hi - lo]])

    def at(v):
        return _System(base, params_at(params0, parameter, v), H, aft=proto.aft, rec=proto.rec if reuse else None,
                       rail=cycle.rail)

    def fun(yt):
        y = yt * ys
        sysm = at(y[-1])
        r, J = sysm.fun(y[:-1])
        dp = 1e-6 * (hi - lo)
        rp = at(y[-1] + dp).fun(y[:-1])[0]
        rm = at(y[-1] - dp).fun(y[:-1])[0]
        Jf = np.hstack([J * ys[:-1], ((rp - rm) / (2 * dp) * ys[-1])[:, None]])
        row = np.zeros(len(yt))
        row[1] = 1.0
        return np.concatenate([r, [yt[1] - sgn]]), np.vstack([Jf, row])

    y0 = np.concatenate([x0, [cycle.omega], [value_of(params0, parameter) + shift]]) / ys
    y, _, _, it, nr = newton(fun, y0, rscale=np.ones(len(y0)), yscale=np.ones(len(y0)), rtol=1e-12, xtol=1e-12,
                             max_iter=30, what=f"Hopf point in {parameter}")
    y = y * ys
    return {"kind": "hopf", "value": float(y[-1]), "peak_to_peak_velocity": 0.0,
            "frequency_hz": float(y[-2] / (2 * np.pi)), "between": None, "amplitude": eps, "y": y}


def illinois(at, pa: float, ta: float, pb: float, tb: float, tol: float, max_iter: int):
    """Regula falsi (Illinois) for the sign change of a test function between pa (its value ta) and pb (tb):
    ``at(p, s)`` -> (t, payload), or None to stop, s the fraction of the current bracket at p. Stops when
    |t| < tol or the bracket has closed to 1e-12; returns the last (p, payload, t), or None."""
    best, side = None, 0
    for _ in range(max_iter):
        s = ta / (ta - tb)
        p = pa + s * (pb - pa)
        got = at(p, s)
        if got is None:
            break
        t, payload = got
        best = (p, payload, t)
        if abs(t) < tol or abs(pb - pa) < 1e-12 * max(abs(pa), abs(pb), 1e-300):
            break
        if np.sign(t) == np.sign(ta):
            pa, ta = p, t
            if side == -1:
                tb *= 0.5
            side = -1
        else:
            pb, tb = p, t
            if side == 1:
                ta *= 0.5
            side = 1
    return best


def refine_crossing(a: HBCycle, b: HBCycle, parameter: str, kind: int, rank: int = 1, max_iter: int = 8) -> dict:
    """Regula falsi (Illinois) on the test function tau = log|mu| (:func:`test_function`)
    between the branch points a and b: HB solves at fixed p from the interpolated cycle, Hill's
    multipliers at each. Returns the located value, p-p, frequency and tau there."""
    pa, pb = value_of(a.params, parameter), value_of(b.params, parameter)

    def at(p, s):
        W, om = a.W + s * (b.W - a.W), a.omega + s * (b.omega - a.omega)
        try:
            c = solve_cycle(source_of(a), params_at(a.params, parameter, p), W, om, harmonics=a.harmonics,
                            samples=a.samples, name=a.name, rail=a.rail)
        except HBError:
            return None
        safe_stability(c)
        return None if c.floquet is None else (test_function(c, kind, rank), c)

    best = illinois(at, pa, test_function(a, kind, rank), pb, test_function(b, kind, rank), 1e-10, max_iter)
    if best is None:
        return {}
    p, c, t = best
    return {"value": float(p), "peak_to_peak_velocity": c.peak_to_peak_velocity, "frequency_hz": c.frequency_hz,
            "located": f"regula falsi on log|mu| (|log|mu|| = {abs(t):.1e})"}


