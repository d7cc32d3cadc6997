"""Universal File Format dataset 55 (data at nodes), normal modes, read with ``pyuff``.

Per mode one dataset 55 with analysis type 2 (normal mode): record 8 carries the natural
frequency f_i [Hz], the modal mass m_i [kg] (0: not given) and the viscous damping ratio
xi_i [-] (0: not given), records 9/10 per node the translational components (data
characteristic 2, three per node; or 3, six per node, the rotations ignored) of a
displacement shape (specific data type 8, or 0 unknown) [m per unit modal coordinate].
Datasets 2411 or 15 give the node coordinates [m] (UFF files are read as SI: dataset 164's
units are not converted). Complex modes (analysis type 3, 7) and frequency responses (5) are
refused, as are velocity or acceleration shapes.

pyuff parses the file; this module checks what it returns and names the dataset (its number
in the file and its first line) and the problem: a truncated or malformed file is refused.
"""
from __future__ import annotations

import math
import os

import numpy as np

from ..parameters import ValidationError
from .modeset import ModeSet

__all__ = ["read_uff"]

_MAX_BYTES = 512 * 1024 * 1024


def _dataset_lines(lines) -> list:
    """First line (1-based: the type line) of every dataset, delimited by '    -1' lines."""
    starts, inside = [], False
    for k, ln in enumerate(lines):
        if ln.strip() == "-1" and len(ln.rstrip()) <= 6:
            inside = not inside
            if inside:
                starts.append(k + 2)
    return starts


def read_uff(path) -> ModeSet:
    """The normal modes of a UFF file (datasets 55, with 2411/15 for coordinates)."""
    import pyuff
    where = os.fspath(path)

    def fail(problem, ds=None, line=None):
        at = "" if ds is None else f" dataset {ds + 1}" + (f" (line {line})" if line else "")
        raise ValidationError([f"{where}{at}: {problem}"], "UFF file")

    if not os.path.exists(where):
        fail("does not exist")
    if os.path.isdir(where) or os.path.getsize(where) > _MAX_BYTES:
        fail("is a directory or larger than 512 MB, not a UFF file")
    with open(where, "rb") as fh:
        raw = fh.read()
    if not raw.strip():
        fail("is empty")
    text = raw.decode("latin-1")
    lines = text.splitlines()
    starts = _dataset_lines(lines)
    if not starts or text.count("\n    -1") + (1 if text.startswith("    -1") else 0) < 2:
        fail("has no dataset delimited by '    -1' lines: not a UFF ASCII file (or truncated)")
    if sum(1 for ln in lines if ln.strip() == "-1" and len(ln.rstrip()) <= 6) % 2:
        fail(f"the last dataset (line {starts[-1]}) has no closing '    -1' line: the file is truncated", len(starts) - 1,
             starts[-1])
    try:
        uff = pyuff.UFF(where)
        types = list(uff.get_set_types())
    except Exception as exc:  # noqa: BLE001 - pyuff raises bare Exceptions
        fail(f"cannot be indexed as UFF: {exc}")
    coords, modes = {}, []
    for ds, typ in enumerate(types):
        line = starts[ds] if ds < len(starts) else None
        if int(typ) not in (55, 2411, 15):
            continue
        try:
            d = uff.read_sets(ds)
        except Exception as exc:  # noqa: BLE001
            fail(f"type {int(typ)} cannot be read: {exc}", ds, line)
        if int(typ) in (2411, 15):
            try:
                for n, x, y, z in zip(d["node_nums"], d["x"], d["y"], d["z"]):
                    coords[int(n)] = (float(x), float(y), float(z))
            except (KeyError, TypeError, ValueError) as exc:
                fail(f"type {int(typ)} node coordinates do not parse ({exc})", ds, line)
            continue
        at = d.get("analysis_type")
        if at != 2:
            what = {3: "complex eigenvalue (first order)", 7: "complex eigenvalue (second order)",
                    5: "frequency response"}.get(at, f"analysis type {at}")
            fail(f"analysis type {at} ({what}) is not supported; normal modes (analysis type 2) are", ds, line)
        if d.get("data_ch") not in (2, 3) or d.get("n_data_per_node") not in (3, 6):
            fail(f"data characteristic {d.get('data_ch')} with {d.get('n_data_per_node')} values per node; a "
                 "translation vector (2, three values) or translation and rotation (3, six) is needed", ds, line)
        if d.get("spec_data_type") not in (0, 8):
            fail(f"specific data type {d.get('spec_data_type')} is not a displacement (8) shape", ds, line)
        try:
            nodes = np.asarray(d["node_nums"], dtype=int)
            r = np.stack([np.asarray(d[f"r{c}"], dtype=float) for c in (1, 2, 3)], axis=1)
            freq, mm, zeta = float(d["freq"]), float(d.get("modal_m", 0.0)), float(d.get("modal_damp_vis", 0.0))
            num = int(d["mode_n"])
        except (KeyError, TypeError, ValueError) as exc:
            fail(f"type 55 record does not parse ({type(exc).__name__}: {exc}); truncated?", ds, line)
        if len(nodes) == 0 or r.shape != (len(nodes), 3):
            fail(f"type 55 has {len(nodes)} nodes and values of shape {r.shape}: a truncated node list", ds, line)
        if not (np.all(np.isfinite(r)) and math.isfinite(freq) and math.isfinite(mm) and math.isfinite(zeta)):
            fail(f"mode {num}: non-finite values (frequency {freq!r} Hz, modal mass {mm!r} kg, damping {zeta!r})",
                 ds, line)
        if mm < 0 or zeta < 0:
            fail(f"mode {num}: modal mass {mm!r} kg and damping ratio {zeta!r} must be >= 0", ds, line)
        modes.append((num, freq, mm, zeta, nodes, r, ds, line))
    if not modes:
        fail("has no dataset 55 of normal modes")
    ref = modes[0][4]
    for num, *_rest in modes:
        nodes, ds, line = _rest[3], _rest[5], _rest[6]
        if not np.array_equal(np.sort(nodes), np.sort(ref)):
            fail(f"mode {num} is given at other nodes than mode {modes[0][0]}", ds, line)
    numbers = [m[0] for m in modes]
    if len(set(numbers)) != len(numbers):
        fail(f"mode numbers repeat: {numbers}")
    node_ids = np.sort(ref)
    shapes = np.zeros((len(modes), len(node_ids), 3))
    for j, m in enumerate(modes):
        pos = np.argsort(m[4])
        shapes[j] = m[5][pos]
    mm = np.array([m[2] for m in modes])
    zeta = np.array([m[3] if m[3] > 0 else np.nan for m in modes])
    missing = [n for n in node_ids if int(n) not in coords]
    if coords and missing:
        fail(f"{len(missing)} nodes of the mode shapes have no coordinates in the 2411/15 datasets "
             f"(first: {int(missing[0])})")
    xyz = np.array([coords[int(n)] for n in node_ids]) if coords else None
    notes = ["UFF values read as SI units (m, kg)"]
    if np.all(mm > 0):
        notes.append("modal masses from the datasets 55")
    elif np.any(mm > 0):
        fail("some datasets 55 give a modal mass, others 0: give all or none")
    return ModeSet(source=where, kind="UFF 55", node_ids=node_ids, coordinates=xyz, numbers=np.array(numbers),
                   frequency_hz=np.array([m[1] for m in modes]), shapes=shapes,
                   modal_mass=mm if np.all(mm > 0) else None, damping_ratio=zeta, names=None, notes=tuple(notes))
