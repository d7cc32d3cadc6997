"""Mode names of the FE wheel (squeal_model/wheel/classify.py): families from the whole section's
kinetic energy by component, nodal circles ranked within a family and harmonic (issue 27).

Independent numbers: on the straight-web generic wheel, the circles of every axial mode below
4 kHz against the sign changes of its axial displacement along the section's mid-line (the
count the classifier no longer uses); the classic order of a monobloc wheel's modes (one-circle
axial modes 1L0 ... 1L2 between 0L3 and 0R2; Thompson, Railway Noise and Vibration, ch. 5).
"""
import numpy as np
import pytest

import wheel920
from squeal_model.wheel import FESettings, generic_profile, wheel_modes
from squeal_model.wheel.classify import count_sign_changes


@pytest.fixture(scope="module")
def generic():
    return wheel_modes(generic_profile(), settings=FESettings(max_harmonic=8, fmax=7000.0))


@pytest.fixture(scope="module")
def curved():
    return wheel_modes(wheel920.profile(), settings=FESettings(max_harmonic=8, fmax=7000.0))


def test_straight_web_circles_are_the_sign_changes_along_the_web(generic):
    line = generic.profile.midline(120)
    along = generic.evaluate(line.T)           # (3, npts, m): U, W, V along the mid-line
    checked = 0
    for k in range(generic.n_modes):
        if generic.family[k] == "L" and generic.frequency_hz[k] < 4000.0:
            assert count_sign_changes(along[1, :, k]) == generic.circles[k], generic.names[k]
            checked += 1
    assert checked >= 15


def test_the_generic_wheel_has_the_classic_order(generic):
    f = dict(zip(generic.names, generic.frequency_hz))
    assert f["0L3"] < f["1L0"] < f["1L1"] < f["1L2"] < f["0R2"] < f["0R3"]
    assert 2000 < f["0R2"] < 2600   # a 860 mm wheel's first radial ovalling mode
    for n in range(2, 9):           # the paper's axial modes keep their names
        assert f"0L{n}" in generic.names


@pytest.mark.parametrize("which", ["generic", "curved"])
def test_names_are_unique_and_circles_rise_with_frequency_in_each_family(which, request):
    m = request.getfixturevalue(which)
    assert len(set(m.names)) == m.n_modes and not [n for n in m.names if "_" in n]
    for fam in ("L", "R", "C"):
        for n in set(m.harmonic.tolist()):
            sel = [k for k in range(m.n_modes) if m.family[k] == fam and m.harmonic[k] == n]
            f = m.frequency_hz[sel]
            assert np.all(np.diff(f) > 0)
            assert [int(m.circles[k]) for k in sel] == list(range(len(sel)))
    # the curved web's first radial mode of each harmonic is 0Rn, below 0R(n+1) (before: 2R2, 2R3,
    # and 0R2 at 6.7 kHz)
    f = dict(zip(m.names, m.frequency_hz))
    assert f["0R2"] < f["0R3"] < f["0R4"] < 4000.0


@pytest.mark.parametrize("which", ["generic", "curved"])
def test_named_modes_are_calculix_3d_modes(which, request, tmp_path):
    """The straight-web generic wheel and the 920 mm curved-web wheel against CalculiX: each one's
    section mesh revolved into C3D15 wedges (tests/ccx_wheel.py), clamped at the bore. Every named
    axisymmetric mode below the 3-D model's highest frequency has a 3-D mode within 3 % of its
    frequency whose shape lies in the span of its cos / sin members with MAC >= 0.9, and no two names
    take the same 3-D mode."""
    import subprocess

    from ccx_ring import read_frequencies, read_mode_shapes
    from ccx_wheel import axisymmetric_fields, section_fields, subspace_mac, write_wheel_inp
    from squeal_model.wheel.mesh import mesh_profile
    from tools import require
    ccx = require("ccx")
    m = request.getfixturevalue(which)
    prof = m.profile
    coords = write_wheel_inp(tmp_path / "wheel.inp", mesh_profile(prof, 0.04), 20, 2.1e11, 0.3, 7800.0, 28, prof.r_min)
    subprocess.run([ccx, "-i", "wheel"], cwd=tmp_path, check=True, capture_output=True, timeout=900,
                   env={"OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"})
    f3 = read_frequencies(tmp_path / "wheel.dat")
    ids = sorted(coords)
    shapes = [np.array([s[i] for i in ids]) for s in read_mode_shapes(tmp_path / "wheel.frd")]
    assert len(f3) == len(shapes) == 28
    taken, named = set(), 0
    section = section_fields(m, coords, ids)   # every mode at the nodes' (r, z), located once
    for k in range(m.n_modes):
        if m.frequency_hz[k] > 0.97 * f3[-1]:
            continue
        members = axisymmetric_fields(m, k, coords, ids, section)
        near = [j for j in range(len(f3)) if abs(f3[j] / m.frequency_hz[k] - 1) < 0.03]
        macs = {j: subspace_mac(shapes[j], members) for j in near}
        j = max(macs, key=macs.get)
        assert macs[j] >= 0.9, (m.names[k], m.frequency_hz[k], macs)
        pair = {j} if m.harmonic[k] == 0 else {q for q in near if macs[q] >= 0.9}
        assert not pair & taken, m.names[k]
        taken |= pair
        named += 1
    assert named >= 12
