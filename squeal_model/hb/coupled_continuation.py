"""Continuation of a coupled-contact cycle (hb/coupled.py) in one parameter: the branch of mode-coupling
(or falling-friction) cycles with the normal contact, and its Hopf end (issue 28).

Unknowns y = (x, p): x the coupled balance's 4H + 2 unknowns (W_k, E_k, E_0, omega) and p the parameter
(contact_angle [rad], mu0 [-], lam [-], normal_load [N], speed [m/s], angle_of_attack [rad]), scaled by
y_s = (|W|, |E|, |E| + delta0, omega, p range) of the start cycle to y~ = y / y_s:

    predictor:  y~_pred = y~_j + ds t_j,   t_j = the secant (y~_j - y~_(j-1)) / |.|  (the first: along p),
    corrector:  r(x; p) = 0,   t_j . (y~ - y~_pred) = 0     (4H + 3 equations, MINPACK's hybrid method),

so the branch passes folds (p turns back along the arc). Step control: ds halved on a failed corrector,
times 1.3 after one that converged, within [ds_min, ds_max]. A branch stops at the range ends, at
``max_points``, when ds < ds_min, or where the amplitude falls below ``min_amplitude`` (default 2 % of
the start's) or passes through zero (Im W_1 changes sign; that point is dropped): its Hopf end. There the balance is solved once more with p free and the first harmonic held
at Im W_1 = eps (1e-5 of the start's |W|; the phase condition Re W_1 + ... = 0 stays), so that
p(eps) = p_H + O(eps^2): the Hopf point, which the complex-eigenvalue analysis of the coupled contact
(physics/mode_coupling.coupled_stability: its growth rate crossing zero) must give too.

Why not hb/continuation.py: that branch is of the lateral balance with its analytical AFT Jacobian and
Hill's multipliers; the coupled balance is scipy's hybrid method with a finite-difference Jacobian and
a monodromy matrix (``coupled_multipliers``), so the corrector here is the same scipy call with one
equation more (40 lines), not a second copy of the lateral one. Each point's multipliers are optional
(``stability``): about 0.1-1 s a point.

With the multipliers, the period-doubling and Neimark-Sacker points between two points (the count of
real mu < -1, or of complex pairs with |mu| > 1, changes: hb/bifurcations.py's count_outside) are located
by regula falsi (Illinois) on tau = log|mu| of the multiplier that crosses (the real negative one, or the
complex pair's, nearest the unit circle), each trial a coupled balance solved at fixed p from the cycle
interpolated between the two points and its monodromy matrix: ``bifurcations``.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..parameters import ModelParameters, ValidationError, check_range
from .bifurcations import count_outside, crossing_multiplier, illinois
from .coupled import CoupledHBCycle, _Problem, coupled_multipliers

__all__ = ["CoupledBranch", "continue_coupled_cycle", "COUPLED_PARAMETERS"]

# parameter -> (unit, validated range)
COUPLED_PARAMETERS = {"contact_angle": ("rad", (-1.5, 1.5)), "mu0": ("-", (0.0, 2.0)), "lam": ("-", (0.0, 1.0)),
                      "normal_load": ("N", (1.0, 1e6)), "speed": ("m/s", (0.1, 100.0)),
                      "angle_of_attack": ("rad", (-0.1, 0.1))}


@dataclass(eq=False)
class CoupledBranch:
    """A branch of coupled cycles: parameter, values [its unit], peak_to_peak [m/s] (lateral contact
    velocity), frequency_hz [Hz], normal_load_min [N] (0: the cycle leaves the rail), floquet_max [-] (nan:
    not computed), hopf (the Hopf end's value [its unit] and frequency [Hz], or None), end (why it stopped),
    cycles (the CoupledHBCycle of every point), bifurcations (with the multipliers: the period-doubling and
    Neimark-Sacker points located between points, each {"kind", "value", "peak_to_peak_velocity",
    "frequency_hz", "multiplier": [re, im], "between", "located"})."""
    parameter: str
    values: np.ndarray
    peak_to_peak: np.ndarray
    frequency_hz: np.ndarray
    normal_load_min: np.ndarray
    floquet_max: np.ndarray
    hopf: dict | None
    end: str
    seconds: float
    cycles: list = field(repr=False, default_factory=list)
    bifurcations: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"parameter": self.parameter, "unit": COUPLED_PARAMETERS[self.parameter][0],
                "points": [{"value": float(v), "peak_to_peak_velocity": float(a), "frequency_hz": float(f),
                            "normal_load_min_n": float(n), "floquet_max": None if not np.isfinite(m) else float(m),
                            "stable": None if not np.isfinite(m) else bool(m < 1.0)}
                           for v, a, f, n, m in zip(self.values, self.peak_to_peak, self.frequency_hz,
                                                    self.normal_load_min, self.floquet_max)],
                "hopf": self.hopf, "bifurcations": self.bifurcations, "end": self.end, "seconds": self.seconds}

    def plot(self, ax=None):
        """p-p lateral contact velocity against the parameter, the Hopf end marked."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(8, 4.8), constrained_layout=True)
        ax.plot(self.values, self.peak_to_peak, ".-", color="C0", label="coupled HB cycles")
        if self.hopf:
            ax.plot(self.hopf["value"], 0.0, "o", color="k", mfc="none", ms=9, label="Hopf")
        for b in self.bifurcations:
            ax.plot(b["value"], b["peak_to_peak_velocity"], "s" if b["kind"] == "neimark_sacker" else "D",
                    color="C3", mfc="none", ms=9, label=b["kind"].replace("_", "-"))
        ax.set(xlabel=f"{self.parameter} [{COUPLED_PARAMETERS[self.parameter][0]}]",
               ylabel="p-p lateral contact velocity [m/s]", title="branch of coupled-contact cycles (harmonic balance)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        return ax


def _problem(base, params, contact_angle, parameter, value, H, rail=None):
    if parameter == "contact_angle":
        return _Problem(base, params, float(value), H, rail)
    return _Problem(base, params.replace(**{parameter: float(value)}), contact_angle, H, rail)


def _value0(params, contact_angle, parameter, base):
    if parameter == "contact_angle":
        if contact_angle is None:
            raise ValidationError(["parameter = 'contact_angle' needs the start cycle's contact_angle [rad]"],
                                  "coupled continuation")
        return float(contact_angle)
    for g in (params.operating, params.friction):
        if hasattr(g, parameter):
            return float(getattr(g, parameter))
    raise KeyError(parameter)


def continue_coupled_cycle(cycle: CoupledHBCycle, base, params: ModelParameters, parameter: str, lo: float, hi: float,
                           *, contact_angle=None, direction: int = -1, ds: float = 0.02, ds_min: float = 1e-5,
                           ds_max: float = 0.1, max_points: int = 100, min_amplitude: float | None = None,
                           stability: bool = False) -> CoupledBranch:
    """Continue the coupled ``cycle`` (solved at ``params`` and ``contact_angle``) in ``parameter`` over
    [lo, hi] (module doc), first towards ``direction`` (+1: increasing p, -1: decreasing; 0: both ways from
    the start, joined, ``max_points`` each)."""
    from scipy.optimize import root
    t0 = time.perf_counter()
    p: list = []
    if parameter not in COUPLED_PARAMETERS:
        raise ValidationError([f"parameter = {parameter!r} is not one of {', '.join(COUPLED_PARAMETERS)}"],
                              "coupled continuation")
    unit, (vlo, vhi) = COUPLED_PARAMETERS[parameter]
    u = "" if unit == "-" else f" {unit}"   # the end messages' unit (none for a number)
    check_range(p, f"range of {parameter} (min)", lo, vlo, vhi, unit=unit)
    check_range(p, f"range of {parameter} (max)", hi, vlo, vhi, unit=unit)
    check_range(p, "max_points", max_points, 2, 10000)
    if direction not in (-1, 0, 1):
        p.append(f"direction = {direction!r} must be +1, -1 or 0")
    if not p and not lo < hi:
        p.append(f"range {lo!r}:{hi!r} of {parameter} is empty: MIN must be below MAX")
    v0 = _value0(params, contact_angle, parameter, base)
    if not p and not lo <= v0 <= hi:
        p.append(f"the start cycle's {parameter} = {v0!r} {unit} is outside the range [{lo!r}, {hi!r}]")
    if p:
        raise ValidationError(p, "coupled continuation")
    if direction == 0:
        kw = dict(contact_angle=contact_angle, ds=ds, ds_min=ds_min, ds_max=ds_max, max_points=max_points,
                  min_amplitude=min_amplitude, stability=stability)
        down = continue_coupled_cycle(cycle, base, params, parameter, lo, hi, direction=-1, **kw)
        up = continue_coupled_cycle(cycle, base, params, parameter, lo, hi, direction=1, **kw)
        cat = lambda a, b: np.concatenate([a[::-1], b[1:]])   # noqa: E731
        return CoupledBranch(parameter, cat(down.values, up.values), cat(down.peak_to_peak, up.peak_to_peak),
                             cat(down.frequency_hz, up.frequency_hz), cat(down.normal_load_min, up.normal_load_min),
                             cat(down.floquet_max, up.floquet_max), down.hopf or up.hopf,
                             f"{down.end}; {up.end}", time.perf_counter() - t0, down.cycles[::-1] + up.cycles[1:],
                             sorted(down.bifurcations + up.bifurcations, key=lambda b: b["value"]))
    H = len(cycle.W)
    x0 = np.concatenate([cycle.W.real, cycle.W.imag, cycle.E.real, cycle.E.imag, [cycle.E0, cycle.omega]])
    prob0 = _problem(base, params, contact_angle, parameter, v0, H, cycle.rail)
    amp0, ae = float(np.abs(cycle.W).max()), float(max(np.abs(cycle.E).max(), 1e-6 * prob0.delta0))
    ys = np.concatenate([np.full(2 * H, amp0), np.full(2 * H, ae), [ae + prob0.delta0, cycle.omega], [hi - lo]])
    floor = 0.02 * cycle.peak_to_peak_velocity if min_amplitude is None else float(min_amplitude)

    def r_of(y):
        return _problem(base, params, contact_angle, parameter, y[-1], H, cycle.rail).residual(y[:-1])

    yt = np.concatenate([x0, [v0]]) / ys
    t = np.zeros_like(yt)
    t[-1] = float(direction)
    points, cycles, vals = [yt], [cycle], [v0]
    end, hopf = "max_points", None
    while len(cycles) < max_points:
        ok = False
        while ds >= ds_min:
            yp = yt + ds * t
            tt = t.copy()
            sol = root(lambda z: np.concatenate([r_of(z * ys), [tt @ (z - yp)]]), yp, method="hybr",
                       options={"xtol": 1e-11, "maxfev": 60 * len(yp)})
            if sol.success or float(np.abs(r_of(sol.x * ys)).max()) < 1e-8:
                ok = True
                break
            ds *= 0.5
        if not ok:
            end = f"step below ds_min = {ds_min:g} (the corrector failed near {parameter} = {yt[-1] * ys[-1]:.6g}{u})"
            break
        y = sol.x * ys
        c = _problem(base, params, contact_angle, parameter, y[-1], H, cycle.rail).cycle(y[:-1])
        vals.append(float(y[-1]))
        t_new = sol.x - yt
        t = t_new / np.linalg.norm(t_new)
        yt = sol.x
        points.append(yt)
        cycles.append(c)
        ds = min(ds * 1.3, ds_max)
        if not lo <= y[-1] <= hi:
            end = f"range end {parameter} = {lo if y[-1] < lo else hi:g}{u}"
            break
        flipped = np.sign(c.W[0].imag) != np.sign(cycle.W[0].imag)   # through zero amplitude to the mirror branch
        if c.peak_to_peak_velocity < floor or flipped:
            end = "zero amplitude (Hopf point)"
            if flipped:   # a point past the Hopf end is not a cycle of this branch
                cycles.pop()
                points.pop()
                vals.pop()
            hopf = _locate_hopf(base, params, contact_angle, parameter, cycles[-1], vals[-1], ys, amp0)
            if hopf is None:
                end += "; the Hopf point was not located (the amplitude-held solve failed)"
            break
    values = np.array(vals)
    fm = np.full(len(cycles), np.nan)
    bif = []
    if stability:
        ms = [_multipliers(base, params, contact_angle, parameter, c, v) for c, v in zip(cycles, values)]
        fm = np.array([m.max_nontrivial for m in ms])
        for j in range(len(cycles) - 1):
            ca, cb = (count_outside(m.multipliers, m.trivial) for m in (ms[j], ms[j + 1]))
            for kind in (0, 1):
                if ca[kind] != cb[kind]:
                    b = _refine(base, params, contact_angle, parameter, cycles[j], cycles[j + 1], values[j],
                                values[j + 1], ms[j], ms[j + 1], kind, max(ca[kind], cb[kind]))
                    if b:
                        bif.append(b)
    return CoupledBranch(parameter, values, np.array([c.peak_to_peak_velocity for c in cycles]),
                         np.array([c.frequency_hz for c in cycles]), np.array([c.normal_load.min() for c in cycles]),
                         fm, hopf, end, time.perf_counter() - t0, cycles, bif)


def _multipliers(base, params, contact_angle, parameter, c, v):
    pr, ca = (params, float(v)) if parameter == "contact_angle" else \
        (params.replace(**{parameter: float(v)}), contact_angle)
    return coupled_multipliers(c, base, pr, contact_angle=ca, rail=c.rail)


def _tau(m, kind: int, rank: int) -> float:
    """The test function of the MonodromyResult m (hb/bifurcations.py's crossing_multiplier)."""
    return crossing_multiplier(m.multipliers, m.trivial, kind, rank)[0]


def _refine(base, params, contact_angle, parameter, a, b, pa, pb, ma, mb, kind, rank, max_iter=12):
    """Regula falsi (Illinois) on _tau between the points a (at pa) and b (at pb): the coupled balance at fixed p
    from the interpolated cycle, its multipliers (module doc). The located point's dict, or None."""
    from .coupled import solve_coupled_cycle
    ta, tb = _tau(ma, kind, rank), _tau(mb, kind, rank)
    if not (np.isfinite(ta) and np.isfinite(tb)) or np.sign(ta) == np.sign(tb):
        return None
    a0, b0 = pa, pb

    def at(p, _s):
        f = (p - a0) / (b0 - a0)   # the cycle interpolated between the two branch points
        guess = (a.W + f * (b.W - a.W), a.E + f * (b.E - a.E), a.E0 + f * (b.E0 - a.E0),
                 a.omega + f * (b.omega - a.omega))
        pr, ca = (params, float(p)) if parameter == "contact_angle" else \
            (params.replace(**{parameter: float(p)}), contact_angle)
        try:
            c = solve_coupled_cycle(base, pr, guess, contact_angle=ca, rail=a.rail)
        except ValidationError:
            return None
        m = coupled_multipliers(c, base, pr, contact_angle=ca, rail=a.rail)
        t = _tau(m, kind, rank)
        return None if not np.isfinite(t) else (t, (c, m))

    best = illinois(at, pa, ta, pb, tb, 1e-9, max_iter)
    if best is None:
        return None
    p, (c, m), t = best
    z = crossing_multiplier(m.multipliers, m.trivial, kind, rank)[1]
    return {"kind": "period_doubling" if kind == 0 else "neimark_sacker", "value": float(p),
            "peak_to_peak_velocity": c.peak_to_peak_velocity, "frequency_hz": c.frequency_hz,
            "multiplier": [float(z.real), float(z.imag)], "between": [float(a0), float(b0)],
            "located": f"regula falsi on log|mu| (|log|mu|| = {abs(t):.1e})"}


def _locate_hopf(base, params, contact_angle, parameter, c: CoupledHBCycle, value, ys, amp0):
    """The Hopf point: the balance with p free and Im W_1 held at eps = 1e-5 |W|_start (module doc);
    {"value", "frequency_hz", "amplitude"} or None when the solve fails."""
    from scipy.optimize import root
    H = len(c.W)
    eps = 1e-5 * amp0 * (1.0 if c.W[0].imag >= 0 else -1.0)
    scale = abs(eps) / abs(c.W[0].imag) if c.W[0].imag != 0 else 1e-3   # > 0: the cycle kept, not mirrored
    x = np.concatenate([c.W.real * scale, c.W.imag * scale, c.E.real * scale, c.E.imag * scale,
                        [c.E0, c.omega], [value]])
    ys2 = ys.copy()
    ys2[:4 * H] *= scale

    def g(z):
        y = z * ys2
        r = _problem(base, params, contact_angle, parameter, y[-1], H, c.rail).residual(y[:-1])
        return np.concatenate([r, [(y[H] - eps) / abs(eps)]])

    sol = root(g, x / ys2, method="hybr", options={"xtol": 1e-13, "maxfev": 400 * len(x)})
    y = sol.x * ys2
    if not (sol.success or float(np.abs(g(sol.x)).max()) < 1e-8):
        return None
    return {"value": float(y[-1]), "frequency_hz": float(y[-2] / (2 * math.pi)), "amplitude": float(abs(eps))}
