"""Quasi-static bogie curving: squeal_model.physics.curving, the face of the C core (core/sq_bogie.c),
against closed forms and the slow reference tests/naive_curving.py."""
import ctypes
import dataclasses
import math
import os
import shutil
import subprocess

import numpy as np
import pytest

from naive_curving import naive_curving_outputs
from squeal_model.physics.curving import (GRAVITY, BogieParameters, Route, cant, constant_curve, curvature,
                                  curve_end, curve_start, curving_outputs, position, transition_start)
from squeal_model.parameters import ValidationError

THRESHOLD = 5.70e-3  # rad
BOGIE = BogieParameters()
N0 = BOGIE.static_wheel_load
ROUTE = Route(tangent_length=50.0, transition_length=30.0, curve_length=120.0, radius=150.0,
              cant=0.08, exit_transition_length=25.0, exit_tangent_length=40.0)
CORE = os.path.join(os.path.dirname(__file__), os.pardir, "squeal_model", "core")


def closed_form_alpha(R, b=BOGIE):
    a, b0, lam = b.semi_wheelbase, b.contact_distance / 2, b.conicity
    y0, r0, kap = b.flangeway_clearance, b.wheel_radius, b.creep_ratio
    if R >= b.flange_contact_radius:
        return a / R                                   # free curving, creep-steered
    if R <= b.diagonal_radius:
        return a / R + y0 / a                          # diagonal position
    s = ((kap * a * a + b0 * b0) / R - b0 * lam * y0 / r0) / (a * (kap - b0 * lam / r0))
    return a / R + s


def test_tangent_track_gives_zero_alpha_and_static_load():
    x = np.linspace(-100.0, transition_start(ROUTE), 50)
    o = curving_outputs(x, 15.0, ROUTE)
    assert np.all(o.alpha == 0.0) and np.all(o.curvature == 0.0) and np.all(o.cant == 0.0)
    np.testing.assert_array_equal(o.N_inner, N0)
    np.testing.assert_array_equal(o.N_outer, N0)
    np.testing.assert_array_equal(o.V_x, 15.0)
    after = curving_outputs(ROUTE.length + np.array([0.0, 10.0, 1e3]), 15.0, ROUTE)
    assert np.all(after.alpha == 0.0) and np.all(after.N_inner == N0)


@pytest.mark.parametrize("R", [80.0, 100.0, 150.0, 300.0, 406.0, 500.0, 600.0, 1000.0, 1048.0, 3000.0])
@pytest.mark.parametrize("V, h", [(30 / 3.6, 0.0), (60 / 3.6, 0.1), (12.0, 0.05)])
def test_constant_curve_closed_form(R, V, h):
    route = Route(tangent_length=10.0, transition_length=20.0, curve_length=200.0, radius=R, cant=h)
    o = curving_outputs(curve_start(route) + 100.0, V, route)
    assert o.curvature == pytest.approx(1.0 / R, rel=1e-14) and o.cant == pytest.approx(h, rel=1e-14)
    assert o.alpha == pytest.approx(closed_form_alpha(R), rel=1e-12)
    dn = (2 * N0 / GRAVITY) * (V ** 2 / R - GRAVITY * h / 1.5) * BOGIE.cg_height / 1.5
    assert o.N_outer == pytest.approx(N0 + dn, rel=1e-12)
    assert o.N_inner == pytest.approx(N0 - dn, rel=1e-12)
    assert o.N_inner + o.N_outer == pytest.approx(2 * N0, rel=1e-13)
    assert o.V_x == V
    c = constant_curve(R, V, h)
    assert (c.alpha, c.N_inner, c.N_outer) == pytest.approx((o.alpha, o.N_inner, o.N_outer), rel=1e-14)


def test_regimes_and_rigid_bogie_geometry():
    a, y0 = BOGIE.semi_wheelbase, BOGIE.flangeway_clearance
    assert constant_curve(3000.0, 10.0).alpha == pytest.approx(a / 3000.0, rel=1e-12)
    assert constant_curve(3000.0, 10.0).alpha_trailing == pytest.approx(-a / 3000.0, rel=1e-12)
    assert constant_curve(100.0, 10.0).alpha == pytest.approx(a / 100.0 + y0 / a, rel=1e-12)
    assert BOGIE.diagonal_radius < 406.3 < BOGIE.flange_contact_radius
    # the squeal model's default operating point alpha = 0.011 rad lies at R ~ 143 m
    assert constant_curve(1.0 / (0.011 - y0 / a), 10.0).alpha == pytest.approx(0.011, rel=1e-12)


def test_longitudinal_creepage_balances_the_yaw_moment_in_free_curving():
    """Free curving (no flange contact): the longitudinal creep couple of each axle, 2 f11 xi b0,
    balances the yaw moment of its lateral creep forces, 2 f22 (a k) a, so xi_outer = kappa a^2 k / b0
    (kappa = f22 / f11), the axle shifted out by y1 = r0 (xi + b0 k) / lambda; in flange contact the
    shift is the clearance, xi_outer = lambda y0 / r0 - b0 k; inner = -outer."""
    a, b0, lam = BOGIE.semi_wheelbase, 0.5 * BOGIE.contact_distance, BOGIE.conicity
    y0, r0, kap = BOGIE.flangeway_clearance, BOGIE.wheel_radius, BOGIE.creep_ratio
    for R in (3000.0, 2000.0, 1100.0):    # above BOGIE.flange_contact_radius (1048 m)
        c = constant_curve(R, 10.0)
        f22, f11 = kap, 1.0   # the ratio is what the balance needs
        assert 2 * f11 * c.xi_outer * b0 == pytest.approx(2 * f22 * (a / R) * a, rel=1e-12)
        assert c.xi_inner == -c.xi_outer
    for R in (300.0, 150.0, 100.0):
        c = constant_curve(R, 10.0)
        assert c.xi_outer == pytest.approx(lam * y0 / r0 - b0 / R, rel=1e-12)
    assert constant_curve(1e5, 10.0).xi_outer == pytest.approx(kap * a * a / (b0 * 1e5), rel=1e-12)
    k_f = lam * b0 * y0 / (r0 * (b0 * b0 + kap * a * a))     # continuous where flange contact starts
    lo, hi = constant_curve(1 / (k_f * (1 - 1e-9)), 10.0), constant_curve(1 / (k_f * (1 + 1e-9)), 10.0)
    assert lo.xi_outer == pytest.approx(hi.xi_outer, rel=1e-7)


def test_load_transfer_symmetry_and_balanced_cant():
    x = np.linspace(0.0, ROUTE.length, 2001)
    for V in (5.0, 10.0, 20.0):
        o = curving_outputs(x, V, ROUTE)
        np.testing.assert_allclose(o.N_inner + o.N_outer, 2 * N0, rtol=1e-13)
    for R, h in [(150.0, 0.08), (300.0, 0.1), (1000.0, 0.15)]:
        V = math.sqrt(GRAVITY * h * R / 1.5)            # V^2 / R = g h / gauge_c
        o = constant_curve(R, V, h)
        assert abs(o.lateral_acceleration) < 1e-12
        assert o.N_inner == pytest.approx(N0, abs=1e-8) and o.N_outer == pytest.approx(N0, abs=1e-8)
        slower, faster = constant_curve(R, 0.8 * V, h), constant_curve(R, 1.2 * V, h)
        assert slower.N_inner > N0 > faster.N_inner       # cant excess loads, deficiency unloads


def test_monotone_in_curvature():
    R = np.geomspace(50.0, 1e5, 400)[::-1]              # increasing 1/R
    o = [constant_curve(r, 60 / 3.6, 0.0) for r in R]
    alpha = np.array([c.alpha for c in o])
    n_in = np.array([c.N_inner for c in o])
    assert np.all(np.diff(alpha) > 0.0)
    assert np.all(np.diff(n_in) < 0.0)
    ramp = Route(tangent_length=0.0, transition_length=100.0, curve_length=0.0, radius=1 / 0.03)
    o = curving_outputs(np.linspace(0.0, 100.0, 3001), 10.0, ramp)      # k = 0 ... 0.03 1/m
    assert np.all(np.diff(o.curvature) > 0.0) and np.all(np.diff(o.alpha) > 0.0)


@pytest.mark.parametrize("R", [60.0, 80.0, 100.0, 120.0, 150.0])
def test_tight_curve_above_threshold(R):
    assert constant_curve(R, 30 / 3.6).alpha > THRESHOLD


@pytest.mark.parametrize("R", [1000.0, 1500.0, 3000.0, 10000.0])
def test_wide_curve_well_below_threshold(R):
    assert constant_curve(R, 30 / 3.6).alpha < 0.5 * THRESHOLD


@pytest.mark.parametrize("route", [ROUTE, dataclasses.replace(ROUTE, radius=600.0, cant=0.0),
                                   Route(radius=100.0, transition_length=40.0, cant=0.1)])
def test_transition_is_continuous(route):
    x = np.linspace(0.0, route.length + 20.0, 200001)
    dx = x[1] - x[0]
    o = curving_outputs(x, 12.0, route)
    b = BOGIE
    b0 = b.contact_distance / 2
    slope_k = 1.0 / (route.radius * min(route.transition_length, route.exit_transition_length or 1e9))
    lip_alpha = slope_k * (b.semi_wheelbase + (b.creep_ratio * b.semi_wheelbase ** 2 + b0 ** 2)
                           / (b.semi_wheelbase * (b.creep_ratio - b0 * b.conicity / b.wheel_radius)))
    assert np.max(np.abs(np.diff(o.alpha))) <= lip_alpha * dx * (1 + 1e-6)
    assert np.max(np.abs(np.diff(o.curvature))) <= slope_k * dx * (1 + 1e-6)
    assert np.max(np.abs(np.diff(o.N_inner))) < 1e-3 * N0
    # alpha follows the curvature: 0 at the transition start, the full-curve value at its end
    edges = curving_outputs(np.array([transition_start(route), curve_start(route)]), 12.0, route)
    assert edges.alpha[0] == 0.0
    assert edges.alpha[1] == pytest.approx(closed_form_alpha(route.radius), rel=1e-12)
    mid = curving_outputs(transition_start(route) + 0.5 * route.transition_length, 12.0, route)
    assert mid.curvature == pytest.approx(0.5 / route.radius) and mid.cant == pytest.approx(0.5 * route.cant)


def test_route_geometry_helpers():
    assert transition_start(ROUTE) == 50.0 and curve_start(ROUTE) == 80.0 and curve_end(ROUTE) == 200.0
    assert ROUTE.length == 265.0
    np.testing.assert_allclose(curvature([0.0, 65.0, 100.0, 212.5, 300.0], ROUTE),
                               [0.0, 0.5 / 150, 1 / 150, 0.5 / 150, 0.0], rtol=1e-14)
    np.testing.assert_allclose(cant([65.0, 100.0], ROUTE), [0.04, 0.08], rtol=1e-14)
    open_end = dataclasses.replace(ROUTE, exit_transition_length=None, exit_tangent_length=0.0)
    assert open_end.length == 200.0 and curvature(1e4, open_end) == pytest.approx(1 / 150)
    abrupt = Route(transition_length=0.0, radius=200.0)
    assert curvature(49.999, abrupt) == 0.0 and curvature(50.0, abrupt) == 1 / 200.0
    np.testing.assert_allclose(position([0.0, 2.0], 10.0, x0=5.0), [5.0, 25.0])


def _problems(excinfo):
    return "\n".join(excinfo.value.problems)


@pytest.mark.parametrize("kwargs, name, fragment", [
    (dict(radius=0.0), "radius", "[1, 100000] m"),
    (dict(radius=-50.0), "radius", "[1, 100000] m"),
    (dict(radius=float("nan")), "radius", "[1, 100000] m"),
    (dict(cant=float("nan")), "cant", "[0, 0.2] m"),
    (dict(curve_length=-1.0), "curve_length", "[0, 100000] m"),
    (dict(tangent_length=float("inf")), "tangent_length", "[0, 100000] m"),
    (dict(transition_length=5000.0, radius=100.0), "transition_length", "[0, 314.159] m"),
    (dict(curve_length=2000.0, radius=100.0), "curve_length", "[0, 618.319] m (at most 2 pi rad in all)"),
    (dict(transition_length=0.0, cant=0.1), "transition_length", "(0, 10000] m when cant > 0"),
    (dict(exit_tangent_length=10.0), "exit_tangent_length", "exit_transition_length is None"),
    (dict(exit_transition_length=float("nan")), "exit_transition_length", "[0, 10000] m"),
])
def test_route_validation_names_the_option(kwargs, name, fragment):
    with pytest.raises(ValidationError) as e:
        Route(**kwargs).validate()
    msg = _problems(e)
    assert name in msg and fragment in msg
    with pytest.raises(ValidationError):
        curving_outputs(0.0, 10.0, Route(**kwargs))


def test_validation_collects_every_problem_and_rejects_bad_speed_and_x():
    with pytest.raises(ValidationError) as e:
        Route(radius=-1.0, cant=float("nan"), curve_length=-5.0).validate()
    assert len(e.value.problems) == 3
    with pytest.raises(ValidationError) as e:
        BogieParameters(semi_wheelbase=0.0, static_wheel_load=float("nan"), cg_height=-1.0).validate()
    assert [p.split(" = ")[0] for p in e.value.problems] == ["semi_wheelbase", "static_wheel_load", "cg_height"]
    with pytest.raises(ValidationError, match=r"creep_ratio = 0.2 must exceed"):
        BogieParameters(creep_ratio=0.2).validate()
    for speed in (0.0, -3.0, float("nan"), 500.0):
        with pytest.raises(ValidationError, match=r"speed = .* m/s is outside the allowed range \(0, 100\] m/s"):
            curving_outputs(10.0, speed, ROUTE)
    with pytest.raises(ValidationError, match=r"x = nan m"):
        curving_outputs(np.array([1.0, np.nan]), 10.0, ROUTE)
    with pytest.raises(ValidationError, match=r"radius = 0"):
        constant_curve(0.0, 10.0)
    assert BOGIE.validate() is BOGIE and ROUTE.validate() is ROUTE


# --- the C core through its own API (the CurvingBogie FMU's), against the slow reference --------

class CParams(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in (
        "semi_wheelbase", "contact_distance", "wheel_radius", "conicity", "flangeway_clearance",
        "creep_ratio", "static_wheel_load", "cg_height", "tangent_length", "transition_length",
        "curve_length", "radius", "cant", "exit_transition_length", "exit_tangent_length")]


class COutputs(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in (
        "alpha", "v_x", "n_inner", "n_outer", "curvature", "cant", "lateral_acceleration",
        "alpha_trailing", "xi_inner", "xi_outer")]


@pytest.fixture(scope="module")
def libbogie(tmp_path_factory):
    gcc = shutil.which("gcc")
    assert gcc, "gcc is needed (the package itself is compiled with it)"
    from squeal_model.variables import CURVING, c_header
    tmp = tmp_path_factory.mktemp("sq_bogie")
    (tmp / "sq_curving_vars.h").write_text(c_header(CURVING))   # the defaults come from the table
    out = tmp / "libsq_bogie.so"
    cmd = [gcc, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror", "-shared", "-fPIC", f"-I{tmp}",
           f"-I{os.path.join(CORE, 'bogie')}", f"-I{os.path.join(CORE, 'common')}", os.path.join(CORE, "bogie", "sq_bogie.c"),
           "-o", str(out), "-lm"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    lib = ctypes.CDLL(str(out))
    lib.sq_bogie_eval.argtypes = [ctypes.POINTER(CParams), ctypes.c_double, ctypes.c_double,
                                  ctypes.POINTER(COutputs)]
    lib.sq_bogie_eval.restype = ctypes.c_int
    lib.sq_bogie_defaults.argtypes = [ctypes.POINTER(CParams)]
    lib.sq_bogie_check.argtypes = [ctypes.POINTER(CParams)]
    lib.sq_bogie_check.restype = ctypes.c_int
    return lib


def c_params(route, bogie):
    fields = {**dataclasses.asdict(bogie), **dataclasses.asdict(route)}
    if fields["exit_transition_length"] is None:
        fields["exit_transition_length"] = -1.0
    return CParams(**fields)


def test_c_defaults_match_python(libbogie):
    p = CParams()
    libbogie.sq_bogie_defaults(ctypes.byref(p))
    ref = c_params(Route(), BogieParameters())
    assert [getattr(p, n) for n, _ in CParams._fields_] == [getattr(ref, n) for n, _ in CParams._fields_]
    assert libbogie.sq_bogie_check(ctypes.byref(p)) == 0


def test_the_core_matches_the_slow_reference(libbogie):
    bogies = [BOGIE, BogieParameters(semi_wheelbase=1.25, conicity=0.05, flangeway_clearance=0.007,
                                     cg_height=1.1, static_wheel_load=40e3)]
    routes = []
    for R in (60.0, 100.0, 150.0, 300.0, 600.0, 1000.0, 3000.0, 20000.0):
        routes.append(Route(tangent_length=30.0, transition_length=40.0, curve_length=80.0, radius=R,
                            cant=0.1, exit_transition_length=35.0, exit_tangent_length=20.0))
        routes.append(Route(tangent_length=10.0, transition_length=0.0, curve_length=50.0, radius=R))
    names = [("alpha", "alpha"), ("V_x", "v_x"), ("N_inner", "n_inner"), ("N_outer", "n_outer"),
             ("curvature", "curvature"), ("cant", "cant"), ("lateral_acceleration", "lateral_acceleration"),
             ("alpha_trailing", "alpha_trailing"), ("xi_inner", "xi_inner"), ("xi_outer", "xi_outer")]
    out = COutputs()
    n = 0
    for bogie in bogies:
        for route in routes:
            p = c_params(route, bogie)
            x = np.concatenate([np.linspace(-10.0, route.length + 10.0, 157),
                                [transition_start(route), curve_start(route), curve_end(route)]])
            for V in (2.0, 30 / 3.6, 60 / 3.6, 25.0):
                ref = naive_curving_outputs(x, V, route, bogie)
                lib = curving_outputs(x, V, route, bogie)
                for i, xi in enumerate(x):
                    assert libbogie.sq_bogie_eval(ctypes.byref(p), float(xi), V, ctypes.byref(out)) == 0
                    for py, c in names:
                        want, got = ref[py][i], getattr(out, c)
                        assert got == pytest.approx(want, rel=1e-12, abs=1e-300), (py, route, V, xi)
                        assert getattr(lib, py)[i] == pytest.approx(want, rel=1e-12, abs=1e-300), (py, route, V)
                    n += 1
    assert n > 10000


def test_c_rejects_bad_input(libbogie):
    out = COutputs()
    p = c_params(ROUTE, BOGIE)
    for x, V in [(float("nan"), 10.0), (10.0, 0.0), (10.0, -1.0), (10.0, float("inf"))]:
        assert libbogie.sq_bogie_eval(ctypes.byref(p), x, V, ctypes.byref(out)) == 2
        assert math.isnan(out.alpha) and math.isnan(out.n_inner)
    for field, value in [("radius", 0.0), ("radius", float("nan")), ("creep_ratio", 0.1),
                         ("curve_length", -1.0)]:
        bad = c_params(ROUTE, BOGIE)
        setattr(bad, field, value)
        assert libbogie.sq_bogie_check(ctypes.byref(bad)) == 1
        assert libbogie.sq_bogie_eval(ctypes.byref(bad), 10.0, 10.0, ctypes.byref(out)) == 1
