"""The rail's receptance (squeal_model/track, issue 29 part 1) against independent solutions.

- the pinned-pinned frequency: the analytic Timoshenko value against the eigenvalue of one span
  of the module's elements pinned at both ends (scipy.linalg.eigh), and its Euler-Bernoulli limit;
- the track's pinned-pinned resonance: where mid-span and above-sleeper receptances part most;
- the low-frequency limit: an infinite Euler beam on the supports smeared into a Winkler
  foundation (s = k_s / d), static receptance beta / (2 s), beta = (s / 4 EI)^(1/4);
- the ends: doubling the section changes nothing (absorbing ends), refining the elements little;
- the decay rate: above 5 kHz that of a free Timoshenko rail with the same loss factor,
  8.686 Im(k) (k the propagating root of the complex dispersion relation, numpy.roots), and the
  field's trend with the pad: stiffer pads decay faster in the 400 - 1000 Hz bands;
- bad input: one error naming it.
"""
import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.linalg import eigh

from squeal_model.parameters import ValidationError
from squeal_model.track.parameters import load_track, track_from_dict
from squeal_model.track.presets import PRESETS
from squeal_model.track.receptance import element_matrices, pinned_pinned_hz, receptance

MEDIUM = PRESETS["uic60_medium_pad"]


@pytest.fixture(scope="module")
def medium():
    return receptance(MEDIUM)


def span_eigenfrequencies(track, direction, n=20):
    r, d = track.rail, track.sleeper.spacing
    I = r.second_moment_vertical if direction == "vertical" else r.second_moment_lateral
    ke, me = element_matrices(r.youngs_modulus, r.shear_modulus, r.shear_coefficient, r.density, r.area, I, d / n)
    K = np.zeros((2 * n + 2,) * 2)
    M = np.zeros_like(K)
    for e in range(n):
        K[2 * e:2 * e + 4, 2 * e:2 * e + 4] += ke
        M[2 * e:2 * e + 4, 2 * e:2 * e + 4] += me
    keep = [i for i in range(2 * n + 2) if i not in (0, 2 * n)]   # w = 0 at both ends, rotations free
    return np.sqrt(eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True)) / (2 * math.pi)


@pytest.mark.parametrize("direction", ["vertical", "lateral"])
def test_pinned_pinned_frequency_is_one_spans_first_mode(direction):
    f_fe = span_eigenfrequencies(MEDIUM, direction)[0]
    assert f_fe == pytest.approx(pinned_pinned_hz(MEDIUM, direction), rel=1e-3)
    # Euler-Bernoulli's is higher (no shear, no rotary inertia) and is the limit of a long span
    assert pinned_pinned_hz(MEDIUM, direction, euler=True) > pinned_pinned_hz(MEDIUM, direction)
    # a long span: Timoshenko's first-order correction to Euler, 1 - (k^2 I / 2A) (1 + E / kappa G)
    long = dataclasses.replace(MEDIUM, sleeper=dataclasses.replace(MEDIUM.sleeper, spacing=5.0))
    r = MEDIUM.rail
    I = r.second_moment_vertical if direction == "vertical" else r.second_moment_lateral
    corr = (math.pi / 5.0) ** 2 * I / (2 * r.area) * (1 + r.youngs_modulus / (r.shear_coefficient * r.shear_modulus))
    ratio = pinned_pinned_hz(long, direction) / pinned_pinned_hz(long, direction, euler=True)
    assert 1 - ratio == pytest.approx(corr, rel=0.05)


def test_pinned_pinned_values_of_uic60_at_0_6_m():
    # the figures: near 1 kHz vertically and 0.5 kHz laterally
    assert 950 < pinned_pinned_hz(MEDIUM, "vertical") < 1150
    assert 450 < pinned_pinned_hz(MEDIUM, "lateral") < 650


@pytest.mark.parametrize("direction", ["vertical", "lateral"])
def test_the_track_shows_its_pinned_pinned_resonance(medium, direction):
    """The mid-span receptance peaks at the pinned-pinned frequency, where the one above a sleeper is
    far below it."""
    f, pp = medium.frequency_hz, medium.pinned_pinned_hz[direction]
    mid, above = (np.abs(medium.point[direction][p]) for p in ("mid_span", "above_sleeper"))
    sel = (f > 0.75 * pp) & (f < 1.3 * pp)
    k = np.flatnonzero(sel)[np.argmax(mid[sel])]
    assert f[k] == pytest.approx(pp, rel=0.05)
    assert mid[k] > 3 * above[k]


@pytest.mark.parametrize("name", ["uic60_soft_pad", "uic60_stiff_pad", "uic54_medium_pad"])
def test_low_frequency_limit_is_the_beam_on_an_elastic_foundation(name):
    """At 5 Hz: the infinite Timoshenko beam on the supports smeared into a Winkler foundation,
    s = k_s / d, whose point receptance is the Fourier integral (1/pi) int_0^inf dk / (s + EI k^4 /
    (1 + EI k^2 / kappa G A)) (scipy.integrate.quad). The discrete supports bracket it: stiffer right
    above a sleeper, softer at mid-span, each within 6 %."""
    from scipy.integrate import quad
    t = PRESETS[name]
    r = t.rail
    res = receptance(t, frequency_hz=[5.0], directions=("vertical",))
    s = abs(t.support_stiffness(2 * math.pi * 5.0)) / t.sleeper.spacing
    EI, kGA = r.youngs_modulus * r.second_moment_vertical, r.shear_coefficient * r.shear_modulus * r.area
    winkler = quad(lambda k: 1.0 / (s + EI * k ** 4 / (1 + EI * k * k / kGA)), 0, np.inf, limit=200)[0] / math.pi
    above, mid = (abs(res.point["vertical"][p][0]) for p in ("above_sleeper", "mid_span"))
    assert above < winkler < mid
    assert above == pytest.approx(winkler, rel=0.06) and mid == pytest.approx(winkler, rel=0.06)


def test_the_section_is_long_enough_and_the_elements_fine_enough(medium):
    longer = receptance(MEDIUM, bays=320, absorbing=60)
    finer = receptance(MEDIUM, elements_per_bay=60)
    for d in ("vertical", "lateral"):
        for pos in ("above_sleeper", "mid_span"):
            a = np.abs(medium.point[d][pos])
            assert np.max(np.abs(20 * np.log10(a / np.abs(longer.point[d][pos])))) < 0.05
            assert np.max(np.abs(20 * np.log10(a / np.abs(finer.point[d][pos])))) < 0.5


def test_decay_rate_above_5_khz_is_the_free_rails(medium):
    r = MEDIUM.rail
    for fc, dr in zip(medium.band_hz, medium.decay_rate["vertical"]):
        if not 5000 <= fc <= 8000:
            continue
        w = 2 * math.pi * fc
        E, kG = r.youngs_modulus * (1 + 1j * r.loss_factor), r.shear_coefficient * r.shear_modulus * (1 + 1j * r.loss_factor)
        rho, A, I = r.density, r.area, r.second_moment_vertical
        k = np.sqrt(np.roots([E * I, -w * w * rho * I * (1 + E / kG), -w * w * rho * A + w ** 4 * rho * rho * I / kG]))
        prop = k[np.argmin(np.abs(k.imag / k.real))]
        assert dr == pytest.approx(8.686 * abs(prop.imag), rel=0.10), fc


def test_stiffer_pads_decay_faster_in_the_middle_bands():
    soft = receptance(PRESETS["uic60_soft_pad"], directions=("vertical",))
    stiff = receptance(PRESETS["uic60_stiff_pad"], directions=("vertical",))
    sel = (soft.band_hz >= 400) & (soft.band_hz <= 1000)
    assert np.all(stiff.decay_rate["vertical"][sel] > soft.decay_rate["vertical"][sel])


def test_every_preset_computes_and_says_where_it_comes_from():
    for t in PRESETS.values():
        res = receptance(t, frequency_hz=[100.0, 1000.0])
        assert t.source and all(np.all(np.isfinite(res.point[d][p])) for d in res.point for p in res.point[d])


@pytest.mark.parametrize("d, needle", [
    ({"rail": {}, "pad": {"stiffness": -1, "loss_factor": 0.2}}, "pad.stiffness = -1 N/m is outside the allowed range"),
    ({**MEDIUM.to_dict(), "rails": 1}, "'rails' is not a part of the track"),
    ({**MEDIUM.to_dict(), "sleeper": {"mass": 150.0}}, "sleeper.spacing is missing (m)"),
    ({**MEDIUM.to_dict(), "pad": {"stiffness": 3.5e8, "loss_factor": 0.25, "colour": 1}}, "pad.colour is not a field"),
    ([1, 2], "the track file holds list"),
])
def test_a_bad_track_file_is_named(d, needle, tmp_path):
    with pytest.raises(ValidationError, match=__import__("re").escape(needle)):
        track_from_dict(d)
    f = tmp_path / "t.json"
    f.write_text(json.dumps(d))
    proc = subprocess.run([sys.executable, "-m", "squeal_model", "track", "--file", str(f)], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and needle in proc.stderr and "Traceback" not in proc.stderr


def test_a_track_file_round_trips_and_the_cli_writes_json_and_plot(tmp_path):
    f = tmp_path / "mine.json"
    f.write_text(json.dumps(MEDIUM.to_dict()))
    assert load_track(f).to_dict() == MEDIUM.to_dict()
    png = tmp_path / "t.png"
    proc = subprocess.run([sys.executable, "-m", "squeal_model", "track", "--file", str(f), "--json", "--plot",
                           str(png)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    d = json.loads(proc.stdout)
    assert set(d["pinned_pinned_hz"]) == {"vertical", "lateral"}
    assert set(d["receptance"]["vertical"]) == {"above_sleeper", "mid_span"}
    assert len(d["receptance"]["lateral"]["mid_span"]) == len(d["frequency_hz"]) == 300
    assert len(d["decay_rate_db_per_m"]["vertical"]) == len(d["band_hz"])
    assert png.stat().st_size > 10_000
    not_json = tmp_path / "x.json"
    not_json.write_text("{rail")
    proc = subprocess.run([sys.executable, "-m", "squeal_model", "track", "--file", str(not_json)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "is not JSON" in proc.stderr
