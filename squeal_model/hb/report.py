"""The reproduction report's section on the direct methods: the harmonic-balance cycles of
the periodic families beside the time integration's end states of the same-named cases.

    rows = direct_rows()                 # HB (H = 32) + Hill for 0L2, 0L4, 0L5, 0L6: ~1 s
    md = direct_markdown(rows, cases)    # cases: the reproduce summary's per-case dicts
"""
from __future__ import annotations

FAMILIES = ("0L2", "0L4", "0L5", "0L6")
QUASI_CASES = ("All_unstable_V2.0", "0L3", "0L7", "0L8")

__all__ = ["direct_rows", "direct_markdown", "FAMILIES"]


def direct_rows(modes=FAMILIES) -> list:
    """Per mode: the HB cycle's dict (cycle near the mode, default base and parameters)."""
    from .study import hb_cycle
    out = []
    for m in modes:
        try:
            out.append(hb_cycle(m).to_dict())
        except Exception as exc:  # noqa: BLE001 - a report section must not fail the main job
            out.append({"name": m, "error": str(exc)})
    return out


def direct_markdown(rows: list, cases: list) -> str:
    by = {c["case"]: c for c in cases}
    lines = ["| family (start mode) | HB f [Hz] | HB p-p [m/s] | Hill max non-trivial abs(mu) | HB stability | "
             "time integration of the case: f [Hz], p-p [m/s] | p-p difference |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['name']} | not computed: {r['error']} | | | | | |")
            continue
        c = by.get(r["name"])
        ti = "(case not run)" if c is None else \
            f"{c['regime']}, {', '.join(f'{f:.1f}' for f in c['fundamentals_hz'])}; {c['peak_to_peak_velocity']:.5f}"
        diff = "" if c is None or c["regime"] != "periodic" else \
            f"{100 * (r['peak_to_peak_velocity'] / c['peak_to_peak_velocity'] - 1):+.3f} %"
        lines.append(f"| {r['name']} | {r['frequency_hz']:.3f} | {r['peak_to_peak_velocity']:.5f} | "
                     f"{r['floquet_max']:.6f} | {'stable' if r['stable'] else 'unstable'} | {ti} | {diff} |")
    q = [by[n] for n in QUASI_CASES if n in by and by[n]["regime"] == "quasi-periodic"]
    qtxt = ", ".join(f"{c['case']} ({c['peak_to_peak_velocity']:.4f} m/s)" for c in q) or "none of the run cases"
    lines += ["", "Quasi-periodic family: the two-frequency (torus) harmonic balance is **not implemented** in this "
              f"version (docs/direct_methods.md); the time integration reaches it from {qtxt}."]
    return "\n".join(lines)
