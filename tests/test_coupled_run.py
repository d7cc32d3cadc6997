"""The coupled normal and lateral contact in the C core's time step (issue 28 item 2;
core/common/sq_normal.h, physics/coupled_run.py), against independent numbers:

- scipy's DOP853 integration of the same nonlinear equations (tests/naive_coupled.py: the Hertz
  spring with loss of contact, the lateral law at the varying load), in the linear regime and
  through a loss of contact; the scheme's second order in dt;
- the closed form of the two-mode flutter (docs/mode_coupling.md): growth and frequency of the
  merged pair, and no growth at a stable contact angle;
- the lateral-only limit (phi_n = 0): the wheel model's lateral run of the paper's case;
- bad input named.
"""
import math

import numpy as np
import pytest

from squeal_model import _kernel
from squeal_model.parameters import IntegrationSettings, ValidationError
from squeal_model.physics.contact import creep_stiffness, normal_contact
from squeal_model.physics.coupled_run import simulate_coupled
from squeal_model.physics.integrate import simulate
from squeal_model.physics.modal import default_base
from squeal_model.physics.mode_coupling import contact_directions, coupled_stability
from squeal_model.variables import WHEEL

import naive_coupled
from test_mode_coupling import FLANGE, closed_form, two_modes

BETA = 1.3          # inside the two-mode flutter region of FLANGE (test_mode_coupling)
N0 = FLANGE.operating.normal_load


def model_law(params):
    """The model's lateral law F(w, N) [N] at the load N (f22 ~ N^(2/3)), from the core's force function."""
    op, fr = params.operating, params.friction
    f22 = creep_stiffness(params.contact, op.normal_load)
    s0, inv_v, _, f22e = _kernel.contact_inputs(op.angle_of_attack, op.speed, op.normal_load,
                                                WHEEL.var("min_speed").start, f22, op.normal_load)
    return lambda w, nl: _kernel.force(w, s0, inv_v, nl, f22e * (nl / op.normal_load) ** (2 / 3), fr.mu0, fr.kappa,
                                       fr.lam)[0]


def run(q0, duration, scheme="exponential", dt=1e-6, beta=BETA, params=FLANGE, base=None):
    s = IntegrationSettings(scheme=scheme, dt=dt, duration=duration, output_interval=1e-6)
    return simulate_coupled("quasi_static", two_modes() if base is None else base, params, s, contact_angle=beta,
                            q0=q0)


_REFERENCE = {}


def reference(q0, duration, beta=BETA, params=FLANGE):
    """The DOP853 run (cached per test process: two tests compare against the same one)."""
    key = (tuple(np.asarray(q0, float)), duration, beta, id(params))
    if key not in _REFERENCE:
        _REFERENCE[key] = _reference(q0, duration, beta, params)
    return _REFERENCE[key]


def _reference(q0, duration, beta=BETA, params=FLANGE):
    b = two_modes()
    pt, pn = contact_directions(b, beta)
    d0 = normal_contact(params.contact, params.operating.normal_load)[0]
    return naive_coupled.integrate(b.frequency_hz, b.damping_ratio, pt, pn, None, params.operating.normal_load, d0,
                                   duration, law=model_law(params), q0=q0, max_step=1e-6, sample=1e-6)


def test_the_step_follows_dop853_and_is_second_order():
    q0 = 1e-9 * np.ones(2)
    t, e, nl, _ = reference(q0, 0.02)
    scale = np.abs(e).max()
    errs = []
    for dt in (1e-6, 5e-7):
        r = run(q0, 0.02, dt=dt)
        assert np.allclose(r.t[1:], t, rtol=0, atol=1e-12) and r.lost_steps == 0
        errs.append(np.abs(r.e[1:] - e).max() / scale)
        assert np.abs(r.normal_load[1:] - nl).max() < 1e-6 * N0
    assert errs[0] < 2e-4                                 # (omega dt)^2 ~ 1.7e-4 at 2071 Hz, 1 us
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.1)      # second order
    r = run(q0, 0.02, scheme="newmark", dt=5e-7)
    assert np.abs(r.e[1:] - e).max() / scale < 2e-3          # newmark's period error, larger than the exponential's


def test_the_hermite_step_follows_dop853_to_fourth_order():
    """The Hermite hold of both forces (sq_normal.h): 1e-9 of the amplitude at dt = 1 us where the
    exponential scheme's first-order hold is 2.6e-4; fourth order in dt (recorded every 4 us)."""
    q0 = 1e-9 * np.ones(2)
    t, e, nl, _ = reference(q0, 0.02)
    scale = np.abs(e).max()
    r = run(q0, 0.02, scheme="hermite", dt=1e-6)
    assert np.abs(r.e[1:] - e).max() < 1e-9 * scale and np.abs(r.normal_load[1:] - nl).max() < 1e-12 * N0
    errs = []
    for dt in (2e-6, 4e-6):
        s = IntegrationSettings(scheme="hermite", dt=dt, duration=0.02, output_interval=4e-6)
        got = simulate_coupled("quasi_static", two_modes(), FLANGE, s, contact_angle=BETA, q0=q0)
        errs.append(np.abs(got.e[1:] - e[3::4]).max() / scale)
    assert errs[1] / errs[0] == pytest.approx(16.0, rel=0.15)    # fourth order


def test_growth_and_frequency_are_the_closed_forms():
    r = run(1e-9 * np.ones(2), 0.08)
    lin = coupled_stability(two_modes(), FLANGE, contact_angle=BETA)
    growth, freq, disc = closed_form(BETA, 2070.0, lin.h, lin.normal_stiffness)
    assert disc < 0
    g, f = naive_coupled.growth_and_frequency(r.t, r.e)
    assert g == pytest.approx(growth, rel=2e-3)
    assert f == pytest.approx(freq, rel=2e-5)
    stable = run(1e-9 * np.ones(2), 0.04, beta=0.6)      # outside the flutter region: no growth
    assert np.abs(stable.e[len(stable.e) // 2:]).max() < 3 * np.abs(stable.e[:len(stable.e) // 10]).max()


@pytest.mark.parametrize("scheme, dt, tol", [("exponential", 2.5e-7, 2e-3), ("hermite", 1e-6, 1e-7)])
def test_loss_of_contact_against_dop853(scheme, dt, tol):
    """Pulled 1.5 delta0 off the rail: out of contact (N = 0, no creep force) until the preload brings
    the wheel back; the steps out of contact counted; the trajectory the reference's."""
    b = two_modes()
    pn = contact_directions(b, BETA)[1]
    d0 = normal_contact(FLANGE.contact, N0)[0]
    q0 = -1.5 * d0 * pn / (pn @ pn)
    t, e, nl, wt = reference(q0, 0.004)
    r = run(q0, 0.004, scheme=scheme, dt=dt)
    off = nl == 0
    assert off.any() and (~off).any() and r.lost_contact
    assert np.mean(r.normal_load[1:] == 0) == pytest.approx(off.mean(), abs=0.01)
    assert r.lost_steps * r.dt == pytest.approx(off.mean() * 0.004, rel=0.05)   # simulated time out of contact [s]
    assert np.abs(r.e[1:] - e).max() < tol * np.abs(e).max()
    assert np.abs(r.normal_load[1:] - nl).max() < 2.5 * tol * nl.max()
    assert np.abs(r.ud[1:] - wt).max() < 2.5 * tol * np.abs(wt).max()
    assert np.all(r.F[r.normal_load == 0] == 0.0)


def test_without_a_normal_shape_it_is_the_lateral_run():
    """The paper's base with phi_normal = 0: N stays N0, and the coupled step is the lateral model's (the
    wheel model's run of case 0L2), to the solves' tolerance; the base without the column is refused."""
    import dataclasses
    flat = dataclasses.replace(default_base(), phi_normal=np.zeros(default_base().n_modes))
    for scheme, dt in (("exponential", 1e-5), ("hermite", 2.5e-5)):
        s = IntegrationSettings(scheme=scheme, dt=dt, duration=0.05, output_interval=dt)
        lat = simulate("0L2", settings=s)
        r = simulate_coupled("0L2", flat, None, s)
        assert r.lost_steps == 0 and np.all(r.normal_load == N0) and np.all(r.e == 0.0)
        assert np.abs(r.ud - lat.ud).max() < 1e-9 * np.abs(lat.ud).max()
        assert np.abs(r.F - lat.F).max() < 1e-9 * np.abs(lat.F).max()
    with pytest.raises(ValidationError, match="no phi_normal column"):
        simulate_coupled("0L2", default_base(), None, s)


def test_the_fe_wheels_fastest_mode_grows_at_the_coupled_analysis_rate():
    """The generic FE wheel at the paper's point: its fastest growing mode with the normal contact is 0L8,
    'combined' (unstable only with falling friction and the load-following friction together); the
    nonlinear run grows at its eigenvalue, at its frequency."""
    from squeal_model.bases import load_base
    from squeal_model.parameters import ModelParameters
    base = load_base("fe-generic")
    params = ModelParameters()
    lin = coupled_stability(base, params)
    i = int(np.argmax(lin.growth_rate))
    assert base.names[i] == "0L8" and lin.mechanism[i] == "combined"
    q0 = np.zeros(base.n_modes)
    q0[i] = 1e-9
    for scheme, dt in (("exponential", 2e-6), ("hermite", 2.5e-5)):   # hermite at the FMUs' default step
        s = IntegrationSettings(scheme=scheme, dt=dt, duration=0.5, output_interval=dt)
        r = simulate_coupled("quasi_static", base, params, s, q0=q0)
        g, f = naive_coupled.growth_and_frequency(r.t, r.ud)
        assert g == pytest.approx(lin.growth_rate[i], rel=2e-3)
        assert f == pytest.approx(lin.frequency_hz[i], rel=1e-5)


def test_bad_input_is_named():
    with pytest.raises(ValidationError, match="contact_angle = 2.0 rad"):
        run(np.zeros(2), 1e-3, beta=2.0)
    with pytest.raises(ValidationError, match="normal_load"):
        run(np.zeros(2), 1e-3, params=FLANGE.replace(normal_load=0.0))


@pytest.mark.parametrize("beta, scheme", [(BETA, "exponential"), (-0.7, "newmark"), (0.9, "hermite")])
def test_the_wheel_models_set_up_is_the_references(beta, scheme):
    """The wheel model's set-up of the coupled run (core/wheel/sq_wheel_normal.c: the shapes turned by the
    core's sin, the quasi-static point, the Hertz approach) against the same set-up in Python on the bare
    loop (tests/reference_coupled.py): the same run to round-off."""
    from reference_coupled import reference_coupled
    s = IntegrationSettings(scheme=scheme, dt=1e-6, duration=0.02, output_interval=1e-6)
    q0 = 1e-7 * np.array([1.0, -2.0])
    r = run(q0, 0.02, scheme=scheme, beta=beta)
    t, ud, F, nl, lost = reference_coupled("quasi_static", two_modes(), FLANGE, s, contact_angle=beta, q0=q0)
    assert np.allclose(r.t[1:], t, rtol=0, atol=1e-12) and r.lost_steps == lost
    assert np.abs(r.ud[1:] - ud).max() <= 1e-11 * np.abs(ud).max()
    assert np.abs(r.F[1:] - F).max() <= 1e-14 * np.abs(F).max()
    assert np.abs(r.normal_load[1:] - nl).max() <= 1e-14 * N0


def test_the_commands_take_the_coupled_contact(capsys, tmp_path):
    """run, map --nonlinear and sweep with --normal-contact: each run is simulate(normal_contact=True)'s, the
    lateral studies' run ids hold, and a base without phi_normal is refused naming it."""
    import json

    from squeal_model import analyse
    from squeal_model.bases import load_base
    from squeal_model.cli import main
    from squeal_model.parameters import ModelParameters
    from squeal_model.studies.sweep import grid_study, with_normal_contact
    fe = load_base("fe-generic")
    s = IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=0.2, output_interval=5e-5)
    lib = simulate("0L8", fe, ModelParameters.for_base(fe), s, normal_contact=True)
    assert main(["run", "0L8", "--base", "fe-generic", "--normal-contact", "--scheme", "hermite", "--duration", "0.2",
                 "--output-interval", "5e-5", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["normal_contact"] and d["lost_steps"] == 0
    assert (d["normal_load_min_n"], d["normal_load_max_n"]) == (lib.normal_load.min(), lib.normal_load.max())
    assert d["peak_to_peak_velocity"] == analyse(lib).peak_to_peak_velocity
    assert main(["map", "--nonlinear", "--base", "fe-generic", "--normal-contact", "--alpha", "0.011", "--speed",
                 "8.333333333333334", "--initial-conditions", "0L8", "--duration", "0.2", "--json"]) == 0
    m = json.loads(capsys.readouterr().out)
    lat = simulate("0L8", fe, ModelParameters.for_base(fe), s)
    assert m["peak_to_peak_velocity"][0][0][0] == pytest.approx(analyse(lib).peak_to_peak_velocity, rel=1e-12)
    assert abs(analyse(lat).peak_to_peak_velocity / analyse(lib).peak_to_peak_velocity - 1) > 1e-3
    assert main(["map", "--nonlinear", "--base", "fe-generic", "--contact-angle", "0.05", "--alpha", "0.011",
                 "--speed", "8.3", "--initial-conditions", "0L8", "--duration", "0.1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["failed"] == 0
    assert main(["map", "--nonlinear", "--base", "fe-generic", "--contact-angle", "0:0.1:2", "--duration", "0.1"]) == 2
    assert "give one value" in capsys.readouterr().err
    assert main(["run", "0L2", "--normal-contact", "--duration", "0.01"]) == 2
    assert "no phi_normal column" in capsys.readouterr().err
    lateral = grid_study(base_csv=fe.to_csv_text())
    coupled = with_normal_contact(lateral, 0.1)
    assert "normal_contact" not in lateral.config() and coupled.config()["normal_contact"] == {"contact_angle": 0.1}
    assert lateral.run_id(lateral.runs[0]) != coupled.run_id(coupled.runs[0])
    with pytest.raises(ValidationError, match="no phi_normal column"):
        with_normal_contact(grid_study())
    out = tmp_path / "s.csv"
    assert main(["sweep", "--base", "fe-generic", "--normal-contact", "--kind", "modal", "--modes", "0L8",
                 "--duration", "0.2", "--out", str(out), "--no-figure", "--quiet", "--workers", "1"]) == 0
    capsys.readouterr()
    import csv
    rows = list(csv.DictReader(open(out)))
    assert len(rows) == 1 and rows[0]["status"] == "ok"
