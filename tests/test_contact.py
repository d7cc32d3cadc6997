import math

import pytest

from squeal_model.physics.contact import contact_patch, hertz_semi_axes, kalker_c22
from squeal_model.parameters import ContactParameters, ValidationError


def test_nominal_contact_matches_spec():
    p = contact_patch(ContactParameters(), 51e3)
    assert p.a == pytest.approx(5.54e-3, rel=2e-3)
    assert p.b == pytest.approx(4.36e-3, rel=2e-3)
    assert p.a / p.b == pytest.approx(1.27, rel=5e-3)
    assert p.c22 == pytest.approx(4.095, rel=1e-3)
    assert p.f22 == pytest.approx(7.98e6, rel=2e-3)


def test_circular_limit_is_hertz_sphere():
    # Equal curvatures: a = b = (3 N R / (4 E*))^(1/3) with 1/R = A + B.
    c = ContactParameters(wheel_radius=0.3, rail_radius=0.3)
    a, b = hertz_semi_axes(c, 51e3)
    e_star = c.youngs_modulus / (2 * (1 - c.poisson_ratio ** 2))
    R = 1 / (1 / (2 * 0.3) + 1 / (2 * 0.3))
    assert a == b == pytest.approx((3 * 51e3 * R / (4 * e_star)) ** (1 / 3), rel=1e-12)
    # ... and the elliptic solution is continuous into it.
    a2, b2 = hertz_semi_axes(ContactParameters(wheel_radius=0.3 * (1 + 1e-7), rail_radius=0.3), 51e3)
    assert a2 == pytest.approx(a, rel=1e-5) and b2 == pytest.approx(b, rel=1e-5)


def test_semi_axes_scale_with_cube_root_of_load_and_f22_with_two_thirds():
    c = ContactParameters()
    a1, b1 = hertz_semi_axes(c, 10e3)
    a2, b2 = hertz_semi_axes(c, 80e3)
    assert a2 / a1 == pytest.approx(2.0, rel=1e-12) and b2 / b1 == pytest.approx(2.0, rel=1e-12)
    assert contact_patch(c, 80e3).f22 / contact_patch(c, 10e3).f22 == pytest.approx(4.0, rel=1e-12)


def test_semi_axes_swap_when_curvatures_swap():
    a, b = hertz_semi_axes(ContactParameters(wheel_radius=0.43, rail_radius=0.3), 51e3)
    a2, b2 = hertz_semi_axes(ContactParameters(wheel_radius=0.3, rail_radius=0.43), 51e3)
    assert a2 == pytest.approx(b, rel=1e-12) and b2 == pytest.approx(a, rel=1e-12)


@pytest.mark.parametrize("g, nu, expected", [(0.5, 0.25, 3.01), (0.8, 0.0, 3.19), (1.0, 0.5, 3.98)])
def test_kalker_reproduces_table_nodes_a_le_b(g, nu, expected):
    assert kalker_c22(g, nu) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("g, nu, expected", [(0.5, 0.25, 4.90), (0.1, 0.5, 16.0), (0.7, 0.0, 3.82)])
def test_kalker_reproduces_table_nodes_a_gt_b(g, nu, expected):
    assert kalker_c22(1 / g, nu) == pytest.approx(expected, rel=1e-12)


def test_kalker_interpolation_is_linear_in_g_between_nodes():
    mid = kalker_c22(1 / 0.75, 0.25)
    assert mid == pytest.approx(0.5 * (4.21 + 3.99), rel=1e-12)


def test_kalker_rejects_out_of_table():
    with pytest.raises(ValidationError, match="a/b"):
        kalker_c22(0.05, 0.3)
    with pytest.raises(ValidationError, match="poisson_ratio"):
        kalker_c22(1.0, 0.7)


def test_bad_load_is_rejected():
    with pytest.raises(ValidationError, match="normal_load"):
        hertz_semi_axes(ContactParameters(), -1.0)
    with pytest.raises(ValidationError, match="normal_load"):
        hertz_semi_axes(ContactParameters(), math.nan)
