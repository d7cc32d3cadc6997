"""Continuation of the coupled contact's cycle (hb/coupled_continuation.py; issue 28: the mode-coupling
branch and its Hopf end) on the two-mode case of docs/mode_coupling.md (constant friction, light damping).

Independent numbers: the branch's zero-amplitude end against the complex-eigenvalue analysis of the
coupled contact (coupled_stability: its growth rate crossing zero, by Brent; eigenvalues, not a balance);
a point of the branch against the core's time integration of the coupled contact at that angle."""
import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from squeal_model.hb.coupled import guess_from_run, solve_coupled_cycle
from squeal_model.hb.coupled_continuation import continue_coupled_cycle
from squeal_model.parameters import IntegrationSettings, ValidationError
from squeal_model.physics.coupled_run import simulate_coupled
from squeal_model.physics.mode_coupling import coupled_stability

from test_mode_coupling import FLANGE, two_modes

BETA = 1.3
DT = 2e-6
BASE = two_modes(zeta=0.002)


def run_at(beta, duration):
    s = IntegrationSettings(scheme="hermite", dt=DT, duration=duration, output_interval=DT)
    return simulate_coupled("quasi_static", BASE, FLANGE, s, contact_angle=beta, q0=1e-9 * np.ones(2))


@pytest.fixture(scope="module")
def branch():
    r = run_at(BETA, 0.6)
    cyc = solve_coupled_cycle(BASE, FLANGE, guess_from_run(r.t, r.ud, r.e, periods=20, harmonics=8), contact_angle=BETA)
    return continue_coupled_cycle(cyc, BASE, FLANGE, "contact_angle", 1.0, 1.5, contact_angle=BETA, direction=-1,
                                  max_points=80)


def test_the_branch_ends_at_the_eigenvalue_analysis_flutter_boundary(branch):
    """Towards smaller angles the cycle shrinks to zero amplitude where the eigenvalues of the coupled contact put the merged pair's
    growth through zero: the angle within 1e-9, the frequency within 1e-7 (the undamped closed form's
    boundary, 1.1072 rad, is 1.1e-2 rad away: the damping matters, and is in both)."""
    assert branch.end.startswith("zero amplitude") and branch.hopf is not None
    edge = brentq(lambda b: coupled_stability(BASE, FLANGE, contact_angle=b).growth_rate.max(), 1.1, 1.15,
                  xtol=1e-15, rtol=1e-15)
    assert branch.hopf["value"] == pytest.approx(edge, rel=1e-9)
    cs = coupled_stability(BASE, FLANGE, contact_angle=edge)   # the member of the pair whose growth crosses 0
    assert branch.hopf["frequency_hz"] == pytest.approx(cs.frequency_hz[np.argmax(cs.growth_rate)], rel=1e-7)
    assert np.all(np.diff(branch.peak_to_peak) < 0)   # the cycle shrinks all the way


def test_a_point_of_the_branch_is_the_time_integrations(branch):
    """At the branch point nearest 1.22 rad the coupled run (Hermite hold at 2 us, 1 s) settles on the
    branch's cycle: p-p within 2e-4 (the run's peaks on its grid), frequency within 1e-6."""
    j = int(np.argmin(np.abs(branch.values - 1.22)))
    beta = float(branch.values[j])
    r = run_at(beta, 1.0)
    assert r.lost_steps == 0
    guess = guess_from_run(r.t, r.ud, r.e, periods=20, harmonics=8)
    assert branch.frequency_hz[j] == pytest.approx(guess[3] / (2 * math.pi), rel=1e-6)
    assert branch.peak_to_peak[j] == pytest.approx(np.ptp(r.ud[len(r.ud) // 2:]), rel=2e-4)
    assert 0 < branch.normal_load_min[j] < FLANGE.operating.normal_load


def test_the_cycles_near_the_hopf_end_are_stable():
    """A supercritical Hopf point: the small cycles next to it are stable (the monodromy matrix)."""
    r = run_at(1.16, 1.0)
    cyc = solve_coupled_cycle(BASE, FLANGE, guess_from_run(r.t, r.ud, r.e, periods=20, harmonics=8), contact_angle=1.16)
    br = continue_coupled_cycle(cyc, BASE, FLANGE, "contact_angle", 1.1, 1.17, contact_angle=1.16, direction=-1,
                                max_points=4, stability=True)
    assert np.all(br.floquet_max < 1.0) and np.all(np.isfinite(br.floquet_max))
    d = br.to_dict()
    assert d["unit"] == "rad" and all(p["stable"] for p in d["points"])


def test_bad_input_names_it():
    r = run_at(BETA, 0.3)
    cyc = solve_coupled_cycle(BASE, FLANGE, guess_from_run(r.t, r.ud, r.e, periods=10, harmonics=4), contact_angle=BETA)
    for kw, what in (({"parameter": "kappa"}, "kappa"), ({"lo": 1.4}, "outside the range"),
                     ({"hi": 2.0}, r"range of contact_angle \(max\) = 2.0 rad"), ({"lo": 1.4, "hi": 1.2}, "range")):
        a = dict(parameter="contact_angle", lo=1.0, hi=1.5)
        a.update(kw)
        with pytest.raises(ValidationError, match=what):
            continue_coupled_cycle(cyc, BASE, FLANGE, a["parameter"], a["lo"], a["hi"], contact_angle=BETA)


def test_the_bifurcation_command_takes_the_coupled_contact(capsys):
    """bifurcation --normal-contact on the FE wheel's 0L8: the branch's JSON, its points' multipliers; the
    options it cannot take are named, exit 2; on a rail (bifurcation and hb) the rail is named."""
    from squeal_model.cli import main
    args = ["bifurcation", "0L8", "--base", "fe-generic", "--parameter", "mu0", "--range", "0.29:0.31"]
    assert main(args + ["--normal-contact", "--points", "4", "--no-runs", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["parameter"] == "mu0" and len(d["points"]) >= 2 and d["case"] == "0L8"
    assert all(p["floquet_max"] is not None and 5700 < p["frequency_hz"] < 5800 for p in d["points"])
    for extra, said in ((["--normal-contact", "--start", "hopf"], "--start hopf"),
                        (["--normal-contact", "--torus", "All_unstable_V2.0"], "--torus"),
                        (["--normal-contact", "--track", "no_such_track"], "no_such_track"),
                        (["--contact-angle", "0.1", "--parameter", "contact_position"], "--parameter contact_position")):
        assert main(args + extra) == 2
        assert said in capsys.readouterr().err
    assert main(["bifurcation", "0L2", "--parameter", "contact_angle", "--range", "0:0.1"]) == 2
    assert "needs --normal-contact" in capsys.readouterr().err
    # on a rail (hb and bifurcation take it by the same start, _coupled_start): the rail is named, the run is
    # on it (its tail the balance's guess)
    assert main(["hb", "0L8", "--base", "fe-generic", "--normal-contact", "--harmonics", "4", "--track",
                 "uic60_soft_pad", "--json"]) == 0
    h = json.loads(capsys.readouterr().out)
    assert h["track"] == "uic60_soft_pad lateral and vertical mid_span" == h["time_integration"]["track"]
    assert h["residual"] < 1e-8


@pytest.fixture(scope="module")
def on_rail():
    from squeal_model.hb.coupled import coupled_rail
    rail = coupled_rail("uic60_stiff_pad")
    r = run_at(BETA, 0.6)   # the rigid rail's run: the guess (the time step has the coupled contact there only)
    g = guess_from_run(r.t, r.ud, r.e, periods=20, harmonics=8)
    return rail, solve_coupled_cycle(BASE, FLANGE, g, contact_angle=BETA, rail=rail), \
        solve_coupled_cycle(BASE, FLANGE, g, contact_angle=BETA)


def test_the_rail_moves_the_mode_coupling_boundary_as_the_eigenvalues_on_its_states(on_rail):
    """The coupled cycle on the rail's lateral and vertical states (the fitted mobilities as Y(s)/s at the
    harmonics, the track's static receptance at the mean), continued in the contact angle, ends where the
    eigenvalue analysis of the coupled contact on the same states (physics/track_coupling.py: a state matrix
    with the rail's displacement integrated) puts the flutter boundary: within 1e-9; the rail moves it by
    2e-2 rad from the rigid rail's (Meehan 2020: the rail's 'viscous mode coupling')."""
    from squeal_model.physics.track_coupling import coupled_stability_on_track
    rail, cyc, rigid = on_rail
    assert cyc.residual < 1e-8 and cyc.rail is rail and cyc.to_dict()["track"] == rail.label
    assert abs(cyc.peak_to_peak_velocity / rigid.peak_to_peak_velocity - 1) > 0.1
    assert not np.allclose(cyc.wheel_W, cyc.W)      # the wheel's lateral velocity is not the relative one
    br = continue_coupled_cycle(cyc, BASE, FLANGE, "contact_angle", 1.0, 1.5, contact_angle=BETA, direction=-1,
                                max_points=100)
    lat, ver = rail.lateral.state_space(), rail.vertical.state_space()
    edge = brentq(lambda b: coupled_stability_on_track(BASE, FLANGE, contact_angle=b, lateral=lat,
                                                       vertical=ver)[1].max(), 1.0, 1.3, xtol=1e-15, rtol=1e-15)
    assert br.hopf is not None and br.hopf["value"] == pytest.approx(edge, rel=1e-9)
    rigid_edge = brentq(lambda b: coupled_stability(BASE, FLANGE, contact_angle=b).growth_rate.max(), 1.1, 1.15)
    assert edge - rigid_edge > 0.01


def test_the_multipliers_on_a_rail(on_rail):
    """The monodromy matrix with the rail's states in both directions: the trivial multiplier 1 (to the
    cycle's accuracy), the cycle stable; on a rail of zero mobility (blocks of a vanishing output) the same
    function gives the rigid rail's multipliers and the rail's own, exp(lambda T) of its states."""
    import dataclasses
    from squeal_model.hb.coupled import CoupledRail, coupled_multipliers
    rail, cyc, rigid = on_rail
    mr = coupled_multipliers(cyc, BASE, FLANGE, contact_angle=BETA)
    assert mr.trivial_error < 1e-4 and mr.max_nontrivial < 1.0 and mr.n_states > 4
    mute = [dataclasses.replace(b, a=0 * b.a, b=0 * b.b, d=0.0) for b in (rail.lateral, rail.vertical)]
    still = CoupledRail(*mute, (0.0, 0.0), "mute")
    again = solve_coupled_cycle(BASE, FLANGE, (rigid.W, rigid.E, rigid.E0, rigid.omega), contact_angle=BETA, rail=still)
    assert again.peak_to_peak_velocity == pytest.approx(rigid.peak_to_peak_velocity, rel=1e-9)
    m0 = coupled_multipliers(rigid, BASE, FLANGE, contact_angle=BETA)
    m1 = coupled_multipliers(again, BASE, FLANGE, contact_angle=BETA)
    # the mute rail's states are driven but read by nothing: the wheel's multipliers and the rail's own, exp(lambda T)
    T = 2 * math.pi / again.omega
    own = np.concatenate([np.exp(np.linalg.eigvals(b.state_space().a) * T) for b in mute])
    expected = np.concatenate([m0.multipliers, own])
    assert len(m1.multipliers) == len(expected)
    assert max(np.abs(m1.multipliers - z).min() for z in expected) < 1e-7


def test_the_neimark_sacker_point_of_the_fe_wheels_coupled_branch():
    """The FE wheel's 0L8 coupled branch in mu0 with the multipliers: a complex pair (at 63.6 degrees) leaves the
    unit circle between two points, and the branch locates that Neimark-Sacker point by regula falsi on log|mu|:
    there |mu| = 1 within 1e-9, and a monodromy matrix integrated four times finer gives |mu| = 1 within 1e-5
    (the location is the cycle's, not the integration's); the cycle is the one the time step's quasi-periodic
    run at the default mu0 = 0.3 leaves (its largest |mu| 1.00046)."""
    from squeal_model.bases import load_base
    from squeal_model.hb.coupled import coupled_multipliers
    from squeal_model.parameters import ModelParameters
    from squeal_model.physics.initial_conditions import resolve
    fe = load_base("fe-generic")
    P = ModelParameters.for_base(fe)
    s = IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=1.0, output_interval=2.5e-5)
    run = simulate_coupled(resolve("0L8", fe, P), fe, P, s)
    c = solve_coupled_cycle(fe, P, guess_from_run(run.t, run.ud, run.e, periods=20, harmonics=8))
    br = continue_coupled_cycle(c, fe, P, "mu0", 0.26, 0.32, contact_angle=run.contact_angle, direction=-1,
                                max_points=8, stability=True)
    assert br.floquet_max[0] == pytest.approx(1.00046, abs=1e-5) and br.floquet_max[-1] < 1.0
    assert len(br.bifurcations) == 1
    b = br.bifurcations[0]
    assert b["kind"] == "neimark_sacker" and min(b["between"]) < b["value"] < max(b["between"])
    z = complex(*b["multiplier"])
    assert abs(abs(z) - 1) < 1e-9 and math.degrees(math.atan2(z.imag, z.real)) == pytest.approx(63.6, abs=0.2)
    pr = P.replace(mu0=b["value"])
    j = int(np.argmin(np.abs(br.values - b["value"])))
    at = solve_coupled_cycle(fe, pr, (br.cycles[j].W, br.cycles[j].E, br.cycles[j].E0, br.cycles[j].omega))
    fine = coupled_multipliers(at, fe, pr, max_step=1 / 4000)
    mu = np.delete(fine.multipliers, fine.trivial)
    pair = mu[np.argmin(np.abs(mu - z))]
    assert abs(abs(pair) - 1) < 1e-5
    assert br.to_dict()["bifurcations"][0]["kind"] == "neimark_sacker"
