"""Modal base of the wheel at the contact point, tangential (lateral) direction.

    M = diag(m_i),  C = diag(2 xi_i omega_i m_i),  K = diag(omega_i^2 m_i),
    omega_i = 2 pi f_i,  u = Phi(y) Q  with Phi_i(y) the mode shape at the contact point,
    Phi_i(y) = Phi_i(y_j) + t (Phi_i(y_{j+1}) - Phi_i(y_j)),  t = (y - y_j) / (y_{j+1} - y_j)

between the nodes y_j <= y < y_{j+1} of a phi table over the tread (y the lateral contact
position [m] from the nominal rolling circle, positive towards the flange).

CSV format (UTF-8, comma separated, ``#`` comment lines allowed, one header row):

    mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi[,phi@-0.02,phi@0,phi@0.015]
    5,0L0,304.43,0.001,1.0,0.0931[,0.071,0.0931,0.112]

- ``mode``          mode number (integer >= 1, unique)
- ``name``          mode name (text, unique, may be empty: then ``mode<N>``)
- ``frequency_hz``  natural frequency f_i [Hz] (> 0)
- ``damping_ratio`` modal damping ratio xi_i [-] in [0, 10)
- ``modal_mass_kg`` generalized mass m_i [kg] (> 0)
- ``phi``           mode shape at the nominal contact point (y = 0), lateral [m per unit modal coordinate]
- ``phi@Y``         optional, at least two, Y strictly increasing: phi at lateral contact position Y [m]
- ``phi_normal``    optional: the mode shape at the nominal contact point along the contact normal
                    (out of the wheel, into the rail) [m per unit modal coordinate]; the coupled
                    contact's (physics/mode_coupling.py). The wheel's time step and the FMUs use phi only.
- ``phi_normal@Y``  optional, with ``phi_normal``: the normal shape at the phi@Y positions (all of
                    them, in their order), interpolated the same way
- ``radiation_area_m2`` optional: A_i = W_i / (rho0 c0 <q_dot_i^2>), the mode's sound power per
                    mean-square modal velocity at its own frequency [m^2 per unit modal coordinate^2],
                    from the wheel's own shape (wheel/radiation.py: the FE mode on the section's
                    boundary, by the axisymmetric BEM); the radiation model's and the FMU monitor's
                    (physics/radiation.py) in place of the family formula's level at f_i

Comment lines ``# source: ...`` and ``# contact_angle_rad: ...`` record provenance and the
contact angle [rad] the tangential direction was taken at. With unit modal mass (mass
normalization) Phi is in kg^-1/2.

The reader and every check are the C core's (``core/sq_base_csv.c``, through the kernel): the
FMU's ``modal_base_file`` and :meth:`ModalBase.from_csv` are the same code, and so is the
interpolation of :meth:`ModalBase.at_contact_position` (``sq_base_phi_at``).
"""
from __future__ import annotations

import csv
import dataclasses
import io
import math
import os
import re
from dataclasses import dataclass, field
from importlib import resources

import numpy as np

from .. import _kernel
from ..parameters import ValidationError

__all__ = ["ModalBase", "default_base", "COLUMNS", "MAX_MODES", "MAX_POSITIONS"]

COLUMNS = ("mode", "name", "frequency_hz", "damping_ratio", "modal_mass_kg", "phi")
MAX_MODES = 2000
MAX_POSITIONS = 256


@dataclass(frozen=True, eq=False)
class ModalBase:
    """A wheel's modal base at the contact point.

    numbers:        mode numbers [-]
    names:          mode names
    frequency_hz:   natural frequencies f_i [Hz]
    damping_ratio:  modal damping ratios xi_i [-]
    modal_mass:     generalized masses m_i [kg]
    phi:            tangential mode shape at the nominal contact point (y = 0) Phi_i
                    [m per unit modal coordinate]
    description:    free text (provenance); written as ``#`` comments in the CSV
    phi_table_positions: lateral contact positions y_j [m] of the phi table, strictly
                    increasing, at least two (None: no table, the base is valid at y = 0 only)
    phi_table:      Phi_i(y_j), shape (n_modes, n_positions) [m per unit modal coordinate]
    contact_position: without a table, the lateral contact position [m] phi is given at (0 for
                    a base read from a file; y for ``at_contact_position(y)``): the one valid position
    phi_normal:     optional normal mode shape at the nominal contact point [m per unit modal
                    coordinate] (None: the base has the lateral component only)
    phi_normal_table: optional normal shapes at the phi table's positions, (n_modes, n_positions)
                    [m per unit modal coordinate] (None: phi_normal holds at y = 0 only)
    radiation_area: optional A_i, each mode's sound power per mean-square modal velocity over
                    rho0 c0, at its frequency [m^2 per unit modal coordinate^2] (None: the formula's)
    """
    numbers: np.ndarray
    names: tuple
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    modal_mass: np.ndarray
    phi: np.ndarray
    description: str = field(default="")
    phi_table_positions: np.ndarray | None = None
    phi_table: np.ndarray | None = None
    contact_position: float = 0.0
    phi_normal: np.ndarray | None = None
    phi_normal_table: np.ndarray | None = None
    radiation_area: np.ndarray | None = None

    def __post_init__(self):
        for name in ("numbers", "frequency_hz", "damping_ratio", "modal_mass", "phi"):
            arr = np.array(getattr(self, name), dtype=int if name == "numbers" else float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "names", tuple(str(n) for n in self.names))
        for name in ("phi_normal", "radiation_area"):
            if getattr(self, name) is not None:
                arr = np.array(getattr(self, name), dtype=float).reshape(-1)
                arr.setflags(write=False)
                object.__setattr__(self, name, arr)
        if self.phi_normal_table is not None:
            arr = np.array(self.phi_normal_table, dtype=float)
            if arr.ndim == 1 and len(self.numbers) == 1:
                arr = arr.reshape(1, -1)
            arr.setflags(write=False)
            object.__setattr__(self, "phi_normal_table", arr)
        try:
            object.__setattr__(self, "contact_position", float(self.contact_position))
        except (TypeError, ValueError):
            raise ValidationError([f"contact_position = {self.contact_position!r} is not a number [m]"],
                                  "modal base") from None
        if not math.isfinite(self.contact_position) or (self.phi_table is not None and self.contact_position != 0.0):
            raise ValidationError([f"contact_position = {self.contact_position!r} m: a base with a phi table has none "
                                   "(0); without a table it must be finite"], "modal base")
        if (self.phi_table_positions is None) != (self.phi_table is None):
            raise ValidationError(["phi_table_positions and phi_table go together: give both or neither"],
                                  "modal base")
        if self.phi_table is not None:
            pos = np.array(self.phi_table_positions, dtype=float).reshape(-1)
            tab = np.array(self.phi_table, dtype=float)
            if tab.ndim == 1 and len(self.numbers) == 1:
                tab = tab.reshape(1, -1)
            if tab.shape != (len(self.numbers), len(pos)):
                raise ValidationError([f"phi_table has shape {tab.shape}; expected (n_modes, n_positions) = "
                                       f"({len(self.numbers)}, {len(pos)})"], "modal base")
            for arr in (pos, tab):
                arr.setflags(write=False)
            object.__setattr__(self, "phi_table_positions", pos)
            object.__setattr__(self, "phi_table", tab)
        self.validate()

    # -- derived quantities -------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        return len(self.numbers)

    @property
    def omega(self) -> np.ndarray:
        """Circular frequencies omega_i = 2 pi f_i [rad/s]."""
        return 2.0 * np.pi * self.frequency_hz

    @property
    def stiffness(self) -> np.ndarray:
        """Modal stiffnesses k_i = omega_i^2 m_i [N/m per unit modal coordinate^2]."""
        return self.omega ** 2 * self.modal_mass

    @property
    def damping(self) -> np.ndarray:
        """Modal dampings c_i = 2 xi_i omega_i m_i [N s/m per unit modal coordinate^2]."""
        return 2.0 * self.damping_ratio * self.omega * self.modal_mass

    def index(self, mode) -> int:
        """Position of a mode given by name (``"0L2"``) or number (``6``)."""
        if isinstance(mode, (int, np.integer)) and not isinstance(mode, bool):
            hits = np.flatnonzero(self.numbers == int(mode))
            if len(hits):
                return int(hits[0])
        elif str(mode) in self.names:
            return self.names.index(str(mode))
        elif str(mode).isdigit():
            return self.index(int(mode))
        raise ValidationError([f"mode = {mode!r} is not in the modal base; allowed: mode numbers "
                               f"{int(self.numbers.min())}..{int(self.numbers.max())} or names "
                               f"{', '.join(n for n in self.names if not n.startswith('mode'))}"],
                              "mode")

    def validate(self) -> "ModalBase":
        """Raise :class:`ValidationError` listing every problem of the base (the core's checks,
        ``core/sq_base.c``: ranges, NaN, duplicates, the phi table)."""
        p: list[str] = []
        n = len(self.numbers)
        if n > MAX_MODES:
            p.append(f"the modal base has {n} modes; at most {MAX_MODES} are allowed")
        for name in ("names", "frequency_hz", "damping_ratio", "modal_mass", "phi", "phi_normal", "radiation_area"):
            if getattr(self, name) is not None and len(getattr(self, name)) != n:
                p.append(f"{name} has {len(getattr(self, name))} entries, numbers has {n}")
        if self.phi_normal_table is not None:
            if self.phi_table is None or self.phi_normal is None:
                p.append("phi_normal_table needs phi_normal and a phi table (its positions are the phi table's)")
            elif self.phi_normal_table.shape != self.phi_table.shape:
                p.append(f"phi_normal_table has shape {self.phi_normal_table.shape}; expected the phi table's "
                         f"{self.phi_table.shape}")
            elif not np.all(np.isfinite(self.phi_normal_table) & (np.abs(self.phi_normal_table) <= 1e3)):
                p.append("phi_normal_table: every value must be finite, in [-1e3, 1e3] m per unit modal coordinate")
        if self.phi_normal is not None and not np.all(np.isfinite(self.phi_normal) & (np.abs(self.phi_normal) <= 1e3)):
            bad = int(np.flatnonzero(~(np.isfinite(self.phi_normal) & (np.abs(self.phi_normal) <= 1e3)))[0])
            p.append(f"phi_normal of mode {self.names[bad] if bad < len(self.names) else bad} = "
                     f"{float(self.phi_normal[bad])!r} is outside the allowed range [-1e3, 1e3] m per unit modal "
                     "coordinate")
        if self.radiation_area is not None and len(self.radiation_area) == n:
            bad = np.flatnonzero(~(np.isfinite(self.radiation_area) & (self.radiation_area >= 0)
                                   & (self.radiation_area <= 1e6)))
            if len(bad):
                p.append(f"radiation_area of mode {self.names[bad[0]]} = {float(self.radiation_area[bad[0]])!r} m^2 is "
                         "outside the allowed range [0, 1e6] m^2 per unit modal coordinate^2")
        if not p:
            if np.any(np.abs(self.numbers) > 2_000_000_000):
                p.append("mode numbers must be integers of at most 2e9 in magnitude")
            else:
                p = _kernel.base_problems(self.numbers, self.names, self.frequency_hz, self.damping_ratio,
                                          self.modal_mass, self.phi, self.phi_table_positions, self.phi_table)
        try:   # the wheel's geometry lines (physics/geometry.py)
            self.geometry
        except ValidationError as exc:
            p += exc.problems
        if p:
            raise ValidationError(p, "modal base")
        return self

    # -- the contact position ---------------------------------------------------------------
    @property
    def has_phi_table(self) -> bool:
        """True when phi is tabulated over the tread (``phi@Y`` columns)."""
        return self.phi_table is not None

    @property
    def contact_position_range(self) -> tuple:
        """(y_min, y_max) [m] of the valid contact positions ((y, y) without a table, y its
        ``contact_position``)."""
        if self.phi_table is None:
            return (self.contact_position, self.contact_position)
        return (float(self.phi_table_positions[0]), float(self.phi_table_positions[-1]))

    @property
    def contact_angle(self) -> float | None:
        """The contact angle [rad] of the ``# contact_angle_rad: ...`` comment line, else None."""
        m = re.search(r"^\s*contact_angle_rad\s*:\s*(\S+)", self.description, re.MULTILINE)
        try:
            return float(m.group(1)) if m else None
        except ValueError:
            return None

    @property
    def geometry(self):
        """The wheel's geometry of the description's ``# key: value`` lines (physics/geometry.py):
        rolling radius, mass, hub and bore radii, tread, profile; every field None for a base
        without them (the shipped reconstruction: the variable table's wheel)."""
        from .geometry import WheelGeometry
        return WheelGeometry.from_description(self.description)

    def with_geometry(self, geometry) -> "ModalBase":
        """The base with its description's geometry lines replaced by ``geometry``'s."""
        return dataclasses.replace(self, description=geometry.with_description(self.description))

    def phi_at(self, y: float, name: str = "contact_position") -> np.ndarray:
        """Phi_i(y) [m per unit modal coordinate] of every mode at lateral contact position y [m]
        (the core's linear interpolation, ``sq_base_phi_at``); :class:`ValidationError` naming
        ``name``, y and the table's range when y is outside it."""
        try:
            y = float(y)
        except (TypeError, ValueError):
            raise ValidationError([f"{name} = {y!r} is not a number (a lateral contact position in m)"],
                                  "contact position") from None
        if self.phi_table is None:
            if y == self.contact_position:
                return self.phi
            c = self.contact_position
            where = "the nominal contact position 0" if c == 0.0 else f"its contact position {c!r} m"
            hint = "" if c == 0.0 else f" (it was taken there from a table: give contact_position = {c!r})"
            raise ValidationError([f"{name} = {y!r} m is outside the range [{c:g}, {c:g}] m of the modal base: it "
                                   f"has one phi (no phi@Y table over the tread), valid at {where} only{hint}"],
                                  "contact position")
        try:
            return _kernel.phi_at(self.phi_table_positions, np.ascontiguousarray(self.phi_table), y, name)
        except ValueError as exc:
            raise ValidationError([str(exc)], "contact position") from None

    def at_contact_position(self, y: float) -> "ModalBase":
        """The base with phi interpolated at lateral contact position y [m] and no table (valid at
        that point only: its ``contact_position`` is y); ``self`` for a base without a table at
        its own position."""
        phi = self.phi_at(y)
        if self.phi_table is None:
            return self
        desc = (self.description + "\n" if self.description else "") + \
            f"phi at contact position y = {float(y)!r} m (interpolated in the phi@Y table)"
        # phi_normal: interpolated in its table as phi is (the core's sq_base_phi_at); without a table it
        # is given at the nominal contact point only and goes with y = 0
        normal = self.phi_normal if float(y) == 0.0 else None
        if self.phi_normal_table is not None:
            normal = _kernel.phi_at(self.phi_table_positions, np.ascontiguousarray(self.phi_normal_table), float(y),
                                    "contact_position")
        return ModalBase(numbers=self.numbers, names=self.names, frequency_hz=self.frequency_hz,
                         damping_ratio=self.damping_ratio, modal_mass=self.modal_mass, phi=phi, description=desc,
                         contact_position=float(y), phi_normal=normal, radiation_area=self.radiation_area)

    # -- CSV ----------------------------------------------------------------------------
    @classmethod
    def from_csv(cls, path) -> "ModalBase":
        """Load a base from the CSV format of the module docstring with the core's reader
        (``core/sq_base_csv.c``, the FMU's; never executes code)."""
        where = os.fspath(path)
        try:
            d = _kernel.base_from_csv_file(where)
        except ValueError as exc:
            raise ValidationError(exc.args[0], "modal base file") from None
        with open(where, encoding="utf-8-sig", errors="replace") as fh:   # the comment lines only
            d["description"] = _comments(fh.read())
        return cls._from_dict(d)

    @classmethod
    def from_csv_text(cls, text: str, source: str = "<text>") -> "ModalBase":
        """Parse the CSV format from a string (the core's reader)."""
        try:
            d = _kernel.base_from_csv_text(text, source)
        except ValueError as exc:
            raise ValidationError(exc.args[0], "modal base file") from None
        d["description"] = _comments(text)
        return cls._from_dict(d)

    @classmethod
    def _from_dict(cls, d: dict) -> "ModalBase":
        if "description" not in d:
            d = dict(d, description="")
        return cls(**d)

    def to_csv_text(self) -> str:
        out = io.StringIO()
        for line in self.description.splitlines():
            out.write(f"# {line}\n")
        w = csv.writer(out, lineterminator="\n")
        pos = [] if self.phi_table is None else list(self.phi_table_positions)
        normal = self.phi_normal is not None
        area = self.radiation_area is not None
        ntab = self.phi_normal_table is not None
        w.writerow(list(COLUMNS) + ["phi_normal"] * normal + ["radiation_area_m2"] * area
                   + [f"phi@{float(y)!r}" for y in pos]
                   + [f"phi_normal@{float(y)!r}" for y in (pos if ntab else ())])
        for i in range(self.n_modes):
            w.writerow([int(self.numbers[i]), self.names[i], repr(float(self.frequency_hz[i])),
                        repr(float(self.damping_ratio[i])), repr(float(self.modal_mass[i])),
                        repr(float(self.phi[i]))] + ([repr(float(self.phi_normal[i]))] if normal else [])
                       + ([repr(float(self.radiation_area[i]))] if area else [])
                       + [repr(float(x)) for x in (self.phi_table[i] if pos else ())]
                       + [repr(float(x)) for x in (self.phi_normal_table[i] if ntab else ())])
        return out.getvalue()

    def to_csv(self, path) -> None:
        """Write the base in the CSV format (floats with full precision: round-trips exactly)."""
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(self.to_csv_text())

    def select(self, modes) -> "ModalBase":
        """A base with only the given modes (names or numbers)."""
        idx = sorted({self.index(m) for m in modes})
        # a subset's unstable modes are not the whole base's: its '# unstable_modes:' line is dropped
        desc = "\n".join(ln for ln in self.description.splitlines() if not ln.strip().startswith("unstable_modes"))
        return ModalBase(numbers=self.numbers[idx], names=[self.names[i] for i in idx],
                         frequency_hz=self.frequency_hz[idx], damping_ratio=self.damping_ratio[idx],
                         modal_mass=self.modal_mass[idx], phi=self.phi[idx],
                         description=desc, phi_table_positions=self.phi_table_positions,
                         phi_table=None if self.phi_table is None else self.phi_table[idx],
                         contact_position=self.contact_position,
                         phi_normal=None if self.phi_normal is None else self.phi_normal[idx],
                         phi_normal_table=None if self.phi_normal_table is None else self.phi_normal_table[idx],
                         radiation_area=None if self.radiation_area is None else self.radiation_area[idx])

    def __repr__(self):
        tab = "" if self.phi_table is None else \
            f", phi table at {len(self.phi_table_positions)} positions {self.contact_position_range} m"
        return f"ModalBase({self.n_modes} modes, {self.frequency_hz.min():.1f}-{self.frequency_hz.max():.1f} Hz{tab})"


def _comments(text: str) -> str:
    """The ``#`` comment lines of a CSV text, without the ``#``: the base's description."""
    return "\n".join(ln.lstrip()[1:].strip() for ln in text.splitlines() if ln.lstrip().startswith("#"))


DEFAULT_BASE_FILE = "default_modal_base.csv"


def default_base() -> ModalBase:
    """The shipped 37-mode reconstruction of the paper's metro wheel (docs/model.md §6)."""
    text = resources.files("squeal_model").joinpath("data/" + DEFAULT_BASE_FILE).read_text()
    return ModalBase.from_csv_text(text, source="default_modal_base.csv")
