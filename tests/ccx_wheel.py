"""An independent 3-D computation of a wheel: its section's triangle mesh revolved into 15-node
quadratic wedges (C3D15: corners and mid-edge nodes on the exact arcs) and its modes by CalculiX
(*FREQUENCY), clamped at the bore. Used by tests/test_wheel_names.py: the axisymmetric model's named
modes against the 3-D shapes (MAC)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def write_wheel_inp(path, mesh, nt, E, nu, rho, n_modes, bore_r):
    """The .inp of ``mesh`` (a skfem MeshTri1 of the section, coordinates (r, z)) revolved in ``nt``
    sectors; returns {node id: (r, theta, z, r_in, z_in)} ((r_in, z_in): the node's (r, z) nudged into
    the section)."""
    p, t, fac, t2f = mesh.p, mesh.t, mesh.facets, mesh.t2f
    nv, nf = p.shape[1], fac.shape[1]
    dth = 2 * math.pi / nt
    coords = {}

    def vid(v, j):          # vertex v at theta_j
        return 1 + v * nt + j % nt

    def mid(v, j):          # vertex v at theta_(j + 1/2)
        return 1 + nv * nt + v * nt + j % nt

    def eid(e, j):          # edge e's midpoint at theta_j
        return 1 + 2 * nv * nt + e * nt + j % nt

    # each node also keeps a point 1e-6 of the way into a triangle it belongs to, where another mesh of
    # the same section can evaluate its field (a boundary point may fall a rounding error outside it)
    cen = p[:, t].mean(axis=1)
    tri_of_v = np.empty(nv, int)
    tri_of_v[t.reshape(-1)] = np.tile(np.arange(t.shape[1]), 3)
    tri_of_e = np.empty(nf, int)
    tri_of_e[t2f.reshape(-1)] = np.tile(np.arange(t.shape[1]), 3)

    def inside(x, tri):
        return tuple(x + 1e-6 * (cen[:, tri] - x))
    for v in range(nv):
        rin, zin = inside(p[:, v], tri_of_v[v])
        for j in range(nt):
            coords[vid(v, j)] = (p[0, v], j * dth, p[1, v], rin, zin)
            coords[mid(v, j)] = (p[0, v], (j + 0.5) * dth, p[1, v], rin, zin)
    for e in range(nf):
        a, b = fac[:, e]
        x = 0.5 * (p[:, a] + p[:, b])
        rin, zin = inside(x, tri_of_e[e])
        for j in range(nt):
            coords[eid(e, j)] = (x[0], j * dth, x[1], rin, zin)

    def edge(a, b, k):
        for f in t2f[:, k]:
            if {int(fac[0, f]), int(fac[1, f])} == {int(a), int(b)}:
                return int(f)
        raise AssertionError("edge not found")

    def xyz(nid):
        r, th, z = coords[nid][:3]
        return np.array([r * math.cos(th), r * math.sin(th), z])

    elems = []
    for k in range(t.shape[1]):
        a, b, c = t[:, k]
        for j in range(nt):
            conn = [vid(a, j), vid(b, j), vid(c, j)]
            if np.dot(np.cross(xyz(conn[1]) - xyz(conn[0]), xyz(conn[2]) - xyz(conn[0])),
                      xyz(vid(a, j + 1)) - xyz(conn[0])) < 0:
                b, c = c, b          # the face 1-2-3 must turn towards the face 4-5-6
                conn = [vid(a, j), vid(b, j), vid(c, j)]
            ab, bc, ca = edge(a, b, k), edge(b, c, k), edge(c, a, k)
            conn += [vid(a, j + 1), vid(b, j + 1), vid(c, j + 1), eid(ab, j), eid(bc, j), eid(ca, j),
                     eid(ab, j + 1), eid(bc, j + 1), eid(ca, j + 1), mid(a, j), mid(b, j), mid(c, j)]
            elems.append(conn)
    lines = ["*HEADING", "wheel section revolved, squeal_model wheel test", "*NODE"]
    for nid in sorted(coords):
        x = xyz(nid)
        lines.append(f"{nid}, {x[0]:.12e}, {x[1]:.12e}, {x[2]:.12e}")
    lines.append("*ELEMENT, TYPE=C3D15, ELSET=EALL")
    for e, conn in enumerate(elems, start=1):
        s = [str(e)] + [str(q) for q in conn]
        lines.append(", ".join(s[:16]))
    bore = sorted(nid for nid, c in coords.items() if c[0] <= bore_r + 1e-9)
    lines.append("*NSET, NSET=BORE")
    lines += [", ".join(str(x) for x in bore[q:q + 16]) for q in range(0, len(bore), 16)]
    lines += ["*BOUNDARY", "BORE, 1, 3", "*MATERIAL, NAME=STEEL", "*ELASTIC", f"{E:.10e}, {nu}", "*DENSITY",
              f"{rho}", "*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL", "*STEP", "*FREQUENCY", f"{n_modes}",
              "*NODE FILE", "U", "*END STEP"]
    Path(path).write_text("\n".join(lines) + "\n")
    return coords


def axisymmetric_fields(modes, k, coords, ids, section=None):
    """The cos and sin members of axisymmetric mode k at the 3-D nodes ``ids``, Cartesian (len(ids), 3)
    each (the sin member None for n = 0): u_r = U cos n theta, u_z = W cos n theta, u_theta = V sin n theta
    and its twin U, W ~ sin n theta, u_theta ~ -V cos n theta; at n = 0, u_theta = V. ``section``: every
    mode's (U, W, V) at the nodes' (r, z), section_fields(modes, coords, ids), computed once for all k."""
    th = np.array([coords[i][1] for i in ids])
    U, W, V = (section if section is not None else section_fields(modes, coords, ids, k))[:, :, k if section is not None else 0]
    n = int(modes.harmonic[k])

    def cart(ur, ut, uz):
        return np.column_stack([ur * np.cos(th) - ut * np.sin(th), ur * np.sin(th) + ut * np.cos(th), uz])
    if n == 0:
        return cart(U, V, W), None
    c, s = np.cos(n * th), np.sin(n * th)
    return cart(U * c, V * s, W * c), cart(U * s, -V * c, W * s)


def section_fields(modes, coords, ids, k=None):
    """(3, len(ids), modes) of (U, W, V) of every mode (or mode k alone) at the 3-D nodes' (r, z)."""
    rz = np.array([[coords[i][3], coords[i][4]] for i in ids]).T
    return modes.evaluate(rz) if k is None else modes.evaluate(rz, k)


def subspace_mac(phi, members) -> float:
    """MAC of the 3-D shape phi against the span of the (orthogonal) members."""
    v = phi.reshape(-1)
    num = sum(float(np.dot(v, m.reshape(-1))) ** 2 / float(np.dot(m.reshape(-1), m.reshape(-1)))
              for m in members if m is not None)
    return num / float(np.dot(v, v))
