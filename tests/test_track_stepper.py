"""The library's Stepper on a rail (issue 29: the rail in every face): its blocks' states read and set
between steps, a run continued from a simulate's final state and rail state as the longer run.

Independent numbers: the longer simulate of the same case (one loop, no restart) against the
Stepper's restart; without the rail's states the continuation is off by far more."""
import numpy as np
import pytest

from squeal_model import IntegrationSettings, ModelParameters, Stepper, ValidationError, default_base, simulate

B, P = default_base(), ModelParameters()
TRACK = "uic60_soft_pad"
INPUTS = (P.operating.angle_of_attack, P.operating.speed, P.operating.normal_load)


@pytest.mark.parametrize("scheme, dt", [("exponential", 1e-5), ("hermite", 2.5e-5), ("newmark", 1e-6)])
def test_a_run_continued_on_a_rail_from_its_final_states_is_the_longer_run(scheme, dt):
    """20 ms of simulated time of 0L2 on the rail, then 20 ms more by the Stepper from the run's final state and its rail's
    state: the 40 ms run's modal and rail states, bit for bit with the exponential scheme (whose restart
    keeps every loop scalar) and to round-off (1e-12 of the state) with the others (their restart evaluates
    the force again, as on the rigid rail); without the rail's state the modes are 3e-7 of their size off."""
    s1 = IntegrationSettings(scheme=scheme, dt=dt, duration=0.02, output_interval=dt)
    s2 = IntegrationSettings(scheme=scheme, dt=dt, duration=0.04, output_interval=dt)
    a = simulate("0L2", B, P, s1, track=TRACK)
    b = simulate("0L2", B, P, s2, track=TRACK)
    assert a.final_rail_state is not None and len(a.final_rail_state[0]) == a.rail.n_blocks
    st = Stepper(B, P, dt, scheme=scheme, track=TRACK)
    assert st.rail.label == a.rail.label
    st.set_state(a.final_state, rail_state=a.final_rail_state)
    n = round(0.02 / dt)
    assert st.advance(n, *INPUTS) == n
    Qb, Vb = b.final_state[:B.n_modes], b.final_state[B.n_modes:2 * B.n_modes]
    q, v = st.rail_state()
    if scheme == "exponential":
        assert np.array_equal(st.Q, Qb) and np.array_equal(st.V, Vb)
        assert np.array_equal(q, b.final_rail_state[0]) and np.array_equal(v, b.final_rail_state[1])
    else:
        assert np.abs(st.Q - Qb).max() < 1e-12 * np.abs(Qb).max()
        assert np.abs(v - b.final_rail_state[1]).max() < 1e-12 * np.abs(b.final_rail_state[1]).max()
    lost = Stepper(B, P, dt, scheme=scheme, track=TRACK)   # the rail left at its start state
    lost.set_state(a.final_state)
    lost.advance(n, *INPUTS)
    assert np.abs(lost.Q - Qb).max() > 1e-8 * np.abs(Qb).max()   # 1e4 times the restart's round-off


def test_the_rail_state_is_validated():
    st = Stepper(B, P, 1e-5, scheme="exponential", track=TRACK)
    q, v = st.rail_state()
    with pytest.raises(ValidationError, match="blocks' entries"):
        st.set_rail_state(q[:-1], v[:-1])
    bad = v.copy()
    bad[2] = np.nan
    with pytest.raises(ValidationError, match="block 2 has q"):
        st.set_rail_state(q, bad)
    assert np.array_equal(st.rail_state()[1], v)          # refused: the state untouched
    rigid = Stepper(B, P, 1e-5, scheme="exponential")
    assert rigid.rail is None and rigid.rail_state()[0].size == 0
    with pytest.raises(ValidationError, match="rigid rail"):
        rigid.set_rail_state(q, v)


def test_the_orbit_on_a_rail_is_the_harmonic_balances(capsys):
    """orbit --track: shooting the exponential scheme's discrete map with the rail's blocks' states in the
    shot state (the C core's step) against the harmonic balance on the same blocks (numpy's rational
    mobility in the receptance; its multipliers from the monodromy matrix): p-p within 1e-5 and the
    frequency within 1e-7 (the scheme's force hold at 1 us: (omega h)^2 = 6e-6), the largest non-trivial
    multiplier within 1e-6; the rigid rail's orbit is 4 % away."""
    import json

    from squeal_model.cli import main
    from squeal_model.hb.study import hb_cycle
    from squeal_model.studies.shooting import orbit
    o = orbit("0L2", guess="time", scheme="exponential", duration=1.0, track="uic60_stiff_pad")
    c = hb_cycle("0L2", track="uic60_stiff_pad")
    assert o.converged and o.rail.label == c.rail.label and abs(o.trivial_multiplier - 1) < 1e-6
    assert o.peak_to_peak_velocity == pytest.approx(c.peak_to_peak_velocity, rel=1e-5)
    assert o.frequency_hz == pytest.approx(c.frequency_hz, rel=1e-7)
    assert o.max_multiplier == pytest.approx(c.floquet_max, abs=1e-6)
    rigid = orbit("0L2", guess="time", scheme="exponential", duration=1.0)
    assert abs(rigid.peak_to_peak_velocity / o.peak_to_peak_velocity - 1) > 0.03
    assert len(o.multipliers) > len(rigid.multipliers) and o.to_dict()["liouville_error"] is None
    assert main(["orbit", "0L2", "--guess", "time", "--scheme", "exponential", "--duration", "1",
                 "--track", "uic60_stiff_pad", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["track"] == o.rail.label and d["peak_to_peak_velocity"] == o.peak_to_peak_velocity


def test_the_orbit_study_on_a_rail(capsys):
    """orbit study --track: each orbit shot on the rail, checked by the core's run started on it with the rail's
    blocks at the orbit's own start state (the run stays on the stable orbit to 1e-4, as on the rigid rail) and
    by the case's run on the rail, which settles at the orbit's frequency; the rail moves the orbit's
    amplitude. The Liouville check (the wheel's map's determinant) is said not to be made."""
    import json

    from squeal_model.cli import main
    from squeal_model.studies.orbit_study import orbit_study
    on = orbit_study(modes=("0L6",), duration=0.3, track="uic60_stiff_pad")
    rigid = orbit_study(modes=("0L6",), duration=0.3)
    o, r = on.orbits[0], on.runs[0]
    assert o.converged and o.stable and o.rail is on.rail and len(o.rail_state[0]) == on.rail.n_blocks
    assert abs(r["on_orbit_ptp"] / o.peak_to_peak_velocity - 1) < 1e-4
    assert r["regime"] == "periodic" and r["fundamentals_hz"][0] == pytest.approx(o.frequency_hz, abs=0.1)
    assert abs(o.peak_to_peak_velocity / rigid.orbits[0].peak_to_peak_velocity - 1) > 5e-3
    assert "not made on the rail" in on.to_markdown() and "On the rail uic60_stiff_pad" in on.to_markdown()
    assert main(["orbit", "study", "--track", "uic60_stiff_pad", "--duration", "0.05", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["track"] == on.rail.label and len(d["orbits"]) == 10
