"""The coupled normal contact on a rail in the C core's time step (issue 29 item 4; core/common/sq_normal.h,
"On a rail"): the wheel's modes, the rail's lateral and vertical blocks and the Hertz contact between them,
against independent numbers:

- scipy's DOP853 integration of the same nonlinear equations written from the rail's state-space form
  (tests/naive_coupled.py's integrate_on_rail: its own rest state, its own solve of the feedthroughs'
  implicit relative velocity), in every scheme, second order for the exponential scheme;
- the rail matters: the rigid rail's run differs;
- bad input named; the wheel model's track parameter still refused with the coupled contact (the FMU does not
  carry the vertical blocks), naming what to do.
"""
import math

import numpy as np
import pytest

from squeal_model.hb.coupled_rail import coupled_rail
from squeal_model.parameters import IntegrationSettings, ValidationError
from squeal_model.physics.contact import normal_contact
from squeal_model.physics.coupled_run import simulate_coupled
from squeal_model.physics.mode_coupling import contact_directions

import naive_coupled
from test_coupled_run import BETA, FLANGE, N0, model_law, two_modes

DURATION = 0.002
Q0 = 1e-9 * np.ones(2)
_REF = {}


def rail():
    return coupled_rail("uic60_soft_pad")


def reference():
    if "ref" not in _REF:
        b = two_modes()
        pt, pn = contact_directions(b, BETA)
        d0 = normal_contact(FLANGE.contact, N0)[0]
        cr = rail()
        t_r = (math.cos(BETA), -math.sin(BETA))
        n_r = (-math.sin(BETA), -math.cos(BETA))
        rails = [(t_r[0], n_r[0], cr.lateral.state_space()), (t_r[1], n_r[1], cr.vertical.state_space())]
        _REF["ref"] = naive_coupled.integrate_on_rail(b.frequency_hz, b.damping_ratio, pt, pn, N0, d0, DURATION,
                                                      model_law(FLANGE), rails, Q0, 1e-6, 1e-6)
    return _REF["ref"]


def run(scheme, dt, track="rail", out=1e-6):
    s = IntegrationSettings(scheme=scheme, dt=dt, duration=DURATION, output_interval=out)
    return simulate_coupled("quasi_static", two_modes(), FLANGE, s, contact_angle=BETA, q0=Q0,
                            track=rail() if track == "rail" else track)


def test_the_step_on_a_rail_follows_dop853_in_every_scheme():
    """The relative approach e, the normal load and the wheel's lateral velocity of the core's step against DOP853.
    The Hermite hold's 2e-6 of e's amplitude (8e-11 m) is round-off: 2e-16 m, where e sums the blocks' static
    deflection under the 25.5 kN lateral force, 2.5 mm (their low-frequency compliance, docs/track.md)."""
    t, e, nl, wv = reference()
    scale, wscale = np.abs(e).max(), np.abs(wv).max()
    errs = []
    for dt in (1e-6, 5e-7):
        r = run("exponential", dt)
        assert np.allclose(r.t[1:], t, rtol=0, atol=1e-12) and r.lost_steps == 0
        errs.append(np.abs(r.e[1:] - e).max() / scale)
        assert np.abs(r.normal_load[1:] - nl).max() < 1e-9 * N0
        assert np.abs(r.ud[1:] - wv).max() < 1e-5 * wscale
    assert errs[0] < 2e-4                                    # (omega dt)^2 ~ 1.7e-4 at 2071 Hz, 1 us
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.1)      # second order
    h = run("hermite", 1e-6)
    assert np.abs(h.e[1:] - e).max() < 2e-6 * scale and np.abs(h.ud[1:] - wv).max() < 1e-7 * wscale
    assert np.abs(h.normal_load[1:] - nl).max() < 1e-11 * N0
    nm = run("newmark", 5e-7)
    assert np.abs(nm.e[1:] - e).max() < 2e-4 * scale
    rigid = run("exponential", 1e-6, track=None)   # the rail is in it: the rigid rail's run is another
    assert np.abs(rigid.e[1:] - e).max() > 0.1 * scale


def test_bad_input_is_named():
    from squeal_model.track.blocks import track_blocks
    with pytest.raises(ValidationError, match="RailBlocks .*both directions"):
        run("exponential", 1e-6, track=track_blocks("uic60_soft_pad"))
    with pytest.raises(ValidationError, match="no_such_track"):
        run("exponential", 1e-6, track="no_such_track")


def test_the_limit_cycle_on_a_rail_is_the_harmonic_balances():
    """The coupled cycle on a rail by the harmonic balance (hb/coupled.py with hb/coupled_rail.py) and by the
    time step on the same system agree to 1e-6 in the wheel's peak-to-peak velocity: the balance's mean takes
    the blocks' own static receptance (cu (-A)^-1 b) there, the system the time step integrates. With the
    track's static receptance (the balance's default, 30x and 14x stiffer than the blocks' at DC) the cycle
    moves by 5e-4 on this case: the time step's low-frequency rail is the fit's (docs/track.md)."""
    from squeal_model.hb.coupled import CoupledRail, guess_from_run, solve_coupled_cycle
    from test_mode_coupling import two_modes as modes
    base = modes(zeta=0.002)
    track = coupled_rail("uic60_stiff_pad")

    def static(b):
        ss = b.state_space()
        return float(ss.cu @ np.linalg.solve(-ss.a, ss.b))

    same = CoupledRail(track.lateral, track.vertical, (static(track.lateral), static(track.vertical)), "the blocks'")
    s = IntegrationSettings(scheme="hermite", dt=2e-6, duration=1.4, output_interval=2e-6)
    r = simulate_coupled("quasi_static", base, FLANGE, s, contact_angle=BETA, q0=Q0, track=track)
    assert r.lost_steps == 0
    seg = int(0.02 / 2e-6)
    ti = float(np.ptp(r.ud[-seg:]))
    assert float(np.ptp(r.ud[-2 * seg:-seg])) == pytest.approx(ti, rel=1e-7)   # settled
    g = guess_from_run(r.t, r.ud, r.e, periods=20, harmonics=16)
    hb = solve_coupled_cycle(base, FLANGE, g, contact_angle=BETA, rail=same)
    assert hb.residual < 1e-8 and hb.peak_to_peak_velocity == pytest.approx(ti, rel=1e-6)
    default = solve_coupled_cycle(base, FLANGE, g, contact_angle=BETA, rail=track)
    assert 1e-4 < abs(default.peak_to_peak_velocity / ti - 1) < 2e-3


def test_the_commands_and_the_power_balance_on_a_rail(capsys):
    """run --normal-contact --track is simulate(normal_contact=True, track=...)'s run, naming both directions; the
    wheel's power balance (the creep force on phi_t V, the normal force on phi_n V) closes on the rail as on the
    rigid rail, within 10 % of its residual (the scheme's)."""
    import json

    from squeal_model import analyse
    from squeal_model.bases import load_base
    from squeal_model.cli import main
    from squeal_model.parameters import ModelParameters
    from squeal_model.physics.integrate import simulate
    fe = load_base("fe-generic")
    s = IntegrationSettings(scheme="exponential", dt=1e-6, duration=0.05, output_interval=1e-5)
    lib = simulate("0L8", fe, ModelParameters.for_base(fe), s, normal_contact=True, track="uic60_soft_pad")
    rigid = simulate("0L8", fe, ModelParameters.for_base(fe), s, normal_contact=True)
    assert lib.energy_balance_residual == pytest.approx(rigid.energy_balance_residual, rel=0.1)
    assert len(lib.final_rail_state[0]) == 19 and not np.array_equal(lib.ud, rigid.ud)
    assert main(["run", "0L8", "--base", "fe-generic", "--normal-contact", "--track", "uic60_soft_pad", "--scheme",
                 "exponential", "--dt", "1e-6", "--duration", "0.05", "--output-interval", "1e-5", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["track"] == "uic60_soft_pad lateral and vertical mid_span"
    assert d["peak_to_peak_velocity"] == analyse(lib).peak_to_peak_velocity
    assert (d["normal_load_min_n"], d["normal_load_max_n"]) == (lib.normal_load.min(), lib.normal_load.max())
