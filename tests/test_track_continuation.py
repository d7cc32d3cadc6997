"""Continuation on a rail (issue 29: ``bifurcation --track``): the branch of 0L2's cycle in the
friction law's lam with the rail's lateral blocks in every balance (hb/receptance.py: R + Y / s).

Independent numbers: the branch's Hopf end against the complex-eigenvalue stability with the
rail's states (physics/track_coupling.stability_on_track on the blocks' state space: eigenvalues of
a state matrix, not a harmonic balance); a branch point against the C core's time integration on the
same rail; the rail moves both by far more than the tolerances (the rigid rail's numbers beside).
"""
import json

import numpy as np
import pytest

from squeal_model import IntegrationSettings, ModelParameters, analyse, default_base, simulate
from squeal_model.hb.continuation import continue_cycle, hopf_crossing
from squeal_model.hb.study import hb_cycle
from squeal_model.track.blocks import preset_blocks

BASE = default_base()
TRACK = "uic54_soft_pad"


@pytest.fixture(scope="module")
def branches():
    P = ModelParameters()
    on_rail = continue_cycle(hb_cycle("0L2", BASE, P, track=TRACK), "lam", 0.003, P.friction.lam, direction=-1,
                             max_points=60, stability=False)
    rigid = continue_cycle(hb_cycle("0L2", BASE, P), "lam", 0.003, P.friction.lam, direction=-1, max_points=60,
                           stability=False)
    return on_rail, rigid


def test_the_blocks_state_space_is_their_mobility():
    b = preset_blocks(TRACK)
    s = 2j * np.pi * np.array([20.0, 386.0, 1000.0, 5000.0])
    ss = b.state_space()
    assert np.max(np.abs(ss.laplace(s) / b.laplace(s) - 1)) < 1e-12
    assert ss.n_states == 2 * int(np.sum(b.k > 0)) + int(np.sum(b.k == 0))


def test_the_hopf_end_on_a_rail_is_the_stability_crossing_on_its_states(branches):
    """The branch ends at zero amplitude where the stability analysis on the rail's states has 0L2's
    damping cross zero: within 1e-6 (both are located to ~1e-8); the rail moves the point by 1.2e-3."""
    on_rail, rigid = branches
    assert on_rail.track == f"{TRACK} lateral mid_span" and rigid.track is None
    hopf = [b for b in on_rail.bifurcations if b["kind"] == "hopf"]
    assert len(hopf) == 1, on_rail.end
    i = BASE.index("0L2")
    xc = hopf_crossing(BASE, ModelParameters(), "lam", i, 0.003, 0.008, rail=preset_blocks(TRACK))
    x_rigid = hopf_crossing(BASE, ModelParameters(), "lam", i, 0.003, 0.008)
    assert abs(hopf[0]["value"] / xc - 1) < 1e-6
    assert abs(x_rigid / xc - 1) > 5e-4
    rigid_hopf = [b for b in rigid.bifurcations if b["kind"] == "hopf"][0]["value"]
    assert abs(rigid_hopf / x_rigid - 1) < 1e-6 and abs(rigid_hopf / xc - 1) > 5e-4
    # bifurcation --start hopf on the rail: the small cycle at the crossing on the rail's states, continued up,
    # meets the same two folds (a hysteresis between two stable cycles) as the branch continued down from lam = 0.2
    from squeal_model.hb.continuation import cycle_from_hopf
    c = cycle_from_hopf(BASE, ModelParameters(), "0L2", "lam", 0.003, 0.008, rail=preset_blocks(TRACK))
    assert c.hopf_value == xc and c.rail.label == on_rail.track
    up = continue_cycle(c, "lam", 0.003, 0.008, direction=1, max_points=30, stability=False)
    folds = sorted(b["value"] for b in up.bifurcations if b["kind"] == "fold")
    down = sorted(b["value"] for b in on_rail.bifurcations if b["kind"] == "fold")
    assert len(folds) == len(down) == 2 and np.allclose(folds, down, rtol=1e-6)


def test_a_point_of_the_branch_on_a_rail_is_the_time_integrations(branches):
    """At the branch point nearest lam = 0.05, the core's run on the same rail (Hermite hold, 2.5e-5 s,
    its blocks stepped in C) settles on the branch's cycle: p-p within 1e-3, frequency within 0.05 Hz;
    the rigid rail's branch is 5e-3 away there."""
    on_rail, rigid = branches
    j = int(np.argmin(np.abs(on_rail.values - 0.05)))
    lam = float(on_rail.values[j])
    run = simulate("0L2", BASE, ModelParameters().replace(lam=lam),
                   IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=1.0, output_interval=2.5e-5), track=TRACK)
    lc = analyse(run)
    assert on_rail.peak_to_peak[j] == pytest.approx(lc.peak_to_peak_velocity, rel=1e-3)
    assert on_rail.frequency_hz[j] == pytest.approx(lc.fundamentals_hz[0], abs=0.05)
    o = np.argsort(rigid.values)
    pp_rigid = float(np.interp(lam, rigid.values[o], rigid.peak_to_peak[o]))
    assert abs(pp_rigid / on_rail.peak_to_peak[j] - 1) > 3e-3


def test_bifurcation_command_on_a_rail(capsys, tmp_path):
    """bifurcation --track: the branch's JSON names the rail, its points' multipliers come from the
    monodromy matrix with the rail's states (the cycle at the paper's lam is stable, as the runs settle
    on it); a bad track is an error naming it, exit 2, nothing written."""
    from squeal_model.cli import main
    assert main(["bifurcation", "0L2", "--parameter", "lam", "--range", "0.18:0.2", "--track", TRACK, "--points", "4",
                 "--no-runs", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["track"] == f"{TRACK} lateral mid_span"
    assert d["points"] and all(p["stable"] is True and 0.99 < p["floquet_max"] < 1.0 for p in d["points"])
    start = hb_cycle("0L2", BASE, ModelParameters(), track=TRACK)
    near = min(d["points"], key=lambda p: abs(p["value"] - 0.2))
    assert near["peak_to_peak_velocity"] == pytest.approx(start.peak_to_peak_velocity, rel=5e-3)
    # --no-stability: the points' multipliers are not computed (null in the JSON, "not computed" in the diagram)
    assert main(["bifurcation", "0L2", "--parameter", "lam", "--range", "0.18:0.2", "--track", TRACK, "--points", "4",
                 "--no-runs", "--no-stability", "--json", "--out", str(tmp_path / "fast")]) == 0
    d = json.loads(capsys.readouterr().out)
    unknown = [p for p in d["points"] if p["stable"] is None and p["floquet_max"] is None]
    assert len(d["points"]) >= 3 and len(unknown) >= len(d["points"]) - 1   # all but the start cycle's (hb's own)
    assert (tmp_path / "fast" / "bifurcation_lam.png").exists()
    assert main(["bifurcation", "0L2", "--parameter", "lam", "--range", "0.18:0.2", "--track", "no_such_track",
                 "--out", str(tmp_path / "x")]) == 2
    assert "no_such_track" in capsys.readouterr().err and not (tmp_path / "x").exists()
