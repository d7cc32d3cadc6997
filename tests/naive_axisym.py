"""Slow reference for squeal_model.wheel.assembly: the harmonic-n matrices written directly as
scikit-fem bilinear forms of the strain amplitudes (one form call per pair of local basis
functions), K(n) assembled at each n (no K0 + n K1 + n^2 K2 split).

    e_rr = dU/dr, e_zz = dW/dz, e_tt = (U + n V)/r, g_rz = dU/dz + dW/dr,
    g_rt = dV/dr - (n U + V)/r, g_zt = dV/dz - n W/r
    K(n) = c_n int [lambda tr(e) tr(e') + 2 mu (e_rr e_rr' + e_zz e_zz' + e_tt e_tt') + mu (g . g')] r dA
    M    = c_n int rho (U U' + W W' + V V') r dA
"""
import math

from skfem import Basis, BilinearForm, ElementQuad2, ElementTriP2, ElementVector, MeshTri


def _strains(u, n, r):
    U, W, V = u[0], u[1], u[2]
    dU, dW, dV = u.grad
    return (dU[0], dW[1], (U + n * V) / r, dU[1] + dW[0], dV[0] - (n * U + V) / r, dV[1] - n * W / r)


def naive_matrices(mesh, n, E, nu, rho):
    """(K(n), M(n)) with the DOF numbering of ElementVector(P2 or Q2, 3)."""
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    c = 2 * math.pi if n == 0 else math.pi
    elem = ElementTriP2() if isinstance(mesh, MeshTri) else ElementQuad2()
    basis = Basis(mesh, ElementVector(elem, 3), intorder=6)

    @BilinearForm
    def stiff(u, v, w):
        r = w.x[0]
        eu, ev = _strains(u, n, r), _strains(v, n, r)
        tu, tv = eu[0] + eu[1] + eu[2], ev[0] + ev[1] + ev[2]
        return c * r * (lam * tu * tv + 2 * mu * (eu[0] * ev[0] + eu[1] * ev[1] + eu[2] * ev[2])
                        + mu * (eu[3] * ev[3] + eu[4] * ev[4] + eu[5] * ev[5]))

    @BilinearForm
    def mass(u, v, w):
        return c * rho * (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) * w.x[0]

    return stiff.assemble(basis), mass.assemble(basis)
