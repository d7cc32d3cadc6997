"""simulate on the core's wheel model (issue 19): the run's set-up has one home, sq_wheel.c.

The library's run equals, bit for bit, the Python set-up it replaced (tests/reference_simulate.py:
the bare kernel loop with the quasi-static point, initial state, energy reference and contact
moves done in Python); the recording hook records what the wheel outputs; chunks at the
internal-step limit change no number; the modal-state setter restarts the balance."""
import math

import numpy as np
import pytest

from reference_simulate import reference_simulate
from test_contact_position import H, N_COMM, ramp
from test_phi_table import table_base
from squeal_model import (IntegrationSettings, InitialCondition, ModelParameters, ValidationError, _kernel,
                          default_base, simulate)
from squeal_model.physics import integrate
from squeal_model.physics.wheel_model import new_wheel

S = IntegrationSettings
P = ModelParameters()
SC = {name: i for i, name in enumerate(_kernel.SCALARS)}

CASES = {
    "0L2 newmark, modes": ("0L2", None, P, S(duration=0.02, record_modes=True), None),
    "V_0.1 exponential": ("V_0.1", None, P, S(duration=0.1, dt=1e-5, scheme="exponential", output_interval=5e-5), None),
    "U_0.5 hermite, modes": ("U_0.5", None, P, S(duration=0.1, dt=2.5e-5, scheme="hermite", output_interval=5e-5,
                                                 record_modes=True), None),
    "quasi-static": ("quasi_static", None, P, S(duration=0.01), None),
    "custom modal by number": (InitialCondition("modal", 0.3, (6, "0L3")), None, P, S(duration=0.01), None),
    "custom velocity, other point": (InitialCondition("velocity", -0.7), None,
                                     P.replace(speed=12.0, mu0=0.35, angle_of_attack=-0.02),
                                     S(duration=0.03, dt=1e-5, scheme="exponential"), None),
    "user base (4 modes)": ("0L2", "subset", P, S(duration=0.05, dt=1e-5, output_interval=3e-5), None),
    "phi table at 0.01 m": ("V_0.1", "table", P.replace(contact_position=0.01), S(duration=0.02, dt=1e-5), None),
    "ramp of the contact (hermite)": ("V_0.1", "table", P.replace(contact_position=ramp(0)),
                                      S(duration=N_COMM * H, dt=2.5e-5, output_interval=H, scheme="hermite"), 1),
    "steps of the contact (newmark)": ("0L2", "table", P.replace(contact_position=ramp(0)),
                                       S(duration=0.01, dt=1e-6, output_interval=H, record_modes=True), 7),
}


def _base(which):
    return {None: None, "subset": default_base().select(["0L2", "0L3", "0L5", 6]), "table": table_base()}[which]


def _ramp(stride):
    ks = np.arange(0, N_COMM, stride)
    return ks * H, [ramp(int(k)) for k in ks]


@pytest.mark.parametrize("name", list(CASES))
def test_simulate_equals_the_python_set_up_it_replaced_bit_for_bit(name):
    ic, which, p, s, stride = CASES[name]
    base = _base(which)
    sched = None if stride is None else _ramp(stride)
    res = simulate(ic, base, p, s, contact_position=sched)
    steps = ((0, None),) if sched is None else tuple((int(round(t / s.dt)), y) for t, y in zip(*sched))
    ref = reference_simulate(ic, default_base() if base is None else base, p, s, steps)
    for key in ("t", "u", "ud", "F"):
        assert np.array_equal(getattr(res, key), ref[key]), key
    assert (res.modal_velocity is None) == (ref["mv"] is None)
    if ref["mv"] is not None:
        assert np.array_equal(res.modal_velocity, ref["mv"])
    assert res.u_static == ref["u_static"] and res.F_static == ref["F_static"]
    assert res.newton_iterations_per_step == ref["newton"] / (s.n_steps if ref["status"] == 0 else 1)
    assert np.array_equal(res.final_state, ref["final_state"])   # the monitor's ring slots 0, as the bare loop's
    for key, want in ref["energy"].items():
        got = res.energy[key]
        if stride is None:   # no move: the same sums
            assert got == want or (math.isnan(got) and math.isnan(want)), key
        else:                # E0 shifted at each move (the wheel's) vs. the shifts summed apart: round-off
            assert got == pytest.approx(want, rel=1e-9, abs=1e-12 * abs(ref["energy"]["friction_work"]),
                                        nan_ok=True), key


def test_the_recording_hook_records_what_the_wheel_outputs():
    w = new_wheel()
    assert w.init() == 0
    n, dt, every, cap = w.n_modes, w.get("time_step"), 4, 25
    rec, recm = np.full((3, cap), np.nan), np.full((cap, n), np.nan)
    w.set_recording(every, rec, recm)
    for k in range(cap + 5):   # five steps past the buffer: recording stops at cap
        assert w.step(k * every * dt, every * dt) == 0
        if k < cap:
            assert rec[0, k] == w.get("contact_displacement")
            assert rec[1, k] == w.get("contact_velocity") and rec[2, k] == w.get("contact_force")
            assert np.array_equal(recm[k], w.modal_state()[1])
    assert w.scalars()[SC["rec_idx"]] == cap and np.all(np.isfinite(rec))
    assert np.ptp(rec[1]) > 0.0   # a run that moves


def test_set_recording_and_the_modal_state_need_an_initialized_model_and_good_arguments():
    w = new_wheel()
    with pytest.raises(ValueError, match="not initialized"):
        w.set_recording(1, np.zeros((3, 4)))
    with pytest.raises(ValueError, match="after init"):
        w.set_modal_state(np.zeros(3), np.zeros(3))
    assert w.init() == 0
    with pytest.raises(ValueError, match=r"every = -1 and cap = 4 must be >= 0"):
        w.set_recording(-1, np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"recm must be \(cap, n_modes\)"):
        w.set_recording(1, np.zeros((3, 4)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="n_modes"):
        w.set_modal_state(np.zeros(2), np.zeros(2))


def test_a_new_modal_state_restarts_the_power_balance_and_the_loop_scalars_follow():
    w = new_wheel()
    w.set("scheme", "newmark")
    w.set("time_step", 1e-6)
    assert w.init() == 0 and w.step(0.0, 1e-3) == 0
    Q, V = w.modal_state()
    V2 = 1.5 * V
    w.set_modal_state(Q, V2)
    phi = default_base().phi
    sc = w.scalars()
    assert sc[SC["w"]] == _kernel.dot(phi, V2) == sc[SC["w_prev"]]
    e, e0, floor, f_ref = w.balance()
    assert e == e0 and sc[SC["work_trap"]] == sc[SC["diss_trap"]] == 0.0 and floor > 0.0 and f_ref < 0.0
    assert w.step(1e-3, 2e-3) == 0
    e, e0, floor, _ = w.balance()
    sc = w.scalars()   # newmark's consistent sums: the balance since the new state, to round-off
    assert abs((e - e0) - (sc[SC["work_cons"]] - sc[SC["diss_cons"]])) < 1e-9 * max(abs(e - e0), floor * 1e10)


def test_chunks_at_the_internal_step_limit_change_no_number(monkeypatch):
    s = S(duration=2e-3, dt=1e-5, output_interval=3e-5, scheme="exponential")
    sched = ([0.0, 5e-4, 1.2e-3], [-0.01, 0.02, 0.0])
    one = simulate("0L2", table_base(), P.replace(contact_position=-0.01), s, contact_position=sched)
    monkeypatch.setattr(_kernel, "MAX_INTERNAL_STEPS", 7)
    calls = []
    orig = integrate._advance
    monkeypatch.setattr(integrate, "_advance", lambda *a: calls.append(a[2]) or orig(*a))
    many = simulate("0L2", table_base(), P.replace(contact_position=-0.01), s, contact_position=sched)
    assert calls == [50, 70, 80]   # the schedule's segments, each stepped 7 internal steps at a time
    for key in ("u", "ud", "F", "final_state"):
        assert np.array_equal(getattr(one, key), getattr(many, key)), key
    assert one.energy == many.energy


def test_the_wheel_set_up_takes_every_library_parameter():
    # a small wheel (below the radiation model's default hub radius) and another operating point
    p = ModelParameters().replace(wheel_radius=0.08, rail_radius=0.5, speed=20.0, normal_load=30e3, mu0=0.4,
                                  kappa=0.08, lam=0.3, youngs_modulus=200e9, poisson_ratio=0.28)
    res = simulate("V_0.1", params=p, settings=S(duration=0.005, dt=1e-5))
    ref = reference_simulate("V_0.1", default_base(), p, S(duration=0.005, dt=1e-5))
    assert np.array_equal(res.ud, ref["ud"]) and res.F_static == ref["F_static"]
    # a disturbance at a start below min_speed is added to the quasi-static state at those inputs, with a warning
    # (the core's set-up, the FMU's): u_dot0 = eps alpha V_x
    with pytest.warns(UserWarning, match=r"the disturbance is added to the quasi-static state"):
        slow = simulate("V_0.1", params=ModelParameters().replace(speed=0.05), settings=S(duration=1e-3))
    assert slow.ud[0] == pytest.approx(0.1 * 0.011 * 0.05, rel=1e-12)


def test_a_stepper_on_the_wheel_runs_what_simulate_runs_moves_included():
    from squeal_model import Stepper, initial_state
    s = S(duration=3e-3, dt=1e-5, output_interval=1e-5, scheme="exponential", record_modes=True)
    p = P.replace(contact_position=-0.01)
    sched = ([0.0, 1e-3, 2e-3], [-0.01, 0.02, 0.005])
    res = simulate("V_0.1", table_base(), p, s, contact_position=sched)
    st = Stepper(table_base(), p, s.dt, scheme=s.scheme)
    q0, v0 = initial_state("V_0.1", st.base, p)
    op = p.operating
    inp = (op.angle_of_attack, op.speed, op.normal_load)
    st.reset(st.q_ref + q0, v0, *inp)
    rec, recm = np.zeros((3, 300)), np.zeros((300, st.n))
    st.set_recording(1, rec, recm)
    u_refs = []
    for y in sched[1]:
        st.move_contact(y)
        u_refs.append(st.u_ref)
        assert st.advance(100, *inp) == 100
    assert np.array_equal(rec[1], res.ud[1:]) and np.array_equal(rec[2], res.F[1:])
    assert np.array_equal(recm, res.modal_velocity[1:])
    assert np.array_equal(rec[0] - np.repeat(u_refs, 100), res.u[1:])
    assert np.array_equal(st.get_state(), res.final_state) and st.u_ref == res.u_static
    assert st.energy() - st._k.balance()[1] == res.energy["delta_energy"]   # E - E0, E0 shifted at the moves


def test_a_failed_step_stops_the_stepper_until_a_new_state_and_its_arrays_outlive_it():
    from squeal_model import Stepper
    op = P.operating
    inp = (op.angle_of_attack, op.speed, op.normal_load)
    st = Stepper(default_base(), P, 1e-5, scheme="exponential")
    V = np.zeros(st.n)
    V[0] = 1e300   # its damping power overflows at the first step
    st.reset(st.q_ref, V, *inp)
    assert st.advance(10, *inp) == 1 and st.status == 1   # "the state became non-finite"
    # stopped: no step, and the error kept is still the first one (the cause), not "stopped after ..."
    assert st.advance(10, *inp) == 0 and "the state became non-finite" in st._k.last_error
    st.reset(st.q_ref, np.zeros(st.n), *inp)   # the quasi-static point: stays there
    assert st.advance(10, *inp) == 10 and st.status == 0
    assert abs(st.contact_displacement - st.u_ref) < 1e-12 * abs(st.u_ref)
    with pytest.raises(RuntimeError, match="loop arrays are in use"):
        st._k.init()   # a new set-up would free the memory the views show
    q, q_ref = st.Q, st.q_ref.copy()
    del st
    import gc
    gc.collect()
    assert np.allclose(q, q_ref, rtol=1e-12, atol=0.0)   # the view keeps the wheel model's memory alive


def test_a_modal_disturbance_reaches_the_wheel_whatever_the_mode_names():
    from squeal_model import ModalBase
    b = default_base().select(["0L2", "0L3", "0L5"])
    odd = ModalBase(numbers=b.numbers, names=["left, right", " padded ", "x" * 70], frequency_hz=b.frequency_hz,
                    damping_ratio=b.damping_ratio, modal_mass=b.modal_mass, phi=b.phi)
    s = S(duration=0.01, dt=1e-5)
    for modes in (("left, right",), (" padded ", "x" * 70), (int(b.numbers[1]),)):
        ic = InitialCondition("modal", 0.5, modes)
        res = simulate(ic, odd, P, s)
        ref = reference_simulate(ic, odd, P, s)
        assert np.array_equal(res.ud, ref["ud"]) and np.array_equal(res.final_state, ref["final_state"]), modes
