"""The Hermite loop of the core (sq_hermite.c: the modes in blocks of four, the last block's modes
one by one, the scalar step equation by a safeguarded Newton) against the step written out mode by
mode in Python with brentq for the scalar equation (tests/naive_hermite.py), for every number of
modes modulo the four lanes, in the saturated and the creep zone and across the wheel lift."""
import math

import numpy as np
import pytest

from naive_hermite import hermite_run
from squeal_model import _kernel

SC = {name: i for i, name in enumerate(_kernel.SCALARS)}
MU0, KAPPA, LAM = 0.3, 0.05, 0.2


def _base(n):
    f = 300.0 + 5400.0 * np.arange(n) / max(n - 1, 1)
    om = 2 * math.pi * f
    m = np.linspace(1.0, 2.0, n)
    k = m * om ** 2
    c = 2 * 1e-3 * om * m
    phi = 0.12 / (1.0 + 0.3 * np.arange(n)) * np.where(np.arange(n) % 2, -1.0, 1.0)
    return m, c, k, np.ascontiguousarray(phi)


def _core_run(m, c, k, phi, h, q, v, nsteps, s0, inv_v, load, f22):
    n = len(m)
    coef, Ga, Gb = _kernel.coefficients("hermite", m, c, k, phi, h)
    Q, V, sc = q.copy(), v.copy(), np.zeros(_kernel.N_SCALARS)
    kern = _kernel.Kernel(coef, Q, V, sc, Ga, Gb, h, "hermite", MU0, KAPPA, LAM)
    w = float(sum(phi[i] * V[i] for i in range(n)))
    sc[SC["w"]] = sc[SC["w_prev"]] = w
    sc[SC["F"]] = _kernel.force(w, s0, inv_v, load, f22, MU0, KAPPA, LAM)[0]
    assert kern.advance(nsteps, s0, inv_v, load, f22, 0.0) == nsteps
    return Q, V, sc[SC["w"]], sc[SC["F"]], sc[SC["F_dot"]]


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 7, 8, 9])
@pytest.mark.parametrize("zone", ["saturated", "creep"])
def test_the_core_loop_is_the_step_written_out(n, zone):
    m, c, k, phi = _base(n)
    h, load, f22, V0 = 2.5e-5, 5e4, 8e6, 10.0
    s0 = 0.01 if zone == "saturated" else 5e-4   # alpha far in the saturated zone, or inside the creep zone
    q = 1e-7 * np.cos(np.arange(n) + 0.5)
    v = 2e-3 * np.sin(2.0 * np.arange(n) + 1.0)
    ref = hermite_run(m, c, k, phi, h, q, v, 120, s0, 1.0 / V0, load, f22, MU0, KAPPA, LAM)
    got = _core_run(m, c, k, phi, h, q, v, 120, s0, 1.0 / V0, load, f22)
    for a, b, name in zip(got, ref, ("Q", "V", "w", "F", "F_dot")):
        scale = np.max(np.abs(b)) + 1e-300
        assert np.max(np.abs(np.asarray(a) - np.asarray(b))) <= 1e-10 * scale, name


def test_without_contact_the_loop_is_free_vibration_in_every_lane():
    """Normal load 0 (wheel lift): no force, and modes in full blocks and in the last one move alike."""
    m, c, k, phi = _base(6)
    q, v = 1e-6 * np.ones(6), np.zeros(6)
    Q, V, w, F, Fd = _core_run(m, c, k, phi, 2.5e-5, q, v, 400, 0.01, 0.1, 0.0, 8e6)
    t = 400 * 2.5e-5
    om, z = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    wd = om * np.sqrt(1 - z * z)
    ref = np.exp(-z * om * t) * q * (np.cos(wd * t) + z * om / wd * np.sin(wd * t))
    assert np.allclose(Q, ref, rtol=1e-9, atol=1e-18) and F == 0.0
