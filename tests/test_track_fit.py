"""The rail's receptance as states (issue 29 item 2): scikit-rf's vector fitting of the mobility.

Independent numbers: the fit is measured against receptances computed afresh at frequencies
between the fitted ones; passivity is checked on a dense grid far beyond the band (Re Y >= 0),
stability by the eigenvalues of the states; a mobility known in closed form (two modes) is
recovered with its own poles.
"""
import numpy as np
import pytest

from squeal_model.parameters import ValidationError
from squeal_model.track.fit import fit_receptance
from squeal_model.track.presets import preset
from squeal_model.track.receptance import receptance

F = np.geomspace(150.0, 10000.0, 600)


@pytest.fixture(scope="module", params=["uic60_medium_pad", "uic60_slab"])
def fitted(request):
    track = preset(request.param)
    r = receptance(track, F)
    return track, {(d, p): fit_receptance(F, r.point[d][p], d, p) for d in ("lateral", "vertical")
                   for p in ("mid_span",)}


def test_within_1_db_and_10_degrees_between_the_fitted_frequencies(fitted):
    track, fits = fitted
    mid = np.sqrt(F[:-1] * F[1:])
    mid = mid[(mid >= 200) & (mid <= 8000)][::3]
    fresh = receptance(track, mid)
    for (d, p), s in fits.items():
        ratio = s.receptance(mid) / fresh.point[d][p]
        assert np.abs(20 * np.log10(np.abs(ratio))).max() <= 1.0, (d, p)
        assert np.abs(np.degrees(np.angle(ratio))).max() <= 10.0, (d, p)
        assert s.max_error_db <= 1.0 and s.max_error_deg <= 10.0 and 6 <= s.n_states <= 90


def test_stable_and_passive(fitted):
    _, fits = fitted
    dense = np.concatenate([np.linspace(0.01, 100, 200), np.geomspace(100, 2e5, 4000)])
    for s in fits.values():
        assert s.stable and s.passive
        assert np.linalg.eigvals(s.a).real.max() < 0
        assert s.mobility(dense).real.min() >= -1e-9 * np.abs(s.mobility(dense)).max()
        assert s.d >= 0


def test_a_closed_form_mobility_is_recovered():
    """Two modes, Y = sum i w / (m_k (w_k^2 - w^2 + 2 i z_k w_k w)): the fit's poles include theirs."""
    w = 2 * np.pi * F
    modes = [(10.0, 2 * np.pi * 700, 0.02), (4.0, 2 * np.pi * 2500, 0.05)]
    rec = sum(1.0 / (m * (wk ** 2 - w ** 2 + 2j * z * wk * w)) for m, wk, z in modes)
    s = fit_receptance(F, rec)
    assert s.max_error_db < 0.05 and s.max_error_deg < 0.5
    eig = np.linalg.eigvals(s.a)
    for _, wk, z in modes:
        p = -z * wk + 1j * wk * np.sqrt(1 - z * z)
        assert np.abs(eig - p).min() < 1e-3 * abs(p)


def test_bad_input_names_it():
    with pytest.raises(ValidationError, match="at least 20"):
        fit_receptance(F[:5], np.ones(5))
    with pytest.raises(ValidationError, match="band_hz"):
        fit_receptance(F, np.ones(len(F)) * 1e-9, band_hz=(100.0, 8000.0))
    with pytest.raises(ValidationError, match="increasing"):
        fit_receptance(F[::-1], np.ones(len(F)))


def test_track_cli_fit(capsys):
    import json
    from squeal_model.cli import main
    assert main(["track", "--preset", "uic60_slab", "--fit", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    fit = d["fit"]["lateral"]["mid_span"]
    assert fit["passive"] and fit["stable"] and fit["max_error_db"] <= 1.0 and fit["n_states"] == len(fit["a"])
    assert main(["track", "--preset", "uic60_slab", "--fit"]) == 0
    assert "states" in capsys.readouterr().out


@pytest.mark.parametrize("name", ["uic60_medium_pad", "uic54_stiff_pad"])
def test_dc_free_states_have_no_mobility_at_dc_and_stay_passive(name):
    """RailStates.dc_free: Y(0) = 0 (a rail under a steady force does not move steadily), one state
    more, stable, Re Y >= 0 to 200 kHz; against fresh receptances of the track its error in the band
    is the fit's own plus at most the correction's size there (0.25 dB, 2.5 degrees at a 2 Hz corner:
    Y(0) w_c / (w |Y|)); the correction itself is Y(0) w_c / (s + w_c)."""
    from squeal_model.track.fit import DC_CORNER_HZ, rail_states
    f = np.geomspace(150.0, 10000.0, 397)    # fresh frequencies, between the fitted ones
    r = receptance(preset(name), f)
    for direction in ("lateral", "vertical"):
        for position in ("mid_span", "above_sleeper"):
            rs = rail_states(name, direction, position)
            z = rs.dc_free(reference=(f, r.point[direction][position]))
            assert z.n_states == rs.n_states + 1 and z.stable and z.passive
            assert abs(z.dc_mobility) <= 1e-12 * abs(rs.dc_mobility) + 1e-20
            band = (f >= 200) & (f <= 8000)
            own = rs.mobility(f[band]) / (2j * np.pi * f[band] * r.point[direction][position][band])
            assert z.max_error_db <= np.abs(20 * np.log10(np.abs(own))).max() + 0.25
            assert z.max_error_deg <= np.abs(np.angle(own, deg=True)).max() + 2.5
            g = np.array([150.0, 1000.0, 7000.0])
            wc = 2 * np.pi * DC_CORNER_HZ
            np.testing.assert_allclose(z.mobility(g), rs.mobility(g) - rs.dc_mobility * wc / (2j * np.pi * g + wc),
                                       rtol=1e-9)
            grid = np.geomspace(1e-3, 2e5, 1500)
            assert np.all(z.mobility(grid).real >= -1e-12 * abs(rs.d))
