"""The C core's pieces against independent references: the FFT and peak interpolation against
numpy, the Hertz/Kalker contact against the former Python implementation (naive_contact), the
monitor's sound power weights against radiation.py, the initial states against docs/model.md §7's
formulas, the state block's checks, and the core model against the library's run."""
import math

import numpy as np
import pytest

import naive_contact
from squeal_model import ContactParameters, ModelParameters, _kernel, default_base
from squeal_model.physics.analysis import parabolic_vertex
from squeal_model.physics.contact import contact_patch, kalker_table
from squeal_model.fmu.cosim import CoSimError, CoSimModel
from fmu_helpers import fmu_settings


@pytest.mark.parametrize("n", [1, 2, 3, 5, 7, 8, 16, 17, 60, 97, 128, 250, 999, 1000, 1024])
def test_fft_power_spectrum_equals_numpy(n):
    x = np.random.default_rng(n).normal(size=n)
    ref = np.abs(np.fft.rfft(x)) ** 2
    got = _kernel.power_spectrum(x)
    assert got.shape == ref.shape
    assert np.allclose(got, ref, rtol=1e-11, atol=1e-11 * ref.max())


def test_peak_frequency_is_the_gaussian_interpolation_of_the_largest_line():
    rng = np.random.default_rng(3)
    power = rng.uniform(0.1, 1.0, 500)
    power[137] = 50.0
    power[136], power[138] = 20.0, 30.0
    df = 2.5
    k = 137 + float(parabolic_vertex(*np.log(power[136:139])))
    assert _kernel.peak_frequency(power, df, 50.0) == pytest.approx(k * df, rel=1e-14)
    power[5] = 1e6  # below f_min = 50 Hz: ignored
    assert _kernel.peak_frequency(power, df, 50.0) == pytest.approx(k * df, rel=1e-14)


def _naive_peak(power, df, f_min):
    """The largest line at or above f_min; interpolated (Gaussian) only where it is a local maximum."""
    k0 = int(np.ceil(f_min / df))
    k = k0 + int(np.argmax(power[k0:]))
    if 0 < k < len(power) - 1 and power[k] >= power[k - 1] and power[k] >= power[k + 1]:
        return (k + float(parabolic_vertex(*np.log(power[k - 1:k + 2])))) * df
    return k * df


def test_peak_frequency_at_the_lowest_allowed_line_below_a_larger_one():
    # the largest line at or above 50 Hz is the lowest one (k0 = 20 at 2.5 Hz), and its neighbour below
    # 50 Hz is larger: the parabola through them has its vertex far away (here 9 lines lower, at 27.5 Hz,
    # below f_min; nearer a log-linear slope it is anywhere, negative frequencies included). Before the
    # fix the FMU's squeal_frequency read -735 Hz in such a window (a falling-speed transient).
    df = 2.5
    power = np.full(400, 1e-6)
    power[19], power[20], power[21] = 1.0, 0.9, 0.8
    assert float(parabolic_vertex(*np.log(power[19:22]))) < -8.0   # what the unguarded interpolation gave
    assert _kernel.peak_frequency(power, df, 50.0) == 50.0
    rng = np.random.default_rng(11)
    for _ in range(300):
        p = rng.uniform(0.0, 1.0, 64) ** 4
        p[rng.integers(0, 64)] *= 50.0
        f = _kernel.peak_frequency(p, df, 50.0)
        assert f == pytest.approx(_naive_peak(p, df, 50.0), rel=1e-13)
        assert f >= 50.0 - 0.5 * df


@pytest.mark.parametrize("rw, rr, nu, load", [(0.43, 0.3, 0.3, 51e3), (0.3, 0.43, 0.25, 10e3), (0.5, 0.08, 0.28, 80e3),
                                              (0.3, 0.3, 0.3, 51e3), (0.43, 0.4, 0.0, 51e3), (0.2, 1.5, 0.5, 3e3)])
def test_core_contact_equals_the_reference_implementation(rw, rr, nu, load):
    c = ContactParameters(wheel_radius=rw, rail_radius=rr, poisson_ratio=nu)
    got = contact_patch(c, load)
    ref = naive_contact.contact_patch(c, load)
    for name in ("a", "b", "c22", "f22"):
        assert getattr(got, name) == pytest.approx(getattr(ref, name), rel=1e-12), name


def test_core_kalker_interpolation_equals_the_reference():
    for g in np.linspace(0.1, 10.0, 57):
        for nu in (0.0, 0.1, 0.25, 0.3, 0.5):
            assert _kernel.kalker_c22(kalker_table(), g, nu) == pytest.approx(naive_contact.kalker_c22(g, nu), rel=1e-13)


def test_monitor_sound_power_weights_equal_the_slow_reference(base):
    from naive_radiation import line_weights
    from squeal_model.physics.radiation import RadiationParameters
    for n, fs in ((1000, 20_000.0), (997, 20_000.0), (512, 100_000.0)):
        wz, wa = _kernel.radiation_weights(list(base.names), base.frequency_hz, base.damping_ratio, base.modal_mass,
                                           base.phi, n, fs, RadiationParameters().constants)
        for w, weighting in ((wz, "Z"), (wa, "A")):
            ref = line_weights(base, n, fs, weighting)
            inside = ref > 0
            assert np.array_equal(inside, w > 0) or np.sum(inside != (w > 0)) <= 2  # band-edge lines
            both = inside & (w > 0)
            assert np.allclose(w[both], ref[both], rtol=1e-9)


def test_core_initial_states_follow_the_spec(base):
    p = ModelParameters()
    op = p.operating
    phi, m = np.ascontiguousarray(base.phi), np.ascontiguousarray(base.modal_mass)
    q_st = np.linspace(1e-6, 2e-6, base.n_modes)
    for eps in (-1.0, 0.01, 2.0):
        ud0 = eps * op.angle_of_attack * op.speed
        q0, v0 = _kernel.initial_state("velocity", eps, ud0, phi, m, q_st, [])
        expect = ud0 * (phi / m) / np.sum(phi * phi / m)
        assert np.allclose(v0, expect, rtol=1e-13) and np.all(q0 == 0)
        assert phi @ v0 == pytest.approx(ud0, rel=1e-13)
        q0, v0 = _kernel.initial_state("displacement", eps, ud0, phi, m, q_st, [])
        assert np.array_equal(q0, eps * q_st) and np.all(v0 == 0)
        sel = [base.index("0L2"), base.index("0L7"), base.index("0L8")]
        q0, v0 = _kernel.initial_state("modal", eps, ud0, phi, m, q_st, sel)
        assert np.allclose(v0[sel], ud0 / (phi[sel] * 3), rtol=1e-15) and np.count_nonzero(v0) == 3
    with pytest.raises(ValueError, match="named twice"):
        _kernel.initial_state("modal", 0.1, 0.01, phi, m, q_st, [3, 3])


def test_the_core_model_is_the_library_run_and_its_state_round_trips():
    from squeal_model import simulate
    m = CoSimModel()
    m.initialize({"initial_condition": "V_0.1"}, (0.011, 30 / 3.6, 51e3))
    out = []
    for k in range(300):
        m.do_step(k * 1e-4, 1e-4, 0.011, 30 / 3.6, 51e3)
        out.append(m.contact_velocity)
    lib = simulate("V_0.1", settings=fmu_settings(duration=0.03, output_interval=1e-4))
    assert np.array_equal(np.array(out), lib.ud[1:])
    assert m.static_displacement == pytest.approx(lib.u_static, rel=1e-15)
    blob = m.get_state()
    a = [m.do_step(0.03 + k * 1e-4, 1e-4, 0.011, 30 / 3.6, 51e3) or m.contact_velocity for k in range(50)]
    m.set_state(blob)
    b = [m.do_step(0.03 + k * 1e-4, 1e-4, 0.011, 30 / 3.6, 51e3) or m.contact_velocity for k in range(50)]
    assert a == b
    with pytest.raises(CoSimError, match="truncated"):
        m.set_state(blob[:-3])
    with pytest.raises(CoSimError, match="checksum"):
        m.set_state(blob[:-1] + bytes([blob[-1] ^ 1]))


def test_the_core_model_lists_every_set_up_problem_at_once():
    m = CoSimModel()
    with pytest.raises(CoSimError) as exc:
        m.initialize({"mu0": -1.0, "kappa": math.inf, "time_step": 0.0, "scheme": "euler"}, (0.5, 30 / 3.6, 51e3))
    text = str(exc.value)
    for needle in ("mu0 = -1.0 is outside the allowed range [0, 2]", "kappa = inf", "time_step = 0.0 s",
                   "scheme = 'euler' is not one of newmark, exponential",
                   "input angle_of_attack = 0.5 rad is outside the allowed range [-0.2, 0.2] rad"):
        assert needle in text, text


def test_the_variable_table_is_the_compiled_one():
    from squeal_model.variables import WHEEL
    types = {"Real": 0, "Boolean": 1, "String": 2}
    caus = {"input": 0, "output": 1, "parameter": 2}
    assert _kernel.variable_table() == [(v.name, types[v.type], caus[v.causality]) for v in WHEEL.variables]


def test_the_core_base_reader_equals_the_library_reader(tmp_path, base):
    """The same file, read by the C core (through a run) and by modal.py: the same trajectory."""
    from squeal_model import ModalBase, simulate
    path = tmp_path / "b.csv"
    lines = base.to_csv_text().splitlines()
    comments = [ln for ln in lines if ln.startswith("#")]
    table = [ln for ln in lines if not ln.startswith("#")]
    path.write_text("\n".join(comments + ["# rows in reverse order"] + table[:1] + table[1:][::-1]) + "\n")
    read = ModalBase.from_csv(path)
    m = CoSimModel()
    m.initialize({"initial_condition": "0L2", "modal_base_file": str(path)}, (0.011, 30 / 3.6, 51e3))
    got = []
    for k in range(200):
        m.do_step(k * 1e-4, 1e-4, 0.011, 30 / 3.6, 51e3)
        got.append(m.contact_velocity)
    lib = simulate("0L2", read, settings=fmu_settings(duration=0.02, output_interval=1e-4))
    assert np.array_equal(np.array(got), lib.ud[1:])
    assert read.n_modes == default_base().n_modes
