"""The ``hb`` and ``bifurcation`` commands (registered by :mod:`squeal_model.cli`).

    hb CASE_OR_MODE [--harmonics H] [--json]
    hb CASE --torus [--torus-order K] [--json]
    bifurcation CYCLE --parameter NAME --range MIN:MAX [--start cycle|hopf] [--points N] [--json] [--out DIR]
                [--no-runs] [--torus CASE] [--track PRESET|FILE.json] [--track-position POS]
"""
from __future__ import annotations

import json
import math

from ..parameters import ValidationError
from .newton import HBError

__all__ = ["add_cli"]


def _model(args):
    from ..cli import _load_base, _params
    base = _load_base(args.base)
    return base, _params(args, base)


def _harmonics(h):
    if not (1 <= h <= 512):
        raise ValidationError([f"harmonics = {h!r} is outside the allowed range [1, 512]"], "hb")
    return h


def cmd_hb(args):
    from .study import hb_cycle
    base, params = _model(args)
    if args.normal_contact or args.contact_angle is not None:
        return _cmd_coupled(args, base, params)
    if args.torus:
        return _cmd_torus(args, base, params)
    try:
        c = hb_cycle(args.target, base, params, harmonics=_harmonics(args.harmonics), track=args.track,
                     track_position=args.track_position or "mid_span")
    except HBError as exc:
        raise ValidationError([str(exc)], "hb") from None
    from .periodic import refine_harmonics
    c2 = refine_harmonics(c, min(2 * c.harmonics, 1024))
    d = dict(c.to_dict(), convergence_2H=abs(c2.peak_to_peak_velocity / c.peak_to_peak_velocity - 1))
    if args.json:
        print(json.dumps(d, indent=1))
    else:
        stab = (f"{'stable' if c.stable else 'UNSTABLE'} ({'Hill' if c.rail is None else 'monodromy, on the rail ' + c.rail.label}"
                f": max non-trivial |mu| = {c.floquet_max:.6f})")
        print(f"HB cycle {c.name}: {c.frequency_hz:.4f} Hz, peak-to-peak contact velocity "
              f"{c.peak_to_peak_velocity:.6f} m/s, {stab}; H = {c.harmonics}, N = {c.samples} samples, residual {c.residual:.1e}, "
              f"mean shift U0 = {c.U0 * 1e6:.3f} um, {c.seconds:.3f} s; p-p change to H = {c2.harmonics}: "
              f"{d['convergence_2H']:.1e}")


def _coupled_run(case, base, params, contact_angle, rail=None):
    """The coupled contact's run of ``case`` (hermite at 25 us, 1 s) the coupled cycles start from, on ``rail``
    (a CoupledRail; None: the rigid rail)."""
    from ..parameters import IntegrationSettings
    from ..physics.coupled_run import simulate_coupled
    from ..physics.initial_conditions import resolve
    return simulate_coupled(resolve(case, base, params), base, params,
                            IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=1.0, output_interval=2.5e-5),
                            contact_angle=contact_angle, track=rail)


def _coupled_start(args, base, params, what: str):
    """(cycle, run, guess) of the coupled contact near args' case: the cycle (hb/coupled.py) from the last 20
    periods of its run."""
    from .coupled import coupled_rail, guess_from_run, solve_coupled_cycle
    if args.torus:
        raise ValidationError(["--normal-contact with --torus: the coupled cycle is periodic"], what)
    H = _harmonics(args.harmonics)
    if H > 64:
        raise ValidationError([f"--harmonics = {H} with --normal-contact: at most 64"], what)
    rail = coupled_rail(args.track, args.track_position or "mid_span")   # checked before the work
    run = _coupled_run(getattr(args, "target", None) or args.cycle, base, params, args.contact_angle, rail)
    guess = guess_from_run(run.t, run.ud, run.e, periods=20, harmonics=H)
    return solve_coupled_cycle(base, params, guess, contact_angle=args.contact_angle, rail=rail), run, guess


def _cmd_coupled(args, base, params):
    """hb --normal-contact: the coupled contact's cycle (hb/coupled.py) from the last periods of the case's run
    (hermite at 25 us, 1 s) with that run beside it."""
    import numpy as np
    from .coupled import coupled_multipliers
    c, run, guess = _coupled_start(args, base, params, "hb")
    mr = coupled_multipliers(c, base, params, contact_angle=args.contact_angle)
    tail = run.ud[len(run.ud) // 2:]
    d = dict(c.to_dict(), contact_angle_rad=run.contact_angle, floquet_max=mr.max_nontrivial,
             stable=bool(mr.max_nontrivial < 1), floquet_trivial_error=mr.trivial_error,
             time_integration={"frequency_hz": guess[3] / (2 * np.pi), "peak_to_peak_velocity": float(np.ptp(tail)),
                               "lost_steps": run.lost_steps, "track": None if c.rail is None else c.rail.label})
    if args.json:
        print(json.dumps(d, indent=1))
    else:
        on = "" if c.rail is None else f" on the rail {c.rail.label}"
        print(f"HB cycle of the coupled contact near {args.target} at {run.contact_angle:g} rad{on}: {c.frequency_hz:.4f} Hz, "
              f"peak-to-peak contact velocity {c.peak_to_peak_velocity:.6f} m/s, normal load {c.normal_load.min():.6g} "
              f"to {c.normal_load.max():.6g} N; H = {len(c.W)}, residual {c.residual:.1e} (the run{on}: "
              f"{d['time_integration']['frequency_hz']:.4f} Hz, {d['time_integration']['peak_to_peak_velocity']:.6f} "
              f"m/s); {'stable' if d['stable'] else 'UNSTABLE'} (monodromy: max non-trivial |mu| = "
              f"{mr.max_nontrivial:.6f})")


def _cmd_torus(args, base, params):
    from .study import torus_from_case
    if not (2 <= args.torus_order <= 40):
        raise ValidationError([f"torus-order = {args.torus_order!r} is outside the allowed range [2, 40]"], "hb")
    try:
        ts, ref = torus_from_case(args.target, base, params, K=args.torus_order, track=args.track,
                                  track_position=args.track_position or "mid_span")
    except HBError as exc:
        raise ValidationError([str(exc)], "hb") from None
    d = dict(ts.to_dict(), time_integration=ref)
    if args.json:
        print(json.dumps(d, indent=1))
    else:
        f1, f2 = ts.frequencies_hz
        on = "" if ts.rail is None else f" on the rail {ts.rail.label}"
        print(f"torus HB near {args.target}{on}: {'converged' if ts.converged else 'NOT converged'} ({ts.message}); "
              f"f1 = {f1:.3f} Hz, f2 = {f2:.3f} Hz (run: {ref['f1_hz']:.3f}, {ref['f2_hz']:.3f}), f2 - f1 = "
              f"{f2 - f1:.3f} Hz, 5 f2 - 6 f1 = {5 * f2 - 6 * f1:.3f} Hz; p-p {ts.peak_to_peak_velocity:.5f} m/s "
              f"(run {ref['peak_to_peak_velocity']:.5f}); K = {ts.K}, {len(ts.indices)} combinations, N = {ts.N}^2 "
              f"samples, residual {ts.residual:.1e}, {ts.seconds:.2f} s")


def _range(text):
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise ValidationError([f"range = {text!r} is not MIN:MAX"], "bifurcation") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValidationError([f"range = {text!r}: MIN and MAX must be finite"], "bifurcation")
    return lo, hi


def end_state_cases(base, params, cycle: str) -> list:
    """The initial conditions of the end-state runs for ``base``: V_0.1, the cycle's own mode (a
    modal disturbance of it, where CYCLE names a mode of the base; else 0L2 where the base has it)
    and All_unstable_V2.0 (the base's own unstable modes where it lacks the paper's ten),
    resolved before any work (initial_conditions.resolve: an error names what the base lacks)."""
    from ..physics.initial_conditions import CASES, resolve
    names = ["V_0.1"]
    if cycle in CASES:
        names.append(cycle)
    else:
        try:
            names.append(base.names[base.index(cycle)])
        except (KeyError, ValueError, ValidationError):
            if "0L2" in base.names:
                names.append("0L2")
    names.append("All_unstable_V2.0")
    ics = [resolve(n, base, params) for n in dict.fromkeys(names)]
    missing = [f"end-state case {ic.name!r} disturbs mode {m!r}, which the base does not have (its modes: "
               f"{', '.join(base.names[:10])}{', ...' if base.n_modes > 10 else ''}); or give --no-runs"
               for ic in ics for m in ic.modes if m not in base.names]
    if missing:
        raise ValidationError(missing, "bifurcation")
    return ics


def end_states(base, params, parameter, values, cases=None, duration=2.0, rail=None):
    """(value, p-p [m/s], case) of short time integrations (exponential scheme, 1e-5 s) at
    ``values`` of ``parameter`` from the initial conditions ``cases`` (default: end_state_cases of
    0L2); ``rail``: on that rail's blocks (track/blocks.py; None: rigid)."""
    from .. import IntegrationSettings, analyse, simulate
    from .bifurcations import params_at as _params_at
    cases = end_state_cases(base, params, "0L2") if cases is None else cases
    out = []
    for v in values:
        pr = _params_at(params, parameter, v)
        for ic in cases:
            res = simulate(ic, base, pr, IntegrationSettings(dt=1e-5, duration=duration, scheme="exponential"),
                           track=rail)
            out.append((float(v), float(analyse(res, window=min(1.25, 0.5 * duration)).peak_to_peak_velocity),
                        ic.name if hasattr(ic, "name") else str(ic)))
    return out


def torus_branch(base, params, case, parameter, lo, hi, n=20, rail=None):
    """(value, p-p [m/s], [f1, f2] [Hz]) of the torus near ``case``'s end state, continued in
    ``parameter`` over [lo, hi] in n steps each way from the operating point (stops where the
    torus Newton fails); ``rail``: on that rail's blocks (None: rigid)."""
    import numpy as np

    from .bifurcations import value_of
    from .study import torus_from_case
    from .torus import continue_torus
    try:
        ts, _ = torus_from_case(case, base, params, track=rail)
    except HBError as exc:
        raise ValidationError([str(exc)], "bifurcation --torus") from None
    v0 = value_of(params, parameter)
    ts.params_value = v0
    out = [(v0, ts.peak_to_peak_velocity, [float(f) for f in ts.frequencies_hz])]
    step = (hi - lo) / n
    for vals in (np.arange(v0 + step, hi + 1e-12 * abs(hi), step), np.arange(v0 - step, lo - 1e-12 * abs(lo), -step)):
        for t in continue_torus(base, ts, params, parameter, vals):
            if t.converged:
                out.append((t.params_value, t.peak_to_peak_velocity, [float(f) for f in t.frequencies_hz]))
    return sorted(out)


def _agg():
    import matplotlib
    matplotlib.use("Agg")


def _write_diagram(args, d: dict) -> None:
    """The current figure as bifurcation_<parameter>.png and d as bifurcation_<parameter>.json in --out
    (d gains "figure")."""
    import os

    import matplotlib.pyplot as plt
    os.makedirs(args.out, exist_ok=True)
    png = os.path.join(args.out, f"bifurcation_{args.parameter}.png")
    plt.savefig(png, dpi=120)
    plt.close("all")
    with open(os.path.join(args.out, f"bifurcation_{args.parameter}.json"), "w") as f:
        json.dump(d, f, indent=1)
    d["figure"] = png


def _cmd_coupled_bifurcation(args, base, params, lo, hi):
    """bifurcation --normal-contact: the coupled cycle of CYCLE's run continued both ways in the parameter
    (hb/coupled_continuation.py), its points' multipliers, the Hopf end; the end-state runs of the coupled
    contact from CYCLE at three values."""
    import numpy as np

    from .coupled_continuation import COUPLED_PARAMETERS, continue_coupled_cycle
    if args.parameter not in COUPLED_PARAMETERS:
        raise ValidationError([f"--parameter {args.parameter} with --normal-contact: one of "
                               f"{', '.join(COUPLED_PARAMETERS)}"], "bifurcation")
    if args.start != "cycle":
        raise ValidationError(["--start hopf with --normal-contact: the coupled branch starts from its cycle "
                               "(it finds the Hopf end itself)"], "bifurcation")
    c, run, _ = _coupled_start(args, base, params, "bifurcation")
    beta = run.contact_angle
    br = continue_coupled_cycle(c, base, params, args.parameter, lo, hi, contact_angle=beta, direction=0,
                                max_points=max(2, args.points // 2), stability=not args.no_stability)
    d = dict(br.to_dict(), contact_angle_rad=beta, case=args.cycle, track=None if c.rail is None else c.rail.label)
    runs = []
    if not args.no_runs:   # the end states of runs on the branch's rail
        for v in np.linspace(lo, hi, 5)[1:-1]:
            pr, ca = (params, float(v)) if args.parameter == "contact_angle" else \
                (params.replace(**{args.parameter: float(v)}), beta)
            r = _coupled_run(args.cycle, base, pr, ca, c.rail)
            runs.append((float(v), float(np.ptp(r.ud[len(r.ud) // 2:]))))
        d["time_integration"] = [{"value": v, "peak_to_peak_velocity": a, "case": args.cycle} for v, a in runs]
    if args.out:
        _agg()
        ax = br.plot()
        if runs:
            ax.plot(*zip(*runs), "x", color="C2", ms=7, label="time integration end states")
            ax.legend(fontsize=8)
        _write_diagram(args, d)
    if args.json:
        print(json.dumps(d, indent=1))
    else:
        print(f"branch of the coupled cycle near {args.cycle} at {beta:g} rad in {args.parameter}: {len(br.values)} "
              f"points, {br.seconds:.1f} s; end: {br.end}")
        if br.hopf:
            print(f"  hopf at {args.parameter} = {br.hopf['value']:.8g} ({br.hopf['frequency_hz']:.4f} Hz)")
        for b in br.bifurcations:
            print(f"  {b['kind'].replace('_', '-')} at {args.parameter} = {b['value']:.8g}: p-p "
                  f"{b['peak_to_peak_velocity']:.6f} m/s, {b['frequency_hz']:.4f} Hz, multiplier "
                  f"{complex(*b['multiplier']):.6f} ({b['located']})")
        if args.out:
            print(f"wrote {d['figure']}")


def cmd_bifurcation(args):
    import numpy as np

    from .continuation import continue_cycle
    from .study import hb_cycle
    base, params = _model(args)
    lo, hi = _range(args.range)
    if args.normal_contact or args.contact_angle is not None:
        return _cmd_coupled_bifurcation(args, base, params, lo, hi)
    if args.parameter == "contact_angle":
        raise ValidationError(["--parameter contact_angle needs --normal-contact (the coupled contact's branch)"],
                              "bifurcation")
    track = None if args.track in (None, "rigid") else args.track
    from ..track.blocks import track_blocks
    rail = track_blocks(track, args.track_position or "mid_span")   # checked before the work, as the cases
    ics = None if args.no_runs else end_state_cases(base, params, args.cycle)
    try:
        if args.start == "hopf":
            from .continuation import cycle_from_hopf
            from .hill import with_stability
            if not lo < hi:
                raise ValidationError([f"range {lo!r}:{hi!r} is empty: MIN must be below MAX"], "bifurcation")
            c = with_stability(cycle_from_hopf(base, params, args.cycle, args.parameter, lo, hi,
                                               harmonics=_harmonics(args.harmonics), rail=rail))
            br = continue_cycle(c, args.parameter, lo, hi, max_points=args.points,
                                stability=not args.no_stability)
        else:
            c = hb_cycle(args.cycle, base, params, harmonics=_harmonics(args.harmonics), track=rail)
            br = continue_cycle(c, args.parameter, lo, hi, max_points=args.points,
                                stability=not args.no_stability)
    except HBError as exc:
        raise ValidationError([str(exc)], "bifurcation") from None
    d = br.to_dict()
    torus = []
    if args.torus:
        torus = torus_branch(base, params, args.torus, args.parameter, lo, hi, rail=rail)
        d["torus_points"] = [{"value": v, "peak_to_peak_velocity": a, "frequencies_hz": f} for v, a, f in torus]
    runs = []
    if not args.no_runs:
        runs = end_states(base, params, args.parameter, np.linspace(lo, hi, 5)[1:-1] if hi > lo else [lo], ics,
                          rail=rail)
        d["time_integration"] = [{"value": v, "peak_to_peak_velocity": a, "case": cs} for v, a, cs in runs]
    if args.out:
        _agg()
        br.plot(runs=[(v, a) for v, a, _ in runs], torus=[(v, a) for v, a, _ in torus])
        _write_diagram(args, d)
    if args.json:
        print(json.dumps(d, indent=1))
    else:
        on = "" if rail is None else f" on the rail {rail.label}"
        print(f"branch of {c.name} in {args.parameter}{on}: {len(br.values)} points, {br.seconds:.1f} s; end: {br.end}")
        for b in br.bifurcations:
            print(f"  {b['kind']} at {args.parameter} = {b['value']:.6g}")
        if args.out:
            print(f"wrote {d['figure']}")


def add_cli(sub) -> None:
    from ..cli import _add_model_options
    from .continuation import PARAMETERS
    from .periodic import DEFAULT_HARMONICS
    sp = sub.add_parser("hb", help="periodic limit cycle by harmonic balance, Floquet stability by Hill's method")
    sp.add_argument("target", metavar="CASE_OR_MODE", help="a mode (0L2 or a number) or a Table 3 case")
    sp.add_argument("--harmonics", type=int, default=DEFAULT_HARMONICS, help=f"H (default {DEFAULT_HARMONICS})")
    sp.add_argument("--torus", action="store_true",
                    help="the quasi-periodic regime: two-frequency HB on a torus, started from the case's run")
    sp.add_argument("--torus-order", dest="torus_order", type=int, default=12,
                    help="K: combinations |k1| + |k2| <= K (default 12)")
    sp.add_argument("--json", action="store_true", help="print JSON")
    from ..cli import add_track_options
    add_track_options(sp, "its lateral mobility's fitted states added to the contact's receptance (the Floquet "
                          "multipliers from the monodromy matrix with the rail's states; --torus: the torus on the "
                          "rail, started from the case's run on it; --normal-contact: the coupled cycle on the rail's "
                          "lateral and vertical states, started from the run on it)")
    from ..cli import add_normal_contact_options
    add_normal_contact_options(sp, "its cycle (hb/coupled.py: the lateral velocity and the normal approach balanced "
                                   "together, started from the case's run)")
    _add_model_options(sp)
    sp.set_defaults(func=cmd_hb)
    sp = sub.add_parser("bifurcation", help="continuation of a periodic cycle in one parameter, bifurcations")
    sp.add_argument("cycle", metavar="CYCLE", help="the start cycle: a mode or a Table 3 case (as for hb)")
    from .coupled_continuation import COUPLED_PARAMETERS
    sp.add_argument("--parameter", required=True, choices=tuple(dict.fromkeys([*PARAMETERS, *COUPLED_PARAMETERS])),
                    help="continuation parameter (contact_angle: with --normal-contact)")
    sp.add_argument("--range", required=True, metavar="MIN:MAX", help="parameter range (its SI unit)")
    sp.add_argument("--start", choices=("cycle", "hopf"), default="cycle",
                    help="cycle: from the HB cycle of CYCLE at the given operating point (default); hopf: from "
                         "the Hopf point of mode CYCLE in the range (small cycle along the critical mode)")
    sp.add_argument("--points", type=int, default=100, help="at most this many points (default 100)")
    sp.add_argument("--harmonics", type=int, default=DEFAULT_HARMONICS, help=f"H (default {DEFAULT_HARMONICS})")
    sp.add_argument("--no-runs", action="store_true", help="skip the time-integration end states")
    sp.add_argument("--no-stability", dest="no_stability", action="store_true",
                    help="skip the points' Floquet multipliers (their stable and floquet_max are null; no PD/NS "
                         "points): on a rail or with --normal-contact they cost about 1 s a point")
    sp.add_argument("--torus", metavar="CASE", help="also continue the quasi-periodic torus found near CASE's end "
                    "state (e.g. All_unstable_V2.0) over the range, natural steps of range/20")
    sp.add_argument("--json", action="store_true", help="print JSON")
    sp.add_argument("--out", metavar="DIR", help="write the bifurcation diagram PNG and the branch JSON here")
    add_track_options(sp, "its lateral mobility's blocks in every balance of the branch (the Floquet multipliers "
                          "from the monodromy matrix with the rail's states, the Hopf start from the stability on "
                          "them, the end-state runs and the --torus branch on the rail)")
    add_normal_contact_options(sp, "the coupled cycle of CYCLE's run continued both ways (hb/coupled_continuation.py: "
                                   "its Hopf end, the points' multipliers from the monodromy matrix; with --track on "
                                   "the rail's lateral and vertical states, no end-state runs; no --torus or --start "
                                   "hopf)")
    _add_model_options(sp)
    sp.set_defaults(func=cmd_bifurcation)
