"""Rigid-body modes of a free wheel and the normalization of the 3-D modes.

With a free bore, harmonic 0 holds two rigid modes (axial translation, rotation about the
axle) and harmonic 1 two more (lateral translation and rotation about a diameter), each a
cos/sin pair in 3-D: six rigid modes, at 0 Hz to round-off (relative to the first elastic
frequency). The mass normalization is checked against the wheel's physical mass
m = rho V (Pappus, from the polygon alone): a rigid translation of amplitude c has 3-D
kinetic energy m c^2 / 2, so the mass-normalized translation has c = 1 / sqrt(m) for n = 0
(u_z = c) and for n = 1 (u_r = c cos theta, u_theta = -c sin theta, i.e. u_x = c); this holds
only with the harmonic weights 2 pi (n = 0) and pi (n >= 1) in M.
"""
import numpy as np
import pytest

from squeal_model.parameters import ValidationError
from squeal_model.wheel import FESettings, Profile, WheelMaterial, make_profile, wheel_modes

MAT = WheelMaterial()


@pytest.fixture(scope="module")
def free_ring():
    prof = Profile([0.1, 0.2, 0.2, 0.1], [-0.03, -0.03, 0.03, 0.03], name="ring")
    return wheel_modes(prof, MAT, FESettings(bore="free", max_harmonic=2, fmax=12000.0, element_size=0.012))


def test_six_rigid_modes_at_zero(free_ring):
    m = free_ring
    rigid = [k for k in range(m.n_modes) if m.family[k] == "rigid"]
    assert sorted(int(m.harmonic[k]) for k in rigid) == [0, 0, 1, 1]
    assert int(m.multiplicity[rigid].sum()) == 6
    f_el = m.frequency_hz[[k for k in range(m.n_modes) if m.family[k] != "rigid"]].min()
    assert np.all(m.frequency_hz[rigid] < 1e-5 * f_el), (m.frequency_hz[rigid], f_el)


def test_modal_mass_is_the_mass_normalization(free_ring):
    m = free_ring
    for k in range(m.n_modes):
        M = m.matrices.mass(int(m.harmonic[k]))
        assert m.vectors[:, k] @ (M @ m.vectors[:, k]) == pytest.approx(1.0, rel=1e-10)
        assert m.modal_mass[k] == pytest.approx(1.0, rel=1e-10)


@pytest.mark.parametrize("n", [0, 1])
def test_rigid_translation_normalized_by_the_physical_mass(free_ring, n):
    m = free_ring
    mass = MAT.density * m.profile.volume()
    assert mass == pytest.approx(MAT.density * np.pi * (0.2 ** 2 - 0.1 ** 2) * 0.06, rel=1e-12)
    c = 1 / np.sqrt(mass)
    idx = m.matrices.basis.split_indices()
    t = np.zeros(m.n_dofs)
    if n == 0:
        t[idx[1]] = c                       # u_z = c
    else:
        t[idx[0]], t[idx[2]] = c, -c        # u_r = c cos, u_theta = -c sin: u_x = c
    M = m.matrices.mass(n)
    assert t @ (M @ t) == pytest.approx(1.0, rel=1e-12)
    # the translation lies in the span of the computed rigid modes of that harmonic (M-projection)
    rig = [k for k in range(m.n_modes) if m.family[k] == "rigid" and m.harmonic[k] == n]
    proj = m.vectors[:, rig].T @ (M @ t)
    assert float(proj @ proj) == pytest.approx(1.0, abs=1e-8)


def test_profile_errors_name_the_problem():
    with pytest.raises(ValidationError, match="r = 0.0 m at vertex 1 is outside the allowed range"):
        Profile([0.0, 0.2, 0.2, 0.0], [0, 0, 0.1, 0.1])
    with pytest.raises(ValidationError, match="cross"):
        Profile([0.1, 0.2, 0.1, 0.2], [0, 0, 0.1, 0.1])
    with pytest.raises(ValidationError, match="at least 3"):
        Profile([0.1, 0.2], [0, 0])
    with pytest.raises(ValidationError) as e:
        WheelMaterial(youngs_modulus=-1, poisson_ratio=0.6).validate()
    assert len(e.value.problems) == 2 and "youngs_modulus = -1" in str(e.value)
    with pytest.raises(ValidationError, match="bore = 'glued'"):
        FESettings(bore="glued").validate()
    assert make_profile().rolling_radius == pytest.approx(0.43, abs=1e-12)


@pytest.mark.parametrize("quads", [False, True])
def test_vectorized_assembly_equals_the_forms(quads):
    from naive_axisym import naive_matrices
    from squeal_model.wheel.assembly import assemble
    from squeal_model.wheel.mesh import mesh_rectangle
    mesh = mesh_rectangle(0.1, 0.3, -0.02, 0.03, 5, 3, quads=quads)
    mats = assemble(mesh, 2.1e11, 0.3, 7800.0)
    for n in (0, 1, 3, 7):
        K, M = naive_matrices(mesh, n, 2.1e11, 0.3, 7800.0)
        scale_k, scale_m = abs(K).max(), abs(M).max()
        assert abs(mats.stiffness(n) - K).max() <= 1e-12 * scale_k
        assert abs(mats.mass(n) - M).max() <= 1e-12 * scale_m


def test_profile_file_errors_name_file_and_line(tmp_path):
    from squeal_model.wheel import load_profile, read_profile_text
    with pytest.raises(ValidationError, match=r"bad.csv line 3: 'x,0.1' is not two numbers"):
        read_profile_text("r,z\n0.1,0\nx,0.1\n0.2,0.1\n", source="bad.csv")
    with pytest.raises(ValidationError, match=r"line 2: 3 fields, expected 2"):
        read_profile_text("0.1,0\n0.2,0,1\n0.2,0.1\n", source="bad.csv")
    (tmp_path / "b.bin").write_bytes(b"\x00\x01")
    with pytest.raises(ValidationError, match="binary"):
        load_profile(tmp_path / "b.bin")
    p = read_profile_text("# tread_m: -0.01, 0.01\nr,z\n0.1,-0.02\n0.2,-0.02\n0.2,0.02\n0.1,0.02\n")
    assert p.tread == (-0.01, 0.01) and p.rolling_radius == pytest.approx(0.2)


def test_plots_draw_every_mode(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    prof = Profile([0.1, 0.2, 0.2, 0.1], [-0.03, -0.03, 0.03, 0.03], name="ring")
    m = wheel_modes(prof, MAT, FESettings(max_harmonic=2, fmax=9000.0, element_size=0.02))
    fig = m.plot()
    assert len(fig.axes) == min(12, m.n_modes)
    assert [ax.get_title().split()[0] for ax in fig.axes] == list(m.names[:len(fig.axes)])
    from squeal_model.wheel import wheel_base
    wb = wheel_base(m, positions=[-0.02, 0.0, 0.02], wheelset_modes=False)
    f2 = wb.plot(modes=list(wb.base.names[:3]))
    assert len(f2.axes[0].lines) == 3


def test_quadrilateral_elements_agree_with_triangles():
    """The Q2 (9-node quadrilateral) path on a gmsh-recombined mesh gives the axial modes of the
    generic wheel that the P2 default gives on the shipped base's converged mesh (0.1 %,
    bench/results_wheel.md): within 0.5 % on a coarse quad mesh."""
    from squeal_model.wheel import generic_base, generic_profile
    m = wheel_modes(generic_profile(), MAT, FESettings(max_harmonic=4, fmax=2000.0, element_size=0.02, quads=True))
    from skfem import MeshQuad
    assert isinstance(m.matrices.basis.mesh, MeshQuad)
    ref = generic_base()
    for name in ("0L2", "0L3", "0L4"):
        f_ref = ref.frequency_hz[ref.names.index(name)]
        assert m.frequency_hz[m.index(name)] == pytest.approx(f_ref, rel=0.005), name


def test_a_too_fine_mesh_is_refused_before_meshing():
    from squeal_model.wheel import generic_profile
    from squeal_model.wheel.mesh import mesh_profile
    with pytest.raises(ValidationError, match=r"element_size = 0.0003 m would make about .* elements"):
        mesh_profile(generic_profile(), 0.0003)
