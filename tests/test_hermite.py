"""The Hermite-hold scheme (core/sq_hermite.c): its phi-functions against the Pade exponential
of the first-order-hold scheme and against scipy's exponential of the augmented matrix, exact
free vibration, fourth-order convergence of the hold against the first-order hold's second,
the co-simulation model bit for bit with the library (chunked, restored, after an input change),
both SIMD paths bit for bit, and the power balance."""
import math

import numpy as np
import pytest
import scipy.linalg as sl

from squeal_model import IntegrationSettings, ModalBase, ModelParameters, Stepper, _kernel, default_base, simulate
from squeal_model.fmu.cosim import CoSimModel
from tools import skip_or_fail

P = ModelParameters()
OP = P.operating
INP = (OP.angle_of_attack, OP.speed, OP.normal_load)
MODES = [(1.0, 2 * 0.8 * 2 * math.pi * 10, (2 * math.pi * 10) ** 2),            # a wheelset mode, xi 0.8
         (1.0, 2e-4 * 2 * math.pi * 5794, (2 * math.pi * 5794) ** 2),         # 0L8
         (300.0, 0.0, 0.0),                                                    # a free rigid body
         (2.0, 2 * 1.0 * 2 * math.pi * 800 * 2.0, 2.0 * (2 * math.pi * 800) ** 2),  # critical damping
         (1.0, 2 * 5.0 * 2 * math.pi * 3000, (2 * math.pi * 3000) ** 2)]       # overdamped, xi 5


def _augmented(m, c, k, h):
    """exp of the 6x6 Van Loan matrix: E and h phi_1..4(A h) b (chain u' = w/h, w' = z/h, z' = y/h)."""
    M = np.zeros((6, 6))
    M[0, 1] = h
    M[1, 0], M[1, 1], M[1, 2] = -k / m * h, -c / m * h, h / m
    M[2, 3] = M[3, 4] = M[4, 5] = 1.0
    X = sl.expm(M)
    return X[:2, :2], X[:2, 2:6].T


@pytest.mark.parametrize("h", [1e-5, 2.5e-5, 1e-4])
@pytest.mark.parametrize("m, c, k", MODES)
def test_phi_functions_against_the_pade_route_and_the_augmented_exponential(m, c, k, h):
    E, phis = _kernel.phi_functions(m, c, k, h)
    E_ref, phi_ref = _augmented(m, c, k, h)
    # E and h phi_1 b, h phi_2 b: the first-order-hold scheme's own coefficients (sq_expm.c, Pade):
    # rows 0-3 E, rows 4 + 5 and 6 + 7 Gamma_a = h phi_1 b, rows 5 and 7 Gamma_b = h phi_2 b (Phi = 1)
    one = lambda x: np.array([float(x)])  # noqa: E731
    coef, _, _ = _kernel.coefficients("exponential", one(m), one(c), one(k), one(1.0), h)
    col = coef[:, 0]
    E_pade = col[:4].reshape(2, 2)
    pade = [np.array([col[4] + col[5], col[6] + col[7]]), np.array([col[5], col[7]])]
    assert np.allclose(E, E_pade, rtol=1e-12, atol=1e-13 * np.abs(E_pade).max())
    assert np.allclose(E, E_ref, rtol=1e-12, atol=1e-13 * np.abs(E_ref).max())
    for j in range(2):
        assert np.allclose(phis[j], pade[j], rtol=1e-11, atol=1e-13 * np.abs(pade[j]).max()), j
    for j in range(4):   # and all four against scipy's 6x6 exponential
        scale = np.abs(phi_ref[j]).max()
        assert np.allclose(phis[j], phi_ref[j], rtol=1e-11, atol=1e-12 * scale), j


def test_free_vibration_is_exact():
    """Wheel lift (no force): each mode is advanced by exp(A h) only: the analytic free vibration."""
    b = ModalBase([1, 2], ["a", "b"], [386.38, 5794.7], [1e-4, 1e-3], [1.0, 2.0], [0.1, 0.05])
    st = Stepper(b, P, 2.5e-5, scheme="hermite")
    q0, v0 = np.array([1e-6, -2e-7]), np.array([0.0, 3e-3])
    st.reset(q0, v0, OP.angle_of_attack, OP.speed, 0.0)
    st.advance(4000, OP.angle_of_attack, OP.speed, 0.0)   # 0.1 s
    t = 0.1
    for i in range(2):
        w, z = b.omega[i], b.damping_ratio[i]
        wd = w * math.sqrt(1 - z * z)
        e = math.exp(-z * w * t)
        q = e * (q0[i] * math.cos(wd * t) + (v0[i] + z * w * q0[i]) / wd * math.sin(wd * t))
        assert st.Q[i] == pytest.approx(q, rel=1e-10, abs=1e-12 * abs(q0[i]) + 1e-12 * abs(v0[i]) / w)
    assert st.contact_force == 0.0


def test_the_hold_converges_at_fourth_order_where_the_first_order_hold_converges_at_second():
    """Case 0L8 over 5 ms (the contact slides: the force is smooth): the difference of the contact
    velocity to a run at a 8 times smaller step falls as h^4 for the cubic Hermite hold (the
    interpolation error of the force), as h^2 for the first-order hold."""
    ref = {s: simulate("0L8", settings=IntegrationSettings(scheme=s, dt=1.25e-6, duration=0.005,
                                                           output_interval=2e-5)).ud for s in ("hermite", "exponential")}
    slopes = {}
    for s in ("hermite", "exponential"):
        errs = []
        for dt in (1e-5, 5e-6):
            r = simulate("0L8", settings=IntegrationSettings(scheme=s, dt=dt, duration=0.005, output_interval=2e-5))
            errs.append(np.max(np.abs(r.ud - ref[s])))
        slopes[s] = math.log2(errs[0] / errs[1])
    assert slopes["exponential"] == pytest.approx(2.0, abs=0.3)
    assert slopes["hermite"] == pytest.approx(4.0, abs=0.3), slopes


@pytest.mark.parametrize("dt", [2.5e-5, 1e-5])
def test_the_cosimulation_model_is_the_library_run_bit_for_bit(dt):
    h, n = 1e-4, 400
    m = CoSimModel()
    m.initialize({"initial_condition": "0L2", "scheme": "hermite", "time_step": dt}, INP)
    ud, F = [], []
    for k in range(n):
        m.do_step(k * h, h, *INP)
        ud.append(m.contact_velocity)
        F.append(m.contact_force)
    lib = simulate("0L2", settings=IntegrationSettings(scheme="hermite", dt=dt, duration=n * h, output_interval=h))
    assert np.array_equal(np.array(ud), lib.ud[1:]) and np.array_equal(np.array(F), lib.F[1:])
    # the force rate is part of the state: a restore continues bit for bit
    blob = m.get_state()
    a = [m.do_step(n * h + k * h, h, *INP) or m.contact_velocity for k in range(30)]
    m.set_state(blob)
    b = [m.do_step(n * h + k * h, h, *INP) or m.contact_velocity for k in range(30)]
    assert a == b


def test_chunked_runs_equal_one_run_and_an_input_change_restarts_the_rate():
    def run(chunks, change_at=None):
        st = Stepper(default_base(), P, 2.5e-5, scheme="hermite")
        from squeal_model.physics.initial_conditions import case, initial_state
        q0, v0 = initial_state(case("V_1.0"), st.base, P)
        st.reset(st.q_ref + q0, v0, *INP)
        done, out = 0, []
        for c in chunks:
            alpha = INP[0] if change_at is None or done < change_at else 0.009
            st.advance(c, alpha, INP[1], INP[2])
            done += c
            out.append(st.contact_velocity)
        return out[-1], st.get_state()
    w1, s1 = run([3000])
    w2, s2 = run([1, 2, 97, 900, 2000])
    assert w1 == w2 and np.array_equal(s1, s2)
    # an input change: the force jumps, its rate is recomputed from the state (not the old rate)
    wa, _ = run([1000, 2000], change_at=1000)
    wb, _ = run([1000, 1, 1999], change_at=1000)
    assert wa == wb and wa != w1


@pytest.mark.parametrize("case", ["V_1.0", "0L2"])
def test_both_simd_paths_are_bit_identical(monkeypatch, case):
    if _kernel.simd_path() != "avx2":
        skip_or_fail("this CPU has no AVX2 (or the core was not built by GCC for x86-64): one code path only")
    s = IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=0.3, output_interval=2.5e-5)
    a = simulate(case, settings=s)
    monkeypatch.setenv("SQUEAL_SIMD", "portable")
    b = simulate(case, settings=s)
    assert np.array_equal(a.ud, b.ud) and np.array_equal(a.final_state, b.final_state)


def test_power_balance_residual_is_small_and_shrinks_with_the_step():
    r = {dt: simulate("0L8", settings=IntegrationSettings(scheme="hermite", dt=dt, duration=0.3,
                                                          output_interval=5e-5)).energy_balance_residual
         for dt in (5e-5, 2.5e-5)}
    # the trapezoidal quadrature of the power is O(h^2): halving the step divides it by about 4
    assert r[2.5e-5] < r[5e-5] / 2.5 and r[2.5e-5] < 1e-2


def test_the_step_solve_converges_in_a_stiff_creep_zone():
    """At 1 m/s and 25.8 mrad the creep slope dF/du_dot = f22 / V is 8e6 N s/m and changes fast at the end of the
    creep zone: the Newton iteration of the Hermite step needs its bracket (this run stopped at
    t = 0.044 s with an unbracketed Newton). The run is still the first-order hold's state."""
    p = ModelParameters().replace(angle_of_attack=float(np.linspace(0.0005, 0.03, 8)[6]), speed=1.0)  # a map point
    r = simulate("0L4", params=p, settings=IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=0.1,
                                                                 output_interval=5e-5))
    e = simulate("0L4", params=p, settings=IntegrationSettings(scheme="exponential", dt=1e-5, duration=0.1,
                                                                 output_interval=5e-5))
    assert np.all(np.isfinite(r.ud)) and r.newton_iterations_per_step < 20
    assert np.ptp(r.ud[-200:]) == pytest.approx(np.ptp(e.ud[-200:]), rel=0.1)
