"""Nastran normal modes: the punch file (``DISPLACEMENT(PUNCH) = ALL`` of a SOL 103 run) with the
GRID cards of the bulk data for the node coordinates and, optionally, the .f06's table of real
eigenvalues for the generalized masses.

Punch records are 72 characters of data and a sequence number in columns 73-80. Per mode a
header block ``$EIGENVECTOR``, ``$REAL OUTPUT``, ``$SUBCASE ID = s``, ``$EIGENVALUE = lambda
MODE = n`` and per grid point two records, ``ID  G  T1 T2 T3`` and ``-CONT-  R1 R2 R3`` (the
rotations are not used; scalar points ``S`` are skipped). lambda = omega^2 [rad^2/s^2], so
f = sqrt(max(lambda, 0)) / (2 pi) [Hz]. Complex or magnitude/phase output, and blocks other
than eigenvectors, are refused; so are node coordinates in a coordinate system other than the
basic one (GRID CP) and shapes in one (GRID CD), which this reader does not transform.

Units: Nastran has none of its own; ``units`` names the model's: "SI" (m, kg, s) or "mm-t-s"
(mm, tonne, s), with L [m] and M [kg] the length and mass units. Shapes s = sum over the
modal coordinates are scaled to m per unit modal coordinate, s [m] = L s_model, and the
generalized masses m = s' M s with them, m [kg m^2] = M L^2 m_model (1e-3 for mm-t-s).
Generalized mass: the .f06's REAL EIGENVALUES table ("GENERALIZED MASS" column) when given;
else the modes are taken as mass-normalized in the model's units (EIGRL's default NORM=MASS,
m_model = 1), which is said in the notes.

Bulk data: GRID in small field (8-character fields), large field (``GRID*``, 16-character fields
on two records) and free field (commas); Nastran's real formats (``1.5-3``, ``.5+2``, ``1.D3``);
``INCLUDE 'file'`` (one record) relative to the including file. Written here (no Nastran
library): pyNastran, the field's reader, pins numpy < 2, which the FMU tool chain (fmpy) cannot
use; the subset needed is small. Each problem names the file and its line.
"""
from __future__ import annotations

import math
import os
import re

import numpy as np

from ..parameters import ValidationError
from .modeset import ModeSet

__all__ = ["read_nastran", "nastran_real", "UNITS"]

UNITS = {"SI": (1.0, 1.0), "mm-t-s": (1e-3, 1e3)}   # (m per length unit, kg per mass unit)
_MAX_BYTES = 1024 * 1024 * 1024
_REAL = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+))(?:[EeDd]?([+-]?\d+))?$")


def nastran_real(text: str) -> float:
    """A Nastran number: 1.5, 1.5E-3, 1.5D-3, 1.5-3 (implicit E), .5+2, 7., 12. ValueError else."""
    t = text.strip().replace(" ", "")
    m = _REAL.match(t)
    if not m:
        raise ValueError(f"{text!r} is not a Nastran number")
    mant, exp = m.group(1), m.group(2)
    return float(f"{mant}e{exp}" if exp is not None else mant)


def _fail(where, problem, line=None):
    raise ValidationError([f"{where}" + (f" line {line}" if line else "") + f": {problem}"], "Nastran file")


def _read_text(path, what):
    where = os.fspath(path)
    if not os.path.exists(where):
        _fail(where, f"does not exist ({what})")
    if os.path.isdir(where) or os.path.getsize(where) > _MAX_BYTES:
        _fail(where, f"is a directory or larger than 1 GB, not a {what}")
    with open(where, "rb") as fh:
        text = fh.read().decode("latin-1")
    if not text.strip():
        _fail(where, f"is empty ({what})")
    return where, text.splitlines()


_OUTPUT_KINDS = ("EIGENVECTOR", "DISPLACEMENTS", "VELOCITY", "ACCELERATION", "ELEMENT FORCES", "ELEMENT STRESSES",
                 "ELEMENT STRAINS", "SPCF", "MPCF", "OLOAD", "GRID POINT FORCE BALANCE")
_COMPLEX = ("COMPLEX OUTPUT", "REAL-IMAGINARY OUTPUT", "MAGNITUDE-PHASE OUTPUT")


def _punch(path):
    """[(mode number, eigenvalue, {node: (t1, t2, t3)}, first line)] of the eigenvector blocks."""
    where, lines = _read_text(path, "punch file")
    modes, cur, kind, eig, header, last = [], None, None, None, False, None

    def check_cont(k):
        if last is not None:
            _fail(where, f"the grid record of node {last[0]} (line {last[1]}) has no -CONT- record: the file is "
                         "truncated or not a punch file", k)

    for k, raw in enumerate(lines, 1):
        s = raw[:72].strip()
        if not s:
            continue
        if s.startswith("$"):
            if not header:   # a new block's headers
                check_cont(k)
                header, kind, eig = True, None, None
            key = s[1:].split("=")[0].strip().upper()
            if key in _OUTPUT_KINDS:
                kind = key
            elif key in _COMPLEX:
                _fail(where, f"{key.lower()} is not supported; real normal modes (SOL 103) are", k)
            elif key == "EIGENVALUE":
                m = re.match(r"\$EIGENVALUE\s*=\s*(\S+)\s+MODE\s*=\s*(\d+)", s, flags=re.I)
                if not m:
                    _fail(where, f"cannot read the $EIGENVALUE header {s!r}", k)
                try:
                    eig = (int(m.group(2)), nastran_real(m.group(1)), k)
                except ValueError as exc:
                    _fail(where, str(exc), k)
            continue
        if header or (kind is None and not modes):   # the block's first record
            header, cur = False, None
            if kind is None:
                _fail(where, "data before a $ header naming the output (not a punch file?)", k)
            if kind == "EIGENVECTOR":
                if eig is None:
                    _fail(where, "an $EIGENVECTOR block without its $EIGENVALUE header", k)
                cur = (eig[0], eig[1], {}, eig[2])
                modes.append(cur)
        if kind != "EIGENVECTOR":
            continue
        tok = s.split()
        if tok[0] == "-CONT-":
            if last is None:
                _fail(where, "a -CONT- record without its grid record", k)
            last = None
            continue
        check_cont(k)
        try:
            node, typ = int(tok[0]), tok[1].upper()
            if typ == "S":
                continue
            if typ != "G" or len(tok) != 5:
                raise ValueError(f"a grid record has 'ID G T1 T2 T3', got {len(tok)} fields")
            vals = tuple(nastran_real(x) for x in tok[2:5])
        except (ValueError, IndexError) as exc:
            _fail(where, f"cannot read the record {s[:60]!r} ({exc})", k)
        if not all(math.isfinite(v) for v in vals):
            _fail(where, f"non-finite shape values at node {node}", k)
        if node in cur[2]:
            _fail(where, f"node {node} appears twice in mode {cur[0]}", k)
        cur[2][node] = vals
        last = (node, k)
    check_cont(len(lines))
    if not modes:
        _fail(where, "has no $EIGENVECTOR blocks (DISPLACEMENT(PUNCH) of a SOL 103 run)")
    return where, modes


def _fields(raw: str):
    """(card name, fields) of a small-, large- or free-field record; large: (name, fields, True)."""
    if "," in raw[:80]:
        f = [x.strip() for x in raw.split("$")[0].split(",")]
        return f[0].upper(), f[1:], False
    head = raw[:8].strip().upper()
    if head.endswith("*"):
        return head, [raw[8 + 16 * j: 24 + 16 * j].strip() for j in range(4)], True
    return head, [raw[8 + 8 * j: 16 + 8 * j].strip() for j in range(8)], False


def _grids(path, seen=None):
    """{node: (x, y, z)} in model units from the GRID cards of a bulk data file."""
    where, lines = _read_text(path, "bulk data file")
    seen = set() if seen is None else seen
    if os.path.abspath(where) in seen:
        _fail(where, "includes itself")
    seen.add(os.path.abspath(where))
    out = {}
    k = 0
    while k < len(lines):
        raw, k = lines[k].rstrip("\n"), k + 1
        up = raw.strip().upper()
        if not up or up.startswith("$"):
            continue
        if up.startswith("INCLUDE"):
            m = re.match(r"\s*INCLUDE\s*'([^']+)'", raw, flags=re.I)
            if not m:
                _fail(where, f"an INCLUDE other than INCLUDE 'file' on one record: {raw.strip()!r}", k)
            inc = os.path.join(os.path.dirname(where), m.group(1))
            out.update(_grids(inc, seen))
            continue
        if not up.startswith("GRID"):
            continue
        name, f, large = _fields(raw)
        if name not in ("GRID", "GRID*"):
            continue
        if large:   # GRID* ID CP X1 X2 / * X3 CD PS SEID
            if k >= len(lines):
                _fail(where, "a GRID* without its continuation record", k)
            nxt = lines[k]
            k += 1
            f = f + [nxt[8 + 16 * j: 24 + 16 * j].strip() for j in range(2)]
        elif "," in raw[:80] and len(f) < 5:
            _fail(where, f"a free-field GRID with {len(f)} fields", k)
        try:
            node = int(f[0])
            cp = int(f[1]) if f[1] else 0
            xyz = tuple(nastran_real(x) if x else 0.0 for x in f[2:5])
            cd = int(f[5]) if len(f) > 5 and f[5] else 0
        except (ValueError, IndexError) as exc:
            _fail(where, f"cannot read the GRID record {raw.strip()[:60]!r} ({exc})", k)
        if cp != 0:
            _fail(where, f"GRID {node} is given in coordinate system CP = {cp}; only the basic system (0) is "
                         "supported: export the coordinates in the basic system", k)
        if cd != 0:
            _fail(where, f"GRID {node} has displacement coordinate system CD = {cd}; its mode shapes are not in "
                         "the basic system, which this reader needs (set CD = 0)", k)
        if node in out:
            _fail(where, f"GRID {node} is defined twice", k)
        out[node] = xyz
    return out


def _f06_masses(path):
    """{mode: generalized mass [model units]} from the .f06's R E A L   E I G E N V A L U E S table."""
    where, lines = _read_text(path, "f06 file")
    out, inside = {}, False
    for k, ln in enumerate(lines, 1):
        if "R E A L   E I G E N V A L U E S" in ln:
            inside = True
            continue
        if not inside:
            continue
        tok = ln.split()
        if len(tok) == 7 and tok[0].isdigit() and tok[1].isdigit():
            try:
                out[int(tok[0])] = nastran_real(tok[5])
            except ValueError as exc:
                _fail(where, str(exc), k)
        elif out and ("PAGE" in ln or ln.startswith("1")) and not tok[:1] == ["MODE"]:
            inside = False
    if not out:
        _fail(where, "has no REAL EIGENVALUES table with a GENERALIZED MASS column")
    return out


def read_nastran(pch, bdf=None, f06=None, units: str = "SI") -> ModeSet:
    """The normal modes of a Nastran punch file, the GRID coordinates of ``bdf`` (default: a .bdf,
    .nas or .blk beside the punch file) and the generalized masses of ``f06`` (optional)."""
    if units not in UNITS:
        raise ValidationError([f"units = {units!r} is not one of {', '.join(UNITS)}"], "Nastran file")
    length, mass = UNITS[units]
    where, modes = _punch(pch)
    if bdf is None:
        stem = os.path.splitext(where)[0]
        bdf = next((stem + e for e in (".bdf", ".nas", ".blk") if os.path.exists(stem + e)), None)
        if bdf is None:
            _fail(where, "no bulk data beside it (.bdf, .nas or .blk with the same name): give the GRID cards' file")
    coords = _grids(bdf)
    numbers = [m[0] for m in modes]
    if len(set(numbers)) != len(numbers):
        _fail(where, f"mode numbers repeat: {numbers} (one subcase at a time)")
    node_ids = np.array(sorted(modes[0][2]), dtype=int)
    for num, _, shape, line in modes[1:]:
        if set(shape) != set(modes[0][2]):
            _fail(where, f"mode {num} is given at other grid points than mode {numbers[0]}", line)
    missing = [int(n) for n in node_ids if int(n) not in coords]
    if missing:
        _fail(os.fspath(bdf), f"{len(missing)} grid points of the mode shapes have no GRID card (first: {missing[0]})")
    lam = np.array([m[1] for m in modes])
    notes = [f"Nastran punch in {units} units: shapes scaled by {length:g} m per length unit"]
    if np.any(lam < 0):
        notes.append(f"{int(np.sum(lam < 0))} negative eigenvalue(s) (rigid-body modes): frequency 0")
    shapes = np.array([[m[2][int(n)] for n in node_ids] for m in modes]) * length
    if f06 is not None:
        gm = _f06_masses(f06)
        lost = [n for n in numbers if n not in gm]
        if lost:
            _fail(os.fspath(f06), f"modes {lost[:5]} of the punch file are not in its eigenvalue table")
        modal_mass = np.array([gm[n] for n in numbers]) * mass * length ** 2
        if not np.all(modal_mass > 0):
            _fail(os.fspath(f06), "a generalized mass is not positive")
        notes.append("generalized masses from the .f06 eigenvalue table")
    else:
        modal_mass = np.full(len(modes), mass * length ** 2)
        notes.append(f"no .f06: modes taken as mass-normalized (EIGRL NORM=MASS), generalized mass 1 in model units "
                     f"= {mass * length ** 2:g} kg m^2")
    return ModeSet(source=where, kind="Nastran punch", node_ids=node_ids,
                   coordinates=np.array([coords[int(n)] for n in node_ids]) * length, numbers=np.array(numbers),
                   frequency_hz=np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi), shapes=shapes, modal_mass=modal_mass,
                   damping_ratio=np.full(len(modes), np.nan), names=None, notes=tuple(notes))
