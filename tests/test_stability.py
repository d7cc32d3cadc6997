import numpy as np
import pytest

from squeal_model import ModalBase, ModelParameters, stability
from squeal_model.physics.calibrate import TABLE2, build_base


def test_table2_is_reproduced_and_no_other_mode_is_unstable(base):
    res = stability(base)
    for num, (name, _f_free, xi_free, xi_eq, f_stab) in TABLE2.items():
        i = base.index(num)
        assert res.name[i] == name
        assert res.damping_ratio[i] == pytest.approx(xi_eq, rel=0.01), name
        assert abs(res.frequency_hz[i] - f_stab) <= 0.05, name
        assert res.unstable[i]
    assert sorted(np.flatnonzero(res.unstable) + 1) == sorted(TABLE2)


def test_single_mode_matches_the_analytic_quadratic():
    # lambda^2 + (c + N dmu/ds phi^2 / V) lambda / m + k / m = 0
    f, xi, m, phi = 500.0, 1e-3, 2.0, 0.08
    b = ModalBase([1], ["x"], [f], [xi], [m], [phi])
    p = ModelParameters()
    res = stability(b, p)
    w = 2 * np.pi * f
    c_lin = 2 * xi * w * m + p.operating.normal_load / p.operating.speed * res.dmu_ds * phi ** 2
    assert res.damping_ratio[0] == pytest.approx(c_lin / (2 * m * w), rel=1e-10)
    assert res.frequency_hz[0] == pytest.approx(f, rel=1e-12)
    assert res.growth_rate[0] == pytest.approx(-c_lin / (2 * m), rel=1e-9)


def test_overdamped_mode_is_handled():
    b = ModalBase([1], ["x"], [10.0], [3.0], [1.0], [1e-4])
    res = stability(b)
    assert res.damping_ratio[0] == pytest.approx(3.0, rel=1e-6)
    assert not res.unstable[0]


def test_creep_zone_operating_point_is_stable(base):
    # alpha below the saturation creepage: positive slope, positive damping everywhere.
    res = stability(base, ModelParameters().replace(angle_of_attack=0.003))
    assert res.dmu_ds > 0 and not res.unstable.any()


def test_calibration_script_regenerates_the_shipped_base(base):
    rebuilt, _ = build_base()
    assert np.allclose(rebuilt.phi, base.phi, rtol=1e-9, atol=0)
    assert np.array_equal(rebuilt.frequency_hz, base.frequency_hz)
