"""The core's wheel model (core/wheel/sq_wheel.h) as the library holds it: what an instance carries
and one instance set up from the library's parameter objects.

The model is the C core's CurveSquealWheel, the one every FMU runs: its set-up checks every
variable against the variable table, takes the base at the start contact position, computes the
creep stiffness f22(N) (Hertz + Kalker), the quasi-static point

    Q_st = Phi F_st / K,   F_st = -N mu(alpha),   U_st = Phi Q_st,

the initial state Q = Q_st + q0, Q_d = q_dot0 of the initial condition (docs/model.md §7), the
step coefficients of the scheme and the energy reference E0 (sq_wheel.c). This module only
names the variables: :func:`set_up` sets ``ModelParameters``, the step, the scheme and an
``InitialCondition`` by their variable-table names and initializes; nothing is computed here.
Used by ``integrate.simulate``, ``stepper.Stepper`` and ``fmu/cosim.py``.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .. import _kernel
from ..parameters import ModelParameters, ValidationError
from ..variables import WHEEL
from .contact import kalker_table
from .initial_conditions import InitialCondition, case_table
from .modal import ModalBase, default_base

__all__ = ["wheel_data", "new_wheel", "set_up", "mode_token"]

_NAME_BYTES = 63   # the core keeps a mode name in SQ_NAME_LEN = 64 bytes, terminator included (sq_base.h)


def wheel_data(base: ModalBase | None = None, tracks=()) -> dict:
    """The data a core instance (and an FMU build) carries: built-in base, Kalker's table, cases, and
    the tracks its parameter ``track`` names (``carried_tracks(tracks)``)."""
    b = default_base() if base is None else base
    return {"numbers": np.asarray(b.numbers, dtype=np.intc), "names": list(b.names),
            "f": b.frequency_hz, "zeta": b.damping_ratio, "m": b.modal_mass, "phi": b.phi,
            "pos": b.phi_table_positions, "table": b.phi_table,
            "kalker": kalker_table(), "cases": case_table(base), "rails": carried_tracks(tracks),
            "phi_normal": b.phi_normal, "normal_table": b.phi_normal_table if b.phi_normal is not None else None,
            "contact_angle": float(b.contact_angle or 0.0)}


def carried_tracks(tracks=()) -> list:
    """[(name, lateral, vertical)] of the tracks a wheel model carries, that its parameter ``track`` names:
    each preset at mid-span (its name) and above a sleeper (``NAME@above_sleeper``), the shipped
    blocks of both directions (track/blocks.py; the vertical ones the coupled normal contact's); then
    ``tracks``, more such triples (``build-fmu --track``)."""
    from ..track.blocks import POSITIONS, preset_blocks
    from ..track.presets import PRESETS
    return [(name if pos == "mid_span" else f"{name}@{pos}", preset_blocks(name, pos),
             preset_blocks(name, pos, "vertical")) for name in PRESETS for pos in POSITIONS] + list(tracks)


def file_tracks(paths) -> list:
    """[(name, lateral, vertical)] of track files (JSON, docs/track.md) for an FMU to carry: each file's stem at
    mid-span and ``STEM@above_sleeper``, fitted in both directions without the DC mobility (track/blocks.py). A
    stem that is a preset's, or given twice, or not a plain name, is a ValidationError naming it."""
    import os
    import re
    from ..track.blocks import POSITIONS, track_blocks
    from ..track.presets import PRESETS
    p, out, seen = [], [], set()
    for path in paths or ():
        stem = os.path.splitext(os.path.basename(str(path)))[0]
        if not re.fullmatch(r"[A-Za-z0-9_.-]{1,60}", stem):
            p.append(f"track file {str(path)!r}: its name {stem!r} must be 1-60 letters, digits, '_', '.' or '-'")
        elif stem in PRESETS or stem == "rigid" or stem in seen:
            p.append(f"track file {str(path)!r}: its name {stem!r} is a preset's, rigid or given twice")
        seen.add(stem)
    if p:
        raise ValidationError(p, "FMU build")
    for path in paths or ():
        stem = os.path.splitext(os.path.basename(str(path)))[0]
        for pos in POSITIONS:
            out.append((stem if pos == "mid_span" else f"{stem}@{pos}", track_blocks(str(path), pos),
                        track_blocks(str(path), pos, "vertical")))
    return out


def new_wheel(base: ModalBase | None = None) -> _kernel.Wheel:
    """An instance of the core's wheel model carrying ``base`` (default: the shipped one) as its
    built-in base; every variable at its start value (the FMU's built with ``base``: its file's
    geometry sets wheel_radius, wheel_mass and hub_radius)."""
    d = wheel_data(base)
    w = _kernel.Wheel(d["numbers"], d["names"], d["f"], d["zeta"], d["m"], d["phi"], d["kalker"], d["cases"],
                      pos=d["pos"], table=d["table"], rails=d["rails"], phi_normal=d["phi_normal"],
                      normal_table=d["normal_table"], contact_angle=d["contact_angle"])
    if base is not None:   # the start values of the FMU built with it (fmu/sources.started): its file's geometry
        for name, value in base.geometry.parameters().items():
            w.set(name, value, master=False)
    return w


def unstable_line(base: ModalBase, params: ModelParameters | None = None) -> str:
    """``unstable_modes: a,b,...``: the base's own unstable modes at ``params`` (default: its wheel at
    Table 1's operating point, ``ModelParameters.for_base``), as a comment line of its CSV (without
    ``#``): the FMU's set-up takes it for the All_unstable_* cases when a ``modal_base_file`` lacks the
    paper's ten modes (core/wheel/sq_wheel.c). Empty list: no unstable mode."""
    from .stability import stability
    st = stability(base, ModelParameters.for_base(base) if params is None else params)
    return "unstable_modes: " + ",".join(mode_token(base, i) for i in range(base.n_modes) if st.unstable[i])


def with_unstable_line(base: ModalBase) -> ModalBase:
    """``base`` with its description's ``unstable_modes:`` line (re)computed (``unstable_line``)."""
    keep = [ln for ln in base.description.splitlines() if not ln.strip().startswith("unstable_modes")]
    return dataclasses.replace(base, description="\n".join(keep + [unstable_line(base)]))


def mode_token(base: ModalBase, i: int) -> str:
    """How the wheel's ``initial_modes`` names mode i of ``base``: its name, or its number where
    the name would not survive the comma-separated list (a comma, outer blanks, over 63 bytes)."""
    name = base.names[i]
    if name and "," not in name and name.strip() == name and len(name.encode("utf-8")) <= _NAME_BYTES:
        return name
    return str(int(base.numbers[i]))


def _params(params: ModelParameters) -> dict:
    """{variable name: value} of every parameter object field declared from the variable table."""
    out = {}
    for group in (params.friction, params.contact, params.operating):
        for f in dataclasses.fields(group):
            if "variable" in f.metadata:
                out[f.metadata["variable"]] = getattr(group, f.name)
    # the sound power is not part of a library run: a wheel smaller than the default hub radius
    # (the radiating web's inner edge) gets none, not a set-up error
    if params.contact.wheel_radius <= WHEEL.var("hub_radius").start:
        out["hub_radius"] = 0.0
    return out


def set_up(base: ModalBase, params: ModelParameters, ic: InitialCondition, modes=(), contact_position: float = 0.0,
           *, time_step: float, scheme: str, min_speed: float | None = None, rail=None,
           rail_vertical=None, extra: dict | None = None) -> _kernel.Wheel:
    """A wheel model carrying ``base`` initialized with ``params`` and the initial condition ``ic``
    (``modes``: the indices of a modal disturbance's modes in ``base``) at ``contact_position`` [m]
    (a base without a phi table: its one position), with internal step ``time_step`` [s], the
    ``scheme`` and ``min_speed`` [m/s] (None: the table's). Everything validated before (the
    library's messages); a set-up the core still refuses is a ValidationError with the core's
    problems. ``rail``: the rail's blocks under the contact (track/blocks.py; None: rigid);
    ``rail_vertical``: its vertical blocks, which the coupled contact takes (None: vertically rigid). ``extra``: more
    variables by their table names (the coupled contact's normal_contact and contact_angle)."""
    w = new_wheel(base)
    if rail is not None:
        w.set_rail(rail)
    if rail_vertical is not None:
        w.set_rail(rail_vertical, "vertical")
    values = _params(params)
    values.update(time_step=float(time_step), scheme=scheme)
    if min_speed is not None:
        values["min_speed"] = float(min_speed)
    values["contact_position"] = float(contact_position) if base.has_phi_table else 0.0
    if ic.kind == "quasi_static":
        values["initial_condition"] = "quasi_static"
    else:
        values.update(initial_condition="custom", initial_kind=ic.kind, initial_epsilon=float(ic.epsilon),
                      initial_modes=",".join(mode_token(base, i) for i in modes))
    values.update(extra or {})
    for name, value in values.items():
        w.set(name, value)
    seen = len(w.messages)
    if w.init(0.0) != 0:
        text = w.last_error
        lines = [ln[4:] if ln.startswith("  - ") else ln for ln in text.split("\n")[1:]] or [text]
        raise ValidationError(lines, "wheel model set-up")
    import warnings
    for level, text in w.messages[seen:]:   # the set-up's warnings (a disturbance at a start below min_speed)
        if level == 1 and "initial_condition" in text:
            warnings.warn(text, stacklevel=3)
    return w
