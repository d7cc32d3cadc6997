"""Harmonic balance (squeal_model.hb) against independent references: a tight solve_ivp of a
one-mode system, the shooting orbits and time integrations of the full model, Hill's
multipliers against the shooting monodromy, convergence in H and N."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from squeal_model import ModelParameters, ValidationError, analyse, default_base, simulate
from squeal_model.hb import HBError, solve_cycle
from squeal_model.hb.aft import ContactForce
from squeal_model.hb.periodic import guess_from_mode, refine_harmonics
from squeal_model.hb.study import hb_cycle, shooting_multipliers
from squeal_model.studies.shooting import orbit

BASE = default_base()
P = ModelParameters()


@pytest.fixture(scope="module")
def cycles():
    return {m: hb_cycle(m, BASE, P) for m in ("0L2", "0L4", "0L5", "0L6", "0L3", "0L7")}


def test_one_mode_against_solve_ivp():
    """HB of the 0L2-only system against DOP853 at rtol 1e-12 from a perturbed start."""
    one = BASE.select([6])
    W, om = guess_from_mode(one, P, "0L2")
    c = solve_cycle(one, P, W, om, harmonics=8)
    c = refine_harmonics(c, 32)
    law = ContactForce(P)
    m, k, d, phi = one.modal_mass[0], one.stiffness[0], one.damping[0], one.phi[0]

    def rhs(t, y):
        F, _ = law(phi * y[1])
        return [y[1], (-d * y[1] - k * y[0] + phi * F) / m]

    q0, v0 = c.modal_state(0.0)
    sol = solve_ivp(rhs, (0, 0.25), [q0[0] * 1.02, v0[0] * 1.02], method="DOP853", rtol=1e-12, atol=1e-16,
                    dense_output=True)
    assert sol.success
    t = np.linspace(0.2, 0.25, 200001)
    w = phi * sol.sol(t)[1]
    up = np.flatnonzero((w[:-1] < 0) & (w[1:] >= 0))
    tz = t[up] - w[up] * (t[up + 1] - t[up]) / (w[up + 1] - w[up])
    f_ref = (len(tz) - 1) / (tz[-1] - tz[0])
    last = (t >= tz[-2]) & (t <= tz[-1])
    ptp_ref = w[last].max() - w[last].min()
    assert abs(c.frequency_hz / f_ref - 1) < 1e-4
    assert abs(c.peak_to_peak_velocity / ptp_ref - 1) < 1e-4


@pytest.mark.parametrize("mode", ["0L2", "0L4", "0L5", "0L6"])
def test_periodic_families_against_shooting_and_time_integration(cycles, mode):
    c = cycles[mode]
    o = orbit(mode, BASE, P, guess="mode")                    # Newmark shooting at 1e-6 s
    lc = analyse(simulate(mode, BASE, P))                     # the case's 2 s run
    assert lc.regime == "periodic"
    for ref_pp, ref_f in ((o.peak_to_peak_velocity, o.frequency_hz), (lc.peak_to_peak_velocity, lc.fundamentals_hz[0])):
        assert abs(c.peak_to_peak_velocity / ref_pp - 1) < 3e-3
        # Newmark's period error (omega h)^2 / 12 is 0.17 Hz at 3752 Hz: inside 0.2 Hz
        assert abs(c.frequency_hz - ref_f) < 0.2
    assert c.stable == o.stable == True  # noqa: E712


@pytest.mark.parametrize("mode", ["0L2", "0L6", "0L3", "0L7"])
def test_hill_against_shooting_monodromy(cycles, mode):
    c = cycles[mode]
    mu, _ = shooting_multipliers(c)                           # exponential scheme, 1e-6 s, at the HB state
    triv = int(np.argmin(np.abs(mu - 1)))
    shoot_max = float(np.max(np.abs(np.delete(mu, triv))))
    assert abs(c.floquet_max - shoot_max) < 2e-5
    assert c.stable == (shoot_max < 1.0)
    assert c.stable == (mode in ("0L2", "0L6"))               # 0L3, 0L7 cycles: 0L7 / 0L8 grow
    top_h = np.sort(np.abs(c.hill.nontrivial()))[::-1][:6]
    top_s = np.sort(np.abs(np.delete(mu, triv)))[::-1][:6]
    assert np.allclose(top_h, top_s, atol=2e-5)


def test_convergence_in_harmonics_and_samples(cycles):
    for mode in ("0L2", "0L6"):
        c = cycles[mode]
        c2 = refine_harmonics(c, 2 * c.harmonics)
        assert abs(c2.peak_to_peak_velocity / c.peak_to_peak_velocity - 1) < 1e-4
        assert abs(c2.frequency_hz / c.frequency_hz - 1) < 1e-6
        cN = refine_harmonics(c, c.harmonics, samples=2 * c.samples)      # aliasing: double N
        assert abs(cN.peak_to_peak_velocity / c.peak_to_peak_velocity - 1) < 1e-6


def test_mean_shift_is_the_static_response_to_the_mean_force(cycles):
    c = cycles["0L2"]
    _, u, _ = c.samples_dense(4096)
    assert abs(np.mean(u) - c.U0) < 1e-12
    assert abs(c.U0 - np.sum(BASE.phi ** 2 / BASE.stiffness) * c.F0) < 1e-15
    lc = analyse(simulate("0L2", BASE, P))
    assert abs(lc.mean_displacement - c.U0) < 0.05 * abs(c.U0)       # the run's mean over its last 1.25 s


def test_case_start_equals_mode_start(cycles):
    c = hb_cycle("V_0.1", BASE, P)
    assert abs(c.frequency_hz - cycles["0L2"].frequency_hz) < 1e-6
    assert abs(c.peak_to_peak_velocity / cycles["0L2"].peak_to_peak_velocity - 1) < 1e-7


def test_bad_starts_name_what_failed():
    with pytest.raises(ValidationError, match="0L1"):
        hb_cycle("0L1", BASE, P, guess="mode")                 # a stable mode: no self-excited cycle
    with pytest.raises(ValidationError, match="angle_of_attack"):
        hb_cycle("0L2", BASE, P.replace(angle_of_attack=0.2))
    with pytest.raises(HBError, match="quasi-periodic"):
        hb_cycle("All_unstable_V2.0", BASE, P, duration=0.5)
    with pytest.raises(HBError, match="no limit cycle"):
        solve_cycle(BASE, P, [1e-9j], 2 * np.pi * 386.3, harmonics=8)           # no cycle near the guess
    with pytest.raises(HBError, match="no limit cycle found near the guess"):
        solve_cycle(BASE, P, [50j, 30.0, 20j], 2 * np.pi * 120.0, harmonics=8, max_iter=6)


def test_hill_against_the_dense_hill_matrix():
    """Condensed Hill (Newton per mode on det M) against the full Hill matrix's eigenvalues
    (tests/naive_hill.py) on a four-mode base: a wheelset mode, 0L2, 0L3, 0L7."""
    from naive_hill import dense_hill_multipliers
    from squeal_model.hb.hill import hill_multipliers
    sub = BASE.select([1, 6, 9, 28])
    W, om = guess_from_mode(sub, P, "0L3")
    c = refine_harmonics(solve_cycle(sub, P, W, om, harmonics=8), 32)
    K = 12                       # the same truncation in both; at K = 8 the copies differ by 1e-4
    hr = hill_multipliers(c, K)
    N = 512
    _, dF = ContactForce(P)(c.velocity_uniform(N))
    ref = dense_hill_multipliers(sub, c.omega, dF, K)
    a = np.sort_complex(np.round(hr.multipliers, 9))
    b = np.sort_complex(np.round(ref, 9))
    assert np.allclose(np.sort(np.abs(hr.multipliers)), np.sort(np.abs(ref)), atol=1e-7)
    # the complex multipliers themselves (copies lambda + i k omega give the same mu)
    for mu in hr.multipliers:
        assert np.min(np.abs(ref - mu)) < 1e-6
    assert a.shape == b.shape


def test_aft_jacobian_against_finite_differences():
    from squeal_model.hb.periodic import _System
    s = _System(BASE, P, 6)
    rng = np.random.default_rng(3)
    y = np.concatenate([0.02 * rng.standard_normal(12), [2 * np.pi * 386.0]])
    _, J = s.fun(y)
    Jn = np.column_stack([(s.fun(y + e)[0] - s.fun(y - e)[0]) / (2 * e.max())
                          for e in np.diag(np.maximum(1e-7 * np.abs(y), 1e-9))])
    assert np.abs(J - Jn).max() < 1e-6 * np.abs(Jn).max()


def test_hb_and_hill_on_the_generic_fe_base_against_shooting():
    """The generic FE base has a mode with no motion at the contact (1C0, phi = 2.6e-15): Hill's root
    search met 0/0 there and `hb 0L2 --base fe-generic` failed (a user's review). Its exponents are
    the free ones; the cycle and its multipliers against shooting on the same base."""
    from squeal_model.wheel.generic_base import generic_base
    b = generic_base()
    assert abs(b.phi[b.names.index("1C0")]) < 1e-12
    c = hb_cycle("0L2", b, P)
    o = orbit("0L2", b, P, guess="mode")
    assert abs(c.peak_to_peak_velocity / o.peak_to_peak_velocity - 1) < 3e-3 and abs(c.frequency_hz - o.frequency_hz) < 0.2
    mu, _ = shooting_multipliers(c)
    triv = int(np.argmin(np.abs(mu - 1)))
    top_h = np.sort(np.abs(c.hill.nontrivial()))[::-1][:6]
    top_s = np.sort(np.abs(np.delete(mu, triv)))[::-1][:6]
    assert np.allclose(top_h, top_s, atol=2e-5)
    assert c.stable == o.stable


def test_a_quiet_operating_point_says_so_instead_of_suggesting_the_torus():
    with pytest.raises(HBError, match="ends on a quiet state .no limit cycle at this operating point"):
        hb_cycle("0L2", BASE, P.replace(angle_of_attack=0.001))
