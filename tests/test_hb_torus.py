"""The quasi-periodic regime as a 2-torus (squeal_model.hb.torus) against the time integration."""
import json

import numpy as np
import pytest

from squeal_model import ModelParameters, default_base
from squeal_model.hb.study import torus_from_case
from squeal_model.hb.torus import solve_torus, torus_indices


@pytest.fixture(scope="module")
def torus():
    return torus_from_case("All_unstable_V2.0", default_base(), ModelParameters(), K=12)


def test_torus_converges_onto_the_time_integration(torus):
    ts, ref = torus
    assert ts.converged and ts.residual < 1e-9
    f1, f2 = ts.frequencies_hz
    # the run is the exponential scheme (free modes exact): the frequencies agree closely
    assert abs(f1 - ref["f1_hz"]) < 0.05 and abs(f2 - ref["f2_hz"]) < 0.05
    f0 = min(ref["fundamentals_hz"])
    assert abs((5 * f2 - 6 * f1) - f0) < 0.1          # the 385 Hz fundamental lies on the torus
    assert abs(ts.peak_to_peak_velocity / ref["peak_to_peak_velocity"] - 1) < 3e-3
    assert ts.guess_residual > 100 * ts.residual       # Newton did move the fit


def test_torus_convergence_in_order_and_samples(torus):
    ts, _ = torus
    S = torus_indices(16)
    idx = {tuple(k): j for j, k in enumerate(ts.indices)}
    W0 = np.array([ts.W[idx[tuple(k)]] if tuple(k) in idx else 0.0 for k in S], complex)
    t16 = solve_torus(default_base(), ModelParameters(), W0, *ts.frequencies_hz, K=16, N=64)
    assert t16.converged
    assert np.allclose(t16.frequencies_hz, ts.frequencies_hz, atol=0.01)
    assert abs(t16.peak_to_peak_velocity / ts.peak_to_peak_velocity - 1) < 1e-3
    t128 = solve_torus(default_base(), ModelParameters(), ts.W, *ts.frequencies_hz, K=12, N=128)
    assert abs(t128.peak_to_peak_velocity / ts.peak_to_peak_velocity - 1) < 1e-6


def test_report_section_sets_hb_beside_the_runs(torus):
    from squeal_model.hb.report import direct_markdown
    from squeal_model.hb.study import hb_cycle
    ts, ref = torus
    c = hb_cycle("0L2", stability=True)
    rows = [c.to_dict(), {"name": "torus", **ts.to_dict(), "time_integration": ref}]
    cases = [{"case": "0L2", "regime": "periodic", "fundamentals_hz": [386.3], "peak_to_peak_velocity": 0.11726},
             {"case": "All_unstable_V2.0", "regime": "quasi-periodic", "fundamentals_hz": [5792.8, 4763.2, 384.9],
              "peak_to_peak_velocity": 0.2044}]
    md = direct_markdown(rows, cases)
    assert f"{c.frequency_hz:.3f}" in md and "-0.0" in md          # the p-p difference to the run, in %
    assert f"{ts.frequencies_hz[0]:.3f}" in md and "the report's FMU run of All_unstable_V2.0" in md


def test_torus_continued_in_alpha_against_a_run(torus):
    from squeal_model import IntegrationSettings, analyse, simulate
    from squeal_model.hb.torus import continue_torus
    ts, _ = torus
    ts.params_value = 0.011
    p = ModelParameters()
    br = continue_torus(default_base(), ts, p, "angle_of_attack", [0.012, 0.013, 0.014, 0.015])
    assert [t.converged for t in br] == [True] * 4
    t = br[-1]
    lc = analyse(simulate("All_unstable_V2.0", default_base(), p.replace(angle_of_attack=0.015),
                          IntegrationSettings(scheme="exponential", dt=1e-6)))
    assert lc.regime == "quasi-periodic"
    f2, f1 = sorted(lc.fundamentals_hz[:2], reverse=True)
    assert abs(t.frequencies_hz[0] - f1) < 0.05 and abs(t.frequencies_hz[1] - f2) < 0.05
    assert abs(t.peak_to_peak_velocity / lc.peak_to_peak_velocity - 1) < 3e-3
    assert t.peak_to_peak_velocity > 1.5 * ts.peak_to_peak_velocity      # 0.345 against 0.204 m/s


def test_the_torus_on_a_rail_is_the_time_integrations(torus, capsys):
    """hb --torus --track: the torus balance with the rail's Y(s)/s in the receptance (its unknowns the relative
    velocity, its p-p the wheel's) from the run on the same rail (the C core's step): frequencies within 0.05 Hz
    and the 385 Hz fundamental on the torus, p-p within 3e-3, as on the rigid rail; the rail moves the p-p by 3 %."""
    from squeal_model.cli import main
    from squeal_model.hb.study import torus_from_case
    rigid, _ = torus
    ts, ref = torus_from_case("All_unstable_V2.0", track="uic60_stiff_pad")
    assert ts.converged and ts.residual < 1e-9 and ts.rail.label == ref["track"] == "uic60_stiff_pad lateral mid_span"
    f1, f2 = ts.frequencies_hz
    assert abs(f1 - ref["f1_hz"]) < 0.05 and abs(f2 - ref["f2_hz"]) < 0.05
    assert abs((5 * f2 - 6 * f1) - min(ref["fundamentals_hz"])) < 0.1
    assert abs(ts.peak_to_peak_velocity / ref["peak_to_peak_velocity"] - 1) < 3e-3
    assert abs(ts.peak_to_peak_velocity / rigid.peak_to_peak_velocity - 1) > 0.02
    assert not np.allclose(ts.wheel_W, ts.W)   # the wheel's harmonics are not the relative ones on a rail
    assert main(["hb", "All_unstable_V2.0", "--torus", "--track", "uic60_stiff_pad", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["track"] == ts.rail.label and d["peak_to_peak_velocity"] == pytest.approx(ts.peak_to_peak_velocity, rel=1e-9)
