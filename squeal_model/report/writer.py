"""The reproduction report: figures (PNG), report.md and a self-contained report.html.

Figures are the counterparts of the paper's: equivalent damping against frequency, the
friction law with the initial creepages s0 = alpha + u_dot0 / V_x, contact velocity over
time, phase plots (u_dot against u) with the final cycle, spectra of the final cycles
(velocity and friction force) and modal projections q_dot_i Phi_i of the unstable modes.
The comparison table puts each finding of the paper (docs/model.md §9) beside ours:

    difference = ours - paper,  relative = (ours - paper) / paper.

matplotlib is imported here only.
"""
from __future__ import annotations

import base64
import html
import os

import numpy as np

from ..physics.initial_conditions import CASES, UNSTABLE_MODES
from ..physics.modal import default_base
from ..parameters import IntegrationSettings, ModelParameters

__all__ = ["write_report", "comparison_rows", "PAPER"]

PAPER = {"ptp_periodic": 0.1172, "ptp_quasi": 0.2042, "periodic_f": (385.0, 1855.0, 2775.0, 3750.0),
         "quasi_f": (384.6, 4763.2, 5792.8), "combo_f2_f1": 1029.6, "combo_2f1_f2": 3733.6}
SPECTRA_CASES = ("0L2", "0L4", "0L5", "0L6", "V_1.0")
PROJECTION_CASES = ("0L2", "0L4", "V_1.0", "0L8")


def _near(values, target, tol):
    values = [v for v in values if abs(v - target) <= tol]
    return float(np.mean(values)) if values else None


def comparison_rows(cases: list[dict]) -> list[tuple]:
    """(finding, paper, ours, difference, relative) rows over the settled cases; ours None
    when not found."""
    cases = [c for c in cases if c.get("settled", True)]
    per = [c for c in cases if c["regime"] == "periodic"]
    qp = [c for c in cases if c["regime"] == "quasi-periodic"]
    p385 = [c for c in per if abs(c["fundamentals_hz"][0] - 385) < 10]
    rows = []

    def add(label, paper, vals, unit):
        ours = float(np.mean(vals)) if vals else None
        rows.append((label, paper, ours, None if ours is None else ours - paper,
                     None if ours is None else (ours - paper) / paper, unit))

    add("p-p contact velocity, periodic (385 Hz) family", PAPER["ptp_periodic"],
        [c["peak_to_peak_velocity"] for c in p385], "m/s")
    add("p-p contact velocity, quasi-periodic family", PAPER["ptp_quasi"], [c["peak_to_peak_velocity"] for c in qp], "m/s")
    for f in PAPER["periodic_f"]:
        add(f"periodic fundamental near {f:.0f} Hz", f,
            [c["fundamentals_hz"][0] for c in per if abs(c["fundamentals_hz"][0] - f) < 20], "Hz")
    for f, lbl in zip(PAPER["quasi_f"], ("f0", "f1", "f2")):
        add(f"quasi-periodic fundamental {lbl}", f,
            [x for c in qp for x in c["fundamentals_hz"] if abs(x - f) < 20], "Hz")
    all_peaks = [p["frequency_hz"] for c in qp for p in c["combination_peaks"]]
    add("combination peak f2 - f1", PAPER["combo_f2_f1"], [x for x in all_peaks if abs(x - 1029.6) < 20], "Hz")
    add("combination peak 2 f1 - f2", PAPER["combo_2f1_f2"], [x for x in all_peaks if abs(x - 3733.6) < 20], "Hz")
    return rows


def _fmt(x, unit):
    if x is None:
        return "not found"
    return f"{x:.4f}" if unit == "m/s" else f"{x:.1f}"


class _Doc:
    """Blocks written both as Markdown and as self-contained HTML."""

    def __init__(self, out_dir):
        self.out_dir, self.md, self.html = out_dir, [], []

    def h(self, level, text):
        self.md.append("#" * level + " " + text + "\n")
        self.html.append(f"<h{level}>{html.escape(text)}</h{level}>")

    def p(self, text):
        self.md.append(text + "\n")
        self.html.append(f"<p>{html.escape(text)}</p>")

    def table(self, header, rows):
        self.md.append("| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n"
                       + "".join("| " + " | ".join(str(c) for c in r) + " |\n" for r in rows))
        self.html.append("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>"
                         + "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>"
                                   for r in rows) + "</table>")

    def fig(self, fig, name, caption):
        path = os.path.join(self.out_dir, name)
        fig.savefig(path, dpi=110, bbox_inches="tight")
        import matplotlib.pyplot as plt
        plt.close(fig)
        self.md.append(f"![{caption}]({name})\n\n*{caption}*\n")
        with open(path, "rb") as fh:
            data = base64.b64encode(fh.read()).decode("ascii")
        self.html.append(f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(caption)}">'
                         f"<figcaption>{html.escape(caption)}</figcaption></figure>")

    def raw_md(self, text):
        self.md.append(text + "\n")
        self.html.append("<pre>" + html.escape(text) + "</pre>")

    def write(self):
        with open(os.path.join(self.out_dir, "report.md"), "w") as fh:
            fh.write("\n".join(self.md))
        style = ("body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
                 "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px}"
                 "img{max-width:100%}figcaption{font-style:italic;color:#444}")
        with open(os.path.join(self.out_dir, "report.html"), "w") as fh:
            fh.write(f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Curve squeal reproduction</title>"
                     f"<style>{style}</style></head><body>{''.join(self.html)}</body></html>")


def _grid(n, ncols=4, w=3.2, h=1.9):
    import matplotlib.pyplot as plt
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(w * ncols, h * nrows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, axes.flat


def _friction_figure(st, p=None):
    import matplotlib.pyplot as plt
    from ..physics.contact import creep_stiffness
    from ..physics.friction import friction_law
    p = ModelParameters() if p is None else p
    op = p.operating
    f22 = creep_stiffness(p.contact, op.normal_load)
    s = np.linspace(-0.012, 0.035, 2000)
    mu, _ = friction_law(s, f22, op.normal_load, p.friction)
    fig, ax = plt.subplots(figsize=(8, 4.2))
    ax.plot(s * 1e3, mu, color="k", lw=1.2, label=r"$\mu(s)$")
    for name, ic in CASES.items():
        if ic.kind == "velocity":
            s0 = op.angle_of_attack * (1 + ic.epsilon)
            ax.plot(s0 * 1e3, friction_law(s0, f22, op.normal_load, p.friction)[0], "o", ms=5, label=name)
    ax.axvline(op.angle_of_attack * 1e3, color="C3", ls="--", lw=0.8, label=r"quasi-static $s=\alpha$")
    ax.set_xlabel(r"creepage $s$ [$10^{-3}$]")
    ax.set_ylabel(r"friction coefficient $\mu$ [-]")
    ax.set_title(f"Shen-Hedrick-Elkins law with falling friction (slope at alpha: {st.dmu_ds:.3f})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return fig


def _case(name, wheel):
    """(initial condition or case name, base, parameters, unstable modes) of a report's case."""
    if wheel is None:
        return name, default_base(), ModelParameters(), UNSTABLE_MODES
    return wheel.cases[name], wheel.base, wheel.params, wheel.unstable


def projection_envelopes(name, window=5e-3, output_interval=2e-5, wheel=None):
    """(t [s], envelopes [m/s] of |q_dot_i Phi_i| of the unstable modes) of a library run (``wheel``:
    a user's wheel, wheel_cases.WheelReport, and its case ``name``)."""
    from ..physics.integrate import simulate
    ic, base, params, unstable = _case(name, wheel)
    idx = [base.index(m) for m in unstable]
    res = simulate(ic, base, params, settings=IntegrationSettings(output_interval=output_interval, record_modes=True))
    proj = res.modal_projections[1:, idx]
    n = int(round(window / output_interval))
    env = np.abs(proj[: len(proj) // n * n]).reshape(-1, n, len(idx)).max(axis=1)
    te = res.t[1: len(proj) // n * n + 1].reshape(-1, n).mean(axis=1)
    return te, env


def library_spectra(name, output_interval=2e-6, f_max=7000.0, wheel=None):
    """(freq [Hz], |U_dot| [m/s], |F| [N]) of the final 1.25 s of a library run sampled every
    ``output_interval``: fine enough that the force harmonics do not alias (the FMU's 20 kHz
    samples fold the harmonics of the friction force above 10 kHz back into the band)."""
    from ..physics.analysis import spectrum
    from ..physics.integrate import simulate
    ic, base, params, _ = _case(name, wheel)
    res = simulate(ic, base, params, settings=IntegrationSettings(output_interval=output_interval))
    n = int(round(1.25 / output_interval))
    f, v = spectrum(res.ud[-n:], output_interval)
    _, F = spectrum(res.F[-n:], output_interval)
    keep = f <= f_max
    return f[keep], v[keep], F[keep]


def _projections_figure(projections, order=PROJECTION_CASES, unstable=UNSTABLE_MODES):
    import matplotlib.pyplot as plt
    names = [n for n in order if n in projections]
    fig, axes = plt.subplots(len(names), 1, figsize=(9, 2.4 * len(names)), sharex=True, squeeze=False)
    axes = axes[:, 0]
    for ax, name in zip(axes, names):
        te, env = projections[name]
        for j, m in enumerate(unstable):
            ax.semilogy(te, env[:, j], lw=1, label=m)
        ax.set_ylim(1e-7, 0.2)
        ax.set_ylabel(r"$|\dot q_i \Phi_i|$ [m/s]")
        ax.set_title(f"case {name}: modal projections of the unstable modes (5 ms envelope)", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=5, fontsize=7)
    axes[-1].set_xlabel("t [s]")
    return fig


def _wheel_intro(doc, wheel, summary):
    g = wheel.base.geometry
    geo = (f"rolling radius {wheel.params.contact.wheel_radius:g} m"
           + (f", mass {g.wheel_mass:.1f} kg" if g.wheel_mass is not None else "")
           + (f", radiating faces from r = {g.hub_radius:g} m" if g.hub_radius is not None else "")
           + ("" if g.given else " (the base file gives no geometry: the variable table's wheel)"))
    doc.p(f"The modal base is {wheel.source} ({wheel.base.n_modes} modes, {wheel.base.frequency_hz.min():.1f}-"
          f"{wheel.base.frequency_hz.max():.1f} Hz; {geo}). Its cases are its own (squeal_model/report/"
          f"wheel_cases.py): modal disturbances of its {len(wheel.unstable)} unstable modes "
          f"({', '.join(wheel.unstable)}) one by one and all together, and Table 3's velocity and displacement "
          "cases, at Table 1's operating point. The paper's findings, orbits and harmonic-balance sections are its "
          "wheel's and are left out. "
          + ("Its sound power is that of each mode's own radiation (the base's radiation_area_m2 column: the FE "
             "shape on the section's boundary by the axisymmetric boundary-element method, docs/sweep_and_radiation.md)."
             if wheel.base.radiation_area is not None else
             "Its sound power is the radiation model's family formula with this wheel's radii (the base has no "
             "radiation_area_m2 column)."))


def write_report(out_dir, summary, arrays, st, projections=None, extra_sections=(), spectra=None, wheel=None):
    """Write the figures, report.md and report.html into ``out_dir`` (``wheel``: the report of a
    user's wheel, wheel_cases.WheelReport)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cases = summary["cases"]
    names = [c["case"] for c in cases]
    doc = _Doc(out_dir)
    doc.h(1, "Curve squeal: reproduction of Arango Montoya et al. (Appl. Sci. 2025) through the FMU" if wheel is None
          else f"Curve squeal of the wheel {wheel.name} through its FMU (the model of Arango Montoya et al. 2025)")
    scheme, dt = summary.get("scheme", "newmark"), summary.get("time_step", 1e-6)
    doc.p(f"Every case ran through the {summary.get('fmu_kind', 'native')} FMU with fmpy: {summary['duration']:g} s "
          f"at a communication step of {summary['communication_step']:g} s, internal {scheme} step {dt:g} s, "
          f"{summary['jobs']} parallel "
          f"processes, {summary['runs_wall_seconds']:.1f} s of wall time for the runs."
          + (" The modal base is the project's 37-mode reconstruction of the paper's wheel (not the paper's "
             "finite-element base)." if wheel is None else ""))
    if wheel is not None:
        _wheel_intro(doc, wheel, summary)
    else:
        doc.h(2, "Comparison with the paper's findings")
        rows = comparison_rows(cases)
        doc.table(["finding", "paper", "this project", "difference", "relative"],
                  [(r[0], f"{_fmt(r[1], r[5])} {r[5]}", f"{_fmt(r[2], r[5])} {r[5]}" if r[2] is not None
                    else "not found (settled cases only)",
                    "" if r[3] is None else f"{r[3]:+.4g} {r[5]}", "" if r[4] is None else f"{100 * r[4]:+.2f} %")
                   for r in rows])
    kind = {c["case"]: (c["kind"] if "kind" in c else CASES[c["case"]].kind) for c in cases}
    phys = [c for c in cases if kind[c["case"]] != "modal"]
    fams = sorted({(c["regime"], round(c["fundamentals_hz"][0]) if c["regime"] == "periodic" else 0) for c in phys})
    doc.p("Physically-derived initial conditions reach: " + "; ".join(
        f"{r} {f} Hz" if f else r for r, f in fams)
        + (" (paper: only the 385 Hz periodic cycle or the quasi-periodic one)." if wheel is None else "."))
    doc.h(2, "Stability analysis (Table 2)" if wheel is None else "Stability analysis of the wheel")
    n_unst = int(np.count_nonzero(st.unstable))
    doc.fig(st.plot().figure, "fig_stability.png", f"Equivalent damping of all {len(st.unstable)} modes against "
            f"frequency; the {n_unst} unstable modes (xi_eq < 0) in red")
    doc.table(["mode", "name", "f [Hz]", "xi_eq", "growth rate [1/s]"],
              [(int(st.mode[i]), st.name[i], f"{st.frequency_hz[i]:.2f}", f"{st.damping_ratio[i]:.3e}",
                f"{st.growth_rate[i]:.3f}") for i in np.flatnonzero(st.unstable)])
    doc.fig(_friction_figure(st, None if wheel is None else wheel.params), "fig_friction.png", "Friction law with the initial creepages of the "
            "velocity cases (s0 = alpha (1 + eps))")
    doc.h(2, f"Final states of the {len(cases)} case{'s' if len(cases) != 1 else ''}")
    doc.table(["case", "regime", "fundamentals [Hz]", "p-p u_dot [m/s]", "settled", "energy residual",
               "L_W [dB re 1 pW]", "L_WA [dB(A)]"],
              [(c["case"], c["regime"], ", ".join(f"{f:.1f}" for f in c["fundamentals_hz"]),
                f"{c['peak_to_peak_velocity']:.4f}", "yes" if c["settled"] else "no",
                f"{c['energy_balance_residual']:.1e}", f"{c.get('sound_power_level_db', float('nan')):.1f}",
                f"{c.get('sound_power_level_dba', float('nan')):.1f}") for c in cases])
    fig, axes = _grid(len(names))
    for ax, n in zip(axes, names):
        a = arrays[n]
        ax.plot(a["t"], a["ud"], lw=0.3)
        ax.set_title(n, fontsize=8)
        ax.set_ylim(-0.15, 0.15)
        ax.tick_params(labelsize=7)
        ax.set_xlabel("t [s]", fontsize=7)
        ax.set_ylabel(r"$\dot u$ [m/s]", fontsize=7)
    fig.tight_layout()
    doc.fig(fig, "fig_time_histories.png", "Contact velocity over time for all cases")
    fig, axes = _grid(len(names))
    for ax, n in zip(axes, names):
        a = arrays[n]
        ax.plot(a["u_hist_phase"] * 1e6, a["ud_hist_phase"], lw=0.1, color="0.75", rasterized=True)
        ax.plot(a["phase_u"] * 1e6, a["phase_ud"], lw=0.6, color="C3")
        ax.set_title(n, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_xlabel(r"$u-U_{st}$ [$\mu$m]", fontsize=7)
        ax.set_ylabel(r"$\dot u$ [m/s]", fontsize=7)
    fig.tight_layout()
    doc.fig(fig, "fig_phase.png", "Phase plots: history (grey) and final limit cycle (red)")
    spectra_cases = SPECTRA_CASES if wheel is None else wheel.spectra_cases
    sel = [n for n in spectra_cases if n in arrays]
    if sel:
        spectra = spectra or {}
        fig, axes = plt.subplots(len(sel), 2, figsize=(12, 2.3 * len(sel)), squeeze=False)
        for row, n in zip(axes, sel):
            c = cases[names.index(n)]
            f, v, F = spectra[n] if n in spectra else library_spectra(n, wheel=wheel)
            row[0].semilogy(f, np.maximum(v, 1e-9), lw=0.6)
            row[1].semilogy(f, np.maximum(F, 1e-3), lw=0.6, color="C1")
            row[0].set_ylabel(r"$|\dot U|$ [m/s]")
            row[1].set_ylabel("|F| [N]")
            for ax in row:
                ax.set_title(f"{n}: {c['regime']}, " + ", ".join(f"{x:.1f}" for x in c["fundamentals_hz"]) + " Hz",
                             fontsize=9)
                ax.grid(alpha=0.3)
        for ax in axes[-1]:
            ax.set_xlabel("frequency [Hz]")
        fig.tight_layout()
        win = min(1.25, float(summary["duration"]))
        doc.fig(fig, "fig_spectra.png", f"Spectra of the final limit cycles (last {win:g} s, {1 / win:.1f} Hz resolution): "
                "contact velocity (left) and friction force (right). Computed from library runs of the same "
                "kernel sampled every 2 us: the FMU's 20 kHz samples are fine for the modes (up to 6.25 kHz) "
                "but would fold the friction force's harmonics above 10 kHz back into the band")
    def _levels(c):   # the case's band levels, or None (a run shorter than the FMU's monitor window has none)
        bands = c.get("third_octave_dba")
        if not isinstance(bands, dict) or c.get("sound_power_level_dba") is None:
            return None
        return None if any(v is None for v in bands.values()) else bands
    shown = [c for c in cases if c["case"] in spectra_cases and _levels(c)]
    if all("third_octave_dba" in c for c in cases) and shown:
        fig, ax = plt.subplots(figsize=(9, 4))
        width = 0.8 / max(len(shown), 1)
        for j, c in enumerate(shown):
            bands = list(c["third_octave_dba"])
            lv = np.array([c["third_octave_dba"][b] for b in bands])
            ax.bar(np.arange(len(bands)) + j * width, np.maximum(lv, 0), width,
                   label=f"{c['case']} ({c['sound_power_level_dba']:.1f} dB(A))")
        ax.set_xticks(np.arange(len(bands)) + 0.4, bands, rotation=90, fontsize=7)
        ax.set_xlabel("one-third-octave band centre [Hz]")
        ax.set_ylabel("L_WA [dB(A) re 1 pW]")
        ax.set_ylim(40, None)
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=8)
        doc.fig(fig, "fig_sound_power.png", "Radiated sound power of the final cycles in thirds of an octave, "
                "A-weighted (mode-wise radiation model of radiation.py, from the contact velocity)")
    order, unstable = (PROJECTION_CASES, UNSTABLE_MODES) if wheel is None else (wheel.projection_cases, wheel.unstable)
    projections = projections or {n: projection_envelopes(n, wheel=wheel) for n in order}
    doc.fig(_projections_figure(projections, order, unstable), "fig_modal_projections.png", "Mode competition: modal projections "
            "q_dot_i Phi_i of the unstable modes (library runs of the same kernel)")
    for title, text in extra_sections:
        doc.h(2, title)
        doc.raw_md(text)
    doc.h(2, "How to read this report")
    doc.p("Regime: periodic when every spectral peak of the final 1.25 s is a harmonic of one fundamental, "
          "quasi-periodic otherwise (see squeal_model/analysis.py). Peak-to-peak over the final 0.05 s. "
          "Settled: the two halves of the final window have the same peak-to-peak within 2 %. Energy residual: "
          "relative power balance of the Newmark run (trapezoidal quadrature, O(dt^2)).")
    doc.write()
