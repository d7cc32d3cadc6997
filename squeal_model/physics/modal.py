"""Modal base of the wheel at the contact point, tangential (lateral) direction.

    M = diag(m_i),  C = diag(2 xi_i omega_i m_i),  K = diag(omega_i^2 m_i),
    omega_i = 2 pi f_i,  u = Phi Q  with Phi_i the mode shape at the contact point.

CSV format (UTF-8, comma separated, ``#`` comment lines allowed, one header row):

    mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi
    5,0L0,304.43,0.001,1.0,0.0931

- ``mode``          mode number (integer >= 1, unique)
- ``name``          mode name (text, unique, may be empty: then ``mode<N>``)
- ``frequency_hz``  natural frequency f_i [Hz] (> 0)
- ``damping_ratio`` modal damping ratio xi_i [-] in [0, 10)
- ``modal_mass_kg`` generalized mass m_i [kg] (> 0)
- ``phi``           mode shape at the contact point, lateral [m per unit modal coordinate]

With unit modal mass (mass normalization) Phi is in kg^-1/2.
"""
from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources

import numpy as np

from ..parameters import ValidationError

__all__ = ["ModalBase", "default_base", "COLUMNS", "MAX_MODES"]

COLUMNS = ("mode", "name", "frequency_hz", "damping_ratio", "modal_mass_kg", "phi")
MAX_MODES = 2000
_MAX_FILE_BYTES = 4 * 1024 * 1024


@dataclass(frozen=True, eq=False)
class ModalBase:
    """A wheel's modal base at the contact point.

    numbers:        mode numbers [-]
    names:          mode names
    frequency_hz:   natural frequencies f_i [Hz]
    damping_ratio:  modal damping ratios xi_i [-]
    modal_mass:     generalized masses m_i [kg]
    phi:            tangential mode shape at the contact point Phi_i [m per unit modal coordinate]
    description:    free text (provenance); written as ``#`` comments in the CSV
    """
    numbers: np.ndarray
    names: tuple
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    modal_mass: np.ndarray
    phi: np.ndarray
    description: str = field(default="")

    def __post_init__(self):
        for name in ("numbers", "frequency_hz", "damping_ratio", "modal_mass", "phi"):
            arr = np.array(getattr(self, name), dtype=int if name == "numbers" else float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "names", tuple(str(n) for n in self.names))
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
        """Raise :class:`ValidationError` listing every problem of the base."""
        p: list[str] = []
        n = len(self.numbers)
        if n == 0:
            p.append("the modal base has no modes; at least 1 is needed")
        if n > MAX_MODES:
            p.append(f"the modal base has {n} modes; at most {MAX_MODES} are allowed")
        for name in ("names", "frequency_hz", "damping_ratio", "modal_mass", "phi"):
            if len(getattr(self, name)) != n:
                p.append(f"{name} has {len(getattr(self, name))} entries, numbers has {n}")
        if p:
            raise ValidationError(p, "modal base")
        for i in range(n):
            lbl = f"mode {int(self.numbers[i])} ({self.names[i]})"
            f, z, m, ph = (float(self.frequency_hz[i]), float(self.damping_ratio[i]), float(self.modal_mass[i]),
                          float(self.phi[i]))
            if not (math.isfinite(f) and 0 < f <= 1e6):
                p.append(f"{lbl}: frequency_hz = {f!r} Hz is outside the allowed range (0, 1e6] Hz")
            if not (math.isfinite(z) and 0 <= z < 10):
                p.append(f"{lbl}: damping_ratio = {z!r} is outside the allowed range [0, 10)")
            if not (math.isfinite(m) and 0 < m <= 1e9):
                p.append(f"{lbl}: modal_mass_kg = {m!r} kg is outside the allowed range (0, 1e9] kg")
            if not (math.isfinite(ph) and abs(ph) <= 1e3):
                p.append(f"{lbl}: phi = {ph!r} is outside the allowed range [-1e3, 1e3]")
            if self.numbers[i] < 1:
                p.append(f"mode = {int(self.numbers[i])} is outside the allowed range [1, inf)")
        for what, seq in (("mode number", list(self.numbers)), ("mode name", list(self.names))):
            seen, dup = set(), []
            for x in seq:
                if x in seen and x not in dup:
                    dup.append(x)
                seen.add(x)
            if dup:
                p.append(f"duplicate {what}s: {', '.join(str(d) for d in dup)}; each must be unique")
        if n and not np.any(self.phi != 0):
            p.append("phi is zero for every mode: the contact does not move the wheel")
        if p:
            raise ValidationError(p, "modal base")
        return self

    # -- CSV ----------------------------------------------------------------------------
    @classmethod
    def from_csv(cls, path) -> "ModalBase":
        """Load a base from the CSV format of the module docstring (never executes code)."""
        where = os.fspath(path)
        if not os.path.exists(where):
            raise ValidationError([f"modal base file {where!r} does not exist"], "modal base file")
        if os.path.isdir(where):
            raise ValidationError([f"modal base file {where!r} is a directory, not a CSV file"],
                                  "modal base file")
        size = os.path.getsize(where)
        if size > _MAX_FILE_BYTES:
            raise ValidationError([f"modal base file {where!r} has {size} bytes; at most "
                                   f"{_MAX_FILE_BYTES} (about {MAX_MODES} modes) are allowed"],
                                  "modal base file")
        try:
            with open(where, "rb") as fh:
                raw = fh.read()
        except OSError as exc:
            raise ValidationError([f"modal base file {where!r} cannot be read: {exc}"], "modal base file")
        if b"\x00" in raw:
            raise ValidationError([f"modal base file {where!r} is binary, not a CSV text file"],
                                  "modal base file")
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError:
            raise ValidationError([f"modal base file {where!r} is not UTF-8 text"], "modal base file")
        return cls.from_csv_text(text, source=where)

    @classmethod
    def from_csv_text(cls, text: str, source: str = "<text>") -> "ModalBase":
        """Parse the CSV format from a string."""
        lines = text.splitlines()
        comments = [ln[1:].strip() for ln in lines if ln.lstrip().startswith("#")]
        body = [ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
        if not body:
            raise ValidationError([f"{source}: no header and no data rows; expected columns "
                                   f"{','.join(COLUMNS)}"], "modal base file")
        reader = csv.reader(io.StringIO("\n".join(body)))
        header = [h.strip() for h in next(reader)]
        missing = [c for c in COLUMNS if c not in header]
        extra = [h for h in header if h not in COLUMNS]
        p = []
        if missing:
            p.append(f"{source}: missing column(s) {', '.join(missing)}; expected {','.join(COLUMNS)}")
        if extra:
            p.append(f"{source}: unknown column(s) {', '.join(extra)}; expected {','.join(COLUMNS)}")
        if p:
            raise ValidationError(p, "modal base file")
        cols = {c: header.index(c) for c in COLUMNS}
        data = {c: [] for c in COLUMNS}
        for lineno, row in enumerate(reader, start=2):
            if len(data["mode"]) > MAX_MODES:
                raise ValidationError([f"{source}: more than {MAX_MODES} modes; at most {MAX_MODES} allowed"],
                                      "modal base file")
            if len(row) != len(header):
                p.append(f"{source} row {lineno}: {len(row)} fields, expected {len(header)}")
                continue
            for c in COLUMNS:
                cell = row[cols[c]].strip()
                if c == "name":
                    data[c].append(cell)
                    continue
                try:
                    val = float(cell)
                    if c == "mode":
                        if not val.is_integer():
                            raise ValueError
                        val = int(val)
                except ValueError:
                    p.append(f"{source} row {lineno}: {c} = {cell!r} is not "
                             f"{'an integer' if c == 'mode' else 'a number'}")
                    val = 0 if c == "mode" else float("nan")
                data[c].append(val)
        if p:
            raise ValidationError(p[:50] + ([f"... and {len(p) - 50} more"] if len(p) > 50 else []),
                                  "modal base file")
        if not data["mode"]:
            raise ValidationError([f"{source}: the file has a header but no modes"], "modal base file")
        names = [nm if nm else f"mode{num}" for nm, num in zip(data["name"], data["mode"])]
        order = np.argsort(np.array(data["frequency_hz"]), kind="stable")
        pick = lambda c: [data[c][i] for i in order]  # noqa: E731
        return cls(numbers=pick("mode"), names=[names[i] for i in order],
                   frequency_hz=pick("frequency_hz"), damping_ratio=pick("damping_ratio"),
                   modal_mass=pick("modal_mass_kg"), phi=pick("phi"), description="\n".join(comments))

    def to_csv_text(self) -> str:
        out = io.StringIO()
        for line in self.description.splitlines():
            out.write(f"# {line}\n")
        w = csv.writer(out, lineterminator="\n")
        w.writerow(COLUMNS)
        for i in range(self.n_modes):
            w.writerow([int(self.numbers[i]), self.names[i], repr(float(self.frequency_hz[i])),
                        repr(float(self.damping_ratio[i])), repr(float(self.modal_mass[i])),
                        repr(float(self.phi[i]))])
        return out.getvalue()

    def to_csv(self, path) -> None:
        """Write the base in the CSV format (floats with full precision: round-trips exactly)."""
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(self.to_csv_text())

    def select(self, modes) -> "ModalBase":
        """A base with only the given modes (names or numbers)."""
        idx = sorted({self.index(m) for m in modes})
        return ModalBase(numbers=self.numbers[idx], names=[self.names[i] for i in idx],
                         frequency_hz=self.frequency_hz[idx], damping_ratio=self.damping_ratio[idx],
                         modal_mass=self.modal_mass[idx], phi=self.phi[idx],
                         description=self.description)

    def __repr__(self):
        return f"ModalBase({self.n_modes} modes, {self.frequency_hz.min():.1f}-{self.frequency_hz.max():.1f} Hz)"


DEFAULT_BASE_FILE = "default_modal_base.csv"


def default_base() -> ModalBase:
    """The shipped 37-mode reconstruction of the paper's metro wheel (docs/model.md §6)."""
    text = resources.files("squeal_model").joinpath("data/" + DEFAULT_BASE_FILE).read_text()
    return ModalBase.from_csv_text(text, source="default_modal_base.csv")
