import numpy as np
import pytest

from squeal_model.physics.analysis import classify, find_peaks, spectrum

DT = 1e-5
T = np.arange(int(1.25 / DT)) * DT


def _peaks(x):
    f, a = spectrum(x, DT)
    return find_peaks(f, a), f[1] - f[0]


def test_spectrum_amplitude_and_frequency_of_a_sine():
    (pf, pa), df = _peaks(0.05 * np.sin(2 * np.pi * 386.3 * T))
    assert len(pf) == 1
    assert pf[0] == pytest.approx(386.3, abs=0.1 * df)
    assert pa[0] == pytest.approx(0.05, rel=0.02)


def test_harmonic_signal_is_periodic():
    x = np.sin(2 * np.pi * 385 * T) + 0.3 * np.sin(2 * np.pi * 770 * T + 1) + 0.1 * np.sin(2 * np.pi * 1155 * T)
    (pf, pa), df = _peaks(x)
    regime, funds, combos = classify(pf, pa, 2 * df)
    assert regime == "periodic" and funds[0] == pytest.approx(385, abs=0.2)
    assert sorted(k[0] for _, k in combos) == [2, 3]


def test_strong_second_harmonic_still_gives_the_true_fundamental():
    x = 0.2 * np.sin(2 * np.pi * 400 * T) + np.sin(2 * np.pi * 800 * T)
    (pf, pa), df = _peaks(x)
    assert classify(pf, pa, 2 * df)[1][0] == pytest.approx(400, abs=0.2)


def test_incommensurate_tones_are_quasi_periodic_with_their_combinations():
    f0, f1, f2 = 384.6, 4763.2, 5792.8
    x = (np.sin(2 * np.pi * f0 * T) + np.sin(2 * np.pi * f1 * T) + np.sin(2 * np.pi * f2 * T)
         + 0.3 * np.sin(2 * np.pi * (f2 - f1) * T) + 0.1 * np.sin(2 * np.pi * (2 * f1 - f2) * T))
    (pf, pa), df = _peaks(x)
    regime, funds, combos = classify(pf, pa, 2 * df, unstable_hz=[386.4, 1028.8, 3752.6, 4762.2, 5794.7])
    assert regime == "quasi-periodic"
    assert sorted(funds) == pytest.approx([f0, f1, f2], abs=0.2)
    assert sorted(f for f, _ in combos) == pytest.approx(sorted([2 * f1 - f2, f2 - f1]), abs=0.2)
