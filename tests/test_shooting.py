"""Shooting: periodic orbits against long time integrations, Floquet multipliers against the
growth or decay that time integration shows, and against Liouville's determinant."""
import json

import numpy as np
import pytest

from squeal_model import ModelParameters, Stepper, ValidationError
from squeal_model.cli import main
from squeal_model.physics.contact import creep_stiffness
from squeal_model.physics.friction import friction_law
from squeal_model.physics.initial_conditions import initial_state
from squeal_model.physics.integrate import SC
from squeal_model.studies.orbit_study import orbit_study
from squeal_model.studies.shooting import OrbitGuess, guess_from_mode, orbit, peak_to_peak, periodic_orbit

P = ModelParameters()
OP = P.operating
INP = (OP.angle_of_attack, OP.speed, OP.normal_load)


def run(base, q0, v0, seconds, window, dt=1e-6):
    """Absolute-form time integration from the relative state (q0, v0); u_dot over the last window."""
    st = Stepper(base, P, dt)
    st.reset(st.q_ref + q0, v0, *INP)
    st.advance(int(round((seconds - window) / dt)), *INP)
    n = int(round(window / dt))
    rec = np.zeros((3, n))
    st.sc[SC["rec_idx"]] = 0.0
    st.set_recording(1, rec)
    st.advance(n, *INP)
    return rec[1]


def mean_period(w, dt):
    """Mean spacing of the upward zero crossings of w (linear interpolation) [s]."""
    i = np.flatnonzero((w[:-1] < 0) & (w[1:] >= 0))
    t = (i + w[i] / (w[i] - w[i + 1])) * dt
    return (t[-1] - t[0]) / (len(t) - 1)


def continuous_liouville(base, o):
    """int_0^T tr A dt of the continuous equations along the orbit (trapezoidal rule)."""
    f22 = creep_stiffness(P.contact, OP.normal_load)
    _, dmu = friction_law(OP.angle_of_attack + o.ud / OP.speed, f22, OP.normal_load, P.friction)
    tr = -np.sum(base.damping / base.modal_mass) - OP.normal_load / OP.speed * dmu * np.sum(base.phi ** 2 / base.modal_mass)
    return float(np.trapezoid(tr, dx=o.dt))


@pytest.fixture(scope="module")
def one_mode(base):
    return base.select(["0L2"])


@pytest.fixture(scope="module")
def orbits(base):
    return {m: orbit(m, base, P) for m in ("0L4", "0L8")}


def test_one_mode_orbit_agrees_with_a_long_time_integration(one_mode):
    o = orbit("0L2", one_mode, P)
    assert o.converged and o.residual < 1e-9
    # 3 s from the paper's modal initial condition 0L2 (eps = 0.1), dt = 1e-6 s.
    q0, v0 = initial_state("0L2", one_mode, P)
    w = run(one_mode, q0, v0, 3.0, 0.2)
    assert mean_period(w, 1e-6) == pytest.approx(o.period, rel=1e-6)
    assert peak_to_peak(w) == pytest.approx(o.peak_to_peak_velocity, rel=1e-6)
    # Two degrees of freedom: the multipliers are 1 and the Jacobian determinant of the period map.
    assert abs(o.trivial_multiplier - 1) < 1e-7
    other = o.multipliers[1 - o.trivial]
    assert abs(other.imag) == 0 and 0 < other.real < 1 and o.stable
    assert np.log(other.real) == pytest.approx(continuous_liouville(one_mode, o), rel=1e-5)
    assert o.liouville_error < 1e-7


def test_one_mode_multiplier_is_the_decay_seen_by_time_integration(one_mode):
    # Started off the orbit, the distance to the cycle's amplitude shrinks by the multiplier each period.
    o = orbit("0L2", one_mode, P)
    mu = o.multipliers[1 - o.trivial].real
    st = Stepper(one_mode, P, o.dt)
    st.reset(st.q_ref + o.q0 * 1.001, o.v0, *INP)
    extremes = []
    for _ in range(18):
        rec = np.zeros((3, o.n_steps))
        st.sc[SC["rec_idx"]] = 0.0
        st.set_recording(1, rec)
        st.advance(o.n_steps, *INP)
        extremes.append(peak_to_peak(rec[1]))
    dev = np.abs(np.array(extremes) - o.peak_to_peak_velocity)
    ratio = np.exp(np.polyfit(np.arange(3, 18), np.log(dev[3:18]), 1)[0])
    assert ratio == pytest.approx(mu, rel=2e-3)


def test_stable_orbit_has_every_multiplier_inside_the_unit_circle_and_time_integration_stays(base, orbits):
    o = orbits["0L4"]
    assert o.converged and o.stable and abs(o.frequency_hz - 1854.0) < 0.5
    mags = np.abs(np.delete(o.multipliers, o.trivial))
    assert mags.max() == o.max_multiplier < 1.0
    assert abs(o.trivial_multiplier - 1) < 1e-6 and o.liouville_error < 1e-6
    # The product of all 74 multipliers is the continuous Liouville value up to the scheme's O((omega h)^2).
    assert np.sum(np.log(np.abs(o.multipliers))) == pytest.approx(continuous_liouville(base, o), rel=1e-3)
    rng = np.random.default_rng(0)
    w = run(base, o.q0 * (1 + 1e-4 * rng.standard_normal(37)), o.v0 * (1 + 1e-4 * rng.standard_normal(37)), 1.0, 0.02)
    assert peak_to_peak(w) == pytest.approx(o.peak_to_peak_velocity, rel=1e-3)
    # The case 0L4 itself settles on this orbit (2 s of time integration reach it to ~1e-5).
    q0, v0 = initial_state("0L4", base, P)
    assert peak_to_peak(run(base, q0, v0, 2.0, 0.02)) == pytest.approx(o.peak_to_peak_velocity, rel=1e-4)


def test_orbit_that_time_integration_leaves_is_unstable_and_grows_at_its_multiplier(base, orbits):
    o = orbits["0L8"]
    assert o.converged and not o.stable and o.max_multiplier > 1.0 and o.unstable_mode == "0L7"
    # Time integration from the orbit, nudged by 1e-4, ends on the quasi-periodic cycle (p-p ~ 0.205 m/s).
    rng = np.random.default_rng(1)
    w = run(base, o.q0 * (1 + 1e-4 * rng.standard_normal(37)), o.v0 * (1 + 1e-4 * rng.standard_normal(37)), 2.0, 0.05)
    assert peak_to_peak(w) > 1.5 * o.peak_to_peak_velocity
    # Linear regime: a small push along the unstable Floquet vector grows by |mu| per period, as seen
    # through the left eigenvector (which filters out the neutral phase drift along the orbit).
    k = int(np.argmax(np.where(np.arange(len(o.multipliers)) == o.trivial, 0, np.abs(o.multipliers))))
    sz = np.concatenate([base.omega, np.ones(37)]) * np.sqrt(np.tile(base.modal_mass, 2))
    z0 = np.concatenate([o.q0, o.v0]) * sz
    left = np.linalg.inv(o.vectors)[k]
    dz = 1e-7 * np.linalg.norm(z0) * np.real(o.vectors[:, k]) / np.linalg.norm(o.vectors[:, k])
    st = Stepper(base, P, o.dt)
    st.reset(st.q_ref + (z0 + dz)[:37] / sz[:37], (z0 + dz)[37:] / sz[37:], *INP)
    periods = 600
    st.advance(periods * o.n_steps, *INP)
    z = np.concatenate([st.Q - st.q_ref, st.V]) * sz
    growth = abs(left @ (z - z0)) / abs(left @ dz)
    assert np.log(growth) / periods == pytest.approx(np.log(o.max_multiplier), rel=1e-3)


def test_time_integration_guess_and_mode_guess_find_the_same_orbit(base):
    a, b = orbit("V_0.1", base, P), orbit("0L2", base, P)
    assert "time integration" in a.source and "linear mode" in b.source
    assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-9)
    # (the two shootings may pick n differing by one step: dt differs by 4e-4, p-p by O((omega dt)^2) of that)
    assert a.peak_to_peak_velocity == pytest.approx(b.peak_to_peak_velocity, rel=1e-6)
    assert a.stable and b.stable


def test_bad_input(base, capsys):
    with pytest.raises(ValidationError, match="case = 'nope' is not a Table 3 case"):
        orbit("nope", base, P)
    with pytest.raises(ValidationError, match="mode = '0R2'.*does not self-excite"):
        guess_from_mode(base, P, "0R2")
    g = OrbitGuess(np.zeros(37), np.ones(37), 1e-3, "test")
    with pytest.raises(ValidationError, match=r"dt = 1(\.0)? s is outside the allowed range \[1e-08, 0.0001\]"):
        periodic_orbit(base, P, g, dt=1)
    with pytest.raises(ValidationError, match="guess = 'x' is not one of"):
        orbit("0L2", base, P, guess="x")
    assert main(["orbit", "nope"]) == 2
    assert "nope" in capsys.readouterr().err
    rc = main(["orbit", "0L2", "--duration", "-1"])  # a bad value exits 2
    assert rc == 2


def test_cli_and_study(tmp_path, capsys):
    out = tmp_path / "o.png"
    assert main(["orbit", "0L5", "--json", "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["stable"] and abs(d["frequency_hz"] - 2776.2) < 0.5 and out.stat().st_size > 1000
    study = orbit_study(modes=("0L6", "0L7"), duration=0.3)
    md = study.to_markdown()
    assert "| 0L6 | 3752.40 |" in md and "**unstable**: 0L8" in md
    assert [o.stable for o in study] == [True, False]
