"""The axisymmetric BEM (wheel/bem.py) and each mode's radiation from the wheel's own shape
(wheel/radiation.py), against independent solutions:

- the sphere: a surface velocity P_l^n(cos theta) cos n phi radiates with the exact efficiency
  Re(-i h_l(ka) / h_l'(ka)) (spherical Hankel functions of the second kind, e^{iwt}), every l, n, ka;
- CHIEF: at ka = pi (the sphere's first interior Dirichlet resonance) the surface equation alone
  fails and the interior points mend it;
- the thin rigid disc oscillating broadside at low ka: a dipole whose strength is Lamb's added
  mass (8/3) rho a^3 (Lamb, Hydrodynamics, art. 102), W = rho c k^4 D^2 U^2 / (24 pi) with
  D = (8/3) a^3 (the oscillating sphere's D = 2 pi a^3 gives its (ka)^4/4 efficiency): the body the
  ring-source superposition could not carry (docs/sweep_and_radiation.md).
"""
import math

import numpy as np
import pytest
from scipy.special import lpmv, spherical_jn, spherical_yn

from squeal_model.wheel.bem import panels_of_polygon, radiation

RHO, C = 1.21, 343.0


def _sphere_exact(l, ka):
    h = spherical_jn(l, ka) - 1j * spherical_yn(l, ka)
    hp = spherical_jn(l, ka, True) - 1j * spherical_yn(l, ka, True)
    return float((-1j * h / hp).real)


def _sphere(npts=61, a=1.0):
    th = np.linspace(math.pi, 0.0, npts)           # z_min to z_max through r > 0 (body on the left)
    return a * np.sin(th), a * np.cos(th)


CHIEF = np.array([[0.3, 0.2, 0.5], [0.1, -0.4, 0.0]])


@pytest.mark.parametrize("l,n", [(0, 0), (1, 0), (1, 1), (2, 2), (3, 1)])
@pytest.mark.parametrize("ka", [0.5, 2.0, math.pi, 5.0])
def test_sphere_every_harmonic(l, n, ka):
    r, z = _sphere()
    p = panels_of_polygon(r, z, size=1.0, closed=False)     # the polygon's 60 edges
    v = lpmv(n, l, p.z / np.hypot(p.r, p.z))
    res = radiation(p, ka * C / (2 * math.pi), n, v, chief=CHIEF, air_density=RHO, sound_speed=C)
    exact = _sphere_exact(l, ka)
    # constant elements on 60 panels (3 degrees): an O(h^2) error, larger for a higher l (1.2e-3 for
    # l = 3 at ka = 2); its fall with h is the next test
    assert abs(res.efficiency - exact) <= 2e-3 * exact + 1e-7
    assert res.power_w > 0


def test_sphere_error_falls_with_the_panel_size():
    """Constant elements: the error of the (2, 2) harmonic at ka = 2 falls about fourfold per halving."""
    exact = _sphere_exact(2, 2.0)
    err = []
    for npts in (31, 61, 121):
        r, z = _sphere(npts)
        p = panels_of_polygon(r, z, size=1.0, closed=False)
        v = lpmv(2, 2, p.z / np.hypot(p.r, p.z))
        err.append(abs(radiation(p, 2.0 * C / (2 * math.pi), 2, v, chief=CHIEF).efficiency - exact))
    assert err[1] < err[0] / 2.5 and err[2] < err[1] / 2.5


def test_chief_points_remove_the_interior_resonance():
    r, z = _sphere()
    p = panels_of_polygon(r, z, size=1.0, closed=False)
    f = math.pi * C / (2 * math.pi)
    v = np.ones(len(p))
    exact = _sphere_exact(0, math.pi)
    alone = radiation(p, f, 0, v).efficiency
    mended = radiation(p, f, 0, v, chief=CHIEF).efficiency
    assert abs(alone - exact) > 0.1 * exact
    assert abs(mended - exact) < 1e-3 * exact


def test_thin_disc_is_lambs_dipole():
    """Power of a disc of thickness t oscillating axially at ka = 0.05, over Lamb's thin-disc dipole:
    the excess is O(t / a) (the disc's volume and edges), halving with t, and the extrapolation to
    t = 0 is Lamb's value."""
    a, ka = 1.0, 0.05
    k = ka / a
    w0 = RHO * C * k ** 4 * (8.0 / 3.0 * a ** 3) ** 2 / (24 * math.pi)
    ratio = []
    for t in (0.02, 0.01):
        p = panels_of_polygon([0.0, a, a, 0.0], [-t / 2, -t / 2, t / 2, t / 2], t, closed=False)
        ratio.append(radiation(p, ka * C / (2 * math.pi), 0, p.nz.copy()).power_w / w0)
    excess = [x - 1.0 for x in ratio]
    assert 0.4 < excess[1] / excess[0] < 0.6
    assert abs(2 * ratio[1] - ratio[0] - 1.0) < 0.02


def test_bad_velocity_shape_is_refused():
    r, z = _sphere(11)
    p = panels_of_polygon(r, z, size=1.0, closed=False)
    with pytest.raises(ValueError, match="one per panel"):
        radiation(p, 100.0, 0, np.ones(3))


# -- the base's radiation_area_m2 column: reader, radiation model, FMU monitor --------------------

from squeal_model import ModalBase, ValidationError, default_base, simulate   # noqa: E402
from squeal_model.physics.radiation import (ModalRadiation, RadiationParameters, a_weighting_db,  # noqa: E402
                                            sound_power_level_from_signal)


def _one_mode(area):
    return ModalBase(numbers=[1], names=["0L3"], frequency_hz=[1000.0], damping_ratio=[1e-4], modal_mass=[2.0],
                     phi=[0.05], radiation_area=None if area is None else [area])


def test_a_mode_with_its_own_radiation_radiates_rho_c_a():
    """One mode with A = 3e-3 m^2, contact velocity V cos(2 pi f_i t): q_dot = u_dot / Phi, so
    W = rho0 c0 A <q_dot^2> = rho0 c0 A V^2 / (2 Phi^2), whatever the formula would say."""
    A, V, phi, fs, n = 3e-3, 0.02, 0.05, 100_000.0, 4000
    ud = V * np.cos(2 * np.pi * 1000.0 * np.arange(n) / fs)
    w = RHO * C * A * V ** 2 / (2 * phi ** 2)
    got = sound_power_level_from_signal(ud, fs, base=_one_mode(A), weighting="Z")
    assert got == pytest.approx(10 * math.log10(w / 1e-12), abs=0.01)
    lwa = sound_power_level_from_signal(ud, fs, base=_one_mode(A))
    assert lwa - got == pytest.approx(float(a_weighting_db(1000.0)), abs=0.01)
    sp = ModalRadiation(_one_mode(A)).from_contact_velocity(ud, 1 / fs)
    assert sp.level_db == pytest.approx(got, abs=0.01)
    # the formula's level is another one: the column is what counts
    assert abs(sound_power_level_from_signal(ud, fs, base=_one_mode(None), weighting="Z") - got) > 1.0


def test_the_column_reads_back_and_bad_values_are_named():
    base = _one_mode(3e-3)
    back = ModalBase.from_csv_text(base.to_csv_text())
    assert np.array_equal(back.radiation_area, base.radiation_area)
    assert ModalBase.from_csv_text(_one_mode(None).to_csv_text()).radiation_area is None
    head = "mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi,radiation_area_m2\n"
    for cell, msg in (("-1", r"radiation_area_m2 = -1 is outside the allowed range \[0, 1e6\] m\^2"),
                      ("abc", "radiation_area_m2 = 'abc' is not a number")):
        with pytest.raises(ValidationError, match=msg):
            ModalBase.from_csv_text(head + f"1,0L3,1000,1e-4,2,0.05,{cell}\n")
    with pytest.raises(ValidationError, match="radiation_area of mode 0L3"):
        _one_mode(float("nan")).validate()


def test_the_fmu_monitor_takes_the_column(fmus, tmp_path):
    """The default base with a radiation_area 10 x its formula level at f_i for every mode: the
    FMU's sound_power_level of the 0L2 cycle rises by 10 dB (the monitor's weights scale line by
    line), and agrees with the library's estimate of the same base."""
    from fmpy import simulate_fmu
    from fmu_helpers import fmu_settings
    base = default_base()
    params = RadiationParameters.for_base(base)
    model = ModalRadiation(base, params)
    sig = np.array([model.sigma([f])[0, i] for i, f in enumerate(base.frequency_hz)])
    area = 10.0 * params.area * sig * model.g
    import dataclasses
    own = dataclasses.replace(base, radiation_area=area)
    path = tmp_path / "own_radiation.csv"
    own.to_csv(path)
    levels = {}
    for label, start in (("table", {}), ("own", {"modal_base_file": str(path)})):
        r = simulate_fmu(str(fmus["fmi2"]), start_values={"initial_condition": "0L2", **start}, stop_time=0.6,
                         output_interval=1e-3, output=["sound_power_level"])
        assert len(r) == 601
        levels[label] = float(r["sound_power_level"][-1])
    assert levels["own"] - levels["table"] == pytest.approx(10.0, abs=1e-6)
    dt = fmu_settings().dt
    lib = simulate("0L2", own, settings=fmu_settings(duration=0.6, output_interval=dt))
    ref = sound_power_level_from_signal(lib.ud[-int(round(0.05 / dt)):], 1.0 / dt, base=lib.base, weighting="Z")
    assert levels["own"] == pytest.approx(ref, abs=0.2)


@pytest.fixture(scope="module")
def generic_modes():
    from squeal_model.wheel.generic import generic_profile
    from squeal_model.wheel.modes import wheel_modes
    return wheel_modes(generic_profile())


def test_wheel_modes_radiate_as_the_field_finds(generic_modes):
    """The generic wheel's modes by the BEM: torsion (0C0, circumferential only) radiates nothing; the
    efficiencies converge with the panel size; above 1.5 kHz the axial modes radiate with
    sigma ~ 1 (0.7-1.7: Thompson and Jones's finding for wheels, JSV 2002), the low ones far less."""
    from squeal_model.wheel.radiation import mode_radiation
    names = ["0L1", "0L2", "0C0", "0L4", "1L2", "0R3", "0L6"]
    r = mode_radiation(generic_modes, which=names)
    fine = mode_radiation(generic_modes, which=names, max_panel=0.01)
    sig = dict(zip(r.names, r.efficiency))
    assert r.radiation_area[names.index("0C0")] < 1e-12 * r.radiation_area.max()
    for nm in ("0L1", "0L2", "0L4", "1L2", "0R3", "0L6"):
        k = names.index(nm)
        assert fine.efficiency[k] == pytest.approx(r.efficiency[k], rel=0.03)
    for nm in ("0L4", "1L2", "0L6"):
        assert 0.7 < sig[nm] < 1.7
    assert sig["0L1"] < 0.1 and sig["0L2"] < 0.3


def test_wheel_command_writes_the_column(tmp_path):
    from squeal_model.cli import main
    out = tmp_path / "b.csv"
    main(["wheel", "--generic", "--fmax", "2000", "--harmonics", "0:4", "--out", str(out)])
    b = ModalBase.from_csv(out)
    assert b.radiation_area is not None and np.all(b.radiation_area >= 0)
    assert "radiation_area_m2:" in b.description
    main(["wheel", "--generic", "--fmax", "2000", "--harmonics", "0:4", "--radiation", "formula",
          "--out", str(out)])
    assert ModalBase.from_csv(out).radiation_area is None
