"""Continuation of the 0L2 cycle in the angle of attack (squeal_model.hb.continuation)."""
import json
import subprocess
import sys

import numpy as np
import pytest

from squeal_model import ModelParameters, ValidationError, default_base
from squeal_model.hb.continuation import continue_cycle, hopf_crossing
from squeal_model.hb.study import hb_cycle
from squeal_model.studies.shooting import orbit

BASE = default_base()


@pytest.fixture(scope="module")
def branch():
    start = hb_cycle("0L2", BASE, ModelParameters().replace(angle_of_attack=0.0095))
    return continue_cycle(start, "angle_of_attack", 0.005, 0.0125, max_points=80)


def test_branch_passes_through_the_0L2_cycle_at_11_mrad(branch):
    v, a, f = branch.values, branch.peak_to_peak, branch.frequency_hz
    up = np.flatnonzero(np.diff(v) > 0)
    j = [i for i in up if v[i] <= 0.011 <= v[i + 1]]
    assert j, "the branch does not cross alpha = 11 mrad"
    i = j[0]
    s = (0.011 - v[i]) / (v[i + 1] - v[i])
    pp, fr = a[i] + s * (a[i + 1] - a[i]), f[i] + s * (f[i + 1] - f[i])
    o = orbit("0L2", BASE, ModelParameters(), guess="mode")            # shooting, independent
    assert abs(pp / o.peak_to_peak_velocity - 1) < 3e-3
    assert abs(fr - o.frequency_hz) < 0.2
    assert branch.stable.all()                                           # no bifurcation on this stretch
    assert not [b for b in branch.bifurcations if b["kind"] in ("fold", "neimark_sacker", "period_doubling")]


def test_hopf_point_equals_the_stability_crossing(branch):
    hopf = [b for b in branch.bifurcations if b["kind"] == "hopf"]
    assert len(hopf) == 1
    xc = hopf_crossing(BASE, ModelParameters(), "angle_of_attack", BASE.index("0L2"), 0.0055, 0.0065)
    assert abs(hopf[0]["value"] / xc - 1) < 1e-4
    assert abs(hopf[0]["frequency_hz"] - 386.38) < 0.05


def test_bad_ranges_are_validation_errors():
    c = hb_cycle("0L2", BASE, ModelParameters(), stability=False)
    with pytest.raises(ValidationError, match=r"speed.*\[0, 100\]"):
        continue_cycle(c, "speed", 1.0, 500.0)
    with pytest.raises(ValidationError, match="outside the range"):
        continue_cycle(c, "angle_of_attack", 0.02, 0.03)
    with pytest.raises(ValidationError, match="not one of"):
        continue_cycle(c, "kappa_x", 0.0, 1.0)


def test_cli_hb_json_and_errors():
    out = subprocess.run([sys.executable, "-m", "squeal_model", "hb", "0L2", "--json"], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert set(d) >= {"peak_to_peak_velocity", "frequency_hz", "harmonics", "residual", "stable", "floquet_max"}
    assert d["stable"] is True and abs(d["frequency_hz"] - 386.3) < 0.1
    bad = subprocess.run([sys.executable, "-m", "squeal_model", "bifurcation", "0L2", "--parameter", "speed",
                          "--range", "0:200"], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and "speed" in bad.stderr


def _perturbation_growth(alpha, mode_name, T=0.5):
    """Growth over T [s] of a 1e-4 perturbation of ``mode_name``'s velocity on the 0L3 HB
    cycle at ``alpha``: two exponential-scheme runs (1e-5 s) side by side, the norm of their
    modal-velocity difference over 0.004 s windows; and Hill's prediction mu^(f T)."""
    from squeal_model import Stepper
    p = ModelParameters().replace(angle_of_attack=alpha)
    cy = hb_cycle("0L3", BASE, p)
    mode = BASE.index(mode_name)
    q, v = cy.modal_state(0.0)
    op = p.operating
    inp = (op.angle_of_attack, op.speed, op.normal_load)
    runs = []
    for eps in (0.0, 1e-4):
        vv = v.copy()
        vv[mode] += eps * abs(cy.W[0]) / abs(BASE.phi[mode])
        st = Stepper(BASE, p, 1e-5, scheme="exponential")
        st.reset(st.q_ref + q, vv, *inp)
        runs.append(st)

    def envelope(n=400):
        a = 0.0
        for _ in range(n):
            for st in runs:
                st.advance(1, *inp)
            a = max(a, float(np.linalg.norm(runs[1].V - runs[0].V)))
        return a

    for st in runs:
        st.advance(2000, *inp)
    a1 = envelope()
    for st in runs:
        st.advance(int(round(T / 1e-5)), *inp)
    a2 = envelope()
    h = cy.hill
    j = [i for i in range(len(h.multipliers)) if i != h.trivial and BASE.names[h.mode_of[i]] == mode_name][0]
    return a2 / a1, abs(h.multipliers[j]) ** (cy.frequency_hz * T)


def test_neimark_sacker_of_the_0L3_cycle_confirmed_by_time_integration():
    start = hb_cycle("0L3", BASE, ModelParameters().replace(angle_of_attack=0.0095))
    br = continue_cycle(start, "angle_of_attack", 0.007, 0.0095, direction=-1, max_points=40)
    ns = [b["value"] for b in br.bifurcations if b["kind"] == "neimark_sacker"]
    assert len(ns) == 1 and 0.008 < ns[0] < 0.0092
    below, hill_below = _perturbation_growth(ns[0] - 0.0008, "0L7")
    above, hill_above = _perturbation_growth(ns[0] + 0.0008, "0L7")
    assert below < 0.5 and above > 2.0                       # 0L7 decays below the NS point, grows above
    assert abs(np.log(below) / np.log(hill_below) - 1) < 0.3
    assert abs(np.log(above) / np.log(hill_above) - 1) < 0.3


def test_branch_from_the_hopf_point_reaches_the_11_mrad_cycle():
    from squeal_model.hb.continuation import cycle_from_hopf
    c = cycle_from_hopf(BASE, ModelParameters(), "0L2", "angle_of_attack", 0.0055, 0.02)
    assert abs(c.params.operating.angle_of_attack / c.hopf_value - 1) < 1e-4      # 1e-4 m/s cycle next to p_H
    br = continue_cycle(c, "angle_of_attack", 0.0055, 0.0115, direction=1, max_points=60)
    v, a = br.values, br.peak_to_peak
    i = np.flatnonzero((v[:-1] <= 0.011) & (v[1:] > 0.011))[0]
    s = (0.011 - v[i]) / (v[i + 1] - v[i])
    ref = hb_cycle("0L2", BASE, ModelParameters(), stability=False).peak_to_peak_velocity
    assert abs((a[i] + s * (a[i + 1] - a[i])) / ref - 1) < 1e-4


def test_cli_bifurcation_writes_the_diagram_and_json(tmp_path):
    out = subprocess.run([sys.executable, "-m", "squeal_model", "bifurcation", "0L2", "--parameter", "angle_of_attack",
                          "--range", "0.009:0.012", "--points", "12", "--no-runs", "--json", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert d["points"] and {"value", "peak_to_peak_velocity", "frequency_hz", "stable"} <= set(d["points"][0])
    assert all(0.009 - 1e-3 <= p["value"] <= 0.012 + 1e-3 for p in d["points"])
    assert (tmp_path / "bifurcation_angle_of_attack.png").stat().st_size > 1000
    assert json.loads((tmp_path / "bifurcation_angle_of_attack.json").read_text())["parameter"] == "angle_of_attack"


def test_result_objects_plot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    c = hb_cycle("0L2", BASE, ModelParameters())
    assert len(c.plot()) == 2
    br = continue_cycle(c, "angle_of_attack", 0.0105, 0.0115, max_points=6)
    assert br.plot(runs=[(0.011, 0.1172)]) is not None
    plt.close("all")


def test_a_fold_is_located_on_the_arc_and_confirmed_by_hill_and_by_fixed_parameter_solves():
    """The 0L4 cycle's branch in alpha turns at a fold near its small-amplitude end (a subcritical
    Hopf point). Located by Brent on the tangent's alpha component along the arc: t_p ~ 0 there,
    alpha there is below both neighbouring points (linear interpolation of t_p could only give a
    value between them); independently, a real Floquet multiplier crosses +1 between the two
    points (Hill), and the HB equations at fixed alpha have a solution just above the fold and
    none just below it."""
    from squeal_model.hb.bifurcations import params_at
    from squeal_model.hb.newton import HBError
    from squeal_model.hb.periodic import solve_cycle
    P = ModelParameters()
    br = continue_cycle(hb_cycle("0L4", BASE, P), "angle_of_attack", 0.003, 0.0125, max_points=80, direction=-1)
    folds = [b for b in br.bifurcations if b["kind"] == "fold"]
    assert len(folds) == 1
    f = folds[0]
    j = f["between"][0]
    assert abs(f["tangent_p"]) < 1e-9 and f["located"].startswith("Brent")
    af = f["value"]
    assert af < min(br.values[j], br.values[j + 1])        # the arc's minimum in alpha
    assert 0.0063 < af < 0.0066

    def real_above_one(c):
        m = np.delete(c.floquet, c.hill.trivial)
        real = np.abs(m.imag) <= 1e-9 * np.abs(m)
        return int(np.sum(real & (m.real > 1.0)))
    assert real_above_one(br.cycles[j]) != real_above_one(br.cycles[j + 1])
    c = br.cycles[j]
    above = solve_cycle(BASE, params_at(P, "angle_of_attack", af * (1 + 1e-4)), c.W, c.omega, harmonics=c.harmonics,
                        samples=c.samples)
    assert above.residual < 1e-10
    with pytest.raises(HBError):
        solve_cycle(BASE, params_at(P, "angle_of_attack", af * (1 - 1e-4)), c.W, c.omega, harmonics=c.harmonics,
                    samples=c.samples)


def test_a_branch_past_its_hopf_point_ends_with_a_reason_not_a_traceback():
    """0L2 in mu0 up to 0.65, past the Hopf point at 0.610023: the corrector meets the trivial
    branch (W = 0) there; the branch ends, keeps no zero-amplitude point and gives no Hopf value
    it cannot trust."""
    br = continue_cycle(hb_cycle("0L2", BASE, ModelParameters()), "mu0", 0.1, 0.65, max_points=150)
    assert "zero amplitude" in br.end
    assert np.min(br.peak_to_peak) > 1e-6
    for b in br.bifurcations:
        if b["kind"] == "hopf":
            assert abs(b["value"] - 0.610023) < 1e-3


def test_both_directions_from_a_hopf_start_share_the_points_budget():
    """From the Hopf point the downward branch ends at once (zero amplitude): the upward one gets the
    points it left (it had half of --points and stopped short of the range, a user's review)."""
    from squeal_model.hb.continuation import cycle_from_hopf
    c = cycle_from_hopf(BASE, ModelParameters(), "0L2", "angle_of_attack", 0.005, 0.02)
    br = continue_cycle(c, "angle_of_attack", 0.005, 0.02, direction=0, max_points=100, stability=False)
    assert len(br.values) <= 100
    assert br.values.max() >= 0.02 * (1 - 1e-3)   # the range end (the last arc step may pass it), not the budget's


def test_a_branch_in_the_contact_position_is_the_hb_cycle_at_each_position():
    """Continuation in contact_position moves phi along the base's table (issue 27): each branch
    point equals the cycle solved directly at that position (no continuation), and the range is
    the table's."""
    start = hb_cycle("0L2", BASE, ModelParameters(), stability=False)
    br = continue_cycle(start, "contact_position", -0.05, 0.03, max_points=40, stability=False)
    assert "end of the base's phi table" in br.end
    v = br.values
    assert v.min() < -0.045 and v.max() > 0.025
    for k in np.linspace(2, len(v) - 3, 4).astype(int):
        c = br.cycles[k]
        direct = hb_cycle("0L2", BASE, ModelParameters().replace(contact_position=float(v[k])), stability=False)
        assert direct.peak_to_peak_velocity == pytest.approx(c.peak_to_peak_velocity, rel=1e-7)
        assert direct.frequency_hz == pytest.approx(c.frequency_hz, rel=1e-9)
    assert np.ptp(br.peak_to_peak) > 0   # the position matters
    with pytest.raises(ValidationError, match=r"outside the modal base's phi table \[-0.05, 0.03\] m"):
        continue_cycle(start, "contact_position", -0.2, 0.2)


def test_bifurcation_checks_its_end_state_cases_against_the_base_before_the_work(tmp_path):
    """A base without the paper's names: the end-state runs disturb its own modes (the cycle's mode and
    its own unstable ones); a cycle that names a mode the base lacks stops at once, nothing written."""
    import dataclasses

    from squeal_model.hb.cli import end_state_cases
    base = dataclasses.replace(BASE, names=[f"m{i + 1}" for i in range(BASE.n_modes)], phi_table=None,
                               phi_table_positions=None)
    f = tmp_path / "renamed.csv"
    base.to_csv(f)
    ics = end_state_cases(base, ModelParameters(), "m6")
    assert [ic.name for ic in ics] == ["V_0.1", "m6", "All_unstable_V2.0"]
    assert ics[1].modes == ("m6",)
    assert ics[2].modes == tuple(f"m{BASE.index(m) + 1}" for m in
                                 ("0L0", "0L2", "0L3", "0L4", "mode16", "0L5", "0L6", "mode26", "0L7", "0L8"))
    out = tmp_path / "diagram"
    proc = subprocess.run([sys.executable, "-m", "squeal_model", "bifurcation", "0L4", "--base", str(f), "--parameter",
                           "speed", "--range", "5:10", "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "disturbs mode '0L4', which the base does not have" in proc.stderr
    assert not out.exists()
