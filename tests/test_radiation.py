"""Radiation model: known answers (single mode at a given velocity, forced two-mode wheel),
IEC 61672 A-weighting table, IEC 61260 bands, and agreement of the modal and contact paths."""
import math

import numpy as np
import pytest

from squeal_model import IntegrationSettings, ModalBase, ModelParameters, ValidationError, default_base, simulate
from squeal_model.physics.radiation import (ModalRadiation, RadiationParameters, SignalLevelEstimator, a_weighting_db,
                                    mode_family, radiation_efficiency, sound_power, sound_power_level_from_signal,
                                    third_octave_bands)

RHO, C, A_W, A_HUB, M_W = 1.21, 343.0, 0.43, 0.1, 300.0
S = 2 * math.pi * (A_W ** 2 - A_HUB ** 2)


def sigma_doc(f, n, p):
    """The documented radiation efficiency, written out independently."""
    fc = (n + 1) * C / (2 * math.pi * A_W)
    return 1.0 / (1.0 + (fc / f) ** p)


def one_mode(name="0L3", f=1000.0, m=2.0, phi=0.05):
    return ModalBase(numbers=[1], names=[name], frequency_hz=[f], damping_ratio=[1e-4], modal_mass=[m], phi=[phi])


def tone(amplitude, f, fs=100_000.0, n=20_000):
    t = np.arange(n) / fs
    return amplitude * np.cos(2 * np.pi * f * t), 1.0 / fs


# IEC 61672-1 Table 3 (A-weighting at the nominal frequencies, rounded to 0.1 dB).
IEC_A = {31.5: -39.4, 63: -26.2, 100: -19.1, 125: -16.1, 250: -8.6, 500: -3.2, 1000: 0.0, 2000: 1.2,
         2500: 1.3, 4000: 1.0, 8000: -1.1, 10000: -2.5}


@pytest.mark.parametrize("nominal,expected", sorted(IEC_A.items()))
def test_a_weighting_matches_iec_61672_table(nominal, expected):
    exact = 1000.0 * 10.0 ** (round(10 * math.log10(nominal / 1000.0)) / 10.0)
    assert abs(float(a_weighting_db(exact)) - expected) <= 0.051


def test_third_octave_bands_follow_iec_61260():
    nom, mid, lo, hi = third_octave_bands(50, 10000)
    assert len(nom) == 24 and nom[0] == 50 and nom[-1] == 10000
    assert np.all(np.abs(mid / nom - 1) < 0.02)           # nominal labels within 2 % of exact
    assert mid[list(nom).index(1000)] == 1000.0
    np.testing.assert_allclose(lo[1:], hi[:-1], rtol=1e-12)  # bands tile the axis
    np.testing.assert_allclose(hi / lo, 10 ** 0.1, rtol=1e-12)
    np.testing.assert_allclose(np.sqrt(lo * hi), mid, rtol=1e-12)


def test_mode_family_parses_names():
    assert mode_family("0L2") == ("axial", 2)
    assert mode_family("1L10") == ("axial", 10)
    assert mode_family("0R4") == ("radial", 4)
    assert mode_family("0C1") == ("circumferential", 1)
    assert mode_family("WS1") == ("rigid", 0)
    assert mode_family("mode16") == ("axial", 0)


@pytest.mark.parametrize("kind,n,p", [("axial", 0, 4), ("axial", 3, 10), ("radial", 2, 6)])
def test_radiation_efficiency_asymptotes(kind, n, p):
    fc = (n + 1) * C / (2 * math.pi * A_W)
    assert float(radiation_efficiency(fc, kind, n)) == pytest.approx(0.5, rel=1e-12)
    low = radiation_efficiency(np.array([fc / 100, fc / 200]), kind, n)
    assert math.log2(low[0] / low[1]) == pytest.approx(p, rel=1e-3)  # multipole slope 6p dB/octave
    assert float(radiation_efficiency(100 * fc, kind, n)) == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("f_tone", [500.0, 1000.0, 2500.0])
def test_single_mode_at_given_velocity(f_tone):
    """One mode, contact velocity V cos(2 pi f t): W = rho c S sigma(f) m/(M_w Phi^2) V^2/2."""
    base, V, m, phi = one_mode(), 0.03, 2.0, 0.05
    ud, dt = tone(V, f_tone)
    sp = ModalRadiation(base).from_contact_velocity(ud, dt)
    # Hann window, bin-centred tone: the mean square V^2/2 sits in three lines, shares 1/6, 2/3, 1/6
    # (exact for the periodic Hann window; np.hanning's symmetric one differs by O(1/N) = 5e-5)
    df = 1.0 / (len(ud) * dt)
    lines = np.array([f_tone - df, f_tone, f_tone + df])
    share = np.array([1 / 6, 2 / 3, 1 / 6])
    per_line = RHO * C * S * sigma_doc(lines, 3, 10) * m / (M_W * phi ** 2) * V ** 2 / 2 * share
    assert sp.power_w == pytest.approx(per_line.sum(), rel=1e-4)
    assert sp.power_w == pytest.approx(RHO * C * S * sigma_doc(f_tone, 3, 10) * m / (M_W * phi ** 2) * V ** 2 / 2,
                                       rel=0.01)
    assert sp.power_a_w == pytest.approx(per_line @ 10 ** (a_weighting_db(lines) / 10), rel=1e-4)
    nominal = {500.0: 500, 1000.0: 1000, 2500.0: 2500}[f_tone]
    assert sp.level_dba - sp.level_db == pytest.approx(IEC_A[nominal], abs=0.06)
    # the whole power is in the band of the tone
    k = list(sp.band_nominal_hz).index(nominal)
    assert sp.band_power_w[k] == pytest.approx(sp.power_w, rel=1e-9)
    # the modal path with q_dot = V / Phi cos(...) gives the same
    sm = ModalRadiation(base).from_modal_velocity((ud / phi)[:, None], dt)
    assert sm.power_w == pytest.approx(sp.power_w, rel=1e-9)


def test_forced_two_mode_wheel_splits_the_contact_velocity_exactly():
    """Steady response to F0 cos(w t) at the contact: modal velocities known analytically."""
    f = np.array([400.0, 2000.0]); xi = np.array([1e-3, 1e-3]); m = np.array([1.0, 1.5]); phi = np.array([0.1, 0.06])
    base = ModalBase(numbers=[1, 2], names=["0L2", "0L5"], frequency_hz=f, damping_ratio=xi, modal_mass=m, phi=phi)
    fs, n, F0 = 100_000.0, 20_000, 50.0
    t = np.arange(n) / fs
    wf = 2 * np.pi * 1000.0  # between the two modes: both contribute
    wi = 2 * np.pi * f
    H = 1j * wf * phi / (m * (wi ** 2 - wf ** 2 + 2j * xi * wi * wf))  # q_dot_i per unit force
    qd = np.real(np.outer(np.exp(1j * wf * t), H * F0))
    ud = qd @ phi
    g = m / M_W
    w_expected = sum(RHO * C * S * sigma_doc(1000.0, n_d, 2 * n_d + 4) * g[i] * abs(H[i] * F0) ** 2 / 2
                     for i, n_d in enumerate((2, 5)))
    sp = ModalRadiation(base).from_contact_velocity(ud, 1 / fs)
    assert sp.power_w == pytest.approx(w_expected, rel=1e-3)
    sm = ModalRadiation(base).from_modal_velocity(qd, 1 / fs)
    assert sm.power_w == pytest.approx(w_expected, rel=1e-3)
    np.testing.assert_allclose(sp.mode_power_w, sm.mode_power_w, rtol=1e-3)


def test_contact_and_modal_paths_agree_on_a_simulated_limit_cycle():
    res = simulate("0L2", default_base(), ModelParameters(), IntegrationSettings(duration=0.8, record_modes=True))
    modal = sound_power(res, window=0.3, method="modal")
    contact = sound_power(res, window=0.3, method="transfer")
    assert modal.method == "modal" and contact.method == "transfer"
    assert contact.level_db == pytest.approx(modal.level_db, abs=0.05)
    assert contact.level_dba == pytest.approx(modal.level_dba, abs=0.05)
    # the 0L2 cycle radiates through 0L2
    i = list(modal.mode_names).index("0L2")
    assert modal.mode_power_w[i] > 0.99 * modal.power_w
    k = list(modal.band_nominal_hz).index(400)   # 386 Hz lies in the 400 Hz band
    assert modal.band_power_w[k] > 0.99 * modal.power_w
    d = modal.to_dict()
    assert set(d["third_octave_dba"]) >= {"400", "1000"}


def test_fmu_estimator_known_answer():
    base, V = one_mode(), 0.02
    fs, n = 100_000.0, 4000                         # 40 ms buffer, 25 Hz lines
    ud, _ = tone(V, 1000.0, fs, n)
    w = RHO * C * S * sigma_doc(1000.0, 3, 10) * 2.0 / (M_W * 0.05 ** 2) * V ** 2 / 2
    expected_dba = 10 * math.log10(w / 1e-12) + float(a_weighting_db(1000.0))
    est = SignalLevelEstimator(n, fs, base)
    assert est(ud) == pytest.approx(expected_dba, abs=0.01)
    assert sound_power_level_from_signal(ud, fs, base=base) == pytest.approx(expected_dba, abs=0.01)
    assert SignalLevelEstimator(n, fs, base, weighting="Z")(ud) == pytest.approx(expected_dba - float(
        a_weighting_db(1000.0)), abs=0.01)
    assert est(np.zeros(n)) == -math.inf


def test_bad_input_names_parameter_and_range():
    with pytest.raises(ValidationError, match="wheel_mass"):
        RadiationParameters(wheel_mass=-1.0).validate()
    with pytest.raises(ValidationError, match="band_min_hz"):
        RadiationParameters(band_min_hz=55.0).validate()
    with pytest.raises(ValidationError, match="hub_radius"):
        RadiationParameters(hub_radius=0.5).validate()
    est = SignalLevelEstimator(1000, 1e5, one_mode())
    with pytest.raises(ValidationError, match="expected \\(1000,\\)"):
        est(np.zeros(999))
    with pytest.raises(ValidationError, match="fs"):
        SignalLevelEstimator(1000, -1.0, one_mode())
    with pytest.raises(ValidationError, match="non-finite"):
        ModalRadiation(one_mode()).from_contact_velocity(np.full(100, np.nan), 1e-5)
