"""The modal-base CSV with phi tabulated over the tread (the format agreed with the importers).

The README's modal-base CSV (columns mode, name, frequency_hz, damping_ratio, modal_mass_kg,
phi) plus optional columns ``phi@Y``: phi [m per unit modal coordinate] at lateral contact
position Y [m] (from the nominal rolling circle, positive towards the flange), Y written as a
decimal number (``phi@-0.02``, ``phi@0``, ``phi@0.015``), columns in strictly increasing Y, at
least two; phi between them is interpolated linearly. ``phi`` is phi at the nominal contact
position (Y = 0). Comment lines ``# source: ...`` and ``# contact_angle_rad: ...`` say where
the base comes from and the contact angle beta [rad] of the tangential direction.

``write_base_csv`` writes it; ``read_base_csv`` parses it here (text only) into the plain
ModalBase and the table, so that the file can be checked before the library's reader knows
the ``phi@Y`` columns.
"""
from __future__ import annotations

import csv
import io

import numpy as np

from ..parameters import ValidationError

__all__ = ["write_base_csv", "read_base_csv", "read_base_csv_text", "position_label"]

_BASE_COLUMNS = ("mode", "name", "frequency_hz", "damping_ratio", "modal_mass_kg", "phi")


def position_label(y: float) -> str:
    """``phi@Y`` with Y as a plain decimal number [m] (no exponent)."""
    return "phi@" + np.format_float_positional(float(np.round(y, 12)), trim="-")


def write_base_csv(base_or_modes, path, positions=None, *, contact_angle: float = 0.0, **base_kw) -> None:
    """Write a WheelBase, or the base of WheelModes at the given ``positions`` [m], as CSV.

    ``positions``: the Y of the ``phi@Y`` columns (default: every 5 mm across the tread;
    an empty list writes the plain README format). For WheelModes, ``contact_angle`` [rad]
    and the keywords of ``wheel_base`` (damping, wheelset_modes) apply; ``phi`` is at Y = 0."""
    from .contact_point import WheelBase, wheel_base
    if isinstance(base_or_modes, WheelBase):
        wb = base_or_modes
        if positions is not None and len(positions):
            wb = WheelBase(wb.base, np.asarray(positions, float),
                           np.vstack([wb.phi(y) for y in positions]), wb.position, wb.contact_angle, wb.source)
    else:
        pos = None if positions is None or not len(positions) else positions
        wb = wheel_base(base_or_modes, 0.0, contact_angle, positions=pos, **base_kw)
    with_table = positions is None or len(positions) > 0
    base = wb.base
    out = io.StringIO()
    lines = base.description.splitlines()
    if not any(ln.startswith("source:") for ln in lines):
        lines.insert(0, f"source: {wb.source}")
    if not any(ln.startswith("contact_angle_rad:") for ln in lines):
        lines.insert(1, f"contact_angle_rad: {wb.contact_angle!r}")
    for ln in lines:
        out.write(f"# {ln}\n")
    w = csv.writer(out, lineterminator="\n")
    labels = [position_label(y) for y in wb.positions] if with_table else []
    if len(set(labels)) != len(labels):
        raise ValidationError([f"positions {list(wb.positions)!r} give duplicate columns {labels}"], "positions")
    w.writerow(list(_BASE_COLUMNS) + labels)
    for i in range(base.n_modes):
        row = [int(base.numbers[i]), base.names[i], repr(float(base.frequency_hz[i])),
               repr(float(base.damping_ratio[i])), repr(float(base.modal_mass[i])), repr(float(base.phi[i]))]
        if with_table:
            row += [repr(float(v)) for v in wb.table[:, i]]
        w.writerow(row)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(out.getvalue())


def read_base_csv(path):
    """(ModalBase, positions [m], table (npositions, n_modes), comments dict) of a file written
    by ``write_base_csv``; the base's own columns through ``ModalBase.from_csv_text``."""
    with open(path, encoding="utf-8") as fh:
        return read_base_csv_text(fh.read(), str(path))


def read_base_csv_text(text: str, path: str = "<text>"):
    """``read_base_csv`` of a string."""
    from ..modal import ModalBase
    lines = text.splitlines()
    comments = {}
    for ln in lines:
        if ln.startswith("#") and ":" in ln:
            k, v = ln[1:].split(":", 1)
            comments.setdefault(k.strip(), v.strip())
    body = [ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
    rows = list(csv.reader(io.StringIO("\n".join(body))))
    header = [h.strip() for h in rows[0]]
    extra = [h for h in header if h.startswith("phi@")]
    p = []
    ys = []
    for h in extra:
        try:
            ys.append(float(h[4:]))
        except ValueError:
            p.append(f"{path}: column {h!r}: the position after phi@ is not a number [m]")
    if p:
        raise ValidationError(p, "modal base file")
    if extra and (len(ys) < 2 or np.any(np.diff(ys) <= 0)):
        raise ValidationError([f"{path}: phi@Y columns {extra} must be at least two, in strictly increasing Y"],
                              "modal base file")
    keep = [header.index(c) for c in _BASE_COLUMNS]
    plain = [",".join(rows[0][i] for i in keep)] + [",".join(r[i] for i in keep) for r in rows[1:]]
    comment_lines = [ln for ln in lines if ln.lstrip().startswith("#")]
    base = ModalBase.from_csv_text("\n".join(comment_lines + plain), source=str(path))
    cols = [header.index(h) for h in extra]
    by_name = {r[header.index("name")]: [float(r[c]) for c in cols] for r in rows[1:]}
    table = np.array([by_name[nm] for nm in base.names]).T if extra else np.zeros((0, base.n_modes))
    return base, np.array(ys), table, comments
