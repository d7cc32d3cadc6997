"""Pseudo-arclength continuation of a harmonic-balance cycle in one operating parameter,
with the bifurcations read from Hill's Floquet multipliers.

Unknowns y = (x, omega, p): the velocity harmonics x = (a_1, b_1, ..., a_H, b_H) [m/s],
omega [rad/s] and the parameter p (angle_of_attack [rad], speed [m/s], normal_load [N], mu0
or lam [-]), scaled by y_s = (max(|W|, 0.5 alpha V_x), omega, p range) to y~ = y / y_s. With the balance
r(x, omega; p) and the phase condition of :mod:`.periodic` (2H + 1 equations):

    predictor:  y~_pred = y~_j + ds t_j,   [J(y_j); t_(j-1)^T] t_j = [0; 1], |t_j| = 1,
    corrector:  r(y) = 0,  t_j . (y~ - y~_pred) = 0     (Newton on 2H + 2 equations),

dr/dp by central differences (step 1e-6 of the range; the law's parameters enter F through
f22(N), mu_st and the creepage, so the analytical AFT Jacobian covers x and the balance
covers omega). Step control: ds *= clip(4 / iterations, 0.5, 1.5), halved on a failed
corrector, within [ds_min, ds_max]; a branch stops at the range ends, at ``max_points``,
below ``min_amplitude`` (the Hopf end) or when ds < ds_min (reported as such).

On a rail (the start cycle's ``rail``, its blocks: hb_cycle(..., track=...)) every balance of the
branch has the rail's Y(s)/s in its receptance (receptance.py) and every point's multipliers come
from the monodromy matrix with the rail's states (hill.with_stability, monodromy.py).

Bifurcations between consecutive points j, j+1 (test functions and their location in
:mod:`.bifurcations`; first by linear interpolation of the test function in the parameter, then, for period doublings and Neimark-Sacker points, by regula
falsi on log|mu| of the crossing multiplier with HB solves at fixed p: ``located`` says which):

    fold:             dp/ds (the tangent's p component t_p) changes sign; located by Brent's
                      method on t_p along the arc between the two points (each trial point
                      a corrector solve at its pseudo-arclength from the first), so that
                      |t_p| < 1e-9 at the reported fold;
    period doubling:  a real multiplier crosses -1 (count of real mu < -1 changes);
    Neimark-Sacker:   a complex pair crosses |mu| = 1 (count of such pairs changes);
    hopf:             the branch's end at zero amplitude (|W| below ``min_amplitude`` or Im W_1
                      changing sign): the HB equations re-solved for (x, omega, p) with
                      Im W_1 held at 1e-7 m/s, so p = p_H + O(1e-14) (``locate_hopf``); the
                      linear stability analysis's crossing (xi_eq of the mode = 0, Brent on
                      :func:`squeal_model.stability`, ``hopf_crossing``) is its check.

Why not a library: pacopy (natural and Euler-Newton continuation of equilibria of F(u, p)),
pycont-lite (matrix-free arclength for equilibria) and pycobi (a front end of AUTO-07p, a
Fortran build) were checked from their PyPI descriptions and documentation (not installed);
none takes Floquet multipliers of a periodic solution from the
caller for the bifurcation tests, and the corrector needs the analytical AFT Jacobian and
the phase condition; the predictor-corrector is 60 lines here.
"""
from __future__ import annotations

import time
import numpy as np

from ..parameters import ModelParameters, ValidationError, check_range
from .bifurcations import (PARAMETERS, _mode_stability, count_outside, hopf_crossing, locate_hopf, moving_systems,
                           params_at, refine_crossing, safe_stability, source_of, test_function, value_of)
from .branch import Branch
from .newton import HBError, newton
from .periodic import HBCycle, _System

__all__ = ["Branch", "continue_cycle", "PARAMETERS", "hopf_crossing", "locate_hopf", "cycle_from_hopf"]

def continue_cycle(cycle: HBCycle, parameter: str, lo: float, hi: float, *, direction: int = 0,
                   ds: float = 0.02, ds_min: float = 1e-5, ds_max: float = 0.08, max_points: int = 200,
                   min_amplitude: float | None = None, stability: bool = True, _refine_points: bool = True) -> Branch:
    """Continue ``cycle`` in ``parameter`` over [lo, hi] (module doc). ``direction``: +1 or -1
    (initial sense of the parameter), 0: both ways from the start, joined. ``ds``: first step
    in scaled arclength."""
    t0 = time.perf_counter()
    p: list = []
    if parameter not in PARAMETERS:
        raise ValidationError([f"parameter = {parameter!r} is not one of {', '.join(PARAMETERS)}"], "continuation")
    unit, (vlo, vhi) = PARAMETERS[parameter][1], PARAMETERS[parameter][2]
    u = "" if unit == "-" else f" {unit}"   # the end messages' unit (none for a number)
    check_range(p, f"range of {parameter} (min)", lo, vlo, vhi, unit=unit)
    check_range(p, f"range of {parameter} (max)", hi, vlo, vhi, unit=unit)
    if not p and not lo < hi:
        p.append(f"range {lo!r}:{hi!r} of {parameter} is empty: MIN must be below MAX")
    if not p:
        for v in (lo, hi):
            p += [f"{parameter} = {v!r} at the range end: {q}" for q in params_at(cycle.params, parameter, v).problems()]
    if not p and parameter == "contact_position":   # the positions the base's phi table covers
        ylo, yhi = source_of(cycle).contact_position_range
        if not ylo <= lo < hi <= yhi:
            p.append(f"range {lo!r}:{hi!r} m of contact_position is outside the modal base's phi table [{ylo:g}, "
                     f"{yhi:g}] m" + ("" if ylo < yhi else " (the base has no phi@Y table: position 0 only)"))
    v0 = value_of(cycle.params, parameter)
    if not p and not lo <= v0 <= hi:
        p.append(f"the start cycle's {parameter} = {v0!r} {unit} is outside the range [{lo!r}, {hi!r}]")
    check_range(p, "max_points", max_points, 2, 10000)
    if p:
        raise ValidationError(p, "continuation")
    if direction == 0:
        down = continue_cycle(cycle, parameter, lo, hi, direction=-1, ds=ds, ds_min=ds_min, ds_max=ds_max,
                              max_points=max_points // 2, min_amplitude=min_amplitude, stability=stability,
                              _refine_points=False)
        # the points the downward branch left unused go to the upward one (at a Hopf start the downward
        # branch ends at once; the whole budget then continues upward): at most max_points in all
        up = continue_cycle(cycle, parameter, lo, hi, direction=+1, ds=ds, ds_min=ds_min, ds_max=ds_max,
                            max_points=max(2, max_points - len(down.cycles) + 1), min_amplitude=min_amplitude,
                            stability=stability, _refine_points=False)
        cyc = down.cycles[::-1] + up.cycles[1:]
        return _assemble(parameter, cyc, down, up, time.perf_counter() - t0)
    H = cycle.harmonics
    params0 = cycle.params
    base, reuse = moving_systems(cycle, parameter)
    op0 = params0.operating
    amp0 = max(float(np.linalg.norm(cycle.W)), 0.5 * abs(op0.angle_of_attack * op0.speed))   # a start at a Hopf point is tiny
    ys = np.concatenate([np.full(2 * H, amp0), [cycle.omega], [hi - lo]])
    floor = min(1e-3 * amp0, 0.5 * float(np.linalg.norm(cycle.W))) if min_amplitude is None else min_amplitude

    rail = cycle.rail   # the rail under the contact (its blocks; None: rigid): in every balance of the branch
    proto = _System(base, params0, H, cycle.samples, rail=rail)

    table = base.contact_position_range if not reuse else None

    def sys_at(v):
        if table is not None and not table[0] <= v <= table[1]:   # a predictor past the phi table's end
            raise HBError(f"contact_position = {v:.6g} m is beyond the modal base's phi table [{table[0]:g}, "
                          f"{table[1]:g}] m")
        return _System(base, params_at(params0, parameter, v), H, aft=proto.aft, rec=proto.rec if reuse else None,
                       rail=rail)

    def full(yt):
        y = yt * ys
        r, J = sys_at(y[-1]).fun(y[:-1])
        dp = 1e-6 * (hi - lo)
        rp = sys_at(y[-1] + dp).fun(y[:-1])[0]
        rm = sys_at(y[-1] - dp).fun(y[:-1])[0]
        Jf = np.hstack([J * ys[:-1], ((rp - rm) / (2 * dp) * ys[-1])[:, None]])
        return r, Jf

    def tangent(yt, prev):
        _, Jf = full(yt)
        try:
            t = np.linalg.solve(np.vstack([Jf, prev[None, :]]), np.concatenate([np.zeros(len(Jf)), [1.0]]))
        except np.linalg.LinAlgError:   # the bordered system is singular (t_prev orthogonal to the null
            t = np.linalg.svd(Jf)[2][-1]   # space): the null vector of J itself, oriented along t_prev
            t = t if t @ prev >= 0 else -t
        return t / np.linalg.norm(t)

    yt = np.concatenate([cycle.x, [cycle.omega], [v0]]) / ys
    e = np.zeros_like(yt)
    e[-1] = float(direction)
    t = tangent(yt, e)
    cycles = [cycle if cycle.floquet is not None or not stability else safe_stability(cycle)]
    tangents, points = [t], [yt]
    end = "max_points"
    hopf = None
    while len(cycles) < max_points:
        ok = False
        while ds >= ds_min:
            yp = yt + ds * t
            tt = t.copy()

            def fun(y):
                r, Jf = full(y)
                return np.concatenate([r, [tt @ (y - yp)]]), np.vstack([Jf, tt[None, :]])
            try:
                y_new, _, _, it, nr = newton(fun, yp, rscale=np.concatenate([np.full(2 * H + 1, amp0), [1.0]]) / amp0,
                                             yscale=np.ones_like(yp), rtol=1e-10, xtol=1e-10, max_iter=12,
                                             what=f"continuation in {parameter}")
                ok = True
                break
            except HBError:
                ds *= 0.5
        if not ok:
            v_end = yt[-1] * ys[-1]
            if table is not None and min(v_end - table[0], table[1] - v_end) <= 0.05 * (hi - lo):
                end = f"range end {parameter} = {v_end:.6g}{u} (the end of the base's phi table)"
            else:
                end = f"step below ds_min = {ds_min:g} (corrector failed near {parameter} = {v_end:.6g}{u})"
            break
        y = y_new * ys
        sysm = sys_at(y[-1])
        pr = sysm.params
        x, om = y[:-2], y[-2]
        _, _, _, F0, Fk = sysm.balance(x, om)
        W = x[0::2] + 1j * x[1::2]
        c = HBCycle(omega=float(om), W=W, F0=F0, F=Fk, U0=sysm.rec.static * F0, harmonics=H, samples=cycle.samples,
                    residual=float(nr), iterations=it, seconds=0.0, base=sysm.base, params=pr, name=cycle.name,
                    source_base=None if reuse else base, rail=rail)
        if stability:
            safe_stability(c)
        t_new = tangent(y_new, t)
        yt, t = y_new, t_new
        points.append(yt)
        cycles.append(c)
        tangents.append(t)
        ds = float(np.clip(ds * np.clip(4.0 / max(it, 1), 0.5, 1.5), ds_min, ds_max))
        if not lo <= y[-1] <= hi:
            end = f"range end {parameter} = {lo if y[-1] < lo else hi:g}{u}"
            break
        if np.linalg.norm(W) < floor or np.sign(W[0].imag) != np.sign(cycles[0].W[0].imag):
            end = "zero amplitude (Hopf point)"
            # a point past the Hopf end (W_1 turned over) or on the trivial branch W = 0 (the
            # corrector's jump there from near the branch point) is not a cycle of this branch
            if np.sign(W[0].imag) != np.sign(cycles[0].W[0].imag) or np.linalg.norm(W) < 1e-9 * amp0:
                cycles.pop()
                tangents.pop()
                points.pop()
            try:
                hopf = locate_hopf(cycles[-1], parameter, lo, hi)
                hopf.pop("y")
                vals = [value_of(c.params, parameter) for c in cycles[-3:]]
                reach = max(5 * abs(vals[-1] - vals[0]), 0.02 * (hi - lo))   # near the end, not elsewhere
                if not abs(hopf["value"] - vals[-1]) <= reach:
                    raise HBError(f"Newton went to {parameter} = {hopf['value']:.6g}, away from the branch's end "
                                  f"at {vals[-1]:.6g}")
            except HBError as exc:   # the branch is kept; the end says why no Hopf value is given
                hopf = None
                end += f"; the Hopf point was not located ({exc})"
            break
    br = _assemble(parameter, cycles, None, None, time.perf_counter() - t0, tangents=tangents, ys=ys,
                   refine=_refine_points)

    def corrected(j, sigma):
        """The branch point at pseudo-arclength sigma from point j along its tangent."""
        tj = tangents[j]
        yp = points[j] + sigma * tj

        def fun(y):
            r, Jf = full(y)
            return np.concatenate([r, [tj @ (y - yp)]]), np.vstack([Jf, tj[None, :]])
        return newton(fun, yp, rscale=np.concatenate([np.full(2 * H + 1, amp0), [1.0]]) / amp0,
                      yscale=np.ones_like(yp), rtol=1e-12, xtol=1e-12, max_iter=12, what="fold")[0]

    for b in br.bifurcations:   # folds: Brent on the tangent's p component along the arc
        if b["kind"] != "fold":
            continue
        j = b["between"][0]
        s1 = float(tangents[j] @ (points[j + 1] - points[j]))
        try:
            from scipy.optimize import brentq
            cache = {}

            def tp(sigma):
                y = corrected(j, sigma)
                cache[sigma] = y
                return float(tangent(y, tangents[j])[-1])
            sig = brentq(tp, 0.0, s1, xtol=1e-13 * max(abs(s1), 1e-300), rtol=1e-12, maxiter=60)
            yf = cache.get(sig)
            yf = corrected(j, sig) if yf is None else yf
            tf = tangent(yf, tangents[j])
            y = yf * ys
            sysm = sys_at(y[-1])
            x, om = y[:-2], y[-2]
            _, _, _, F0, Fk = sysm.balance(x, om)
            c = HBCycle(omega=float(om), W=x[0::2] + 1j * x[1::2], F0=F0, F=Fk, U0=sysm.rec.static * F0, harmonics=H,
                        samples=cycle.samples, residual=0.0, iterations=0, seconds=0.0, base=base, params=sysm.params,
                        name=cycle.name, rail=rail)
            b.update({"value": float(y[-1]), "peak_to_peak_velocity": c.peak_to_peak_velocity,
                      "frequency_hz": c.frequency_hz, "tangent_p": float(tf[-1]),
                      "located": f"Brent on the tangent's p component along the arc (|t_p| = {abs(tf[-1]):.1e})"})
        except (HBError, ValueError, np.linalg.LinAlgError):
            b["located"] = "interpolated (the arc's corrector failed)"
    br.end = end
    if hopf is not None:
        br.bifurcations.append(hopf)
    return br


def cycle_from_hopf(base, params: ModelParameters, mode, parameter: str, lo: float, hi: float, *,
                    harmonics: int = 32, amplitude: float = 1e-4, rail=None) -> HBCycle:
    """A small cycle born at the Hopf point of ``mode`` in ``parameter`` over [lo, hi]: the
    stability analysis's crossing p_H (``hopf_crossing``), then the HB equations solved with
    Im W_1 held at ``amplitude`` [m/s], from W_1 along the critical mode (the condensed
    eigenvector: the contact velocity alone), omega = the crossing's frequency. ``rail``: the
    rail's blocks under the contact (track/blocks.py; None: rigid), in the crossing (the
    stability on the rail's states) and in the balance."""
    i = base.index(mode)
    ph = hopf_crossing(base, params, parameter, i, lo, hi, rail=rail)
    if ph is None:
        raise HBError(f"no Hopf point of mode {base.names[i]} in {parameter} over [{lo:g}, {hi:g}]: its xi_eq "
                      "does not change sign there")
    pr = params_at(params, parameter, ph)
    om = 2 * np.pi * float(_mode_stability(base, pr, rail).frequency_hz[i])
    W = np.zeros(harmonics, complex)
    W[0] = 1j * amplitude
    seed = HBCycle(omega=om, W=W, F0=0.0, F=np.zeros(harmonics, complex), U0=0.0, harmonics=harmonics,
                   samples=None, residual=np.nan, iterations=0, seconds=0.0, base=base, params=pr,
                   name=f"{base.names[i]} (Hopf)", rail=rail)
    from .aft import default_samples
    seed.samples = default_samples(harmonics)
    # one side of p_H has the cycle: try both for the amplitude-held solve
    last = None
    for side in (1.0, -1.0):
        try:
            sol = locate_hopf(seed, parameter, lo, hi, eps=amplitude, sign=1.0, shift=side * 1e-6 * (hi - lo))
            break
        except HBError as exc:
            last = exc
    else:
        raise HBError(f"no small cycle next to the Hopf point of {base.names[i]} at {parameter} = {ph:.8g}: {last}")
    y = sol["y"]
    pr = params_at(params, parameter, y[-1])
    sysm = _System(base, pr, harmonics, seed.samples, rail=rail)
    x, omega = y[:-2], float(y[-2])
    _, _, _, F0, Fk = sysm.balance(x, omega)
    c = HBCycle(omega=omega, W=x[0::2] + 1j * x[1::2], F0=F0, F=Fk, U0=sysm.rec.static * F0, harmonics=harmonics,
                samples=seed.samples, residual=0.0, iterations=0, seconds=0.0, base=sysm.base, params=pr,
                name=f"{base.names[i]} (Hopf)", source_base=base if sysm.base is not base else None, rail=rail)
    c.hopf_value = ph
    return c


def _assemble(parameter, cycles, down, up, seconds, tangents=None, ys=None, refine=True) -> Branch:
    vals = np.array([value_of(c.params, parameter) for c in cycles])
    pp = np.array([c.peak_to_peak_velocity for c in cycles])
    fr = np.array([c.frequency_hz for c in cycles])
    fm = np.array([c.floquet_max for c in cycles])
    st = fm < 1.0
    bif = []
    for j in range(len(cycles) - 1):
        a, b = cycles[j], cycles[j + 1]
        if a.floquet is not None and b.floquet is not None:
            ca, cb = count_outside(a.floquet, a.hill.trivial), count_outside(b.floquet, b.hill.trivial)
            for kind, i in (("period_doubling", 0), ("neimark_sacker", 1)):
                if ca[i] != cb[i]:
                    rank = max(ca[i], cb[i])
                    ga, gb = test_function(a, i, rank), test_function(b, i, rank)
                    s = float(np.clip(ga / (ga - gb), 0.0, 1.0)) if ga != gb else 0.5
                    d = {"kind": kind, "value": float(vals[j] + s * (vals[j + 1] - vals[j])),
                         "peak_to_peak_velocity": float(pp[j] + s * (pp[j + 1] - pp[j])),
                         "frequency_hz": float(fr[j] + s * (fr[j + 1] - fr[j])), "between": [j, j + 1],
                         "located": "interpolated"}
                    if refine and np.isfinite(ga) and np.isfinite(gb) and ga * gb < 0:
                        d.update(refine_crossing(a, b, parameter, i, rank))
                    bif.append(d)
    if tangents is not None and len(tangents) > 2:
        tp = np.array([tg[-1] for tg in tangents[:len(cycles)]])
        for j in range(len(tp) - 1):
            if np.sign(tp[j]) != np.sign(tp[j + 1]) and tp[j] != 0:
                s = tp[j] / (tp[j] - tp[j + 1])
                bif.append({"kind": "fold", "value": float(vals[j] + s * (vals[j + 1] - vals[j])),
                            "peak_to_peak_velocity": float(pp[j] + s * (pp[j + 1] - pp[j])), "between": [j, j + 1],
                            "located": "interpolated"})
    ends = [x for x in (down, up) if x is not None]
    end = "; ".join(x.end for x in ends) if ends else ""
    for x in ends:   # folds found on each half (indices shifted onto the joined branch)
        for bb in x.bifurcations:
            if bb["kind"] in ("fold", "hopf"):
                bif.append(dict(bb, between=None))
    return Branch(parameter, vals, pp, fr, st, fm, bif, end, seconds, cycles)
