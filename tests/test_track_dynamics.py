"""The rail in the time step (issue 29 item 3): the rail's fitted lateral mobility as unit-mass blocks
beside the wheel's modes in the core's step, every scheme (core/common/sq_rail.h), the library's
simulate(track=...), the FMUs' parameter track.

Checked against: the states the blocks come from (their mobility, to round-off), the track's
receptance computed afresh (the shipped blocks of the presets), the eigenvalues of the linearized
system on the rail (physics/track_coupling.py: scipy) for the growth and frequency of the contact
velocity, scipy's DOP853 integration of the same nonlinear system (tests/naive_rail.py), the rigid
rail (bit for bit), the wheel's power balance, and the library against every FMU (bit for bit)."""
import json

import numpy as np
import pytest

import naive_coupled
import naive_rail
from squeal_model import IntegrationSettings, InitialCondition, ModelParameters, ValidationError, simulate
from squeal_model.physics.modal import ModalBase, default_base
from squeal_model.physics.track_coupling import stability_on_track
from squeal_model.track.blocks import POSITIONS, preset_blocks, rail_blocks, track_blocks
from test_track_coupling import oscillator_rail

ONE_MODE = dict(numbers=[1], names=["L"], frequency_hz=[1000.0], damping_ratio=[1e-4], modal_mass=[1.0], phi=[0.12])
V0 = InitialCondition("velocity", epsilon=1e-4)


def _settings(scheme, duration, dt=1e-5):
    return IntegrationSettings(scheme=scheme, dt=dt, duration=duration, output_interval=dt)


def test_the_blocks_are_the_states():
    """The unit-mass blocks of a state-space model (numpy's eigenvectors) have its mobility, to
    round-off, for an exact one-mass rail and for a preset's fit without its DC mobility."""
    from squeal_model.track.fit import rail_states
    f = np.geomspace(0.01, 2e4, 300)
    for states in (oscillator_rail(30.0, 3e8, 2e3, 1e-7), rail_states("uic60_soft_pad").dc_free()):
        blocks = rail_blocks(states)
        assert np.max(np.abs(blocks.mobility(f) / states.mobility(f) - 1)) < 1e-9
    assert blocks.n_blocks == (states.n_states + int(np.sum(np.abs(np.linalg.eigvals(states.a).imag) < 1e-6))) // 2


@pytest.mark.parametrize("name, position, direction", [("uic60_medium_pad", "mid_span", "lateral"),
                                                       ("uic54_stiff_pad", "above_sleeper", "lateral"),
                                                       ("uic60_soft_pad", "mid_span", "vertical"),
                                                       ("uic60_stiff_pad", "above_sleeper", "vertical")])
def test_the_shipped_blocks_are_the_tracks_receptance(name, position, direction):
    """A preset's shipped blocks (squeal_model/data/rail_blocks.json, rail_blocks_vertical.json: the coupled normal
    contact's) against the track's receptance
    computed afresh between the fitted frequencies: within the fit's targets (1 dB, 10 deg over
    0.2 - 8 kHz) plus what removing the DC mobility may add (dc_free: 0.21 dB, 2.2 deg, docs/track.md);
    a mobility that vanishes at DC as i omega C (a compliance, no steady rail velocity), and passive (Re Y >= 0) from 1 mHz to 200 kHz."""
    from squeal_model.track.fit import FIT_FREQUENCIES_HZ
    from squeal_model.track.presets import preset
    from squeal_model.track.receptance import receptance
    blocks = preset_blocks(name, position, direction)
    grid = np.array(FIT_FREQUENCIES_HZ)
    f = np.sqrt(grid[:-1] * grid[1:])
    f = f[(f >= 200.0) & (f <= 8000.0)]
    rec = receptance(preset(name), f, directions=(direction,)).point[direction][position]
    ratio = blocks.mobility(f) / (2j * np.pi * f * rec)
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) <= 1.0 + 0.21 + 0.05   # + the fresh frequencies' 0.04 dB
    assert np.max(np.abs(np.angle(ratio, deg=True)))   <= 10.0 + 2.2
    y = blocks.mobility([1e-3, 1e-2])
    assert abs(y[1] / y[0]) == pytest.approx(10.0, rel=1e-4)   # Y ~ i omega C at DC: no steady rail velocity
    assert np.all(blocks.mobility(np.geomspace(1e-3, 2e5, 3000)).real >= -1e-12 * blocks.d)


@pytest.mark.parametrize("scheme, freq_rel", [("hermite", 1e-6), ("exponential", 1e-6), ("newmark", 5e-4)])
@pytest.mark.parametrize("rail", ["oscillator", "feedthrough"])
def test_the_growth_on_a_rail_is_the_analysis(scheme, freq_rel, rail):
    """One wheel mode (1 kHz) on a damped one-mass rail tuned near it (the growth rate 2.5 % above the
    rigid rail's), and on one with a feedthrough (its DC mobility removed): the contact velocity of the core's nonlinear run grows at the fastest root of the
    linearized system on the rail and oscillates at its frequency (newmark: within its period
    error (omega h)^2 / 12 = 3.3e-4)."""
    base = ModalBase(**ONE_MODE)
    states = oscillator_rail(10.0, 3e8, 5e3) if rail == "oscillator" else \
        oscillator_rail(10.0, 3e8, 5e3, 1e-6).dc_free(corner_hz=20.0)
    lin = stability_on_track(base, ModelParameters(), states)
    fastest = lin.eigenvalues[np.argmax(lin.eigenvalues.real)]
    rigid = lin.rigid
    assert abs(fastest.real - rigid.growth_rate[0]) > 0.02 * rigid.growth_rate[0]   # the rail moves the root
    r = simulate(V0, base=base, params=ModelParameters(), settings=_settings(scheme, 0.12), track=states)
    growth, freq = naive_coupled.growth_and_frequency(r.t, r.ud)
    assert growth == pytest.approx(fastest.real, rel=5e-3)
    assert freq == pytest.approx(abs(fastest.imag) / (2 * np.pi), rel=freq_rel)
    assert r.rail is not None and r.energy["residual"] < 2e-3   # the wheel's own balance


def test_the_core_on_a_rail_is_scipys_integration():
    """The same system integrated by scipy's DOP853 (tests/naive_rail.py, the law solved at every
    evaluation): the contact velocity's growth and frequency agree with the core's Hermite run; on a
    light rail tuned near the mode the merged root (the rail's, rail_unstable) is what grows, in both."""
    base = ModalBase(**ONE_MODE)
    for kw, duration in (((30.0, 3e8, 2e3), 0.1), ((5.0, 2e8, 500.0), 0.05)):
        states = oscillator_rail(*kw)
        t, w = naive_rail.integrate(1000.0, 1e-4, 0.12, states, ModelParameters(), duration)
        g_ref, f_ref = naive_coupled.growth_and_frequency(t, w)
        # the wheel's velocity, from 1e-9 m/s over 0.1 s (the decaying root of the merged pair, 5 Hz away, dies
        # out of it more slowly than out of scipy's relative velocity; its beat is the 2e-4 in frequency)
        r = simulate(InitialCondition("velocity", epsilon=1e-9 / (0.011 * 25 / 3)), base=base, params=ModelParameters(),
                     settings=_settings("hermite", 0.1), track=states)
        g, f = naive_coupled.growth_and_frequency(r.t, r.ud)
        assert g == pytest.approx(g_ref, rel=5e-3) and f == pytest.approx(f_ref, rel=2e-4)


def test_rigid_is_the_papers_run_bit_for_bit():
    """track None, "rigid" and no track argument are one run (the paper's numbers, bench/fingerprint.py)."""
    s = IntegrationSettings(duration=0.02)
    ref = simulate("0L2", settings=s)
    for tr in (None, "rigid"):
        r = simulate("0L2", settings=s, track=tr)
        assert np.array_equal(r.ud, ref.ud) and np.array_equal(r.F, ref.F) and r.rail is None


def test_the_exact_schemes_agree_on_a_preset():
    """0L2 on the paper's base on UIC60 with medium pads: the Hermite hold at 25 and 10 us and the
    exponential scheme at 10 us give one limit cycle (p-p within 3e-5); newmark, whose period error
    on the rail's fast blocks (9.1 kHz: omega h = 0.57 at 10 us) is not small, approaches it as its
    step falls. The rail changes the cycle (the rigid rail's p-p differs by more than 0.3 %)."""
    pp = {}
    for key, scheme, dt in (("h25", "hermite", 2.5e-5), ("h10", "hermite", 1e-5), ("e10", "exponential", 1e-5),
                            ("n10", "newmark", 1e-5), ("n2", "newmark", 2.5e-6)):
        r = simulate("0L2", settings=IntegrationSettings(scheme=scheme, dt=dt, duration=0.5,
                                                         output_interval=max(dt, 1e-5)), track="uic60_medium_pad")
        pp[key] = r.analyse().peak_to_peak_velocity
        assert r.energy["residual"] < 5e-4
    assert pp["h10"] == pytest.approx(pp["h25"], rel=3e-5) and pp["e10"] == pytest.approx(pp["h10"], rel=3e-5)
    assert abs(pp["n2"] - pp["h10"]) < abs(pp["n10"] - pp["h10"]) < 5e-3 * pp["h10"]
    rigid = simulate("0L2", settings=IntegrationSettings(duration=0.5)).analyse().peak_to_peak_velocity
    assert abs(pp["h25"] / rigid - 1) > 3e-3


def test_bad_tracks_are_named():
    with pytest.raises(ValidationError, match="no_such_track"):
        simulate("0L2", settings=IntegrationSettings(duration=0.001), track="no_such_track")
    with pytest.raises(ValidationError, match="track_position = 'middle'"):
        track_blocks("uic60_soft_pad", "middle")
    from squeal_model.physics.wheel_model import new_wheel
    w = new_wheel()
    bad = rail_blocks(oscillator_rail())
    import dataclasses
    with pytest.raises(ValueError, match="block 0"):
        w.set_rail(dataclasses.replace(bad, c=-bad.c))
    with pytest.raises(ValueError, match="feedthrough d = -1"):
        w.set_rail(dataclasses.replace(bad, d=-1.0))


@pytest.fixture(scope="module", params=["fmi2", "fmi3", "python"])
def fmu(request, fmus):
    return str(fmus[request.param])


def test_the_fmus_take_the_track(fmu):
    """Validated; the parameter track names a preset the FMU carries (at mid-span, or
    NAME@above_sleeper), and the run equals the library's simulate(track=...) bit for bit; rigid is
    the paper's run; an unknown track is an error at set-up listing the tracks carried."""
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu
    from fmu_helpers import fmu_settings
    assert validate_fmu(fmu) == []
    s = fmu_settings(duration=0.05, output_interval=1e-4)
    for tr, pos in (("uic60_medium_pad", "mid_span"), ("uic54_soft_pad@above_sleeper", "above_sleeper")):
        r = simulate_fmu(fmu, start_values={"initial_condition": "V_0.1", "track": tr}, stop_time=0.05,
                         output_interval=1e-4, output=["contact_velocity", "contact_force"])
        assert len(r) == 501
        lib = simulate("V_0.1", default_base(), ModelParameters(), s, track=tr.split("@")[0], track_position=pos)
        assert np.array_equal(r["contact_velocity"], lib.ud) and np.array_equal(r["contact_force"], lib.F)
    rigid = simulate_fmu(fmu, start_values={"initial_condition": "V_0.1", "track": "rigid"}, stop_time=0.05,
                         output_interval=1e-4, output=["contact_velocity"])
    assert np.array_equal(rigid["contact_velocity"], simulate("V_0.1", settings=s).ud)
    assert not np.array_equal(rigid["contact_velocity"], r["contact_velocity"])


def test_an_unknown_track_is_refused_naming_the_carried(fmus, capfd):
    from fmpy import simulate_fmu
    from fmu_helpers import fmpy_messages
    with pytest.raises(Exception):
        simulate_fmu(str(fmus["fmi2"]), start_values={"track": "uic99"}, stop_time=0.01)
    msgs = fmpy_messages(capfd.readouterr().out)
    assert any("track = 'uic99'" in m and "uic60_medium_pad@above_sleeper" in m for _, m in msgs), msgs


def test_a_saved_state_carries_the_rail(fmus):
    """getFMUstate on the rail and setFMUstate after the run went on: the rail's states come back
    with the wheel's, and the run repeats exactly; steps off the time_step grid run on the rail too
    (the remainder step's coefficients) and keep the wheel's power balance."""
    from fmpy import read_model_description
    from fmu_helpers import initialized_slave, unpack
    fmu = fmus["fmi2"]
    d = unpack(fmu)
    md = read_model_description(str(fmu))
    s, vr = initialized_slave(d, md, {"initial_condition": "0L2", "track": "uic60_soft_pad"})
    h = 1.1e-4   # 4 steps of 25 us and one of 10 us
    for k in range(200):
        s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)   # raises on an error
    state = s.getFMUstate()
    ref = []
    for k in range(200, 300):
        s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        ref.append(s.getReal([vr["contact_velocity"], vr["creepage"]]))
    s.setFMUstate(state)
    got = []
    for k in range(200, 300):
        s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        got.append(s.getReal([vr["contact_velocity"], vr["creepage"]]))
    assert got == ref and max(abs(v[0]) for v in got) > 1e-3
    assert s.getReal([vr["energy_balance_residual"]])[0] < 1e-3
    s.freeFMUstate(state)
    s.terminate()
    s.freeInstance()


def test_the_hb_cycle_on_a_rail_is_the_time_integrations(capsys):
    """hb --track: the harmonic balance with the rail's mobility added to the contact's receptance
    (hb/receptance.py, numpy on the blocks' rational mobility) against the core's time integration on
    the same rail (its blocks stepped in C): 0L2's cycle on UIC60 with stiff pads, p-p within 1e-3 and
    frequency within 0.03 Hz; the rail moves both by far more (4.8 % and 0.25 Hz on the paper's base).
    Its stability: the monodromy matrix of the variational system with the rail's states, checked
    against Hill's method on the rigid rail."""
    from squeal_model import analyse
    from squeal_model.cli import main
    from squeal_model.hb.study import hb_cycle
    cyc = hb_cycle("0L2", track="uic60_stiff_pad")
    rigid = hb_cycle("0L2")
    run = simulate("0L2", settings=IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=1.0,
                                                       output_interval=2.5e-5), track="uic60_stiff_pad")
    lc = analyse(run)
    assert cyc.peak_to_peak_velocity == pytest.approx(lc.peak_to_peak_velocity, rel=1e-3)
    assert cyc.frequency_hz == pytest.approx(lc.fundamentals_hz[0], abs=0.03)
    assert abs(cyc.peak_to_peak_velocity / rigid.peak_to_peak_velocity - 1) > 0.03
    assert abs(cyc.frequency_hz - rigid.frequency_hz) > 0.2
    # the Floquet multipliers on the rail from the monodromy matrix with the rail's states: the cycle is stable, as
    # the time integration settles on it; on the rigid rail the same method gives Hill's multipliers
    from squeal_model.hb.monodromy import monodromy_multipliers
    assert cyc.stable and 0.99 < cyc.floquet_max < 1.0 and abs(cyc.floquet[cyc.hill.trivial] - 1) < 1e-6
    assert monodromy_multipliers(rigid).max_nontrivial == pytest.approx(rigid.floquet_max, abs=1e-7)
    assert abs(cyc.floquet_max - rigid.floquet_max) > 1e-5
    assert main(["hb", "0L2", "--track", "uic60_stiff_pad", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["track"] == "uic60_stiff_pad lateral mid_span" and d["stable"] is True
    assert d["peak_to_peak_velocity"] == cyc.peak_to_peak_velocity


def test_inputs_that_change_on_a_rail_keep_the_wheels_power_balance(fmus):
    """The contact point moves, the load changes and the wheel lifts on a rail: the relative velocity
    is solved again with the feedthrough at every change of the held inputs, so the wheel's power
    balance holds as on the rigid rail (a residual of 1e-4 at most), and the run stays finite."""
    from fmpy import simulate_fmu
    sig = np.array([(0.0, 0.0, 51e3), (0.05, 0.01, 51e3), (0.1, -0.02, 51e3), (0.15, 0.0, -10.0), (0.2, 0.0, 30e3),
                    (0.25, 0.02, 51e3)], dtype=[("time", float), ("contact_position", float), ("normal_load", float)])
    out = {}
    for tr in ("rigid", "uic60_soft_pad@above_sleeper"):
        r = simulate_fmu(str(fmus["fmi2"]), start_values={"track": tr, "initial_condition": "V_0.1"}, input=sig,
                         stop_time=0.3, output_interval=1e-4, output=["contact_velocity", "energy_balance_residual"])
        assert len(r) == 3001 and np.all(np.isfinite(r["contact_velocity"]))
        assert r["energy_balance_residual"][-1] < 1e-4
        out[tr] = r["contact_velocity"]
    assert not np.array_equal(out["rigid"], out["uic60_soft_pad@above_sleeper"])


def test_an_fmu_carries_your_track_file(tmp_path):
    """build-fmu --track FILE.json: the wheel FMU carries the file's track besides the presets, named
    by its stem (and STEM@above_sleeper), listed in documentation/tracks.json; its run equals the
    library's simulate(track=FILE.json) bit for bit; a file named like a preset is refused."""
    import zipfile
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu
    from fmu_helpers import fmu_settings
    from squeal_model.fmu.build import build_all
    from squeal_model.track.presets import preset
    track = tmp_path / "soft_pads_2e8.json"
    t = preset("uic60_soft_pad")
    track.write_text(json.dumps({"rail": {k: getattr(t.rail, k) for k in ("youngs_modulus", "shear_modulus", "density",
                                                                          "area", "second_moment_vertical",
                                                                          "second_moment_lateral", "shear_coefficient",
                                                                          "loss_factor")},
                                 "pad": {"stiffness": 2e8, "loss_factor": 0.3},
                                 "sleeper": {"mass": 150.0, "spacing": 0.6},
                                 "ballast": {"stiffness": 1e8, "loss_factor": 1.0}}))
    fmu = str(build_all(tmp_path / "fmu", kinds=("fmi2",), tracks=[str(track)], quiet=True)["fmi2"])
    assert validate_fmu(fmu) == []
    with zipfile.ZipFile(fmu) as z:
        listed = {d["name"]: d for d in json.loads(z.read("documentation/tracks.json"))["tracks"]}
    assert {"soft_pads_2e8", "soft_pads_2e8@above_sleeper", "uic60_slab"} <= set(listed)
    assert listed["soft_pads_2e8"]["label"] == "soft_pads_2e8 lateral mid_span"
    r = simulate_fmu(fmu, start_values={"track": "soft_pads_2e8", "initial_condition": "V_0.1"}, stop_time=0.05,
                     output_interval=1e-4, output=["contact_velocity"])
    lib = simulate("V_0.1", settings=fmu_settings(duration=0.05, output_interval=1e-4), track=str(track))
    assert len(r) == 501 and np.array_equal(r["contact_velocity"], lib.ud)
    with pytest.raises(ValidationError, match="'uic60_slab' is a preset's"):
        build_all(tmp_path / "x", kinds=("fmi2",), tracks=[str(tmp_path / "uic60_slab.json")], quiet=True)
