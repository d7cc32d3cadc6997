"""The combined creep law (core/common/sq_creep.h, squeal_model/physics/creep.py; issue 28 in part)
against independent numbers: Kalker's Table E.3 read here from the CSV, his linear theory at small
creepage, saturation at mu_sat N, and the model's lateral law for pure lateral creepage, bit for bit."""
import csv
import math
from importlib import resources

import numpy as np
import pytest

from squeal_model import _kernel
from squeal_model.parameters import ContactParameters, FrictionParameters, ValidationError
from squeal_model.physics.contact import contact_patch, creep_stiffness, kalker_table
from squeal_model.physics.creep import creep_coefficients, creep_forces
from squeal_model.physics.friction import friction_law

CONTACT, N, FRICTION = ContactParameters(), 51e3, FrictionParameters()


def table_rows():
    text = resources.files("squeal_model").joinpath("data/kalker_table_E3.csv").read_text()
    return list(csv.DictReader(ln for ln in text.splitlines() if not ln.startswith("#")))


def naive_coefficient(col, a_over_b, nu):
    """Linear in g, the parabola of 1/C through nu = 0, 0.25, 0.5 (the table's own recipe)."""
    case, g = ("a_le_b", a_over_b) if a_over_b <= 1 else ("a_gt_b", 1 / a_over_b)
    rows = [r for r in table_rows() if r["case"] == case]
    nus = sorted({float(r["nu"]) for r in rows})
    inv = []
    for n in nus:
        pts = sorted((float(r["g"]), float(r[col])) for r in rows if float(r["nu"]) == n)
        inv.append(1 / np.interp(g, [p[0] for p in pts], [p[1] for p in pts]))
    lag = sum(inv[j] * np.prod([(nu - nus[k]) / (nus[j] - nus[k]) for k in range(3) if k != j]) for j in range(3))
    return 1 / lag


@pytest.mark.parametrize("a_over_b, nu", [(0.5, 0.25), (0.37, 0.3), (0.83, 0.1), (2.4, 0.28), (7.0, 0.5)])
def test_kalker_coefficients_are_the_tables(a_over_b, nu):
    c = _kernel.kalker_coefficients(kalker_table(), a_over_b, nu)
    for got, col in zip(c, ("C11", "C22", "C23")):
        assert got == pytest.approx(naive_coefficient(col, a_over_b, nu), rel=1e-12), col
    assert c[1] == _kernel.kalker_c22(kalker_table(), a_over_b, nu)   # C22 as the lateral law has it


def test_small_creepages_give_kalkers_linear_forces():
    f11, f22, f23 = creep_coefficients(CONTACT, N)
    assert f22 == creep_stiffness(CONTACT, N)
    patch = contact_patch(CONTACT, N)
    G = CONTACT.shear_modulus
    c = _kernel.kalker_coefficients(kalker_table(), patch.a / patch.b, CONTACT.poisson_ratio)
    assert (f11, f23) == pytest.approx((G * patch.a * patch.b * c[0], G * (patch.a * patch.b) ** 1.5 * c[2]),
                                       rel=1e-14)
    xi, eta, phi = 2e-7, -3e-7, 4e-6
    fx, fy = creep_forces(xi, eta, phi, CONTACT, N, FRICTION)
    assert fx == pytest.approx(-f11 * xi, rel=1e-4)
    assert fy == pytest.approx(-(f22 * eta + f23 * phi), rel=1e-4)


def test_large_creepage_saturates_at_the_falling_friction():
    xi, eta = 0.03, 0.04
    fx, fy = creep_forces(xi, eta, 0.5, CONTACT, N, FRICTION)
    r = math.hypot(xi, eta)
    mu_sat = FRICTION.mu0 * (1 - FRICTION.lam * math.exp(-FRICTION.kappa / r))
    assert math.hypot(fx, fy) == pytest.approx(mu_sat * N, rel=1e-12)
    f11, f22, f23 = creep_coefficients(CONTACT, N)
    d = np.array([-f11 * xi, -f22 * eta - f23 * 0.5])      # along Kalker's force
    assert d[0] * fy - d[1] * fx == pytest.approx(0.0, abs=1e-9 * N * np.linalg.norm(d))
    assert np.dot(d, [fx, fy]) > 0


@pytest.mark.parametrize("eta", [0.011, -0.004, 1e-5, 0.2, 0.0])
def test_pure_lateral_creepage_is_the_lateral_law_bit_for_bit(eta):
    fx, fy = creep_forces(0.0, eta, 0.0, CONTACT, N, FRICTION)
    mu, _ = friction_law(eta, creep_stiffness(CONTACT, N), N, FRICTION)
    assert fx == 0.0 and fy == -N * mu


@pytest.mark.parametrize("args, needle", [((float("nan"), 0.01), "xi = nan is not a finite number"),
                                          ((0.0, 0.01, float("inf")), "phi = inf is not a finite number")])
def test_bad_creepage_is_named(args, needle):
    with pytest.raises(ValidationError, match=needle):
        creep_forces(*args)
    with pytest.raises(ValidationError, match="normal_load = -1"):
        creep_forces(0.0, 0.01, normal_load=-1.0)
