import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from naive import naive_mu
from squeal_model import _kernel
from squeal_model.physics.friction import friction_law, saturation_creepage
from squeal_model.parameters import FrictionParameters

F22, N = 7.976913689e6, 51e3


def test_quasi_static_point_matches_spec():
    mu, dmu = friction_law(0.011, F22, N)
    assert mu == pytest.approx(0.29936, abs=1e-5)
    assert dmu == pytest.approx(-0.263, abs=1e-3)


def test_saturation_creepage_matches_spec():
    assert saturation_creepage(F22, N) == pytest.approx(5.75e-3, rel=2e-3)


def test_values_match_the_spec_formula():
    s = np.linspace(-0.05, 0.05, 1001)
    mu, _ = friction_law(s, F22, N)
    assert np.allclose(mu, [naive_mu(x, F22, N) for x in s], rtol=1e-14, atol=1e-16)


def test_slope_matches_finite_differences():
    s = np.concatenate([np.linspace(1e-4, 0.05, 400), -np.linspace(1e-4, 0.05, 400)])
    s = s[np.abs(np.abs(s) - saturation_creepage(F22, N)) > 1e-5]
    h = 1e-8
    fd = (friction_law(s + h, F22, N)[0] - friction_law(s - h, F22, N)[0]) / (2 * h)
    assert np.allclose(friction_law(s, F22, N)[1], fd, rtol=1e-5, atol=1e-6)


def test_small_creepage_limit_is_linear_creep():
    mu, dmu = friction_law(1e-9, F22, N)
    assert mu == pytest.approx(F22 * 1e-9 / N, rel=1e-6)
    assert friction_law(0.0, F22, N) == (0.0, pytest.approx(F22 / N))


def test_large_creepage_tends_to_falling_limit():
    fp = FrictionParameters()
    assert friction_law(10.0, F22, N)[0] == pytest.approx(fp.mu0 * (1 - fp.lam), rel=2e-3)


def test_the_vectorized_face_is_the_per_step_law_bit_for_bit():
    """friction_law (arrays, what stability and the maps use) and the step's scalar call are
    the one C implementation: equal bit for bit, element by element."""
    fp = FrictionParameters()
    s = np.concatenate([np.linspace(-0.05, 0.05, 2001), [0.0, 1e-300, -1e-300]])
    mu, dmu = friction_law(s, F22, N, fp)
    for x, m, d in zip(s, mu, dmu):
        assert (m, d) == _kernel.friction(x, F22 / N, fp.mu0, fp.kappa, fp.lam)
    grid = s[:2001].reshape(3, 667)
    mu2, dmu2 = friction_law(grid, F22, N, fp)
    assert mu2.shape == grid.shape and np.array_equal(mu2, friction_law(grid.ravel(), F22, N, fp)[0].reshape(grid.shape))


@settings(max_examples=200, deadline=None)
@given(s=st.floats(-1.0, 1.0), mu0=st.floats(0.05, 1.0), kappa=st.floats(1e-3, 1.0), lam=st.floats(0.0, 0.9),
       load=st.floats(1e3, 2e5))
def test_law_is_odd_bounded_and_continuous(s, mu0, kappa, lam, load):
    fp = FrictionParameters(mu0, kappa, lam)
    f22 = F22 * (load / N) ** (2 / 3)
    mu, dmu = friction_law(s, f22, load, fp)
    assert friction_law(-s, f22, load, fp)[0] == -mu
    assert abs(mu) <= mu0
    assert np.isfinite(dmu)
    eps = 1e-9
    assert abs(friction_law(s + eps, f22, load, fp)[0] - mu) <= 2 * max(abs(dmu), f22 / load) * eps + 1e-15
