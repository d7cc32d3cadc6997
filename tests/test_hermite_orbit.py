"""Shooting on the Hermite hold's discrete map (studies/shooting.py, studies/map_determinant.py):
the orbit is a fixed point of the time integration the FMUs run; its Floquet multipliers
(central differences of the period map) match the map's Jacobian determinant in closed form
(discrete Liouville), which the first-order hold's formula does not; the orbits equal the
exponential scheme's at a fine step; the law's second derivative is the slope's derivative."""
import subprocess
import sys

import numpy as np
import pytest

from squeal_model import ModelParameters, Stepper, default_base, friction_law
from squeal_model.physics.contact import creep_stiffness
from squeal_model.studies.map_determinant import discrete_liouville, hermite_weights
from squeal_model.studies.shooting import _PeriodMap, orbit

P = ModelParameters()
OP = P.operating
INP = (OP.angle_of_attack, OP.speed, OP.normal_load)


@pytest.fixture(scope="module")
def base():
    return default_base()


def test_the_second_derivative_of_the_law_is_the_derivative_of_its_slope():
    f22 = creep_stiffness(P.contact, OP.normal_load)
    s = np.concatenate([np.linspace(-0.05, -1e-4, 40), np.linspace(1e-4, 0.05, 40)])
    _, dmu, d2mu = friction_law(s, f22, OP.normal_load, P.friction, second=True)
    h = 1e-7
    fd = (friction_law(s + h, f22, OP.normal_load, P.friction)[1]
          - friction_law(s - h, f22, OP.normal_load, P.friction)[1]) / (2 * h)
    assert np.allclose(d2mu, fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)))
    assert np.array_equal(dmu, friction_law(s, f22, OP.normal_load, P.friction)[1])


def test_a_hermite_orbit_is_a_fixed_point_of_the_hermite_time_integration(base):
    one = base.select(["0L2"])
    o = orbit("0L2", one, P, guess="mode", dt=2.5e-5, scheme="hermite")
    assert o.converged and o.scheme == "hermite" and abs(o.trivial_multiplier - 1) < 1e-6
    st = Stepper(one, P, o.dt, scheme="hermite")
    st.reset(st.q_ref + o.q0, o.v0, *INP)
    st.advance(o.n_steps, *INP)
    sz = np.concatenate([one.omega, [1.0]]) * np.sqrt(np.tile(one.modal_mass, 2))
    x, x0 = np.concatenate([st.Q - st.q_ref, st.V]), np.concatenate([o.q0, o.v0])
    assert np.linalg.norm((x - x0) * sz) < 1e-9 * np.linalg.norm(x0 * sz)


@pytest.mark.parametrize("mode,one_mode", [("0L2", True), ("0L4", False), ("0L7", False)])
def test_floquet_multipliers_match_the_hermite_map_determinant(base, mode, one_mode):
    b = base.select([mode]) if one_mode else base
    o = orbit(mode, b, P, guess="mode", dt=2.5e-5 if mode != "0L7" else 1e-5, scheme="hermite")
    assert o.converged and o.liouville_error < 1e-7
    # the first-order hold's formula (no rate terms) on the same map misses by far more: the
    # check sees the rate terms
    log_det, (p1, _, _, _), (s1, _, _, _) = hermite_weights(b, o.dt)
    f22 = creep_stiffness(P.contact, OP.normal_load)
    _, dmu = friction_law(OP.angle_of_attack + o.ud[:-1] / OP.speed, f22, OP.normal_load, P.friction)
    D = -OP.normal_load / OP.speed * dmu
    first_order = len(D) * log_det + np.sum(np.log(np.abs(1 + p1 * D)) - np.log(np.abs(1 - s1 * D)))
    logmu = float(np.sum(np.log(np.abs(o.multipliers))))
    assert abs(first_order - logmu) > 100 * max(o.liouville_error, 1e-10)


def test_the_determinant_is_the_product_of_the_steps_jacobians_by_finite_differences(base):
    """The closed form of one period against log|det| of the numerical Jacobian of the period
    map at a point off any orbit (a state of a run, not a fixed point)."""
    one = base.select(["0L2", "0L3"])
    pm = _PeriodMap(one, P, 12, "hermite")
    z = np.array([2e-7, -1e-7, 0.01, -0.004]) * pm.sz
    T = 12 * 2.5e-5
    J, _ = pm.jacobians(z, T)
    u, ud, F = pm.record(z, T)
    Q, V = pm.states(z, T)
    closed = discrete_liouville(one, P, ud[:-1], T / 12, "hermite", F[:-1], Q, V)
    # along an open arc the steps' terms pair F_k with F_(k+1): add the end's and drop the start's
    log_det, (p1, p2, r1, r2), (s1, s2, t1, t2) = hermite_weights(one, T / 12)
    st = Stepper(one, P, T / 12, scheme="hermite")
    pm.start(st, z)
    st.advance(12, *INP)

    def den(w, Fk, q, v):
        f22 = creep_stiffness(P.contact, OP.normal_load)
        _, dmu, d2mu = friction_law(OP.angle_of_attack + w / OP.speed, f22, OP.normal_load, P.friction, second=True)
        D, dD = -OP.normal_load / OP.speed * dmu, -OP.normal_load / OP.speed ** 2 * d2mu
        S = np.sum(one.phi ** 2 / one.modal_mass)
        L = q @ (one.phi * one.stiffness / one.modal_mass) + v @ (one.phi * one.damping / one.modal_mass)
        a = dD * (S * Fk - L) + D * D * S
        return np.log(abs((1 - D * s1) * (1 - a * s2 + D * t2) - D * s2 * (a * s1 - D * t1)))

    arc = closed + den(ud[0], F[0], Q[0], V[0]) - den(st.contact_velocity, st.contact_force, st.Q, st.V)
    assert arc == pytest.approx(np.log(abs(np.linalg.det(J))), abs=1e-6)


def test_hermite_orbits_equal_the_exponential_scheme_at_a_fine_step(base):
    fine = orbit("0L4", base, P, guess="mode", dt=1e-6, scheme="exponential")
    herm = orbit("0L4", base, P, guess="mode", dt=2.5e-5, scheme="hermite")
    assert herm.frequency_hz == pytest.approx(fine.frequency_hz, abs=0.01)
    assert herm.peak_to_peak_velocity == pytest.approx(fine.peak_to_peak_velocity, rel=1e-3)
    assert herm.stable == fine.stable


def test_orbit_command_with_the_hermite_scheme():
    r = subprocess.run([sys.executable, "-m", "squeal_model", "orbit", "0L2", "--scheme", "hermite", "--json"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    import json
    d = json.loads(r.stdout)
    assert d["scheme"] == "hermite" and d["dt"] == pytest.approx(1e-5, rel=0.01) and d["converged"]
