"""Meshes of the cross-section for the quadratic elements of ``assembly``.

Two mesh sources, both returning a scikit-fem mesh whose elements are straight-sided (the
profile is a polygon, so straight edges carry no geometric error; the quadratic element
adds its mid-side nodes itself):

- ``mesh_profile``: any polygon, triangulated by gmsh's Python API (Frontal-Delaunay, a
  target element size, optionally recombined into quadrilaterals). Why gmsh: a wheel
  section is an arbitrary polygon (hub, curved web, rim with flange), and gmsh is the
  well-kept open mesher of the field with a headless Python API on PyPI; writing a robust
  polygon mesher here would be a project of its own.
- ``mesh_rectangle``: a structured mesh of an axis-parallel rectangle (a disc or ring section),
  with independent divisions in r and z, for the thin-plate and 3-D checks where element
  aspect ratios matter and nested refinement is needed (its refinement ratio is exact).

gmsh holds global state: the calls are serialized by a lock, it is initialized without its
signal handler (it must not take over the host's Ctrl-C) and finalized after each mesh.
"""
from __future__ import annotations

import threading

import numpy as np

from ..parameters import ValidationError

__all__ = ["mesh_profile", "mesh_rectangle", "corner_vertices"]

_GMSH_LOCK = threading.Lock()
#: the largest mesh made (about 6 x 10^5 DOFs with P2: a few GB for the factorization)
MAX_ELEMENTS = 100_000


def mesh_rectangle(r0: float, r1: float, z0: float, z1: float, nr: int, nz: int, quads: bool = False):
    """Structured mesh of [r0, r1] x [z0, z1] [m] with nr x nz cells (triangles: each cell split in two)."""
    from skfem import MeshQuad, MeshTri
    if not (0 < r0 < r1 and z0 < z1 and nr >= 1 and nz >= 1):
        raise ValidationError([f"rectangle r in [{r0}, {r1}] m, z in [{z0}, {z1}] m with {nr} x {nz} cells "
                               "needs 0 < r0 < r1, z0 < z1 and at least one cell each way"], "mesh")
    if nr * nz * (1 if quads else 2) > MAX_ELEMENTS:
        raise ValidationError([f"{nr} x {nz} cells make more than {MAX_ELEMENTS} elements"], "mesh")
    rr, zz = np.linspace(r0, r1, nr + 1), np.linspace(z0, z1, nz + 1)
    return MeshQuad.init_tensor(rr, zz) if quads else MeshTri.init_tensor(rr, zz)


def corner_vertices(profile) -> np.ndarray:
    """Indices of the polygon's vertices where the solution is singular: re-entrant corners
    (interior angle > 180 deg: the stresses there go like rho^(lambda - 1), lambda ~ 0.54 for 270
    deg) and the ends of the bore (where a clamped edge meets a free face, lambda ~ 0.71). Uniform
    meshes converge there like h^(2 lambda), about h^1 instead of the quadratic element's h^4."""
    r, z = profile.r, profile.z
    dr1, dz1 = r - np.roll(r, 1), z - np.roll(z, 1)
    dr2, dz2 = np.roll(r, -1) - r, np.roll(z, -1) - z
    turn = np.arctan2(dr1 * dz2 - dz1 * dr2, dr1 * dr2 + dz1 * dz2)   # the polygon is counter-clockwise
    reflex = turn < -np.radians(20.0)                        # interior angle > 200 deg
    tol = 1e-9 * max(1.0, profile.r_max)
    bore = r <= profile.r_min + tol
    return np.flatnonzero(reflex | bore)


def mesh_profile(profile, element_size: float, quads: bool = False, corner_factor: float = 0.15):
    """Unstructured mesh of ``profile`` (a :class:`Profile`) with target element size [m],
    graded down to ``corner_factor`` x that size at the singular corners (``corner_vertices``),
    back to the full size within two element sizes from them (a gmsh distance-threshold field)."""
    from skfem import MeshQuad, MeshTri
    import gmsh

    h = float(element_size)
    span = max(profile.r_max - profile.r_min, float(np.ptp(profile.z)))
    if not (np.isfinite(h) and span / 2000 <= h <= span):
        raise ValidationError([f"element_size = {element_size!r} m is outside the allowed range "
                               f"[{span / 2000:.3g}, {span:.3g}] m for this profile"], "mesh")
    n_est = 4 * profile.area / (np.sqrt(3) * h * h)          # equilateral triangles of side h
    if n_est > MAX_ELEMENTS:
        h_min = np.sqrt(4 * profile.area / (np.sqrt(3) * MAX_ELEMENTS))
        raise ValidationError([f"element_size = {element_size!r} m would make about {n_est:.3g} elements of this "
                               f"profile; at most {MAX_ELEMENTS} are allowed (element_size >= {h_min:.3g} m)"], "mesh")
    with _GMSH_LOCK:
        gmsh.initialize(readConfigFiles=False, interruptible=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.option.setNumber("General.NumThreads", 1)
            gmsh.model.add("section")
            occ = gmsh.model.geo
            tags = [occ.addPoint(float(r), float(z), 0.0, h) for r, z in zip(profile.r, profile.z)]
            lines = [occ.addLine(tags[i], tags[(i + 1) % len(tags)]) for i in range(len(tags))]
            loop = occ.addCurveLoop(lines)
            surf = occ.addPlaneSurface([loop])
            occ.synchronize()
            gmsh.option.setNumber("Mesh.MeshSizeMax", h)
            corners = corner_vertices(profile)
            if corner_factor < 1.0 and len(corners):
                # size h * corner_factor at the singular corners, growing linearly to h at 2 h from them
                dist = gmsh.model.mesh.field.add("Distance")
                gmsh.model.mesh.field.setNumbers(dist, "PointsList", [tags[i] for i in corners])
                thr = gmsh.model.mesh.field.add("Threshold")
                gmsh.model.mesh.field.setNumber(thr, "InField", dist)
                gmsh.model.mesh.field.setNumber(thr, "SizeMin", h * corner_factor)
                gmsh.model.mesh.field.setNumber(thr, "SizeMax", h)
                gmsh.model.mesh.field.setNumber(thr, "DistMin", 0.0)
                gmsh.model.mesh.field.setNumber(thr, "DistMax", 2.0 * h)
                gmsh.model.mesh.field.setAsBackgroundMesh(thr)
                gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
                gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
            gmsh.option.setNumber("Mesh.Algorithm", 6)          # Frontal-Delaunay
            if quads:
                gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)
                gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1)   # all quadrilaterals
                gmsh.model.mesh.setRecombine(2, surf)
            gmsh.model.mesh.generate(2)
            node_tags, coords, _ = gmsh.model.mesh.getNodes()
            etype = 3 if quads else 2
            types, _, enodes = gmsh.model.mesh.getElements(2, surf)
            if etype not in list(types):
                raise ValidationError([f"gmsh made no {'quadrilateral' if quads else 'triangle'} elements "
                                       f"for profile {profile.name} at element_size {h} m"], "mesh")
            conn = np.asarray(enodes[list(types).index(etype)], dtype=np.int64).reshape(-1, 4 if quads else 3)
        finally:
            gmsh.finalize()
    xy = np.asarray(coords).reshape(-1, 3)[:, :2]
    index = np.full(int(np.max(node_tags)) + 1, -1, dtype=np.int64)
    index[np.asarray(node_tags, dtype=np.int64)] = np.arange(len(node_tags))
    t = index[conn]
    used = np.unique(t)
    remap = np.full(len(xy), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    p = xy[used].T.copy()
    t = remap[t].T.copy()
    mesh = (MeshQuad if quads else MeshTri)(p, t)
    return mesh.oriented() if hasattr(mesh, "oriented") and not quads else mesh
