"""Slow reference of the modal-base CSV reader (the Python parser the library had before the C
reader in core/sq_base_csv.c became the one implementation), extended to the phi@Y table.

It returns plain lists (no checks of ranges, duplicates or NaN beyond what parsing needs):
the tests compare what the C reader returns for valid files with what this independent
parser reads, and interpolate phi(y) with numpy's np.interp as the second implementation.
"""
import csv
import io

COLUMNS = ("mode", "name", "frequency_hz", "damping_ratio", "modal_mass_kg", "phi")


def read_csv_text(text: str) -> dict:
    """{column: list, "positions": [y...], "table": [[phi@y...] per mode]} sorted by frequency
    (stable), names defaulted to mode<N>; raises ValueError on what it cannot parse."""
    body = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    reader = csv.reader(io.StringIO("\n".join(body)))
    header = [h.strip() for h in next(reader)]
    cols = {c: header.index(c) for c in COLUMNS}
    tab_cols = [(i, float(h[4:])) for i, h in enumerate(header) if h.startswith("phi@")]
    rows = []
    for row in reader:
        if len(row) != len(header):
            raise ValueError(f"row with {len(row)} fields")
        r = {c: row[cols[c]].strip() for c in COLUMNS}
        r["mode"] = int(float(r["mode"]))
        for c in COLUMNS[2:]:
            r[c] = float(r[c])
        r["name"] = r["name"] or f"mode{r['mode']}"
        r["table"] = [float(row[i]) for i, _ in tab_cols]
        rows.append(r)
    rows.sort(key=lambda r: r["frequency_hz"])  # sorted() is stable
    out = {c: [r[c] for r in rows] for c in COLUMNS}
    out["positions"] = [y for _, y in tab_cols]
    out["table"] = [r["table"] for r in rows]
    return out
