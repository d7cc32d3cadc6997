"""Squeal map: against the single-point stability analysis and known limits."""
import json

import numpy as np
import pytest

from squeal_model import ModalBase, ModelParameters, ValidationError, stability
from squeal_model.cli import main
from squeal_model.physics.contact import creep_stiffness
from squeal_model.physics.friction import friction_law, saturation_creepage
from squeal_model.studies.squeal_map import squeal_map

P = ModelParameters()


def test_every_point_matches_the_single_point_stability_analysis(base):
    alpha = np.linspace(0.002, 0.03, 7)
    speed = np.linspace(1.0, 30.0, 6)
    m = squeal_map(base, P, alpha, speed)
    assert m.unstable.shape == (6, 7)
    for j, v in enumerate(speed):
        for i, a in enumerate(alpha):
            r = stability(base, P.replace(angle_of_attack=a, speed=v))
            k = r.most_unstable
            assert m.unstable[j, i] == (k is not None)
            assert m.n_unstable[j, i] == r.unstable.sum()
            assert m.growth_rate[j, i] == pytest.approx(r.growth_rate.max(), rel=1e-9, abs=1e-9)
            if k is None:
                assert m.dominant[j, i] == -1 and np.isnan(m.frequency_hz[j, i])
            else:
                assert m.dominant_names()[j, i] == r.name[k]
                assert m.frequency_hz[j, i] == pytest.approx(r.frequency_hz[k], rel=1e-10)
                assert m.damping_ratio[j, i] == pytest.approx(r.damping_ratio[k], rel=1e-7, abs=1e-12)
    # The paper's operating point lies in the squeal region with 0L2 dominant (Table 2).
    at = squeal_map(base, P, [P.operating.angle_of_attack], [P.operating.speed])
    assert at.unstable[0, 0] and at.dominant_names()[0, 0] == "0L2" and at.n_unstable[0, 0] == 10


def test_a_mode_the_contact_does_not_see_pairs_like_the_stability_analysis(base):
    """An FE base can hold modes with Phi_i = 0 at the contact (e.g. circumferential ones):
    they keep their free eigenvalues, and the map's rank-one pairing still agrees with the
    eigenvector pairing of the stability analysis, mode by mode."""
    phi = base.phi.copy()
    phi[[3, 10, 20]] = 0.0
    b = ModalBase(base.numbers, base.names, base.frequency_hz, base.damping_ratio, base.modal_mass, phi)
    m = squeal_map(b, P, [0.011, 0.02], [8.0, 20.0])
    for j, v in enumerate([8.0, 20.0]):
        for i, a in enumerate([0.011, 0.02]):
            r = stability(b, P.replace(angle_of_attack=a, speed=v))
            assert np.isfinite(m.growth_rate[j, i])
            assert m.growth_rate[j, i] == pytest.approx(r.growth_rate.max(), rel=1e-9, abs=1e-9)
            assert m.dominant_names()[j, i] == r.name[r.most_unstable]
    for k in (3, 10, 20):  # the unseen modes: their free damping and frequency
        assert r.damping_ratio[k] == pytest.approx(b.damping_ratio[k], rel=1e-9)
        assert r.frequency_hz[k] == pytest.approx(b.frequency_hz[k], rel=1e-12)


def test_no_instability_while_the_creepage_stays_below_the_friction_peak(base):
    op = P.operating
    f22 = creep_stiffness(P.contact, op.normal_load)
    s_sat = saturation_creepage(f22, op.normal_load, P.friction)
    # The friction peak (dmu/ds = 0) by bisection on the friction law; it lies just inside the creep zone.
    lo, hi = 1e-5, s_sat
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if friction_law(mid, f22, op.normal_load, P.friction)[1] > 0 else (lo, mid)
    speeds = np.geomspace(0.5, 90.0, 5)
    m = squeal_map(base, P, np.linspace(-0.999, 0.999, 15) * lo, speeds)
    assert m.peak_creepage == pytest.approx(lo, rel=1e-9) and 0.9 * s_sat < lo < s_sat
    assert np.all(m.dmu_ds > 0) and not m.unstable.any() and np.all(m.growth_rate < 0)
    # ... and just past the peak the slope is negative: at low speed (large N/V) the contact squeals.
    past = squeal_map(base, P, [1.001 * lo, s_sat, 1.05 * s_sat], speeds)
    assert np.all(past.dmu_ds < 0) and past.unstable[0].all()


def test_one_mode_base_follows_the_analytic_damping_ratio():
    # One mode: xi_eq = xi + g phi^2 / (2 m omega), g = (N / V) dmu/ds, omega unchanged.
    one = ModalBase(numbers=[1], names=["m"], frequency_hz=[1000.0], damping_ratio=[2e-3], modal_mass=[1.5],
                    phi=[0.12])
    alpha, speed = np.linspace(0.003, 0.04, 9), np.linspace(2.0, 40.0, 8)
    m = squeal_map(one, P, alpha, speed)
    f22, op = creep_stiffness(P.contact, P.operating.normal_load), P.operating
    om = 2 * np.pi * 1000.0
    for j, v in enumerate(speed):
        _, dmu = friction_law(alpha, f22, op.normal_load, P.friction)
        xi = 2e-3 + op.normal_load / v * dmu * 0.12 ** 2 / (2 * 1.5 * om)
        np.testing.assert_array_equal(m.unstable[j], xi < 0)
        np.testing.assert_allclose(m.growth_rate[j], -xi * om, rtol=1e-9)
        np.testing.assert_allclose(m.frequency_hz[j][xi < 0], 1000.0, rtol=1e-12)
    assert m.unstable.any() and not m.unstable.all()


def test_friction_axes_and_symmetry_in_alpha(base):
    # dmu/ds is even in s: the map is symmetric in alpha; mu0 and lam can be swept.
    a = np.linspace(0.004, 0.02, 5)
    pos, neg = squeal_map(base, P, a, [5.0, 15.0]), squeal_map(base, P, -a, [5.0, 15.0])
    np.testing.assert_array_equal(pos.unstable, neg.unstable)
    np.testing.assert_allclose(pos.growth_rate, neg.growth_rate, rtol=1e-12)
    fr = squeal_map(base, P, [0.0, 0.1, 0.2, 0.4], [0.2, 0.3, 0.5], x_name="lam", y_name="mu0")
    assert not fr.unstable[:, 0].any()     # lambda = 0: no falling friction, no squeal
    assert fr.unstable[:, 1:].all()
    assert np.all(np.diff(fr.growth_rate[1], axis=0) > 0)  # more falling, faster growth


def test_bad_input_names_parameter_value_and_range(base):
    with pytest.raises(ValidationError, match=r"speed = -1.0 m/s is outside the allowed range"):
        squeal_map(base, P, [0.01], [-1.0, 5.0])
    with pytest.raises(ValidationError, match="axis = 'temperature'"):
        squeal_map(base, P, [0.01], [5.0], x_name="temperature")
    with pytest.raises(ValidationError, match="must differ"):
        squeal_map(base, P, [0.01], [0.02], x_name="alpha", y_name="angle_of_attack")


def test_cli_map_json_figure_and_errors(tmp_path, capsys):
    out = tmp_path / "map.png"
    assert main(["map", "--alpha", "0.002:0.03:6", "--speed", "2:20:4", "--json", "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["unstable"]) == 4 and len(d["unstable"][0]) == 6 and out.stat().st_size > 1000
    assert main(["map", "--alpha", "0.002:0.03:4", "--speed", "8", "--lam", "0:0.3:3"]) == 0
    assert "squeal map: angle_of_attack" in capsys.readouterr().out
    assert main(["map", "--alpha", "0:1:x"]) == 2
    assert "--alpha = '0:1:x'" in capsys.readouterr().err
    assert main(["map", "--mu0", "0.2:0.4:3", "--lam", "0:0.3:3", "--speed", "1:3:2"]) == 2
    assert "give exactly two" in capsys.readouterr().err
