"""The shipped generic wheel: Table 2's axial modes, its stability and a 0L2 limit cycle.

The paper's Table 2 (free modes) 0L2 ... 0L8 [Hz], docs/model.md §5, within 5 %.
"""
import numpy as np
import pytest

from squeal_model import IntegrationSettings, analyse, simulate, stability
from squeal_model.bases import load_base
from squeal_model.wheel import TABLE2_AXIAL_HZ, generic_base, generic_profile
from squeal_model.wheel.generic_base import build_generic_base

TABLE2 = {"0L2": 386.38, "0L3": 1028.8, "0L4": 1853.9, "0L5": 2776.3, "0L6": 3752.6, "0L7": 4762.2, "0L8": 5794.7}


def test_profile_is_the_papers_size():
    p = generic_profile()
    assert p.rolling_radius == pytest.approx(0.43, abs=1e-12)
    assert TABLE2_AXIAL_HZ == TABLE2


def test_shipped_base_is_a_fresh_computation():
    fresh = build_generic_base().base
    shipped = generic_base()
    assert fresh.names == shipped.names
    np.testing.assert_allclose(fresh.frequency_hz, shipped.frequency_hz, rtol=1e-9)
    np.testing.assert_allclose(np.abs(fresh.phi), np.abs(shipped.phi), rtol=1e-6, atol=1e-12)
    # the normal component (phi_normal), same sign convention as phi: the sign of each shape
    # is the eigen-solver's, so compare phi_n * sign(phi)
    sign = lambda b: np.where(b.phi >= 0, 1.0, -1.0)
    np.testing.assert_allclose(fresh.phi_normal * sign(fresh), shipped.phi_normal * sign(shipped), rtol=1e-6,
                               atol=1e-9)
    np.testing.assert_allclose(fresh.phi_normal_table * sign(fresh)[:, None],
                               shipped.phi_normal_table * sign(shipped)[:, None], rtol=1e-6, atol=1e-9)
    # each mode's own radiation (a power: no sign); the BEM's arithmetic on shapes equal to 1e-6
    np.testing.assert_allclose(fresh.radiation_area, shipped.radiation_area, rtol=1e-6, atol=1e-15)


@pytest.mark.parametrize("name", list(TABLE2))
def test_axial_modes_within_5_percent_of_table2(name):
    b = generic_base()
    f = b.frequency_hz[b.names.index(name)]
    assert abs(f / TABLE2[name] - 1) < 0.05, (name, f)


def test_stability_and_0L2_limit_cycle():
    b = load_base("fe-generic")
    st = stability(b)
    for name in TABLE2:                         # Table 2's unstable axial modes are unstable here too
        assert name in st.unstable_modes
    res = simulate("0L2", b, settings=IntegrationSettings(duration=1.0))
    lc = analyse(res)
    assert lc.regime == "periodic"
    assert lc.fundamentals_hz[0] == pytest.approx(b.frequency_hz[b.names.index("0L2")], rel=0.01)
    assert 0.05 < lc.peak_to_peak_velocity < 0.3
    assert abs(res.energy_balance_residual) < 1e-4


def test_top_level_name_is_lazy():
    import subprocess
    import sys
    code = ("import sys, squeal_model; assert 'squeal_model.wheel' not in sys.modules; "
            "b = squeal_model.generic_base(); assert 'skfem' not in sys.modules and 'gmsh' not in sys.modules; "
            "print(b.n_modes)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert int(r.stdout) == generic_base().n_modes


@pytest.mark.parametrize("y", [-0.04, 0.02])
def test_stability_follows_phi_over_the_tread(y):
    """Moving the contact across the tread changes each axial mode's coupling as phi(Y)^2:
    first-order perturbation of an isolated mode, xi - xi_eq = N |dmu/ds| phi^2 / (2 V_x omega m).
    The second-order term (mode coupling through the rank-one contact damping) is measured below
    0.3 % here, largest for 0L4 and 0L8, each within 1 % in frequency of a 1-circle mode: 1 %."""
    from squeal_model import ModelParameters
    b = generic_base()
    op = ModelParameters().operating
    st = stability(b, contact_position=y)
    phi = b.phi_at(y)
    for name in TABLE2:
        i = b.names.index(name)
        omega = 2 * np.pi * b.frequency_hz[i]
        first_order = op.normal_load * abs(st.dmu_ds) * phi[i] ** 2 / (2 * op.speed * omega * b.modal_mass[i])
        assert (b.damping_ratio[i] - st.damping_ratio[i]) == pytest.approx(first_order, rel=0.01), name
    assert not np.allclose(phi, b.phi)             # the table does move phi
