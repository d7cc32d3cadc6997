"""The coupled contact's limit cycle by harmonic balance (hb/coupled.py: the lateral velocity and the
normal approach balanced together, the Hertz force and the law at the load by AFT) against the time
integration of the same contact (core/common/sq_normal.h), on the two-mode mode-coupling case of
docs/mode_coupling.md: constant friction (lambda = 0), a flange-like contact angle, light damping.
The two methods share the law's function only (`_kernel.force`): one solves the periodic balance in the
frequency domain, the other steps the modes in time."""
import json

import numpy as np
import pytest

from squeal_model.hb.coupled import coupled_multipliers, guess_from_run, solve_coupled_cycle
from squeal_model.parameters import IntegrationSettings, ValidationError
from squeal_model.physics.coupled_run import simulate_coupled
from squeal_model.physics.mode_coupling import coupled_stability

from test_mode_coupling import FLANGE, two_modes

BETA = 1.3
DT = 2e-6


@pytest.fixture(scope="module")
def run():
    base = two_modes(zeta=0.002)
    s = IntegrationSettings(scheme="hermite", dt=DT, duration=0.6, output_interval=DT)
    return base, simulate_coupled("quasi_static", base, FLANGE, s, contact_angle=BETA, q0=1e-9 * np.ones(2))


def test_the_mode_coupling_cycle_by_hb_is_the_time_integrations(run):
    base, r = run
    assert coupled_stability(base, FLANGE, contact_angle=BETA).mechanism[0] == "mode coupling"
    assert r.lost_steps == 0
    n = len(r.t)
    guess = guess_from_run(r.t, r.ud, r.e, periods=20, harmonics=16)
    cyc = solve_coupled_cycle(base, FLANGE, guess, contact_angle=BETA)
    assert cyc.residual < 1e-9
    f_run = guess[3] / (2 * np.pi)                      # the run's period over its last 20 periods
    assert cyc.frequency_hz == pytest.approx(f_run, rel=1e-6)
    # the run's p-p on its 2 us grid misses the peaks by at most (omega dt)^2 / 8 = 8.5e-5
    assert cyc.peak_to_peak_velocity == pytest.approx(np.ptp(r.ud[n // 2:]), rel=2e-4)
    assert cyc.normal_load.min() == pytest.approx(r.normal_load[n // 2:].min(), rel=1e-3)
    assert cyc.normal_load.max() == pytest.approx(r.normal_load[n // 2:].max(), rel=1e-3)
    coarse = solve_coupled_cycle(base, FLANGE, guess, contact_angle=BETA, harmonics=8)   # converged in H
    assert coarse.peak_to_peak_velocity == pytest.approx(cyc.peak_to_peak_velocity, rel=1e-5)
    assert cyc.normal_load.min() > 0                     # in contact all round: a smooth cycle


def test_the_cycles_floquet_multipliers_are_the_runs_approach(run):
    """The monodromy matrix of the variational system along the HB cycle: the trivial multiplier 1 (to 1e-8),
    the cycle stable; the largest other one is the rate at which the run's peaks approach the cycle's,
    ln(mu) f, within 2 % (the peaks interpolated by a parabola through the samples, over 0.4-0.5 s where the
    approach is linear)."""
    import math
    base, r = run
    cyc = solve_coupled_cycle(base, FLANGE, guess_from_run(r.t, r.ud, r.e, periods=20, harmonics=16),
                              contact_angle=BETA)
    mr = coupled_multipliers(cyc, base, FLANGE, contact_angle=BETA)
    assert mr.trivial_error < 1e-8 and mr.max_nontrivial < 1
    u, t = r.ud, r.t
    k = np.flatnonzero((u[1:-1] > u[:-2]) & (u[1:-1] >= u[2:])) + 1
    y0, y1, y2 = u[k - 1], u[k], u[k + 1]
    peaks = y1 - 0.25 * (y0 - y2) ** 2 / (2 * (y0 - 2 * y1 + y2))
    th = np.linspace(0.0, 2 * math.pi, 8192, endpoint=False)
    top = (cyc.W[None, :] * np.exp(1j * np.outer(th, np.arange(1, len(cyc.W) + 1)))).real.sum(axis=1).max()
    sel = (t[k] > 0.4) & (t[k] < 0.5)
    rate = np.polyfit(t[k][sel], np.log(np.abs(peaks[sel] - top)), 1)[0]
    assert rate == pytest.approx(math.log(mr.max_nontrivial) * cyc.frequency_hz, rel=0.02)


def test_the_hb_command_takes_the_coupled_contact(capsys):
    """hb --normal-contact on the FE wheel: the cycle near 0L8's run (its frequency within 1e-3: the run is not
    settled at 1 s); bad input named."""
    from squeal_model.cli import main
    assert main(["hb", "0L8", "--base", "fe-generic", "--normal-contact", "--harmonics", "4", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["residual"] < 1e-8 and abs(d["frequency_hz"] / d["time_integration"]["frequency_hz"] - 1) < 1e-3
    assert d["floquet_trivial_error"] < 1e-4   # the trivial multiplier: at H = 4 the cycle is exact to ~1e-6
    assert main(["hb", "0L2", "--normal-contact"]) == 2
    assert "no phi_normal column" in capsys.readouterr().err
    with pytest.raises(ValidationError, match="harmonics"):
        solve_coupled_cycle(two_modes(), FLANGE, (np.zeros(1), np.zeros(1), 0.0, 1.0), harmonics=0)
    with pytest.raises(ValidationError, match="lateral law only"):
        solve_coupled_cycle(two_modes(), FLANGE.replace(longitudinal_creepage=1e-3),
                            (np.zeros(1), np.zeros(1), 0.0, 1.0))
    with pytest.raises(ValidationError, match="upward zero crossings"):
        guess_from_run(np.arange(10.0), np.ones(10), np.zeros(10))
