"""The modal-base CSV with phi tabulated over the tread (the format agreed with the importers).

The README's modal-base CSV (columns mode, name, frequency_hz, damping_ratio, modal_mass_kg,
phi) plus optional columns ``phi@Y``: phi [m per unit modal coordinate] at lateral contact
position Y [m] (from the nominal rolling circle, positive towards the flange), Y written as a
decimal number (``phi@-0.02``, ``phi@0``, ``phi@0.015``), columns in strictly increasing Y, at
least two; phi between them is interpolated linearly. ``phi`` is phi at the nominal contact
position (Y = 0); the optional column ``phi_normal`` (after ``phi``) is the mode shape along the
contact normal at Y = 0 and the optional ``phi_normal@Y`` columns (after the ``phi@Y`` ones, at
the same positions) the same over the tread (physics/mode_coupling.py). Comment lines ``# source: ...`` and ``# contact_angle_rad: ...`` say where
the base comes from and the contact angle beta [rad] of the tangential direction.

``write_base_csv`` writes it (this package's own writer, agreed with the importers);
``read_base_csv`` reads it back through the library's reader (``ModalBase.from_csv``, the C
core's, the FMU's), so the tests check the file against the reader that every user has.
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
    """Write a WheelBase, a ModalBase, or the base of WheelModes at the given ``positions`` [m], as CSV.

    ``positions``: the Y of the ``phi@Y`` columns (default: the base's table, or for WheelModes
    every 5 mm across the tread; an empty list writes the plain README format). For WheelModes,
    ``contact_angle`` [rad] and the keywords of ``wheel_base`` (damping, wheelset_modes) apply.
    ``phi`` is at Y = 0."""
    from .contact_point import WheelBase, wheel_base
    from .modes import WheelModes
    if isinstance(base_or_modes, WheelModes):
        pos = None if positions is None or not len(positions) else positions
        base = wheel_base(base_or_modes, contact_angle, positions=pos, **base_kw).base
    else:
        base = base_or_modes.base if isinstance(base_or_modes, WheelBase) else base_or_modes
    if positions is None:
        ys = base.phi_table_positions if base.has_phi_table else np.zeros(0)
    else:
        ys = np.asarray(positions, float)
    if len(ys) == 1 or np.any(np.diff(ys) <= 0):
        raise ValidationError([f"positions = {[float(v) for v in ys]!r} m must be none, or at least two strictly "
                               "increasing"],
                              "positions")
    table = np.vstack([base.phi_at(y, "position") for y in ys]) if len(ys) else np.zeros((0, base.n_modes))
    out = io.StringIO()
    lines = base.description.splitlines()
    if not any(ln.startswith("source:") for ln in lines):
        lines.insert(0, "source: squeal_model")
    if not any(ln.startswith("contact_angle_rad:") for ln in lines):
        angle = base.contact_angle if base.contact_angle is not None else contact_angle
        lines.insert(1, f"contact_angle_rad: {float(angle)!r}")
    for ln in lines:
        out.write(f"# {ln}\n")
    w = csv.writer(out, lineterminator="\n")
    labels = [position_label(y) for y in ys]
    if len(set(labels)) != len(labels):
        raise ValidationError([f"positions {[float(v) for v in ys]!r} m give duplicate columns {labels}"], "positions")
    normal = base.phi_normal is not None
    # the normal table: with the base's own positions only (written as they are, beside phi@Y)
    ntab = base.phi_normal_table is not None and len(ys) and base.has_phi_table and \
        np.array_equal(ys, base.phi_table_positions)
    nlabels = ["phi_normal" + lbl[3:] for lbl in labels] if ntab else []
    area = base.radiation_area is not None
    w.writerow(list(_BASE_COLUMNS) + ["phi_normal"] * normal + ["radiation_area_m2"] * area + labels + nlabels)
    for i in range(base.n_modes):
        w.writerow([int(base.numbers[i]), base.names[i], repr(float(base.frequency_hz[i])),
                    repr(float(base.damping_ratio[i])), repr(float(base.modal_mass[i])), repr(float(base.phi[i]))]
                   + ([repr(float(base.phi_normal[i]))] if normal else [])
                   + ([repr(float(base.radiation_area[i]))] if area else []) + [repr(float(v)) for v in table[:, i]]
                   + ([repr(float(v)) for v in base.phi_normal_table[i]] if ntab else []))
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(out.getvalue())


def read_base_csv(path):
    """(ModalBase, positions [m], table (npositions, n_modes), comments dict) of a base file,
    through the library's reader (``ModalBase.from_csv``, the core's)."""
    from ..physics.modal import ModalBase
    base = ModalBase.from_csv(path)
    return _split(base)


def read_base_csv_text(text: str, path: str = "<text>"):
    """``read_base_csv`` of a string."""
    from ..physics.modal import ModalBase
    return _split(ModalBase.from_csv_text(text, source=path))


def _split(base):
    comments = {}
    for ln in base.description.splitlines():
        if ":" in ln:
            k, v = ln.split(":", 1)
            comments.setdefault(k.strip(), v.strip())
    if base.has_phi_table:
        return base, base.phi_table_positions, base.phi_table.T, comments
    return base, np.zeros(0), np.zeros((0, base.n_modes)), comments
