"""The combined creep law in the wheel's dynamics (issue 28 item 3): the lateral force at a held
longitudinal creepage xi and spin phi, F_y = -N mu_y(eta), in the core's step (sq_law_d), the
library (OperatingPoint.longitudinal_creepage / spin_creepage) and the wheel FMU's inputs.

Checked against: the core's separate closed form of the law (sq_creep_forces, physics/creep.py),
its derivatives by central differences, the law written from its formulas in tests/naive.py, a
textbook Newmark integration with that law (tests/naive.py), and the lateral law for xi = phi = 0
(bit for bit; the paper's numbers: bench/fingerprint.py)."""
import dataclasses
import math

import numpy as np
import pytest

from naive import naive_mu_combined, naive_newmark
from squeal_model import (IntegrationSettings, InitialCondition, ModelParameters, ValidationError, creep_stiffness,
                          default_base, initial_state, simulate, stability)
from squeal_model.physics.creep import creep_coefficients, creep_forces, lateral_law
from squeal_model.physics.friction import friction_law

P = ModelParameters()
N = P.operating.normal_load
CASES = [(0.002, 0.011, 0.0), (-0.004, 0.003, 0.0), (0.001, -0.02, 0.3), (0.0, 0.002, 0.8), (0.0005, 1e-4, -2.0),
         (0.01, 0.05, 1.0)]


def _with(xi=0.0, phi=0.0, **op):
    return dataclasses.replace(P, operating=dataclasses.replace(P.operating, longitudinal_creepage=xi,
                                                                spin_creepage=phi, **op))


@pytest.mark.parametrize("xi,eta,phi", CASES)
def test_step_law_is_the_combined_law(xi, eta, phi):
    mu, dmu, d2mu = lateral_law(eta, xi, phi, P.contact, N, P.friction)
    fx, fy = creep_forces(xi, eta, phi, P.contact, N, P.friction)
    assert -fy / N == pytest.approx(mu, rel=1e-12, abs=1e-15)
    f11, f22, f23 = creep_coefficients(P.contact, N)
    assert naive_mu_combined(eta, xi, phi, f11, f22, f23, N) == pytest.approx(mu, rel=1e-12, abs=1e-15)
    h = 1e-7 * max(abs(eta), 1e-4)
    m = [lateral_law(eta + d, xi, phi, P.contact, N, P.friction)[0] for d in (-h, h)]
    d = [lateral_law(eta + e, xi, phi, P.contact, N, P.friction)[1] for e in (-h, h)]
    assert dmu == pytest.approx((m[1] - m[0]) / (2 * h), rel=1e-5, abs=1e-8)
    assert d2mu == pytest.approx((d[1] - d[0]) / (2 * h), rel=1e-4, abs=1e-4 * abs(dmu) / max(abs(eta), 1e-4))


def test_without_creepages_it_is_the_lateral_law_bit_for_bit():
    s = np.linspace(-0.03, 0.03, 601)
    f22 = creep_stiffness(P.contact, N)
    a = lateral_law(s, 0.0, 0.0, P.contact, N, P.friction)
    b = friction_law(s, f22, N, P.friction, second=True)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    r0 = simulate("V_0.1", default_base(), P, IntegrationSettings(duration=0.01))
    r1 = simulate("V_0.1", default_base(), _with(0.0, 0.0), IntegrationSettings(duration=0.01))
    assert np.array_equal(r0.ud, r1.ud)


@pytest.mark.parametrize("xi,phi", [(0.002, 0.0), (0.0005, 0.6)])
def test_the_core_step_is_newmark_with_the_combined_law(xi, phi):
    """The library's Newmark run (the core's step, its scalar Newton on the combined law) against the
    textbook Newmark with the full Newton on the law written from its formulas."""
    base = default_base().select(["WS1", "0L0", "0L2", "0L3", "0L7"])
    params = _with(xi, phi)
    op = params.operating
    dt, n = 1e-6, 3000
    ic = InitialCondition("velocity", -1.5, (), "reversal")   # through the creep zone and back
    res = simulate(ic, base, params, IntegrationSettings(scheme="newmark", dt=dt, duration=n * dt, output_interval=dt))
    q0, v0 = initial_state(ic, base, params)
    f11, f22, f23 = creep_coefficients(params.contact, op.normal_load)
    ud, _ = naive_newmark(base.modal_mass, base.damping, base.stiffness, base.phi, q0, v0, op.angle_of_attack,
                          op.speed, op.normal_load, f22, dt, n,
                          law=lambda s: naive_mu_combined(s, xi, phi, f11, f22, f23, op.normal_load))
    s = op.angle_of_attack + ud / op.speed
    assert s.min() < 0 < s.max()
    assert np.max(np.abs(res.ud - ud)) <= 1e-9 * np.max(np.abs(ud))
    # the quasi-static point is the combined law's: F_st = -N mu_y(alpha)
    assert res.F_static == pytest.approx(-op.normal_load * lateral_law(op.angle_of_attack, xi, phi, params.contact,
                                                                        op.normal_load, params.friction)[0], rel=1e-12)


def test_longitudinal_creepage_changes_the_slope_and_the_squeal():
    """Saturated, the force is mu_sat(r) N along Kalker's linear direction (f11 xi, f22 eta):
    mu_y = mu_sat(r) p / q, p = (f22/N) eta, q = |((f11/N) xi, p)|, r = |(xi, eta)|, so held xi adds
    mu_sat (f22/N) (f11 xi / N)^2 / q^3 to the falling slope mu_sat'(r) (eta / r) p / q and turns the
    paper's point stable: the 0L2 cycle dies out where the stability says no mode grows; without xi
    it squeals (Table 1)."""
    base = default_base()
    s0, s1 = stability(base, P), stability(base, _with(0.002))
    assert len(s0.unstable_modes) > 0 and len(s1.unstable_modes) == 0
    alpha, xi = P.operating.angle_of_attack, 0.002
    mu, dmu, _ = lateral_law(alpha, xi, 0.0, P.contact, N, P.friction)
    f11, f22, _ = creep_coefficients(P.contact, N)
    r, p = math.hypot(xi, alpha), f22 / N * alpha
    q = math.hypot(f11 / N * xi, p)
    musat, dmusat = friction_law(r, f22, N, P.friction)        # saturated at r: mu = mu_sat(r), mu' = mu_sat'(r)
    assert f22 * r / N >= 3 * musat                              # (the saturated zone)
    expected = dmusat * alpha / r * p / q + musat * (f22 / N) * (f11 / N * xi) ** 2 / q ** 3
    assert mu == pytest.approx(musat * p / q, rel=1e-12)
    assert dmu == pytest.approx(expected, rel=1e-10) and dmu > 0
    quiet = simulate("0L2", base, _with(0.002), IntegrationSettings(duration=0.5))
    loud = simulate("0L2", base, P, IntegrationSettings(duration=0.5))
    tail = int(0.1 / (quiet.t[1] - quiet.t[0]))
    assert np.sqrt(np.mean(quiet.ud[-tail:] ** 2)) < 1e-3 * np.sqrt(np.mean(loud.ud[-tail:] ** 2))


def test_bad_creepages_are_named():
    with pytest.raises(ValidationError, match="longitudinal_creepage = 0.5 is outside the allowed range"):
        _with(0.5).validate()
    with pytest.raises(ValidationError, match="spin_creepage = -9.0 1/m is outside the allowed range"):
        _with(0.0, -9.0).validate()


# -- the wheel FMUs' inputs -------------------------------------------------------------------

@pytest.fixture(scope="module", params=["fmi2", "fmi3", "python"])
def fmu(request, fmus):
    return str(fmus[request.param])


def test_the_fmus_declare_and_take_the_creepages(fmu):
    """Validated, the two inputs declared with their units and ranges; a run at held xi and phi
    equals the library's bit for bit (the same core); a step of xi in the run, as a vehicle model
    gives it, moves the force at once (sample and hold) as the library's Stepper does."""
    from fmpy import read_model_description, simulate_fmu
    from fmpy.validation import validate_fmu
    from fmu_helpers import fmu_settings
    assert validate_fmu(fmu) == []
    md = read_model_description(fmu)
    var = {v.name: v for v in md.modelVariables}
    for name, unit, lo, hi in (("longitudinal_creepage", "1", -0.1, 0.1), ("spin_creepage", "1/m", -5.0, 5.0)):
        assert var[name].causality == "input" and float(var[name].min) == lo and float(var[name].max) == hi
        assert (var[name].declaredType.unit if var[name].unit is None and var[name].declaredType else var[name].unit) \
            == unit
    start = {"initial_condition": "V_0.1", "longitudinal_creepage": 0.0005, "spin_creepage": 0.6}
    r = simulate_fmu(fmu, start_values=start, stop_time=0.05, output_interval=1e-4, output=["contact_velocity"])
    assert len(r) == 501
    lib = simulate("V_0.1", default_base(), _with(0.0005, 0.6), fmu_settings(duration=0.05, output_interval=1e-4))
    assert np.array_equal(r["contact_velocity"], lib.ud)
    plain = simulate("V_0.1", default_base(), P, fmu_settings(duration=0.05, output_interval=1e-4))
    assert not np.array_equal(plain.ud, lib.ud)


def test_a_creepage_beyond_its_range_is_a_discard_naming_it(fmus, capfd):
    """fmpy's own printout is read (fmu_helpers.fmpy_messages): a custom logger= would stay in fmpy's
    process-wide proxy after its callback is freed."""
    from fmpy import simulate_fmu
    from fmu_helpers import fmpy_messages
    sig = np.array([(0.0, 0.0), (0.01, 0.0), (0.0101, 0.3), (0.02, 0.3)],
                   dtype=[("time", float), ("longitudinal_creepage", float)])
    r = simulate_fmu(str(fmus["fmi2"]), input=sig, stop_time=0.02, output_interval=1e-4)
    assert len(r) < 201   # the step with 0.3 was discarded: fmpy stops there
    msgs = fmpy_messages(capfd.readouterr().out)
    assert any("longitudinal_creepage = 0.3" in m and "[-0.1, 0.1]" in m for _, m in msgs), msgs


def test_hb_cycle_with_spin_is_the_time_integrations():
    """Held spin 0.6 1/m moves where the creep zone ends, so the 0L2 cycle grows; its harmonic-balance
    cycle (hb, the law through physics/creep.law_at) and the 2 s Newmark run (the core's step) agree as
    they do on the paper's cycle (tests/test_hb.py: 3e-3 and 0.2 Hz)."""
    from squeal_model import analyse
    from squeal_model.hb.study import hb_cycle
    base = default_base()
    params = _with(0.0, 0.6)
    c = hb_cycle("0L2", base, params)
    lc = analyse(simulate("0L2", base, params))
    paper = hb_cycle("0L2", base, P)
    assert lc.regime == "periodic"
    assert abs(c.peak_to_peak_velocity / lc.peak_to_peak_velocity - 1) < 3e-3
    assert abs(c.frequency_hz - lc.fundamentals_hz[0]) < 0.2
    assert c.peak_to_peak_velocity > 1.1 * paper.peak_to_peak_velocity


def test_the_commands_take_the_creepages(capsys):
    import json
    from squeal_model.cli import main
    assert main(["stability", "--longitudinal-creepage", "0.002", "--json"]) in (0, None)
    d = json.loads(capsys.readouterr().out)
    ref = _with(0.002)
    mu, dmu, _ = lateral_law(ref.operating.angle_of_attack, 0.002, 0.0, ref.contact, N, ref.friction)
    assert d["mu_static"] == pytest.approx(mu, rel=1e-12) and d["dmu_ds"] == pytest.approx(dmu, rel=1e-12)
    assert not any(m["unstable"] for m in d["modes"])
    assert main(["stability", "--spin-creepage", "9"]) == 2
    assert "spin_creepage = 9.0 1/m is outside the allowed range" in capsys.readouterr().err


def test_the_map_takes_the_creepages_as_axes():
    """map over (alpha, xi): each point is the stability at that point's held creepage, and the onset
    angle of attack rises with xi (the saturated slope gains mu_sat (f22/N)(f11 xi/N)^2/q^3)."""
    from squeal_model.studies.squeal_map import squeal_map
    base = default_base()
    alpha = np.linspace(0.001, 0.03, 30)
    xi = np.array([0.0, 0.001, 0.002, 0.004])
    m = squeal_map(base, P, alpha, xi, "angle_of_attack", "longitudinal_creepage")
    for j, x in enumerate(xi):
        for i in (4, 14, 25):
            st = stability(base, _with(float(x), angle_of_attack=float(alpha[i])))
            assert bool(m.unstable[j, i]) == (len(st.unstable_modes) > 0)
    onset = [alpha[np.argmax(m.unstable[j])] for j in range(len(xi))]
    assert all(a < b for a, b in zip(onset, onset[1:]))


def test_a_saved_state_carries_the_held_creepages(fmus):
    """Saved with xi and phi held, a state restored into an instance whose inputs were set otherwise
    goes on as the original run: the held creepages are state (sample and hold)."""
    from fmpy import read_model_description
    from fmu_helpers import initialized_slave, unpack
    fmu = fmus["fmi2"]
    d = unpack(fmu)
    md = read_model_description(str(fmu))
    s, vr = initialized_slave(d, md, {"initial_condition": "V_0.1"})
    s.setReal([vr["longitudinal_creepage"], vr["spin_creepage"]], [0.0005, 0.6])
    for k in range(50):
        s.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
    state = s.getFMUstate()
    ref = []
    for k in range(50, 100):
        s.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
        ref.append(s.getReal([vr["contact_velocity"]])[0])
    s.setReal([vr["longitudinal_creepage"], vr["spin_creepage"]], [0.0, 0.0])   # the state's win
    s.setFMUstate(state)
    got = []
    for k in range(50, 100):
        s.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
        got.append(s.getReal([vr["contact_velocity"]])[0])
    assert got == ref
    assert s.getReal([vr["longitudinal_creepage"]])[0] == 0.0005
    s.freeFMUstate(state)
    s.terminate()
    s.freeInstance()


def test_the_sweep_holds_the_creepages_for_every_run(tmp_path):
    """sweep --longitudinal-creepage: every run holds it (the 0L2-rich velocity start dies out at
    xi = 0.002 where it squeals without); a creepage of 0 is no parameter at all: the run ids of a
    study without creepages hold."""
    import pandas as pd
    from squeal_model.cli import main
    from squeal_model.studies.sweep import grid_study
    common = ["sweep", "--kind", "velocity", "--epsilon", "0.1", "--duration", "0.3", "--no-figure", "--quiet"]
    assert main(common + ["--out", str(tmp_path / "xi.csv"), "--longitudinal-creepage", "0.002"]) in (0, None)
    assert main(common + ["--out", str(tmp_path / "plain.csv")]) in (0, None)
    xi, plain = pd.read_csv(tmp_path / "xi.csv"), pd.read_csv(tmp_path / "plain.csv")
    assert xi["peak_to_peak_velocity"][0] < 1e-2 * plain["peak_to_peak_velocity"][0]
    a = grid_study(kinds=("velocity",), epsilons=(0.1,))
    b = grid_study(kinds=("velocity",), epsilons=(0.1,), friction={"longitudinal_creepage": 0.0, "spin_creepage": 0.0})
    assert a.run_id(a.runs[0]) == b.run_id(b.runs[0])
    assert xi["run_id"][0] != plain["run_id"][0]


def test_the_nonlinear_map_holds_the_creepage(capsys):
    """map --nonlinear --longitudinal-creepage: every run holds it (it was dropped once: the runs of a
    nonlinear map are rebuilt from the friction values); a range is refused, naming the option."""
    import json
    from squeal_model.cli import main
    grid = ["map", "--nonlinear", "--alpha", "0.008:0.011:2", "--speed", "8:9:2", "--duration", "0.3",
            "--initial-conditions", "V_0.1", "--jobs", "1", "--json"]
    main(grid)
    plain = json.loads(capsys.readouterr().out)
    main(grid + ["--longitudinal-creepage", "0.002"])
    held = json.loads(capsys.readouterr().out)
    assert max(max(r) for r in np.array(plain["peak_to_peak_velocity"], dtype=float).reshape(2, 2, -1).max(axis=2)) > 0.05
    assert np.nanmax(np.array(held["peak_to_peak_velocity"], dtype=float)) < 1e-2
    assert main(grid + ["--longitudinal-creepage", "0:0.002:2"]) == 2
    assert "--longitudinal-creepage = '0:0.002:2': with --nonlinear only --alpha and --speed" in capsys.readouterr().err


def test_the_fmu_gives_the_longitudinal_force(fmus):
    """contact_force_longitudinal is the combined law's F_x at the held xi, phi and the wheel's own
    creepage and load at every output point (against creep_forces); 0 without creepages."""
    from fmpy import simulate_fmu
    out = ["contact_force", "contact_force_longitudinal", "creepage"]
    r = simulate_fmu(str(fmus["fmi2"]), start_values={"initial_condition": "V_0.1", "longitudinal_creepage": 0.001,
                                                       "spin_creepage": 0.4},
                     stop_time=0.02, output_interval=1e-3, output=out)
    for k in range(0, len(r), 4):
        fx, fy = creep_forces(0.001, float(r["creepage"][k]), 0.4, P.contact, N, P.friction)
        assert float(r["contact_force_longitudinal"][k]) == pytest.approx(fx, rel=1e-9)
        assert float(r["contact_force"][k]) == pytest.approx(fy, rel=1e-9)
    assert abs(float(r["contact_force_longitudinal"][-1])) > 100.0
    r0 = simulate_fmu(str(fmus["fmi2"]), start_values={"initial_condition": "V_0.1"}, stop_time=0.005,
                      output_interval=1e-3, output=out)
    assert np.all(r0["contact_force_longitudinal"] == 0.0)
