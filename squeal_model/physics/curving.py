"""Quasi-static curving of a two-axle rigid bogie: the inputs alpha, V_x, N of the squeal model.

The bogie (wheelbase 2a, contact points 2 b0 apart, wheel radius r0, conicity lambda, lateral
flangeway clearance +-y0) runs at speed V along a route of tangent, clothoid transition (curvature
and cant linear in the arc length x), circular curve (radius R, cant h_t), and optionally an exit
transition and tangent. x is the position of the LEADING axle; positions follow x = x0 + V t.
Every output is the steady-state value at the local curvature k(x) and cant h(x) (quasi-static:
no transition dynamics; transitions shorter than the wheelbase are outside the model).

Angle of attack (rigid bogie frame, axles parallel, linear creep forces, Kalker ratio
kappa = f22 / f11; the classic free / flange-contact / diagonal positions of a rigid bogie):
    s_lin = ((kappa a^2 + b0^2) k - b0 lambda y0 / r0) / (a (kappa - b0 lambda / r0))      (1)
    s     = min(max(s_lin, 0), y0 / a)      frame yaw relative to the chord of the axles   (2)
    alpha = a k + s     (leading axle),     alpha_trailing = s - a k                        (3)
  * s = 0 for k <= k_f = lambda b0 y0 / (r0 (b0^2 + kappa a^2)): no flange contact, the rigid
    bogie is steered by creep forces alone and alpha = +-a/R (Boocock 1969; Wickens 2003, steady
    curving of a bogie of rigid wheelbase). Pure rolling needs y = r0 b0 / (lambda R) (Contact
    Patch R.0415, eq. (1), R = w r / (2 gamma y) with w = 2 b0); the lateral creep couple of the
    yawed axles pushes them further out, to y = r0 (b0^2 + kappa a^2) / (lambda b0 R), and
    flange contact starts where that reaches y0.
  * 0 < s < y0/a: the leading outer flange is in contact (y1 = y0); lateral and yaw equilibrium
    of the frame with the flange force at the leading axle give (1), continuous at k_f.
  * s = y0/a for k >= k_d = kappa y0 / (kappa a^2 + b0^2): the trailing inner flange touches as
    well (diagonal position), alpha = a/R + y0/a: the classic rigid-bogie geometry, leading
    angle of attack about a/R plus the clearance term (Heumann's geometric construction; the
    "B/(2R) + clearance" angle of attack of ASME JRC2012, proceedings-abstract 266912).
  Longitudinal creepage of the leading wheels (rolling radii r0 +- lambda y1 against the rails'
  path lengths 1 +- b0 k, first order; y1 the leading axle's outward lateral shift):
    y1 = r0 (b0^2 + kappa a^2) k / (lambda b0) (s = 0),   y1 = y0 (s > 0)
    xi_outer = lambda y1 / r0 - b0 k,   xi_inner = -xi_outer                                   (6)
  free curving: xi_outer = kappa a^2 k / b0, the longitudinal creep couple 2 f11 xi b0 of each
  axle balancing the lateral forces' yaw moment 2 f22 (a k) a; in flange contact the axle's shift
  is the clearance y0. The wheels' combined creep law takes them (the curve's SSP connects them).
  Simplifications, stated plainly: alpha does not depend on V (the lateral force of cant
  deficiency, carried mostly by the flange, changes alpha by O(m a_nc / (4 f22)) <~ 1 mrad and
  is neglected); linear creep, no creep saturation, no suspension yaw flexibility (infinite
  primary yaw stiffness), no spin or flange-contact longitudinal lead.

Normal loads (first-order moment balance of the axle's mass share m = 2 N0 / g with the
centre of gravity at h_cg above the rail plane; cant measured over gauge_c = 2 b0 = 1.5 m):
    a_nc    = V^2 k - g h / gauge_c                 uncompensated lateral acceleration [m/s^2]
    Delta_N = m a_nc h_cg / gauge_c = (2 N0 / g) (V^2 k - g h / gauge_c) h_cg / gauge_c      (4)
    N_outer = N0 + Delta_N,   N_inner = N0 - Delta_N   per wheel of the axle               (5)
  (Cant deficiency: Wikipedia "Cant deficiency", forces in the plane of the canted track;
  cant base 1500 mm for standard gauge, EN 13848-1.) Cant deficiency unloads the inner wheel,
  cant excess (a_nc < 0) loads it; N_inner + N_outer = 2 N0 (second-order terms in h/gauge_c
  and suspension roll are neglected; use an effective h_cg for a soft suspension).
  Delta_N > N0 means wheel lift: outside the model (not clipped).

References: D. Boocock, Steady-state motion of railway vehicles on curved track, J. Mech.
Eng. Sci. 11(6), 1969; A.H. Wickens, Fundamentals of Rail Vehicle Dynamics, 2003 (curving);
D. Thompson, Railway Noise and Vibration, 2009, ch. 9; S. Iwnicki (ed.), Handbook of Railway
Vehicle Dynamics, 2006 (curving). Equations (1)-(5) are derived here from these linear
relations; only public excerpts of the books could be checked, no page numbers are claimed.
The one implementation of (1)-(5) is the C core's (core/sq_bogie.c, sq_bogie_eval: what the
CurvingBogie FMU runs); this module holds the parameters, their checks and the model's
description, and evaluates the core through the kernel. The slow reference of the tests is
tests/naive_curving.py.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .. import _kernel

from ..parameters import ValidationError, _Validated, check_range, from_table, table_problems
from ..variables import CURVING

__all__ = ["GRAVITY", "BogieParameters", "Route", "CurvingOutputs", "curvature", "cant",
           "curving_outputs", "constant_curve", "position", "bogie_route_parameters",
           "transition_start", "curve_start", "curve_end"]

GRAVITY = _kernel.BOGIE_GRAVITY  # g [m/s^2], the core's SQ_BOGIE_GRAVITY


@dataclass(frozen=True)
class BogieParameters(_Validated):
    """Two-axle rigid bogie of a metro / tram vehicle (SI units).

    semi_wheelbase:      a, half the bogie wheelbase 2a [m] [0.2, 3]
    contact_distance:    gauge_c = 2 b0, lateral distance of the contact points [m] [0.9, 2]
    wheel_radius:        r0, nominal rolling radius [m] [0.1, 1.5] (squeal model: 0.43)
    conicity:            lambda, equivalent conicity [-] [0, 1]
    flangeway_clearance: y0, lateral play of a centred wheelset to flange contact [m] [0, 0.03]
    creep_ratio:         kappa = f22 / f11, lateral over longitudinal creep coefficient [-]
                         [0.01, 10]; must exceed b0 lambda / r0. Kalker C22/C11 = 3.67/4.12 ~ 0.9
                         for a circular patch at nu = 0.25 (data/kalker_table_E3.csv)
    static_wheel_load:   N0 [N] [1, 1e6] (squeal model: 51 kN)
    cg_height:           h_cg, centre-of-gravity height above the rail plane [m] [0, 5]
    """
    semi_wheelbase: float = from_table(CURVING, "semi_wheelbase")
    contact_distance: float = from_table(CURVING, "contact_distance")
    wheel_radius: float = from_table(CURVING, "wheel_radius")
    conicity: float = from_table(CURVING, "conicity")
    flangeway_clearance: float = from_table(CURVING, "flangeway_clearance")
    creep_ratio: float = from_table(CURVING, "creep_ratio")
    static_wheel_load: float = from_table(CURVING, "static_wheel_load")
    cg_height: float = from_table(CURVING, "cg_height")

    @property
    def flange_contact_radius(self) -> float:
        """R_f = 1/k_f [m]: the leading flange touches in curves tighter than this (inf: never)."""
        b0 = 0.5 * self.contact_distance
        num = self.wheel_radius * (b0 * b0 + self.creep_ratio * self.semi_wheelbase ** 2)
        den = self.conicity * b0 * self.flangeway_clearance
        return math.inf if den == 0.0 else num / den

    @property
    def diagonal_radius(self) -> float:
        """R_d = 1/k_d [m]: both flanges touch (alpha = a/R + y0/a) in curves tighter than this."""
        b0 = 0.5 * self.contact_distance
        num = self.creep_ratio * self.semi_wheelbase ** 2 + b0 * b0
        den = self.creep_ratio * self.flangeway_clearance
        return math.inf if den == 0.0 else num / den

    def problems(self, prefix=""):
        p = table_problems(self, prefix)
        if not p:
            lo = 0.5 * self.contact_distance * self.conicity / self.wheel_radius
            if not self.creep_ratio > lo:
                p.append(f"{prefix}creep_ratio = {self.creep_ratio!r} must exceed conicity * "
                         f"contact_distance / (2 wheel_radius) = {lo:.4g} (no curving equilibrium "
                         f"of the trailing wheelset otherwise); allowed range ({lo:.4g}, 10]")
        return p


@dataclass(frozen=True)
class Route(_Validated):
    """Tangent, clothoid transition with linear cant run-in, circular curve, optional exit.

    tangent_length:         tangent track before the curve [m] [0, 1e5]
    transition_length:      entry clothoid (curvature 0 -> 1/R, cant 0 -> h_t) [m] [0, 1e4]
    curve_length:           circular curve at full radius and cant [m] [0, 1e5]
    radius:                 R [m] [1, 1e5]
    cant:                   h_t, superelevation of the outer rail [m] [0, 0.2] (100 mm = 0.1)
    exit_transition_length: exit clothoid [m] [0, 1e4]; None: no exit, the curve goes on
    exit_tangent_length:    tangent after the exit transition [m] [0, 1e5] (0 without exit)
    Consistency: a cant needs transitions to run in and out; each transition turns the track
    through length / (2 R) <= pi/2, the whole route through at most 2 pi.
    """
    tangent_length: float = from_table(CURVING, "tangent_length")
    transition_length: float = from_table(CURVING, "transition_length")
    curve_length: float = from_table(CURVING, "curve_length")
    radius: float = from_table(CURVING, "radius")
    cant: float = from_table(CURVING, "cant")
    exit_transition_length: Optional[float] = None   # the FMU's -1 (no exit) is None here
    exit_tangent_length: float = from_table(CURVING, "exit_tangent_length")

    @property
    def has_exit(self) -> bool:
        return self.exit_transition_length is not None

    @property
    def length(self) -> float:
        """Route length [m]: to the end of the exit tangent, or of the curve without exit."""
        end = self.tangent_length + self.transition_length + self.curve_length
        return end + self.exit_transition_length + self.exit_tangent_length if self.has_exit else end

    def problems(self, prefix=""):
        p = table_problems(self, prefix)
        if self.has_exit:
            check_range(p, prefix + "exit_transition_length", self.exit_transition_length, 0.0, 1e4, unit="m")
        if p:
            return p
        if not self.has_exit and self.exit_tangent_length > 0.0:
            p.append(f"{prefix}exit_tangent_length = {self.exit_tangent_length!r} m needs an exit "
                     "transition (exit_transition_length is None); allowed 0 m without exit")
        trans = [("transition_length", self.transition_length)]
        if self.has_exit:
            trans.append(("exit_transition_length", self.exit_transition_length))
        for name, length in trans:
            if self.cant > 0.0 and length == 0.0:
                p.append(f"{prefix}{name} = 0.0 m cannot run in cant = {self.cant!r} m; allowed "
                         "range (0, 10000] m when cant > 0")
            turn = length / (2.0 * self.radius)
            if turn > 0.5 * math.pi:
                p.append(f"{prefix}{name} = {length!r} m turns the track through {turn:.4g} rad "
                         f"(length / (2 radius), radius = {self.radius!r} m); allowed range "
                         f"[0, {math.pi * self.radius:.6g}] m (at most pi/2 rad)")
        turn_t = sum(length for _, length in trans) / (2.0 * self.radius)
        if turn_t + self.curve_length / self.radius > 2.0 * math.pi:
            hi = max(2.0 * math.pi - turn_t, 0.0) * self.radius
            p.append(f"{prefix}curve_length = {self.curve_length!r} m with radius = {self.radius!r} m "
                     f"and the transitions turns the route through "
                     f"{turn_t + self.curve_length / self.radius:.4g} rad: lengths inconsistent; "
                     f"allowed range [0, {hi:.6g}] m (at most 2 pi rad in all)")
        return p


@dataclass(frozen=True)
class CurvingOutputs:
    """Outputs at the positions x (arrays shaped like x; floats for a scalar x)."""
    alpha: np.ndarray                 # angle of attack of the leading axle [rad]
    V_x: np.ndarray                   # rolling speed [m/s]
    N_inner: np.ndarray               # normal load of the inner leading wheel [N]
    N_outer: np.ndarray               # normal load of the outer leading wheel [N]
    curvature: np.ndarray             # k [1/m]
    cant: np.ndarray                  # h [m]
    lateral_acceleration: np.ndarray  # a_nc, uncompensated, in the track plane [m/s^2]
    alpha_trailing: np.ndarray        # angle of attack of the trailing axle [rad]
    xi_inner: np.ndarray              # longitudinal creepage of the inner leading wheel [-], eq. (6)
    xi_outer: np.ndarray              # longitudinal creepage of the outer leading wheel [-], eq. (6)


def transition_start(route: Route) -> float:
    """Start of the entry transition [m]."""
    return route.tangent_length


def curve_start(route: Route) -> float:
    """Start of the circular curve (full radius and cant) [m]."""
    return route.tangent_length + route.transition_length


def curve_end(route: Route) -> float:
    """End of the circular curve = start of the exit transition [m]."""
    return curve_start(route) + route.curve_length


def bogie_route_parameters(route: Route, bogie: BogieParameters) -> dict:
    """The CurvingBogie FMU's parameters (and the core's sq_bogie_params) of a bogie on a route;
    exit_transition_length -1 where the route has no exit."""
    p = {k: float(getattr(bogie, k)) for k in ("semi_wheelbase", "contact_distance", "wheel_radius", "conicity",
                                                "flangeway_clearance", "creep_ratio", "static_wheel_load",
                                                "cg_height")}
    p.update({k: float(getattr(route, k)) for k in ("tangent_length", "transition_length", "curve_length", "radius",
                                                     "cant", "exit_tangent_length")})
    p["exit_transition_length"] = -1.0 if route.exit_transition_length is None else float(route.exit_transition_length)
    return p


def _positions(x):
    xa = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(xa)):
        bad = xa[~np.isfinite(xa)].ravel()[0]
        raise ValidationError([f"x = {float(bad)!r} m is outside the allowed range (-inf, inf) m"], "position")
    return xa


def _check_speed(speed):
    p: list[str] = []
    check_range(p, "speed", speed, 0.0, 100.0, lo_open=True, unit="m/s")
    if p:
        raise ValidationError(p, "speed")
    return float(speed)


def _evaluate(x, speed: float, params: dict) -> CurvingOutputs:
    """The core's sq_bogie_eval at the positions x (validated parameters, speed and x)."""
    xa = np.asarray(x, dtype=float)
    flat = np.ascontiguousarray(xa.reshape(-1))
    out = np.empty((len(_kernel.BOGIE_OUTPUTS), flat.size))
    status = _kernel.bogie_eval(params, flat, speed, out)
    if status:  # the Python checks above run first; this is the core's own guard
        raise ValidationError([f"the core refused the bogie and route (status {status}): {params}"], "curving")
    if xa.ndim == 0:
        return CurvingOutputs(**{k: float(out[j, 0]) for j, k in enumerate(_kernel.BOGIE_OUTPUTS)})
    return CurvingOutputs(**{k: out[j].reshape(xa.shape) for j, k in enumerate(_kernel.BOGIE_OUTPUTS)})


def curvature(x, route: Route) -> np.ndarray:
    """Track curvature k(x) [1/m] (>= 0: the curve hand does not matter here)."""
    route.validate()
    return _evaluate(_positions(x), 1.0, bogie_route_parameters(route, BogieParameters())).curvature


def cant(x, route: Route) -> np.ndarray:
    """Cant h(x) [m], run in and out linearly over the transitions."""
    route.validate()
    return _evaluate(_positions(x), 1.0, bogie_route_parameters(route, BogieParameters())).cant


def curving_outputs(x, speed: float, route: Route, bogie: Optional[BogieParameters] = None) -> CurvingOutputs:
    """alpha, V_x, N_inner, N_outer (and k, h, a_nc, alpha_trailing, xi_inner, xi_outer) at positions x [m]."""
    bogie = (bogie or BogieParameters()).validate()
    route.validate()
    speed = _check_speed(speed)
    return _evaluate(_positions(x), speed, bogie_route_parameters(route, bogie))


def constant_curve(radius: float, speed: float, cant: float = 0.0,
                   bogie: Optional[BogieParameters] = None) -> CurvingOutputs:
    """Closed-form outputs inside a circular curve of radius [m] with cant [m] at speed [m/s]."""
    bogie = (bogie or BogieParameters()).validate()
    p: list[str] = []
    check_range(p, "radius", radius, 0.0, 1e5, lo_open=True, unit="m")
    check_range(p, "cant", cant, 0.0, 0.2, unit="m")
    if p:
        raise ValidationError(p, "curve")
    # a route that is the full curve from x = 0 on (a step at x = 0: no transition)
    params = bogie_route_parameters(Route(tangent_length=0.0, transition_length=0.0, curve_length=0.0,
                                          radius=float(radius)), bogie)
    params["cant"] = float(cant)
    return _evaluate(0.0, _check_speed(speed), params)


def position(t, speed: float, x0: float = 0.0):
    """Leading-axle position x = x0 + V t [m] at time t [s]."""
    return x0 + _check_speed(speed) * np.asarray(t, dtype=float)
