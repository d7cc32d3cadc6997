"""Sound radiation of a vibrating body of revolution: an axisymmetric boundary-element method,
one circumferential harmonic at a time (collocation, constant elements, CHIEF points).

The body is the solid of revolution of a meridian polygon (r, z) about the z axis; its surface
moves with the normal velocity v_n(s, theta) = V(s) cos n theta (amplitude, time factor
e^{i w t}, n out of the body). The pressure P(s) cos n theta in the air outside obeys the
Helmholtz integral equation (Kirchhoff; Green's second identity over the fluid, with
G = e^{-ikR} / (4 pi R), k = w / c0 and dP/dn = -i w rho0 V from the momentum equation)

    c(x) P(x) = int_S [ P(y) dG/dn_y - G(x, y) dP/dn(y) ] dS_y,   c = 1/2 on the surface,
                                                                     c = 0 inside the body.

With y = (r' cos theta, r' sin theta, z') and the collocation point x = (r, 0, z), the theta
integrals of the kernels give, per harmonic, kernels on the meridian line:

    G_n(x, s') = int_0^2pi G cos n theta d theta,    H_n(x, s') = int_0^2pi dG/dn_y cos n theta d theta,
    dG/dn_y = -(1 + i k R) e^{-ikR} / (4 pi R^3) d,   d = (y - x).n_y = n_r' (r' - r cos theta) + n_z' (z' - z).

Their static parts (k = 0, cos n theta -> 1) carry the singularities and have closed forms in the
complete elliptic integrals K(m), E(m), m = 4 r r' / A, A = (r + r')^2 + (z - z')^2,
rho^2 = (r - r')^2 + (z - z')^2 (the meridian distance):

    int_0^2pi dtheta / R = 4 K / sqrt(A),
    int_0^2pi d / R^3 dtheta = [n_r'(r' - r) + n_z'(z' - z)] 4 E / (rho^2 sqrt(A)) + n_r' r 4 (K - E) / (2 r r' sqrt(A))

(from int 1/R^3 = 4E / (rho^2 sqrt A) and int (1 - cos theta) / R^3 = 4 (K - E) / (2 r r' sqrt A),
so that nothing cancels as rho -> 0). The rest, [(e^{-ikR} - 1) cos n theta + cos n theta - 1] / R
and the like for H_n, is bounded and is integrated in theta by Gauss-Legendre on [0, pi]
(the integrands are even). On the meridian: constant elements (straight panels, P and V constant
on each, collocation at the midpoints); the panel integrals by Gauss-Legendre, subdivided towards
a near collocation point, and on the panel itself split at the midpoint with a cubic grading
(the log singularity of K). The interior points (CHIEF, Schenck 1968) add the c = 0 equations,
solved with the surface's in least squares: they remove the interior resonances of the body,
at which the surface equation alone is singular. Radiated power and efficiency:

    W = 1/2 Re int_S P conj(V) cos^2 n theta dS = (c_n / 2) Re sum_j P_j conj(V_j) r_j h_j,
    c_n = 2 pi (n = 0), pi (n >= 1);   sigma = W / (rho0 c0 S <v_n^2>),  <v_n^2> = (c_n/2) sum |V_j|^2 r_j h_j / S.

Why written here: the field's wheel radiation is computed this way (Thompson and Jones's
axisymmetric BEM of railway wheels, JSV 2002), and no library on PyPI solves the axisymmetric
Helmholtz problem per harmonic; a 3-D surface BEM of a wheel (bempp-cl) would need ~10^4
triangles and a dense matrix of gigabytes at 5 kHz, where this needs ~10^2 panels. The tests
check it against the sphere's exact solution for every harmonic (tests/test_wheel_radiation.py)
and against Lamb's added mass of a thin disc (the low-frequency dipole).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.special import ellipe, ellipkm1

__all__ = ["Panels", "panels_of_polygon", "radiation", "Radiation"]

_GL = {n: np.polynomial.legendre.leggauss(n) for n in (2, 4, 6, 16)}


@dataclass(frozen=True)
class Panels:
    """Straight panels of a meridian line: ends (r0, z0) - (r1, z1) [m], midpoints (r, z) [m],
    lengths h [m], unit normals (nr, nz) out of the body, and the polygon edge each came from."""
    r0: np.ndarray
    z0: np.ndarray
    r1: np.ndarray
    z1: np.ndarray
    edge: np.ndarray

    @property
    def r(self):
        return 0.5 * (self.r0 + self.r1)

    @property
    def z(self):
        return 0.5 * (self.z0 + self.z1)

    @property
    def h(self):
        return np.hypot(self.r1 - self.r0, self.z1 - self.z0)

    @property
    def nr(self):
        return (self.z1 - self.z0) / self.h

    @property
    def nz(self):
        return -(self.r1 - self.r0) / self.h

    @property
    def area(self) -> float:
        """Surface of revolution of the panels [m^2]."""
        return float(2 * math.pi * np.sum(self.r * self.h))

    def __len__(self):
        return len(self.r0)


def panels_of_polygon(r, z, size: float, closed: bool = True) -> Panels:
    """Panels of at most ``size`` [m] along the polygon (r, z) [m], which runs counter-clockwise in
    the (r, z) plane (the body on the left, so the normal (dz, -dr) / h points out of it).
    ``closed``: the last vertex joins the first (a wheel's section); else the line's ends lie on
    the axis (a sphere's or a disc's meridian, from z_min to z_max through r > 0)."""
    r, z = np.asarray(r, float), np.asarray(z, float)
    if closed:
        r, z = np.append(r, r[0]), np.append(z, z[0])
    out = [[], [], [], [], []]
    for e in range(len(r) - 1):
        length = math.hypot(r[e + 1] - r[e], z[e + 1] - z[e])
        m = max(1, math.ceil(length / size - 1e-9))
        t = np.linspace(0.0, 1.0, m + 1)
        rr, zz = r[e] + t * (r[e + 1] - r[e]), z[e] + t * (z[e + 1] - z[e])
        for lst, v in zip(out, (rr[:-1], zz[:-1], rr[1:], zz[1:], np.full(m, e))):
            lst.append(v)
    return Panels(*(np.concatenate(v) for v in out))


@lru_cache(maxsize=256)
def _theta_rule(m: int):
    """Gauss-Legendre on [0, pi], m points."""
    x, w = np.polynomial.legendre.leggauss(m)
    return 0.5 * math.pi * (x + 1.0), 0.5 * math.pi * w


def _theta_points(k: float, n: int, r: float) -> int:
    """Points for e^{-ikR} cos n theta seen from a collocation point at radius r: over theta, R runs
    from rho to sqrt(A), a range of at most 4 r r' / (r + r') <= 2 r, so the phase is at most
    2 k r + n pi; 16 points and 0.4 per radian of it, rounded up to a multiple of 8 (twice as many
    change a wheel mode's efficiency by under 1e-5)."""
    m = 16 + math.ceil(0.4 * (2 * k * r + n * math.pi))
    return int(8 * math.ceil(m / 8))


def _kernels(r, z, rq, zq, nrq, nzq, k, n, th, wth, own):
    """G_n and H_n (the theta integrals, 1/(4 pi) included) from the collocation point (r, z) to the
    points (rq, zq) with normals (nrq, nzq); arrays of the points' shape. ``own``: the points on the
    collocation point's own (straight) panel, where the flat term is 0 exactly."""
    A = (r + rq) ** 2 + (z - zq) ** 2
    rho2 = (r - rq) ** 2 + (z - zq) ** 2
    sA = np.sqrt(A)
    m1 = rho2 / A                       # 1 - m
    K = ellipkm1(m1)
    E = ellipe(1.0 - m1)
    g_static = 4.0 * K / sA
    with np.errstate(divide="ignore", invalid="ignore"):
        flat = np.where(~own & (rho2 > 0), (nrq * (rq - r) + nzq * (zq - z)) * 4.0 * E / (rho2 * sA), 0.0)
    h_static = flat + nrq * r * 4.0 * (K - E) / (2.0 * r * rq * sA)
    # the bounded rest, in theta (even integrands: 2 x [0, pi])
    c = np.cos(th)
    cn = np.cos(n * th)
    R2 = (r * r + rq[..., None] ** 2 - 2.0 * r * rq[..., None] * c + (z - zq[..., None]) ** 2)
    R = np.sqrt(R2)
    e = np.exp(-1j * k * R)
    d = nrq[..., None] * (rq[..., None] - r * c) + nzq[..., None] * (zq[..., None] - z)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / R
        g1 = (e - 1.0) * inv
        h1 = ((1.0 + 1j * k * R) * e - 1.0) * inv * inv * inv
        small = k * R < 1e-3        # (e - 1)/R and ((1 + ikR) e - 1)/R^3 by their series there (no cancellation)
        if small.any():
            g1[small] = -1j * k - 0.5 * k * k * R[small]
            h1[small] = (0.5 * k * k - 1j * k ** 3 * R[small] / 3.0) * inv[small]
        cm1 = cn - 1.0
        g_rest = g1 * cn + cm1 * inv
        h_rest = (h1 * cn + cm1 * inv * inv * inv) * d
    if not np.all(np.isfinite(R) & (R > 0)):        # a quadrature point at the collocation point: no weight
        bad = ~(np.isfinite(R) & (R > 0))
        g_rest[bad] = 0.0
        h_rest[bad] = 0.0
    G = (g_static + 2.0 * (g_rest @ wth)) / (4.0 * math.pi)
    H = -(h_static + 2.0 * (h_rest @ wth)) / (4.0 * math.pi)
    return G, H


def _panel_points(p: Panels, i_r, i_z, self_panel):
    """Quadrature points on every panel for the collocation point (i_r, i_z): (rq, zq, nrq, nzq,
    weight r' ds', panel index). Panels beyond 4 lengths: 2 Gauss points, beyond 2: 4; nearer ones:
    subdivided so that each piece is at most half its distance; the own panel: split at the midpoint,
    each half graded cubically towards it (16 points)."""
    h = p.h
    # distance from the point to each panel (segment)
    dr, dz = p.r1 - p.r0, p.z1 - p.z0
    t = np.clip(((i_r - p.r0) * dr + (i_z - p.z0) * dz) / (h * h), 0.0, 1.0)
    dist = np.hypot(p.r0 + t * dr - i_r, p.z0 + t * dz - i_z)
    ts, ws, js = [], [], []
    for npts, sel in ((2, dist >= 4.0 * h), (4, (dist >= 2.0 * h) & (dist < 4.0 * h))):
        xg, wg = _GL[npts]
        far = np.flatnonzero(sel)
        far = far[far != self_panel]
        ts.append(np.tile(0.5 * (xg + 1.0), len(far)))
        ws.append(np.tile(0.5 * wg, len(far)))
        js.append(np.repeat(far, npts))
    x6, w6 = _GL[6]
    for j in np.flatnonzero(dist < 2.0 * h):
        if j == self_panel:
            x16, w16 = _GL[16]
            u = 0.5 * (x16 + 1.0)
            for sgn in (-1.0, 1.0):              # from the midpoint to either end, graded s = u^3
                ts.append(0.5 + sgn * 0.5 * u ** 3)
                ws.append(0.75 * w16 * u * u)
                js.append(np.full(16, j))
            continue
        m = int(min(64, max(2, math.ceil(2.0 * h[j] / max(dist[j], 1e-12 * h[j])))))
        edges = np.linspace(0.0, 1.0, m + 1)
        tt = (edges[:-1, None] + 0.5 * (x6[None, :] + 1.0) / m).ravel()
        ts.append(tt)
        ws.append(np.tile(0.5 * w6 / m, m))
        js.append(np.full(len(tt), j))
    tq, wq, jq = np.concatenate(ts), np.concatenate(ws), np.concatenate(js).astype(int)
    rq = p.r0[jq] + tq * dr[jq]
    zq = p.z0[jq] + tq * dz[jq]
    return rq, zq, p.nr[jq], p.nz[jq], wq * h[jq] * rq, jq


def _rows(p: Panels, xr, xz, k, n, self_panels):
    """Rows of the G and H matrices (panel integrals of G_n r' and H_n r') for points (xr, xz)."""
    N = len(p)
    Gm = np.zeros((len(xr), N), complex)
    Hm = np.zeros((len(xr), N), complex)
    for i, (a, b) in enumerate(zip(xr, xz)):
        th, wth = _theta_rule(_theta_points(k, n, float(a)))
        rq, zq, nrq, nzq, wq, jq = _panel_points(p, a, b, self_panels[i])
        G, H = _kernels(a, b, rq, zq, nrq, nzq, k, n, th, wth, jq == self_panels[i])
        Gm[i] = np.bincount(jq, weights=(G * wq).real, minlength=N) + 1j * np.bincount(jq, weights=(G * wq).imag,
                                                                                      minlength=N)
        Hm[i] = np.bincount(jq, weights=(H * wq).real, minlength=N) + 1j * np.bincount(jq, weights=(H * wq).imag,
                                                                                      minlength=N)
    return Gm, Hm


@dataclass(frozen=True)
class Radiation:
    """The radiated field of one harmonic: surface pressure P [Pa] per panel for the normal velocity
    V [m/s] per panel, the sound power W [W], the surface's mean-square normal velocity [m^2/s^2]
    and the radiation efficiency sigma [-] (all for amplitudes: time factor e^{i w t})."""
    panels: Panels
    harmonic: int
    frequency_hz: float
    pressure: np.ndarray
    velocity: np.ndarray
    power_w: float
    mean_square_velocity: float
    efficiency: float


def radiation(panels: Panels, frequency_hz: float, harmonic: int, velocity, chief=None,
              air_density: float = 1.21, sound_speed: float = 343.0) -> Radiation:
    """The radiation of the body of ``panels`` whose surface moves with the normal velocity
    ``velocity`` [m/s] per panel (amplitude, x cos n theta, n = ``harmonic``) at ``frequency_hz``
    [Hz]. ``chief``: interior points (r, z) [m], shape (2, m) (none: the surface equation alone,
    exact away from the body's interior resonances)."""
    v = np.asarray(velocity, dtype=complex)
    if v.shape != (len(panels),):
        raise ValueError(f"velocity has shape {v.shape}; expected ({len(panels)},), one per panel")
    k = 2 * math.pi * frequency_hz / sound_speed
    n = int(harmonic)
    q = -1j * 2 * math.pi * frequency_hz * air_density * v          # dP/dn
    Gs, Hs = _rows(panels, panels.r, panels.z, k, n, np.arange(len(panels)))
    A = 0.5 * np.eye(len(panels)) - Hs
    b = -Gs @ q
    if chief is not None and np.size(chief):
        cr, cz = np.asarray(chief, float).reshape(2, -1)
        Gc, Hc = _rows(panels, cr, cz, k, n, np.full(len(cr), -1))
        scale = np.abs(A).max() / max(np.abs(Hc).max(), 1e-300)
        A = np.vstack([A, -scale * Hc])
        b = np.concatenate([b, -scale * (Gc @ q)])
        P = np.linalg.lstsq(A, b, rcond=None)[0]
    else:
        P = np.linalg.solve(A, b)
    cn = 2 * math.pi if n == 0 else math.pi
    rh = panels.r * panels.h
    W = 0.5 * cn * float(np.sum((P * np.conj(v)).real * rh))
    S = panels.area
    ms = 0.5 * cn * float(np.sum(np.abs(v) ** 2 * rh)) / S
    sigma = W / (air_density * sound_speed * S * ms) if ms > 0 else 0.0
    return Radiation(panels, n, float(frequency_hz), P, v, W, ms, sigma)
