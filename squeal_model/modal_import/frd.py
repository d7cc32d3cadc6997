"""CalculiX eigenmode results: the ``.frd`` result file (ASCII) and the ``.dat`` table.

A ``*FREQUENCY`` step writes, per mode, a ``1PMODE`` parameter line, a ``100CL`` header whose
value is the eigenfrequency f_i = omega_i / 2 pi [Hz] and a ``DISP`` block of the nodal
displacements (D1, D2, D3) [m per unit modal coordinate], mass-normalized by CalculiX
(phi_i' M phi_i = 1). The node block ``2C`` gives the coordinates [m]. Records are fixed
width (CalculiX's short and long formats: node number I5 or I10, values E12.5); binary
results are refused.

The ``.dat`` file (when present beside the ``.frd`` or given) carries the eigenvalue table and,
for each mode, the participation factors Gamma_ij = phi_i' M r_j and effective modal masses
M_eff,ij = Gamma_ij^2 / m_i: m_i = Gamma_ij^2 / M_eff,ij in the direction j of the largest
M_eff,ij is the mode's generalized mass, the mass-normalization check (1 for CalculiX's
modes). Its frequencies must agree with the ``.frd``'s (the same analysis). CalculiX's
eigenmodes carry no damping: the importer's damping model gives it.

Every problem names the file, the line and what is wrong (a truncated block, a number that
does not parse, a mode with missing nodes, a header that says otherwise).
"""
from __future__ import annotations

import os
import re

import numpy as np

from ..parameters import ValidationError
from .modeset import ModeSet

__all__ = ["read_frd", "read_dat"]

_MAX_BYTES = 512 * 1024 * 1024


def _fail(path, line, problem):
    raise ValidationError([f"{path}" + (f" line {line}" if line else "") + f": {problem}"], "CalculiX result file")


def _text(path) -> list:
    where = os.fspath(path)
    if not os.path.exists(where):
        _fail(where, 0, "does not exist")
    if os.path.isdir(where):
        _fail(where, 0, "is a directory, not a result file")
    if os.path.getsize(where) > _MAX_BYTES:
        _fail(where, 0, f"has {os.path.getsize(where)} bytes; at most {_MAX_BYTES} are read")
    with open(where, "rb") as fh:
        raw = fh.read()
    if b"\x00" in raw[:65536]:
        _fail(where, 0, "is binary; write the results in ASCII (CalculiX's default *NODE FILE output)")
    return raw.decode("latin-1").splitlines()


def _record(path, lineno, line, width):
    """(node, values) of a ' -1' data record: node in I5 (width 0) or I10 (width 1), E12.5 values."""
    nw = 5 if width == 0 else 10
    try:
        node = int(line[3:3 + nw])
    except ValueError:
        _fail(path, lineno, f"node number {line[3:3 + nw].strip()!r} is not an integer"
                            + (" (a record cut short: the file is truncated)" if len(line) < 3 + nw + 12 else ""))
    rest = line[3 + nw:].rstrip()
    vals = []
    for k in range(0, len(rest), 12):
        cell = rest[k:k + 12]
        try:
            vals.append(float(cell))
        except ValueError:
            _fail(path, lineno, f"{cell.strip()!r} (columns {4 + nw + k}-{3 + nw + k + 12}) is not a number")
    return node, vals


def _format_flag(path, lineno, line) -> int:
    tail = line[36:].split()
    flag = int(tail[-1]) if tail and tail[-1].lstrip("-").isdigit() else 1
    if flag not in (0, 1):
        _fail(path, lineno, f"binary results (format {flag}); write ASCII results (*NODE FILE without OUTPUT=BINARY)")
    return flag


def read_frd(path, dat=None) -> ModeSet:
    """The eigenmodes of a CalculiX ``.frd`` file (with the ``.dat`` beside it, or ``dat``)."""
    where = os.fspath(path)
    lines = _text(where)
    coords, order = {}, []
    modes = []          # (mode number, frequency, {node: (d1, d2, d3)}, header line)
    mode_no, n = None, len(lines)
    k = 0
    while k < n:
        line = lines[k]
        key = line[:6].strip() if line[:6].strip() in ("2C", "3C") else (line.split() or [""])[0]
        if key == "2C":          # node block
            width = _format_flag(where, k + 1, line)
            k += 1
            while k < n and not lines[k].startswith(" -3"):
                if lines[k].startswith(" -1"):
                    node, vals = _record(where, k + 1, lines[k], width)
                    if len(vals) < 3:
                        _fail(where, k + 1, f"node {node} has {len(vals)} coordinates; 3 expected")
                    coords[node] = vals[:3]
                    order.append(node)
                k += 1
            if k >= n:
                _fail(where, n, "the node block (2C) ends before its -3 record: the file is truncated")
        elif key == "1PMODE":
            try:
                mode_no = int(line.split()[1])
            except (ValueError, IndexError):
                _fail(where, k + 1, f"1PMODE without a mode number: {line.strip()!r}")
        elif key.startswith("100C") and line.startswith("  100C"):
            head_line = k + 1
            try:
                value = float(line[12:24])
                numnod = int(line[24:36])
            except ValueError:
                _fail(where, k + 1, f"the 100CL result header does not parse: {line.strip()!r}")
            analysis = line[63:73].strip().upper()
            width = _format_flag(where, k + 1, line)
            k += 1
            if k >= n:
                _fail(where, k, "the file ends after a 100CL result header: truncated")
            name = lines[k][5:13].strip().upper() if lines[k].startswith(" -4") else ""
            data, ended = {}, False
            k += 1
            while k < n:
                if lines[k].startswith(" -3"):
                    ended = True
                    break
                if lines[k].startswith(" -1"):
                    node, vals = _record(where, k + 1, lines[k], width)
                    data[node] = vals
                elif lines[k].startswith(" -2"):
                    pass
                k += 1
            if not ended:
                _fail(where, n, f"the {name or 'result'} block that starts at line {head_line} ends before its -3 "
                                "record: the file is truncated")
            if name == "DISP" and analysis in ("MODAL", ""):
                if len(data) != numnod:
                    _fail(where, head_line, f"the DISP block of mode {mode_no} has {len(data)} node records; its "
                                            f"100CL header says {numnod}")
                modes.append((mode_no if mode_no is not None else len(modes) + 1, value, data, head_line))
                mode_no = None
        k += 1
    if not modes:
        _fail(where, 0, "no DISP results of a *FREQUENCY step (1PMODE / 100CL ... MODAL blocks) found")
    nodes = sorted(modes[0][2])
    numbers = [m[0] for m in modes]
    if len(set(numbers)) != len(numbers):
        _fail(where, 0, f"mode numbers repeat ({numbers}); one *FREQUENCY step per file is read")
    shapes = np.zeros((len(modes), len(nodes), 3))
    for j, (num, _, data, line) in enumerate(modes):
        if sorted(data) != nodes:
            _fail(where, line, f"mode {num} has results at other nodes than mode {numbers[0]}")
        for i, nd in enumerate(nodes):
            v = data[nd]
            if len(v) < 3:
                _fail(where, line, f"mode {num}, node {nd}: {len(v)} displacement components; 3 expected")
            shapes[j, i] = v[:3]
    missing = [nd for nd in nodes if nd not in coords]
    if coords and missing:
        _fail(where, 0, f"{len(missing)} result nodes have no coordinates in the node block (first: {missing[0]})")
    xyz = np.array([coords[nd] for nd in nodes]) if coords else None
    freq = np.array([m[1] for m in modes])
    notes, mass_check = [], None
    dat_path = dat if dat is not None else (os.path.splitext(where)[0] + ".dat")
    if dat is not None or os.path.exists(dat_path):
        table = read_dat(dat_path)
        mass_check = np.full(len(modes), np.nan)
        for j, num in enumerate(numbers):
            if num not in table["frequency_hz"]:
                _fail(os.fspath(dat_path), 0, f"has no eigenvalue of mode {num} of {where}")
            f_dat = table["frequency_hz"][num]
            if abs(f_dat - freq[j]) > 2e-6 * max(abs(freq[j]), 1e-30):
                _fail(os.fspath(dat_path), 0, f"mode {num} has frequency {f_dat!r} Hz, {where} {freq[j]!r} Hz: not "
                                               "the results of the same analysis")
            if num in table["generalized_mass"]:
                mass_check[j] = table["generalized_mass"][num]
        notes.append(f"eigenvalue table and participation factors from {os.fspath(dat_path)}")
    return ModeSet(source=where, kind="CalculiX .frd", node_ids=np.array(nodes), coordinates=xyz,
                   numbers=np.array(numbers), frequency_hz=freq, shapes=shapes, modal_mass=None,
                   damping_ratio=None, names=None, mass_check=mass_check, notes=tuple(notes))


_TITLES = {"eig": "E I G E N V A L U E   O U T P U T", "part": "P A R T I C I P A T I O N   F A C T O R S",
           "meff": "E F F E C T I V E   M O D A L   M A S S"}
_ROW = re.compile(r"^\s*(\d+)\s+(.*)$")


def read_dat(path) -> dict:
    """{"frequency_hz": {mode: f}, "generalized_mass": {mode: Gamma^2 / M_eff}} of a CalculiX .dat."""
    where = os.fspath(path)
    lines = _text(where)
    section, rows = None, {"eig": {}, "part": {}, "meff": {}}
    for k, line in enumerate(lines):
        text = line.strip()
        hit = [key for key, title in _TITLES.items() if text == title]
        if hit:
            section = hit[0]
            continue
        if text.startswith("TOTAL") or "O U T P U T" in text or "T O T A L" in text:
            section = None
        m = _ROW.match(line)
        if section is None or not m:
            continue
        try:
            vals = [float(x) for x in m.group(2).split()]
        except ValueError:
            _fail(where, k + 1, f"a row of the {_TITLES[section]} table does not parse: {text!r}")
        need = 4 if section == "eig" else 6
        if len(vals) < need:
            _fail(where, k + 1, f"{len(vals)} values in a row of the {section} table; {need} expected (truncated?)")
        rows[section][int(m.group(1))] = vals
    if not rows["eig"]:
        _fail(where, 0, "no eigenvalue table (E I G E N V A L U E   O U T P U T) found")
    freq = {mode: v[2] for mode, v in rows["eig"].items()}
    gm = {}
    for mode, meff in rows["meff"].items():
        part = rows["part"].get(mode)
        if part is None:
            continue
        j = int(np.argmax(np.abs(meff[:3])))
        if meff[j] > 0:
            gm[mode] = part[j] ** 2 / meff[j]
    return {"frequency_hz": freq, "generalized_mass": gm}
