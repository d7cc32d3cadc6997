"""The coupled normal and lateral contact (issue 28, the linear part): the Hertz spring against
closed forms, the two-mode flutter boundary against its closed form (docs/mode_coupling.md), the
onset and frequency against a nonlinear time integration (tests/naive_coupled.py), the naming
of the mechanism, the lateral-only limit against the paper's stability analysis, bad input."""
import json
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from squeal_model.parameters import ContactParameters, ModelParameters, ValidationError
from squeal_model.physics.contact import hertz_semi_axes, normal_contact
from squeal_model.physics.modal import ModalBase, default_base
from squeal_model.physics.mode_coupling import coupled_stability, contact_directions
from squeal_model.physics.stability import stability

import naive_coupled

A_AX, R_RAD = 0.1, 0.08          # the axial mode's lateral and the radial mode's normal shape [kg^-1/2]


def two_modes(f_radial=2070.0, zeta=0.0):
    return ModalBase(numbers=[1, 2], names=["A", "R"], frequency_hz=[2000.0, f_radial], damping_ratio=[zeta, zeta],
                     modal_mass=[1.0, 1.0], phi=[A_AX, 0.0], phi_normal=[0.0, R_RAD])


FLANGE = ModelParameters().replace(lam=0.0, mu0=0.5, angle_of_attack=-0.011)   # constant (saturated) friction


def closed_form(beta, f_radial, mu, k):
    """The undamped two-mode eigenvalues with lambda^2 = -s, s the eigenvalues of
    K = diag(w^2) + k (n + mu t) n^T (docs/mode_coupling.md): (growth [1/s], frequency [Hz], D)."""
    t = np.array([A_AX * math.cos(beta), R_RAD * math.sin(beta)])
    n = np.array([-A_AX * math.sin(beta), R_RAD * math.cos(beta)])
    w2 = (2 * math.pi * np.array([2000.0, f_radial])) ** 2
    k11 = w2[0] + k * (n[0] + mu * t[0]) * n[0]
    k22 = w2[1] + k * (n[1] + mu * t[1]) * n[1]
    k12 = k * (n[0] + mu * t[0]) * n[1]
    k21 = k * (n[1] + mu * t[1]) * n[0]
    disc = (0.5 * (k11 - k22)) ** 2 + k12 * k21
    s = 0.5 * (k11 + k22) + np.sqrt(complex(disc))
    root = np.sqrt(s)
    return abs(root.imag), root.real / (2 * math.pi), disc


def test_hertz_normal_circle_closed_form():
    c = ContactParameters(wheel_radius=0.4, rail_radius=0.4)
    n0 = 60e3
    e_star = c.youngs_modulus / (2 * (1 - c.poisson_ratio ** 2))
    delta = (9 * n0 ** 2 / (16 * e_star ** 2 * 0.4)) ** (1 / 3)      # sphere radius R on a plane: R_e = R
    d, k = normal_contact(c, n0)
    assert d == pytest.approx(delta, rel=1e-12)
    assert k == pytest.approx(1.5 * n0 / delta, rel=1e-12)


def test_hertz_normal_ellipse_against_boussinesq():
    """delta = the centre's displacement under the Hertz pressure, integrated numerically."""
    c = ContactParameters()
    n0 = 51e3
    a, b = hertz_semi_axes(c, n0)
    e_star = c.youngs_modulus / (2 * (1 - c.poisson_ratio ** 2))
    p0 = 3 * n0 / (2 * math.pi * a * b)
    # u(0) = 1/(pi E*) int p / rho dA; the radial integral of sqrt(1 - rho^2 g) is (pi/4) / sqrt(g)
    ang = quad(lambda th: 1 / math.sqrt(math.cos(th) ** 2 / a ** 2 + math.sin(th) ** 2 / b ** 2), 0, 2 * math.pi,
               epsabs=0, epsrel=1e-13)[0]
    delta = p0 / (math.pi * e_star) * math.pi / 4 * ang
    d, k = normal_contact(c, n0)
    assert d == pytest.approx(delta, rel=1e-9)
    h = 1e-3 * n0        # k_n = dN/ddelta of the core's own delta(N)
    assert k == pytest.approx(2 * h / (normal_contact(c, n0 + h)[0] - normal_contact(c, n0 - h)[0]), rel=1e-6)


@pytest.mark.parametrize("beta", [0.0, 0.6, 1.15, 1.25, 1.35, 1.45, -1.25])
def test_two_modes_against_the_closed_form(beta):
    b = two_modes()
    r = coupled_stability(b, FLANGE, contact_angle=beta)
    assert r.g == 0.0 and r.h == pytest.approx(-0.5, rel=1e-9)      # saturated: F = mu0 N, the sign of alpha
    growth, freq, disc = closed_form(beta, 2070.0, r.h, r.normal_stiffness)
    assert r.growth_rate.max() == pytest.approx(growth, rel=1e-6, abs=1e-6)
    if disc < 0:       # a merged pair: one frequency, one growing and one decaying member
        assert np.allclose(r.frequency_hz, freq, rtol=1e-9) and r.unstable.sum() == 1
        i = int(np.flatnonzero(r.unstable)[0])
        assert r.mechanism[i] == "mode coupling" and r.partner[i] == "AR"[1 - i]
    else:
        assert not r.unstable.any()


def test_no_mode_coupling_at_zero_contact_angle_and_the_boundary():
    """beta = 0: K12 K21 = 0, no flutter whatever the friction; the closed-form boundary D = 0
    (found by root finding) separates stable and unstable in the eigenvalue analysis."""
    b = two_modes()
    for mu0 in (0.1, 0.5, 0.9):
        p = FLANGE.replace(mu0=mu0)
        assert not coupled_stability(b, p, contact_angle=0.0).unstable.any()
    k = normal_contact(FLANGE.contact, FLANGE.operating.normal_load)[1]
    edge = brentq(lambda x: closed_form(x, 2070.0, -0.5, k)[2], 1.0, 1.2, xtol=1e-14)
    assert not coupled_stability(b, FLANGE, contact_angle=edge - 1e-4).unstable.any()
    assert coupled_stability(b, FLANGE, contact_angle=edge + 1e-4).unstable.any()


def test_onset_and_frequency_by_time_integration():
    """The nonlinear equations (Hertz spring, mu0 N) integrated by scipy: growth and frequency of
    the merged pair as the eigenvalues say; a stable angle does not grow."""
    b = two_modes()
    beta = 1.3
    r = coupled_stability(b, FLANGE, contact_angle=beta)
    pt, pn = contact_directions(b, beta)
    d0 = normal_contact(FLANGE.contact, 51e3)[0]
    t, u, force = naive_coupled.integrate(b.frequency_hz, b.damping_ratio, pt, pn, -0.5, 51e3, d0, 0.08)
    growth, freq = naive_coupled.growth_and_frequency(t, u)
    assert growth == pytest.approx(r.growth_rate.max(), rel=0.02)
    assert freq == pytest.approx(r.frequency_hz[0], rel=2e-4)
    assert force.min() > 0                          # still in contact: the linear regime
    t, u, _ = naive_coupled.integrate(b.frequency_hz, b.damping_ratio, *contact_directions(b, 0.6), -0.5, 51e3, d0,
                                      0.04)
    assert np.abs(u[len(u) // 2:]).max() < 3 * np.abs(u[:len(u) // 10]).max()


def test_falling_friction_is_named_and_matches_its_damping():
    """A lateral mode alone: xi_eq = xi + g phi^2 / (2 w m) crosses zero: 'falling friction'."""
    b = ModalBase(numbers=[1], names=["L"], frequency_hz=[400.0], damping_ratio=[1e-4], modal_mass=[1.0], phi=[0.1],
                  phi_normal=[0.0])
    p = ModelParameters()
    r = coupled_stability(b, p)
    w = 2 * math.pi * 400.0
    sigma = -(2 * 1e-4 * w + r.g * 0.01) / 2
    assert r.growth_rate[0] == pytest.approx(sigma, rel=1e-9)
    assert r.mechanism == ("falling friction",) and r.partner == ("",)


def test_lateral_only_equals_the_papers_stability():
    base = default_base()
    p = ModelParameters()
    ref = stability(base, p)
    for b in (base, ModalBase(numbers=base.numbers, names=base.names, frequency_hz=base.frequency_hz,
                              damping_ratio=base.damping_ratio, modal_mass=base.modal_mass, phi=base.phi,
                              phi_normal=np.zeros(base.n_modes))):
        r = coupled_stability(b, p)
        np.testing.assert_allclose(np.sort_complex(r.eigenvalues), np.sort_complex(ref.eigenvalues), rtol=1e-9,
                                   atol=1e-9)
        assert r.unstable_modes == ref.unstable_modes
        assert all(m == "falling friction" for m in r.mechanism if m)


def test_phi_normal_round_trip_and_reader_errors(tmp_path):
    b = two_modes()
    again = ModalBase.from_csv_text(b.to_csv_text())
    assert np.array_equal(again.phi_normal, b.phi_normal)
    assert ModalBase.from_csv_text(default_base().to_csv_text()).phi_normal is None
    bad = b.to_csv_text().replace(",0.08", ",nan").replace("0.08\n", "abc\n")
    with pytest.raises(ValidationError) as exc:
        ModalBase.from_csv_text(bad, "w.csv")
    assert "phi_normal" in str(exc.value) and "w.csv" in str(exc.value)


def test_bad_input_names_it():
    b = two_modes()
    with pytest.raises(ValidationError, match=r"contact_angle = 2\.0 rad is outside"):
        coupled_stability(b, FLANGE, contact_angle=2.0)
    with pytest.raises(ValidationError, match="no phi_normal column"):
        coupled_stability(default_base(), contact_angle=0.3)
    with pytest.raises(ValidationError, match=r"normal_stiffness = -1\.0 N/m"):
        coupled_stability(b, FLANGE, normal_stiffness=-1.0)
    with pytest.raises(ValidationError, match="phi_normal has 1 entries"):
        ModalBase(numbers=[1, 2], names=["A", "R"], frequency_hz=[1.0, 2.0], damping_ratio=[0, 0],
                  modal_mass=[1, 1], phi=[0.1, 0.0], phi_normal=[0.0])


def test_cli(capsys, tmp_path):
    from squeal_model.cli import main
    path = tmp_path / "two.csv"
    two_modes().to_csv(path)
    assert main(["stability", "--base", str(path), "--contact-angle", "1.3", "--lam", "0", "--mu0", "0.5",
                 "--angle-of-attack", "-0.011", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert sorted(m["mechanism"] for m in d["modes"]) == ["", "mode coupling"]
    assert main(["stability", "--base", "fe-generic", "--normal-contact"]) == 0
    assert "falling friction" in capsys.readouterr().out
    assert main(["stability", "--contact-angle", "0.3"]) == 2
    assert "no phi_normal column" in capsys.readouterr().err


def test_coupled_map_over_the_contact_angle_is_the_closed_forms_flutter_region():
    from squeal_model.studies.coupled_map import coupled_map
    b = two_modes()
    betas = np.linspace(-1.5, 1.5, 61)
    m = coupled_map(b, FLANGE, x=betas, y=[-0.011], x_name="contact_angle", y_name="angle_of_attack")
    k = normal_contact(FLANGE.contact, 51e3)[1]
    expected = np.array([closed_form(x, 2070.0, -0.5, k)[2] < 0 for x in betas])
    assert expected.sum() >= 5 and np.array_equal(m.unstable[0], expected)
    assert set(m.mechanism[0][expected]) == {1}                  # MECHANISMS[1]: mode coupling
    assert m.contact_angle is None and m.counts() == {"mode coupling": int(expected.sum())}


def test_coupled_map_of_a_lateral_base_is_the_papers_map():
    """No phi_normal: the coupled map's unstable set over (alpha, V) is the lateral map's
    (squeal_map.py, the rank-one path), every point named falling friction."""
    from squeal_model.studies.coupled_map import coupled_map
    from squeal_model.studies.squeal_map import squeal_map
    base = default_base()
    x, y = np.linspace(0.002, 0.03, 8), np.linspace(2.0, 30.0, 5)
    a, b = coupled_map(base, ModelParameters(), x, y), squeal_map(base, ModelParameters(), x, y)
    assert a.unstable.any() and np.array_equal(a.unstable, b.unstable)
    assert set(a.mechanism[a.unstable]) == {0}
    np.testing.assert_allclose(a.growth_rate, b.growth_rate, rtol=1e-7, atol=1e-9)


def test_map_cli_with_the_contact_angle(capsys, tmp_path):
    from squeal_model.cli import main
    path = tmp_path / "two.csv"
    two_modes().to_csv(path)
    assert main(["map", "--base", str(path), "--contact-angle=1.0:1.5:6", "--alpha=-0.011", "--speed", "5:10:2",
                 "--mu0", "0.5", "--lam", "0", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert (d["x_name"], d["y_name"]) == ("speed", "contact_angle") and len(d["unstable"]) == 6
    assert any(row[0] for row in d["unstable"])
    assert main(["map", "--normal-contact", "--nonlinear"]) == 2
    assert "needs a base with a phi_normal column" in capsys.readouterr().err
    assert main(["map", "--base", str(path), "--contact-angle=2:3:4"]) == 2
    assert "outside the allowed range (-pi/2, pi/2)" in capsys.readouterr().err
    assert main(["map", "--base", "fe-generic", "--normal-contact", "--contact-position=-0.04:0.02:4", "--alpha",
                 "0.005:0.03:3", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert (d["x_name"], d["y_name"]) == ("angle_of_attack", "contact_position") and len(d["unstable"]) == 4
    assert main(["map", "--contact-position=-0.01:0.01:3"]) == 2
    assert "needs the coupled contact" in capsys.readouterr().err
    assert main(["map", "--contact-position", "0.01", "--nonlinear"]) == 2
    assert "nominal contact point" in capsys.readouterr().err



def test_phi_normal_table_reader_and_interpolation():
    text = ("mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi,phi_normal,phi@-0.01,phi@0.01,phi_normal@-0.01,"
            "phi_normal@0.01\n2,B,200,0.001,1,0.2,0.02,0.19,0.21,0.01,0.03\n1,A,100,0.001,1,0.1,0.05,0.09,0.11,0.04,0.06\n")
    b = ModalBase.from_csv_text(text, "t.csv")
    assert b.names == ("A", "B") and b.phi_normal_table.tolist() == [[0.04, 0.06], [0.01, 0.03]]   # sorted rows
    assert b.at_contact_position(0.005).phi_normal == pytest.approx([0.055, 0.025], rel=1e-14)
    assert np.array_equal(ModalBase.from_csv_text(b.to_csv_text()).phi_normal_table, b.phi_normal_table)
    for bad, needle in ((text.replace("phi_normal@0.01", "phi_normal@0.02"), "not at the 2 phi@Y positions"),
                        (text.replace(",phi_normal,", ",phi_x,"), "without a phi_normal column"),
                        (text.replace("0.03\n", "abc\n"), "phi_normal@ value 'abc'")):
        with pytest.raises(ValidationError, match=needle):
            ModalBase.from_csv_text(bad, "t.csv")


def test_the_coupled_analysis_moves_with_the_contact_position():
    """At y, the analysis of the base is that of a base built by hand with phi and phi_normal
    interpolated there; a base with phi_normal at y = 0 only is refused elsewhere."""
    from squeal_model.wheel.generic_base import generic_base
    base = generic_base()
    y = 0.0125
    p = ModelParameters.for_base(base).replace(contact_position=y)
    r = coupled_stability(base, p, contact_angle=0.4)
    pos = base.phi_table_positions
    hand = ModalBase(numbers=base.numbers, names=base.names, frequency_hz=base.frequency_hz,
                     damping_ratio=base.damping_ratio, modal_mass=base.modal_mass,
                     phi=[np.interp(y, pos, row) for row in base.phi_table],
                     phi_normal=[np.interp(y, pos, row) for row in base.phi_normal_table], description=base.description)
    ref = coupled_stability(hand, p.replace(contact_position=0.0), contact_angle=0.4)
    np.testing.assert_allclose(np.sort_complex(r.eigenvalues), np.sort_complex(ref.eigenvalues), rtol=1e-9,
                               atol=1e-9)
    elastic = [i for i, n in enumerate(base.names) if not n.startswith("WS")]    # WS1-WS3: one degenerate 10 Hz
    assert [r.mechanism[i] for i in elastic] == [ref.mechanism[i] for i in elastic]
    lone = ModalBase(numbers=[1, 2], names=["A", "R"], frequency_hz=[2000.0, 2070.0], damping_ratio=[0, 0],
                     modal_mass=[1, 1], phi=[0.1, 0.0], phi_normal=[0.0, 0.08], phi_table_positions=[-0.01, 0.01],
                     phi_table=[[0.1, 0.1], [0.0, 0.0]])
    with pytest.raises(ValidationError, match="phi_normal at the nominal contact point only"):
        coupled_stability(lone, FLANGE.replace(contact_position=0.005))
    from squeal_model.studies.coupled_map import coupled_map
    m = coupled_map(base, ModelParameters.for_base(base), x=[-0.02, 0.0, 0.02], y=[0.011], x_name="contact_position",
                    y_name="angle_of_attack", contact_angle=0.4)
    one = coupled_stability(base, ModelParameters.for_base(base).replace(contact_position=0.02), contact_angle=0.4)
    assert m.growth_rate[0, 2] == one.growth_rate.max()
