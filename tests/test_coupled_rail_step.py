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
