"""Stiffness and mass matrices of 3-D linear elasticity for one circumferential harmonic n.

The wheel is a solid of revolution about the z axis, meshed in its (r, z) cross-section.
Its displacement is expanded in harmonics; for harmonic n (n nodal diameters) the
"cosine" member of each pair is

    u_r = U(r, z) cos n theta,   u_z = W(r, z) cos n theta,   u_theta = V(r, z) sin n theta

(its orthogonal twin, U, W ~ sin n theta and u_theta ~ -V cos n theta, has the same
matrices). With these, the six engineering strains are the amplitudes

    e_rr = dU/dr                     e_zz = dW/dz             e_tt = (U + n V) / r      (x cos n theta)
    g_rz = dU/dz + dW/dr             g_rt = dV/dr - (n U + V) / r
    g_zt = dV/dz - n W / r                                                         (x sin n theta)

and the strain energy and kinetic energy of the whole (3-D) wheel are, with the Lame
constants lambda = E nu / ((1 + nu)(1 - 2 nu)), mu = E / (2 (1 + nu)),

    2 E_s = c_n  iint [ lambda (e_rr + e_zz + e_tt)^2 + 2 mu (e_rr^2 + e_zz^2 + e_tt^2)
                        + mu (g_rz^2 + g_rt^2 + g_zt^2) ] r dr dz
    2 E_k = c_n  iint rho (U'^2 + W'^2 + V'^2) r dr dz

where c_n = int_0^2pi cos^2 n theta dtheta = pi for n >= 1 and c_0 = 2 pi. For n = 0 the
cosine member holds the axisymmetric (U, W) motion and V is the torsion (u_theta = V,
constant in theta): at n = 0 they decouple and the same expression, weighted 2 pi, is the
energy of both. Keeping c_n in K and M makes the modal mass the 3-D wheel's: a mode
normalized to x^T M x = 1 is a mass-normalized mode of the 3-D wheel, and its physical
displacement at theta = 0 is (U, W) itself.

The strains are linear in n, so K(n) = K0 + n K1 + n^2 K2 (before the factor c_n): the three
matrices are assembled once per mesh and every harmonic is a sparse sum (``HarmonicMatrices``).
M does not depend on n.

Elements: quadratic (6-node triangles, P2, or 9-node quadrilaterals, Q2) from scikit-fem,
which gives the quadrature points' coordinates in its forms (r = x[0]), so the 1/r terms and
the r dr dz weight are written as they stand and the assembly is vectorized over elements.
The integrands with 1/r are not polynomials: the quadrature order is raised (2p + 2) so that
its error stays below the discretization error. The r -> 0 axis must not be in the domain
(a wheel has a bore): the profile's check refuses r_min <= 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["HarmonicMatrices", "assemble", "harmonic_weight", "COMPONENTS"]

COMPONENTS = ("U", "W", "V")     # radial, axial, circumferential amplitudes [m]


def harmonic_weight(n: int) -> float:
    """c_n = int_0^{2 pi} cos^2(n theta) d theta [-]: 2 pi for n = 0, pi for n >= 1."""
    return 2.0 * math.pi if n == 0 else math.pi


def _strains(u, n, r):
    """The six strain amplitudes of a vector field u = (U, W, V) for harmonic n."""
    U, W, V = u[0], u[1], u[2]
    dU, dW, dV = u.grad          # each (d/dr, d/dz)
    return (dU[0], dW[1], (U + n * V) / r, dU[1] + dW[0], dV[0] - (n * U + V) / r, dV[1] - n * W / r)


@dataclass(frozen=True)
class HarmonicMatrices:
    """K(n) = c_n (K0 + n K1 + n^2 K2), M(n) = c_n M1 for a mesh and a material.

    basis: the scikit-fem basis of the 3-component quadratic field (DOF layout: skfem's
    ``ElementVector``, interleaved U, W, V per node); K0, K1, K2 [N/m], M1 [kg] sparse CSR;
    youngs_modulus [Pa], poisson_ratio [-], density [kg/m^3].
    """
    basis: object
    K0: object
    K1: object
    K2: object
    M1: object
    youngs_modulus: float
    poisson_ratio: float
    density: float

    def stiffness(self, n: int):
        """K(n) [N/m] of the 3-D wheel for harmonic n (sparse CSR)."""
        return (harmonic_weight(n) * (self.K0 + float(n) * self.K1 + float(n * n) * self.K2)).tocsr()

    def mass(self, n: int):
        """M(n) [kg] (sparse CSR)."""
        return (harmonic_weight(n) * self.M1).tocsr()

    @property
    def ndofs(self) -> int:
        return self.basis.N


def assemble(mesh, youngs_modulus: float, poisson_ratio: float, density: float) -> HarmonicMatrices:
    """Assemble K0, K1, K2 and M1 on a scikit-fem MeshTri (P2) or MeshQuad (Q2) of the section."""
    from skfem import Basis, BilinearForm, ElementQuad2, ElementTriP2, ElementVector, MeshQuad, MeshTri

    if isinstance(mesh, MeshTri):
        scalar, order = ElementTriP2(), 6
    elif isinstance(mesh, MeshQuad):
        scalar, order = ElementQuad2(), 6
    else:  # pragma: no cover - guarded by the callers
        raise TypeError(f"mesh must be a scikit-fem MeshTri or MeshQuad, not {type(mesh).__name__}")
    if float(mesh.p[0].min()) <= 0.0:
        raise ValueError("the mesh reaches the axis r <= 0; a wheel section must have a bore (r_min > 0)")
    E, nu, rho = float(youngs_modulus), float(poisson_ratio), float(density)
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    basis = Basis(mesh, ElementVector(scalar, 3), intorder=order)

    @BilinearForm
    def stiff(u, v, w):
        r = w.x[0]
        eu, ev = _strains(u, w.n, r), _strains(v, w.n, r)
        tu, tv = eu[0] + eu[1] + eu[2], ev[0] + ev[1] + ev[2]
        dens = lam * tu * tv + 2 * mu * (eu[0] * ev[0] + eu[1] * ev[1] + eu[2] * ev[2]) \
            + mu * (eu[3] * ev[3] + eu[4] * ev[4] + eu[5] * ev[5])
        return dens * r

    @BilinearForm
    def mass(u, v, w):
        return rho * (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) * w.x[0]

    k = [stiff.assemble(basis, n=float(n)).tocsr() for n in (0, 1, 2)]
    K0 = k[0]
    K2 = ((k[2] - 2 * k[1] + k[0]) * 0.5).tocsr()
    K1 = (k[1] - K0 - K2).tocsr()
    M1 = mass.assemble(basis).tocsr()
    return HarmonicMatrices(basis, K0, K1, K2, M1, E, nu, rho)
