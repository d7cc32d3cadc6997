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

__all__ = ["mesh_profile", "mesh_rectangle"]

_GMSH_LOCK = threading.Lock()


def mesh_rectangle(r0: float, r1: float, z0: float, z1: float, nr: int, nz: int, quads: bool = False):
    """Structured mesh of [r0, r1] x [z0, z1] [m] with nr x nz cells (triangles: each cell split in two)."""
    from skfem import MeshQuad, MeshTri
    if not (0 < r0 < r1 and z0 < z1 and nr >= 1 and nz >= 1):
        raise ValidationError([f"rectangle r in [{r0}, {r1}] m, z in [{z0}, {z1}] m with {nr} x {nz} cells "
                               "needs 0 < r0 < r1, z0 < z1 and at least one cell each way"], "mesh")
    rr, zz = np.linspace(r0, r1, nr + 1), np.linspace(z0, z1, nz + 1)
    return MeshQuad.init_tensor(rr, zz) if quads else MeshTri.init_tensor(rr, zz)


def mesh_profile(profile, element_size: float, quads: bool = False):
    """Unstructured mesh of ``profile`` (a :class:`Profile`) with target element size [m]."""
    from skfem import MeshQuad, MeshTri
    import gmsh

    h = float(element_size)
    span = max(profile.r_max - profile.r_min, float(np.ptp(profile.z)))
    if not (np.isfinite(h) and span / 2000 <= h <= span):
        raise ValidationError([f"element_size = {element_size!r} m is outside the allowed range "
                               f"[{span / 2000:.3g}, {span:.3g}] m for this profile"], "mesh")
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
            gmsh.option.setNumber("Mesh.MeshSizeMin", h / 50)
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
