"""The axisymmetric BEM (wheel/bem.py) and each mode's radiation from the wheel's own shape
(wheel/radiation.py), against independent solutions:

- the sphere: a surface velocity P_l^n(cos theta) cos n phi radiates with the exact efficiency
  Re(-i h_l(ka) / h_l'(ka)) (spherical Hankel functions of the second kind, e^{iwt}), every l, n, ka;
- CHIEF: at ka = pi (the sphere's first interior Dirichlet resonance) the surface equation alone
  fails and the interior points mend it;
- the thin rigid disc oscillating broadside at low ka: a dipole whose strength is Lamb's added
  mass (8/3) rho a^3 (Lamb, Hydrodynamics, art. 102), W = rho c k^4 D^2 U^2 / (24 pi) with
  D = (8/3) a^3 (the oscillating sphere's D = 2 pi a^3 gives its (ka)^4/4 efficiency): the body the
  ring-source superposition could not carry (docs/sweep_and_radiation.md).
"""
import math

import numpy as np
import pytest
from scipy.special import lpmv, spherical_jn, spherical_yn

from squeal_model.wheel.bem import panels_of_polygon, radiation

RHO, C = 1.21, 343.0


def _sphere_exact(l, ka):
    h = spherical_jn(l, ka) - 1j * spherical_yn(l, ka)
    hp = spherical_jn(l, ka, True) - 1j * spherical_yn(l, ka, True)
    return float((-1j * h / hp).real)


def _sphere(npts=61, a=1.0):
    th = np.linspace(math.pi, 0.0, npts)           # z_min to z_max through r > 0 (body on the left)
    return a * np.sin(th), a * np.cos(th)


CHIEF = np.array([[0.3, 0.2, 0.5], [0.1, -0.4, 0.0]])


@pytest.mark.parametrize("l,n", [(0, 0), (1, 0), (1, 1), (2, 2), (3, 1)])
@pytest.mark.parametrize("ka", [0.5, 2.0, math.pi, 5.0])
def test_sphere_every_harmonic(l, n, ka):
    r, z = _sphere()
    p = panels_of_polygon(r, z, size=1.0, closed=False)     # the polygon's 60 edges
    v = lpmv(n, l, p.z / np.hypot(p.r, p.z))
    res = radiation(p, ka * C / (2 * math.pi), n, v, chief=CHIEF, air_density=RHO, sound_speed=C)
    exact = _sphere_exact(l, ka)
    # constant elements on 60 panels (3 degrees): an O(h^2) error, larger for a higher l (1.2e-3 for
    # l = 3 at ka = 2); its fall with h is the next test
    assert abs(res.efficiency - exact) <= 2e-3 * exact + 1e-7
    assert res.power_w > 0


def test_sphere_error_falls_with_the_panel_size():
    """Constant elements: the error of the (2, 2) harmonic at ka = 2 falls about fourfold per halving."""
    exact = _sphere_exact(2, 2.0)
    err = []
    for npts in (31, 61, 121):
        r, z = _sphere(npts)
        p = panels_of_polygon(r, z, size=1.0, closed=False)
        v = lpmv(2, 2, p.z / np.hypot(p.r, p.z))
        err.append(abs(radiation(p, 2.0 * C / (2 * math.pi), 2, v, chief=CHIEF).efficiency - exact))
    assert err[1] < err[0] / 2.5 and err[2] < err[1] / 2.5


def test_chief_points_remove_the_interior_resonance():
    r, z = _sphere()
    p = panels_of_polygon(r, z, size=1.0, closed=False)
    f = math.pi * C / (2 * math.pi)
    v = np.ones(len(p))
    exact = _sphere_exact(0, math.pi)
    alone = radiation(p, f, 0, v).efficiency
    mended = radiation(p, f, 0, v, chief=CHIEF).efficiency
    assert abs(alone - exact) > 0.1 * exact
    assert abs(mended - exact) < 1e-3 * exact


def test_thin_disc_is_lambs_dipole():
    """Power of a disc of thickness t oscillating axially at ka = 0.05, over Lamb's thin-disc dipole:
    the excess is O(t / a) (the disc's volume and edges), halving with t, and the extrapolation to
    t = 0 is Lamb's value."""
    a, ka = 1.0, 0.05
    k = ka / a
    w0 = RHO * C * k ** 4 * (8.0 / 3.0 * a ** 3) ** 2 / (24 * math.pi)
    ratio = []
    for t in (0.02, 0.01):
        p = panels_of_polygon([0.0, a, a, 0.0], [-t / 2, -t / 2, t / 2, t / 2], t, closed=False)
        ratio.append(radiation(p, ka * C / (2 * math.pi), 0, p.nz.copy()).power_w / w0)
    excess = [x - 1.0 for x in ratio]
    assert 0.4 < excess[1] / excess[0] < 0.6
    assert abs(2 * ratio[1] - ratio[0] - 1.0) < 0.02


def test_bad_velocity_shape_is_refused():
    r, z = _sphere(11)
    p = panels_of_polygon(r, z, size=1.0, closed=False)
    with pytest.raises(ValueError, match="one per panel"):
        radiation(p, 100.0, 0, np.ones(3))
