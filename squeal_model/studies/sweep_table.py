"""Result table of a sweep: one row per run, its CSV / Parquet files and the basin map.

Columns (:data:`COLUMNS`, in this order): run_id, index, the run's coordinates (kind,
epsilon, modes, speed V_x [m/s], angle_of_attack alpha [rad], normal_load N [N]),
duration [s], status and message, the classification of the final cycle (regime, family,
fundamentals_hz as ";"-joined values, f0_hz .. f2_hz, peak_to_peak_velocity [m/s], settled,
mean_displacement [m], energy_residual [-]), the radiated sound power L_W [dB] and L_WA
[dB(A)] with the one-third-octave L_WA of every band from 50 Hz to 10 kHz (lwa_<centre>),
wall_seconds, and the run's contact_position y [m] (last: a column added after the others).

Files: CSV with floats written as repr (exact round trip), or Parquet with pyarrow. While a
study runs, rows are appended to a CSV journal as runs finish (the CSV table itself, or
<out>.partial.csv next to a Parquet table); a row cut short by an interruption is skipped
on reading and recomputed. Basin map: the family of each run's final cycle against two
swept coordinates (:meth:`SweepTable.plot`).
"""
from __future__ import annotations

import csv
import math
import os
import sys
from dataclasses import dataclass

import numpy as np

from ..parameters import ValidationError
from ..physics.radiation import NOMINAL_CENTRES_HZ

__all__ = ["SweepTable", "TableFile", "read_table", "COLUMNS", "COLUMN_TYPES", "COORDS", "BANDS"]

COORDS = ("kind", "epsilon", "modes", "speed", "angle_of_attack", "normal_load", "contact_position")
BANDS = [c for c in NOMINAL_CENTRES_HZ if 50 <= c <= 10000]
_F, _S, _I, _B = float, str, int, bool
COLUMNS = ([("run_id", _S), ("index", _I), ("kind", _S), ("epsilon", _F), ("modes", _S), ("speed", _F),
            ("angle_of_attack", _F), ("normal_load", _F), ("duration", _F), ("status", _S), ("message", _S),
            ("regime", _S), ("family", _S), ("fundamentals_hz", _S), ("f0_hz", _F), ("f1_hz", _F), ("f2_hz", _F),
            ("peak_to_peak_velocity", _F), ("settled", _B), ("mean_displacement", _F), ("energy_residual", _F),
            ("lw_db", _F), ("lwa_dba", _F)] + [(f"lwa_{c:g}", _F) for c in BANDS] + [("wall_seconds", _F),
                                                                                 ("contact_position", _F)])
COLUMN_TYPES = dict(COLUMNS)
HEADER = [c for c, _ in COLUMNS]


def empty_row() -> dict:
    """A row with every float column NaN and every other one empty."""
    return {c: (math.nan if t is _F else "") for c, t in COLUMNS}


def csv_row(row: dict) -> list:
    """The CSV cells of a row, in column order."""
    return [_fmt(row[c]) for c in HEADER]


@dataclass(eq=False)
class SweepTable:
    """Result table: ``columns`` maps each name of :data:`COLUMNS` to an array (one entry per run)."""
    columns: dict

    def __len__(self):
        return len(self.columns["run_id"])

    def __getitem__(self, name):
        return self.columns[name]

    @classmethod
    def from_rows(cls, rows) -> "SweepTable":
        rows = sorted(rows, key=lambda r: int(r["index"]))
        return cls({c: np.array([r[c] for r in rows], dtype=object if t is _S else t) for c, t in COLUMNS})

    def rows(self) -> list[dict]:
        return [{c: getattr(v := self.columns[c][i], "item", lambda: v)() for c, _ in COLUMNS} for i in range(len(self))]

    def family_counts(self) -> dict:
        fam, cnt = np.unique(self.columns["family"].astype(str), return_counts=True)
        return dict(zip(fam.tolist(), cnt.tolist()))

    def swept(self) -> list[str]:
        return [c for c in COORDS if len(set(self.columns[c].tolist())) > 1]

    def plot(self, x=None, y=None, ax=None):
        """Basin map: family of the final cycle against two swept coordinates (or against
        one and the peak-to-peak contact velocity [m/s]); hollow markers: not settled."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(8, 5))
        swept = self.swept() or ["epsilon"]
        x = x or ("epsilon" if "epsilon" in swept else swept[0])
        y = y or next((c for c in swept if c != x), "peak_to_peak_velocity")

        def axis(name):
            v = self.columns[name]
            if COLUMN_TYPES.get(name) is _S:
                cats = sorted(set(v.tolist()))
                return np.array([cats.index(e) for e in v], dtype=float), cats
            return v.astype(float), None
        xv, xc = axis(x)
        yv, yc = axis(y)
        fam = self.columns["family"].astype(str)
        settled = self.columns["settled"].astype(bool)
        for k, f in enumerate(sorted(set(fam.tolist()))):
            m, col = fam == f, f"C{k % 10}"
            ax.scatter(xv[m & settled], yv[m & settled], c=col, s=30, label=f"{f} ({m.sum()})")
            ax.scatter(xv[m & ~settled], yv[m & ~settled], facecolors="none", edgecolors=col, s=30)
        for cats, ticks, labels, lim in ((xc, ax.set_xticks, ax.set_xticklabels, ax.set_xlim),
                                         (yc, ax.set_yticks, ax.set_yticklabels, ax.set_ylim)):
            if cats is not None:
                ticks(range(len(cats)))
                labels(cats, fontsize=7)
                lim(-0.5, len(cats) - 0.5)
        nz = np.abs(xv[xv != 0]) if xc is None else np.zeros(0)
        if len(nz) and nz.max() / nz.min() > 20:
            ax.set_xscale("symlog", linthresh=nz.min(), linscale=0.3)
        ax.set_xlabel(x)
        ax.set_ylabel(y + (" [m/s]" if y == "peak_to_peak_velocity" else ""))
        ax.set_title(f"basin map: final cycle of {len(self)} runs (hollow: not settled)")
        ax.legend(fontsize=7, loc="best")
        ax.grid(alpha=0.3)
        return ax

    def save_plot(self, path, dpi: int = 120) -> bool:
        """Draw the basin map (:meth:`plot`) into the image file ``path`` with the Agg backend;
        False, with a note on stderr, when matplotlib is not installed."""
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print("matplotlib is not installed: no basin map drawn", file=sys.stderr)
            return False
        ax = self.plot()
        ax.figure.tight_layout()
        ax.figure.savefig(path, dpi=dpi)
        plt.close(ax.figure)
        return True

    def to_csv(self, path) -> None:
        tmp = f"{path}.tmp"
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(HEADER)
            for r in self.rows():
                w.writerow(csv_row(r))
        os.replace(tmp, path)

    def to_parquet(self, path) -> None:
        pa, pq = _pyarrow()
        pq.write_table(pa.table({c: list(self.columns[c]) for c, _ in COLUMNS}), path)


def _fmt(v):
    return repr(float(v)) if isinstance(v, float) else v


def _pyarrow():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ValidationError(["format = 'parquet' needs pyarrow (pip install pyarrow); use format = 'csv'"],
                              "output") from None
    return pa, pq


def _read_rows(path) -> list[dict]:
    if not os.path.exists(path):
        return []
    if path.endswith(".parquet"):
        _, pq = _pyarrow()
        return pq.read_table(path).to_pylist()
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        if reader.fieldnames != HEADER:
            raise ValidationError([f"output file {path!r} is not a sweep table (its columns differ)"], "output")
        rows = []
        for r in reader:
            try:
                rows.append({c: (r[c] == "True") if t is _B else t(r[c]) for c, t in COLUMNS})
            except (TypeError, ValueError):
                continue  # a row cut short by an interruption: it is recomputed
        return rows


def read_table(path) -> SweepTable:
    """Read a sweep table written by :func:`run_study` (CSV, or Parquet with pyarrow)."""
    return SweepTable.from_rows(_read_rows(os.fspath(path)))


class TableFile:
    """Where a study's table goes: ``path`` (.csv, or .parquet with pyarrow) and the CSV
    journal that rows are appended to as runs finish (``path`` itself for CSV,
    ``<path>.partial.csv`` for Parquet). ``overwrite``: delete both first."""

    def __init__(self, path, overwrite: bool = False):
        self.path = os.fspath(path)
        self.parquet = self.path.endswith(".parquet")
        if self.parquet:
            _pyarrow()
        self.journal = (self.path + ".partial.csv") if self.parquet else self.path
        if overwrite:
            for f in {self.path, self.journal}:
                if os.path.exists(f):
                    os.remove(f)
        self._fh = self._writer = None

    def read_rows(self) -> list[dict]:
        """Rows already in the table and (Parquet) in its journal."""
        return _read_rows(self.path) + (_read_rows(self.journal) if self.parquet else [])

    def resume(self, ids) -> dict:
        """Open the journal and return the rows already stored, by run id, each renumbered to
        its place in ``ids`` (a grown grid renumbers the runs); rows of another study are refused."""
        done = {r["run_id"]: r for r in self.read_rows()}
        foreign = set(done) - set(ids)
        if foreign:
            raise ValidationError([f"output file {self.path!r} holds {len(foreign)} run(s) of another study; "
                                   "use another output path or overwrite=True (--overwrite)"], "output")
        position = dict(zip(ids, range(len(ids))))
        for rid, r in done.items():
            r["index"] = position[rid]
        self._open(len(done))
        return done

    def _open(self, n_done: int) -> None:
        journal = self.journal
        new = not os.path.exists(journal)
        if not new and n_done == 0 and os.path.getsize(journal) == 0:
            new = True
        if not new:
            with open(journal, "rb") as f:
                f.seek(max(os.path.getsize(journal) - 1, 0))
                cut = f.read(1) not in (b"\n", b"")
        self._fh = open(journal, "a", newline="", encoding="utf-8")
        self._writer = csv.writer(self._fh)
        if not new and cut:
            self._fh.write("\r\n")  # end a row cut short by an interruption (it is skipped on reading)
        if new:
            self._writer.writerow(HEADER)
            self._fh.flush()

    def append(self, row: dict) -> None:
        self._writer.writerow(csv_row(row))
        self._fh.flush()

    def close(self) -> None:
        if self._fh:
            self._fh.close()

    def finish(self, table: SweepTable) -> None:
        """Write the whole table to ``path`` (and drop a Parquet table's journal)."""
        if self.parquet:
            table.to_parquet(self.path)
            os.remove(self.journal)
        else:
            table.to_csv(self.path)
