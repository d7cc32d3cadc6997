"""The exponential (first-order-hold) scheme beside Newmark: exact free vibration, second-order
agreement with Newmark, the FMU model bit for bit with the library, the power balance, the
shooting on its discrete map, and the command-line options."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from squeal_model import InitialCondition, IntegrationSettings, ModalBase, ModelParameters, Stepper, simulate
from squeal_model.fmu.cosim import CoSimModel
from squeal_model.studies.map_determinant import discrete_liouville as _discrete_liouville
from squeal_model.studies.shooting import map_determinant_terms, orbit

P = ModelParameters()
OP = P.operating
INP = (OP.angle_of_attack, OP.speed, OP.normal_load)


def free_frequency(scheme, f_hz, dt=1e-4, periods=200):
    """Frequency [Hz] of the free vibration of one undamped mode, load 0 (no contact force): the
    discrete map turns c = omega q - i v by a fixed angle per step (exactly for the
    exponential scheme, 2 atan(omega dt / 2) for Newmark); the angle is summed chunk by chunk
    (each well below pi), so there is no zero-crossing interpolation in the estimate."""
    b = ModalBase([1], ["x"], [f_hz], [0.0], [1.0], [0.1])
    w = b.omega[0]
    st = Stepper(b, P, dt, scheme=scheme)
    st.reset([1e-6], [0.0], OP.angle_of_attack, OP.speed, 0.0)
    chunk = max(1, int(0.2 / (w * dt)))          # 0.2 rad per chunk
    n_chunks = int(periods * 2 * np.pi / (0.2))
    c_old, angle = w * st.Q[0] - 1j * st.V[0], 0.0
    for _ in range(n_chunks):
        st.advance(chunk, OP.angle_of_attack, OP.speed, 0.0)
        c = w * st.Q[0] - 1j * st.V[0]
        angle += np.angle(c / c_old)
        c_old = c
    assert st.contact_force == 0.0
    return angle / (2 * np.pi * n_chunks * chunk * dt), abs(c_old) / (w * 1e-6)


def test_free_vibration_of_an_undamped_mode_has_no_period_error():
    f = 386.38  # the 0L2 mode: omega dt = 0.243 at dt = 1e-4 s
    wh = 2 * np.pi * f * 1e-4
    f_exp, amp_exp = free_frequency("exponential", f)
    f_nm, amp_nm = free_frequency("newmark", f)
    assert abs(f_exp / f - 1) < 1e-9
    # Newmark: 2 atan(omega dt / 2) per step, a relative error -(omega dt)^2 / 12 to leading order
    # (the next term, +(omega dt)^4 / 80, is 0.9 % of it here)
    assert (f_nm / f - 1) == pytest.approx(-wh ** 2 / 12, rel=0.05)
    # both maps are rotations of the undamped mode: no amplitude drift
    assert amp_exp == pytest.approx(1.0, abs=1e-9) and amp_nm == pytest.approx(1.0, abs=1e-9)


def test_exponential_and_newmark_runs_of_0L2_converge_to_each_other_as_dt_squared():
    # Both schemes are second order and time-symmetric (their errors expand in even powers of
    # dt), so their difference is C dt^2 (1 + O((omega dt)^2)): for the highest mode of the base
    # (6.2 kHz) omega dt = 0.16 at 4e-6 s, which moves the slope from 2 by about
    # (3/4) (omega dt)^2 / ln 2 = 0.03 at most; the tolerance is 0.05.
    dts = (4e-6, 2e-6, 1e-6)
    diffs = []
    for dt in dts:
        kw = dict(dt=dt, duration=0.005, output_interval=4e-6)
        a = simulate("0L2", settings=IntegrationSettings(scheme="exponential", **kw))
        b = simulate("0L2", settings=IntegrationSettings(scheme="newmark", **kw))
        diffs.append(np.max(np.abs(a.ud - b.ud)))
    slope = np.polyfit(np.log(dts), np.log(diffs), 1)[0]
    assert slope == pytest.approx(2.0, abs=0.05)
    assert diffs[-1] < 1e-4 * 0.01  # 1e-6 s: 2.5e-7 m/s against a 0.01 m/s contact velocity


@pytest.mark.parametrize("dt", [1e-5, 2e-6])
def test_fmu_model_with_the_exponential_scheme_is_the_library_run_bit_for_bit(dt):
    h, n = 1e-4, 400
    m = CoSimModel()
    m.initialize({"initial_condition": "0L2", "scheme": "exponential", "time_step": dt}, INP)
    ud, F, u = [], [], []
    for k in range(n):
        m.do_step(k * h, h, *INP)
        ud.append(m.contact_velocity)
        F.append(m.contact_force)
        u.append(m.contact_displacement)
    lib = simulate("0L2", settings=IntegrationSettings(dt=dt, duration=n * h, output_interval=h, scheme="exponential"))
    assert np.array_equal(np.array(ud), lib.ud[1:])
    assert np.array_equal(np.array(F), lib.F[1:])
    assert np.array_equal(np.array(u), lib.u[1:] + lib.u_static)
    # the Newton guess's force history is part of the state: a restore continues bit for bit
    blob = m.get_state()
    a = []
    for k in range(n, n + 50):
        m.do_step(k * h, h, *INP)
        a.append(m.contact_velocity)
    m.set_state(blob)
    b = []
    for k in range(n, n + 50):
        m.do_step(k * h, h, *INP)
        b.append(m.contact_velocity)
    assert np.array_equal(a, b)


def test_chunked_exponential_stepping_is_bit_identical():
    from squeal_model import default_base, initial_state
    base = default_base()
    q0, v0 = initial_state("V_0.1", base, P)

    def run(chunks):
        st = Stepper(base, P, 1e-5, scheme="exponential")
        st.reset(st.q_ref + q0, v0, *INP)
        for c in chunks:
            st.advance(c, *INP)
        return st.get_state()
    assert np.array_equal(run([3000]), run([1, 2, 97, 900, 2000]))


def test_energy_balance_of_the_exponential_scheme():
    res = {dt: simulate("0L2", settings=IntegrationSettings(dt=dt, scheme="exponential")) for dt in (1e-5, 2e-6)}
    r1, r2 = res[1e-5].energy["residual"], res[2e-6].energy["residual"]
    # the trapezoidal quadrature of the power balance: small, and O(dt^2) (Newmark at 1e-6 s: 7.5e-7)
    assert r1 < 1e-4 and r2 < 5e-6
    assert r1 / r2 == pytest.approx(25.0, rel=0.3)
    # the endpoint-mean sums are consistent for Newmark only
    assert math.isnan(res[1e-5].energy["residual_consistent"])


def test_discrete_liouville_terms_of_both_maps(base):
    h = 1e-5
    m, c, k, phi = base.modal_mass, base.damping, base.stiffness, base.phi
    log_det, g_plus, g_minus = map_determinant_terms(base, h, "newmark")
    a, b = h * c / (2 * m), h * h * k / (4 * m)
    assert log_det == pytest.approx(np.sum(np.log((1 - a + b) / (1 + a + b))), rel=1e-12)
    assert g_plus == pytest.approx(np.sum(h * phi ** 2 / (2 * m * (1 + a + b))), rel=1e-12)
    assert g_minus == pytest.approx(np.sum(h * phi ** 2 / (2 * m * (1 - a + b))), rel=1e-12)
    # exponential: det e^(A h) = e^(tr A h) = e^(-c h / m) per mode
    log_det, g_plus, g_minus = map_determinant_terms(base, h, "exponential")
    assert log_det == pytest.approx(-np.sum(c * h / m), rel=1e-11)
    # the general formula on the Newmark map equals its closed form along any contact velocities
    ud = np.linspace(-0.05, 0.05, 101)
    lt, gp, gm = map_determinant_terms(base, h, "newmark")
    from squeal_model.physics.contact import creep_stiffness
    from squeal_model.physics.friction import friction_law
    _, dmu = friction_law(OP.angle_of_attack + ud / OP.speed, creep_stiffness(P.contact, OP.normal_load),
                          OP.normal_load, P.friction)
    dF = -OP.normal_load / OP.speed * dmu
    general = len(ud) * lt + np.sum(np.log(np.abs(1 + gm * dF)) - np.log(np.abs(1 - gp * dF)))
    assert general == pytest.approx(_discrete_liouville(base, P, ud, h, "newmark"), rel=1e-12)


def test_shooting_on_the_exponential_map(base):
    one = base.select(["0L2"])
    o = orbit("0L2", one, P, guess="mode", dt=1e-5, scheme="exponential")
    assert o.converged and o.scheme == "exponential" and o.n_steps == 259
    assert abs(o.trivial_multiplier - 1) < 1e-6 and o.liouville_error < 1e-7
    # a fixed point of the same discrete map the time integration runs: one period of steps of
    # o.dt from the orbit returns to it
    st = Stepper(one, P, o.dt, scheme="exponential")
    st.reset(st.q_ref + o.q0, o.v0, *INP)
    st.advance(o.n_steps, *INP)
    x = np.concatenate([st.Q - st.q_ref, st.V])
    x0 = np.concatenate([o.q0, o.v0])
    sz = np.concatenate([one.omega, [1.0]]) * np.sqrt(np.tile(one.modal_mass, 2))
    assert np.linalg.norm((x - x0) * sz) < 1e-9 * np.linalg.norm(x0 * sz)
    # the full base: the 0L4 orbit's frequency does not move with the step (Newmark's moves 2 Hz at 1e-5 s)
    fine = orbit("0L4", base, P, guess="mode", dt=1e-6, scheme="exponential")
    coarse = orbit("0L4", base, P, guess="mode", dt=1e-5, scheme="exponential")
    assert coarse.frequency_hz == pytest.approx(fine.frequency_hz, abs=0.01)
    assert coarse.stable and fine.stable and coarse.liouville_error < 1e-6


def test_run_command_scheme_option():
    r = subprocess.run([sys.executable, "-m", "squeal_model", "run", "0L2", "--duration", "0.05", "--scheme",
                        "exponential", "--json"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["scheme"] == "exponential" and d["dt"] == 1e-5  # the scheme's default step
    assert math.isnan(d["energy_balance_residual_consistent"])
    r = subprocess.run([sys.executable, "-m", "squeal_model", "run", "0L2", "--scheme", "euler"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "euler" in r.stderr and "Traceback" not in r.stderr


def test_sweep_scheme_keeps_the_newmark_run_ids():
    from squeal_model.studies.sweep import DEFAULT_DT, SWEEP_SCHEME, execute_run, grid_study
    nm = grid_study(settings=IntegrationSettings(duration=0.3))
    ex = grid_study(settings=IntegrationSettings(duration=0.3, dt=1e-5, scheme="exponential"))
    assert "scheme" not in nm.config() and ex.config()["scheme"] == "exponential"
    assert nm.run_id(nm.runs[0]) != ex.run_id(ex.runs[0])
    row = execute_run(ex.runs[0], ex.config())
    lib = simulate(InitialCondition("velocity", 0.1, (), "run0"),
                   settings=IntegrationSettings(duration=0.3, dt=1e-5, scheme="exponential"))
    assert row["status"] == "ok" and row["peak_to_peak_velocity"] == pytest.approx(
        float(np.ptp(lib.ud[-5000:])), rel=1e-12)
    assert SWEEP_SCHEME in DEFAULT_DT


@pytest.fixture(scope="module")
def native_fmu(tmp_path_factory):
    from squeal_model.fmu.build import build_all
    out = build_all(tmp_path_factory.mktemp("fmu_exp"), quiet=True, kinds=("fmi2",), platforms=["linux64"])
    return str(out["fmi2"])


def test_native_fmu_through_reproduce_runs_either_scheme_as_the_library(native_fmu):
    from squeal_model.report.reproduce import run_case_fmu
    for scheme, dt in (("exponential", 1e-5), ("newmark", 1e-6)):
        run = run_case_fmu(native_fmu, "0L2", duration=0.1, scheme=scheme)  # the scheme's default step
        lib = simulate("0L2", settings=IntegrationSettings(duration=0.1, output_interval=5e-5, dt=dt, scheme=scheme))
        assert np.array_equal(run.ud, lib.ud) and np.array_equal(run.F, lib.F), scheme
