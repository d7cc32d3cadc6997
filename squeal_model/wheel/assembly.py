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
    """Assemble K0, K1, K2 and M1 on a scikit-fem MeshTri (P2) or MeshQuad (Q2) of the section.

    Vectorized over elements and quadrature points: with B = B0 + n B1 the (6 x 3 nloc)
    strain-displacement matrix of an element at a quadrature point,
    K0 = sum B0^T D B0 r dA, K1 = sum (B0^T D B1 + B1^T D B0) r dA, K2 = sum B1^T D B1 r dA,
    M1 = sum rho N^T N r dA (batched matrix products over elements), scattered once into CSR. scikit-fem gives
    the shape functions, their gradients, the quadrature weights and the points' r; the DOF
    numbering is that of its ``ElementVector`` basis (tests/naive_axisym.py is the same
    matrices written as scikit-fem forms, the slow reference)."""
    import scipy.sparse as sp
    from skfem import Basis, ElementQuad2, ElementTriP2, ElementVector, MeshQuad, MeshTri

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
    sb = Basis(mesh, scalar, intorder=order)
    nloc = sb.Nbfun
    N = np.stack([np.asarray(sb.basis[i][0]) for i in range(nloc)])            # (nloc, nel, nq)
    G = np.stack([np.asarray(sb.basis[i][0].grad) for i in range(nloc)])       # (nloc, 2, nel, nq)
    r = sb.mapping.F(sb.X)[0]                                                  # (nel, nq)
    w = r * sb.dx                                                              # r dA
    Nr = N / r
    Z = np.zeros_like(N)
    # B0, B1: (3 nloc, 6, nel, nq); local DOF a = 3 i + c, c in (U, W, V)
    B0 = np.stack([np.stack(x, axis=1) for x in (
        (G[:, 0], Z, Nr, G[:, 1], Z, Z),                # U
        (Z, G[:, 1], Z, G[:, 0], Z, Z),                 # W
        (Z, Z, Z, Z, G[:, 0] - Nr, G[:, 1]))], axis=1)  # V
    B1 = np.stack([np.stack(x, axis=1) for x in (
        (Z, Z, Z, Z, -Nr, Z), (Z, Z, Z, Z, Z, -Nr), (Z, Z, Nr, Z, Z, Z))], axis=1)
    shape = (3 * nloc, 6) + N.shape[1:]
    B0, B1 = B0.reshape(shape), B1.reshape(shape)
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[np.arange(3), np.arange(3)] += 2 * mu
    D[np.arange(3, 6), np.arange(3, 6)] = mu
    # element axis first: B (nel, 6 nq, 3 nloc), so each product is one batched matmul
    nel, nq = N.shape[1], N.shape[2]
    B0 = B0.transpose(2, 3, 1, 0).reshape(nel, nq * 6, 3 * nloc)
    B1 = B1.transpose(2, 3, 1, 0).reshape(nel, nq * 6, 3 * nloc)
    Dq = np.kron(np.eye(nq), D)                                                # block diagonal (6 nq)^2
    wq = np.repeat(w, 6, axis=1)[:, :, None]                                   # (nel, 6 nq, 1)
    DB0, DB1 = Dq @ B0 * wq, Dq @ B1 * wq
    B0t, B1t = B0.transpose(0, 2, 1), B1.transpose(0, 2, 1)
    k00, k01, k11 = B0t @ DB0, B0t @ DB1, B1t @ DB1
    Nw = N.transpose(1, 0, 2)                                                  # (nel, nloc, nq)
    m_s = rho * (Nw * w[:, None, :]) @ Nw.transpose(0, 2, 1)                   # (nel, nloc, nloc)
    vidx = basis.split_indices()
    gdof = np.stack([vidx[c][sb.element_dofs] for c in range(3)], axis=1)      # (nloc, 3, nel)
    gdof = gdof.reshape(3 * nloc, -1).T                                        # (nel, 3 nloc)
    rows = np.repeat(gdof, 3 * nloc, axis=1).ravel()
    cols = np.tile(gdof, (1, 3 * nloc)).ravel()
    n = basis.N

    def csr(ke):
        return sp.csr_matrix((ke.ravel(), (rows, cols)), shape=(n, n))

    m_e = np.zeros_like(k00)
    for c in range(3):
        m_e[:, c::3, c::3] = m_s
    K0 = csr(k00)
    K1 = csr(k01 + k01.transpose(0, 2, 1))
    K2 = csr(k11)
    M1 = csr(m_e)
    return HarmonicMatrices(basis, K0, K1, K2, M1, E, nu, rho)
