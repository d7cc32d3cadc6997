"""The axisymmetric FE wheel against plate theory and under mesh refinement.

1. A thin annular disc (a = 0.1 m, b = 0.5 m, h = 5 mm: h/b = 1/100), clamped at the bore,
   free at the rim: its axial modes with 0 and 1 nodal circles, n = 0 ... 6, against the exact
   Kirchhoff solution (tests/naive_kirchhoff.py), within 1 %. 3-D elasticity and Kirchhoff
   theory differ by the shear / rotary-inertia term O((h/R)^2), about 1e-4 .. 1e-3 here (the
   largest for n = 6 with a nodal circle, whose radial wavelength is the shortest), and by the
   clamped edge's boundary layer of width ~h: together well under the 1 % tolerance.
2. The observed order of convergence of the quadratic elements: three nested meshes of a thick
   disc (h/b = 1/10, free bore: no clamped corner singularity), the Richardson rate
   log2(|f_h - f_h/2| / |f_h/2 - f_h/4|) of its axial modes. Quadratic elements converge in
   frequency like h^4 for smooth solutions (linear ones like h^2); the section's right-angle
   traction-free corners (displacement ~ rho^1.54) bring the asymptotic rate to about 3.1..4,
   so the test asks for > 3, which linear elements cannot give. On the thin clamped disc itself
   the observed rate is 1.3 ... 2 (structured meshes 20x2 ... 160x16, measured): the clamped edge's
   corners are stress singularities (rho^-0.29, eigenvalue error ~ h^1.4) and its boundary layer
   (width h) is resolved only by the finest meshes; its converged 3-D frequencies lie 0 ... 0.38 %
   below Kirchhoff's (largest for n = 6 with one nodal circle), the 3-D / plate-theory difference.
"""
import numpy as np
import pytest

from naive_kirchhoff import annular_plate_frequencies
from squeal_model.wheel import FESettings, Profile, wheel_modes
from squeal_model.wheel.mesh import mesh_rectangle

E, NU, RHO = 2.1e11, 0.3, 7800.0
A, B = 0.1, 0.5


def _disc(h):
    return Profile([A, B, B, A], [-h / 2, -h / 2, h / 2, h / 2], tread=(-h / 2, h / 2), name="disc")


@pytest.fixture(scope="module")
def thin_disc_modes():
    h = 0.005
    mesh = mesh_rectangle(A, B, -h / 2, h / 2, 40, 4)
    from squeal_model.wheel import WheelMaterial
    return wheel_modes(_disc(h), WheelMaterial(E, NU, RHO), FESettings(max_harmonic=6, fmax=700.0), mesh=mesh)


@pytest.mark.parametrize("n", range(7))
def test_thin_disc_matches_kirchhoff(thin_disc_modes, n):
    ref = annular_plate_frequencies(n, A, B, 0.005, E, NU, RHO, count=2)
    assert len(ref) == 2
    m = thin_disc_modes
    for circles, f_ref in enumerate(ref):
        name = f"{circles}L{n}"
        assert name in m.names, f"{name} not found among {m.names}"
        f = m.frequency_hz[m.index(name)]
        assert abs(f / f_ref - 1) < 0.01, (name, f, f_ref)


def test_quadratic_convergence_rate():
    h = 0.05
    from squeal_model.wheel import WheelMaterial
    freqs = []
    for k in (1, 2, 4):
        mesh = mesh_rectangle(A, B, -h / 2, h / 2, 16 * k, 2 * k)
        m = wheel_modes(_disc(h), WheelMaterial(E, NU, RHO), FESettings(bore="free", max_harmonic=6, fmax=4000.0),
                        mesh=mesh)
        freqs.append([m.frequency_hz[m.index(f"0L{n}")] for n in (2, 3, 4, 5, 6)])
    f = np.array(freqs)
    d = np.abs(np.diff(f, axis=0))
    rate = np.log2(d[0] / d[1])
    assert np.all(d[1] < d[0])
    assert np.all(rate > 3.0), rate
