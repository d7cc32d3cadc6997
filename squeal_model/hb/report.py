"""The reproduction report's section on the direct methods: the harmonic-balance cycles of
the periodic families beside the time integration's end states of the same-named cases.

    rows = direct_rows()                 # HB (H = 32) + Hill for 0L2, 0L4, 0L5, 0L6 (~0.5 s) and the
                                         # torus (K = 12) near All_unstable_V2.0 (its 2 s run, fit, Newton: 2-5 s)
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
    try:
        from .study import torus_from_case
        ts, ref = torus_from_case("All_unstable_V2.0", K=12)
        out.append({"name": "torus", **ts.to_dict(), "time_integration": ref})
    except Exception as exc:  # noqa: BLE001
        out.append({"name": "torus", "error": str(exc)})
    return out


def direct_markdown(rows: list, cases: list) -> str:
    by = {c["case"]: c for c in cases}
    lines = ["| family (start mode) | HB f [Hz] | HB p-p [m/s] | Hill max non-trivial abs(mu) | HB stability | "
             "time integration of the case: f [Hz], p-p [m/s] | p-p difference |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["name"] == "torus":
            continue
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
    torus = [r for r in rows if r["name"] == "torus"]
    if torus and "error" not in torus[0] and torus[0]["converged"]:
        t, ref = torus[0], torus[0]["time_integration"]
        f1, f2 = t["frequencies_hz"]
        c = by.get(ref["case"])
        lines += ["", "Quasi-periodic family, computed directly as a 2-torus (frequencies f1, f2; "
                  f"K = {t['K']}, {t['harmonics']} combinations, residual {t['residual']:.1e}, {t['seconds']:.1f} s):",
                  "", "| | f1 [Hz] | f2 [Hz] | f2 - f1 [Hz] | 2 f1 - f2 [Hz] | 5 f2 - 6 f1 [Hz] | p-p [m/s] |",
                  "|---|---|---|---|---|---|---|",
                  f"| torus HB | {f1:.3f} | {f2:.3f} | {f2 - f1:.3f} | {2 * f1 - f2:.3f} | {5 * f2 - 6 * f1:.3f} | "
                  f"{t['peak_to_peak_velocity']:.5f} |",
                  f"| library run of {ref['case']} ({ref['scheme']}, 1e-6 s) | {ref['f1_hz']:.3f} | {ref['f2_hz']:.3f} | "
                  f"{ref['f2_hz'] - ref['f1_hz']:.3f} | {2 * ref['f1_hz'] - ref['f2_hz']:.3f} | "
                  f"f0 = {min(ref['fundamentals_hz']):.3f} | {ref['peak_to_peak_velocity']:.5f} |"]
        if c is not None:
            lines.append(f"| the report's FMU run of {ref['case']} | {', '.join(f'{f:.1f}' for f in c['fundamentals_hz'])} "
                         f"| | | | | {c['peak_to_peak_velocity']:.5f} |")
        lines += ["", "The FMU runs use the report's scheme (Newmark at 1e-6 s by default), whose period error "
                  "(omega h)^2 / 12 lowers f1 and f2 by about 0.4 and 0.6 Hz; the torus and the library run are "
                  "exact in time for the free modes. The torus's stability is not computed."]
        return "\n".join(lines)
    err = torus[0].get("error", torus[0].get("message", "")) if torus else "not run"
    q = [by[n] for n in QUASI_CASES if n in by and by[n]["regime"] == "quasi-periodic"]
    qtxt = ", ".join(f"{c['case']} ({c['peak_to_peak_velocity']:.4f} m/s)" for c in q) or "none of the run cases"
    lines += ["", f"Quasi-periodic family: the torus harmonic balance did not give a solution here ({err}); "
              f"the time integration reaches it from {qtxt}."]
    return "\n".join(lines)
