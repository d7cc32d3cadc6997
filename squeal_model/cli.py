"""Command line: ``python -m squeal_model {stability,cases,run,...}``.

Every command validates its input; a bad value prints one message naming the parameter,
its value and the allowed range, and the process exits with status 2 (no traceback).
"""
from __future__ import annotations

import argparse
import json
import math
import sys

from .parameters import ValidationError

__all__ = ["main", "COMMAND_MODULES"]

#: The modules that add commands beyond stability, cases and run (each has add_cli(sub)).
COMMAND_MODULES = ("report.reproduce", "fmu.build", "studies.curve_cli", "studies.squeal_map", "studies.orbit_study",
                   "hb.cli", "studies.sweep_cli", "modal_import.cli", "wheel.cli", "track.cli")


class CliError(Exception):
    pass


def _positive_float(name):
    def conv(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r} is not a number") from None
        if not (math.isfinite(v) and v > 0):
            raise argparse.ArgumentTypeError(f"{name} = {text!r} is outside the allowed range (0, inf)")
        return v
    return conv


def _load_base(path):
    from .bases import load_base
    return load_base(path)


def _params(args, base=None):
    """The model parameters of the options, for the wheel of ``base`` (its file's geometry:
    ModelParameters.for_base; None: the table's wheel)."""
    from .parameters import ModelParameters
    p = ModelParameters() if base is None else ModelParameters.for_base(base)
    changes = {k: getattr(args, k) for k in ("speed", "angle_of_attack", "normal_load", "mu0", "kappa", "lam",
                                             "contact_position", "longitudinal_creepage", "spin_creepage")
               if getattr(args, k, None) is not None}
    p = p.replace(**changes) if changes else p
    return p.validate()


def _add_model_options(sp):
    sp.add_argument("--base", metavar="CSV", help="modal base CSV file, or fe-generic (the generic wheel's FE base); "
                    "default: the shipped reconstruction")
    sp.add_argument("--speed", type=float, help="rolling speed V_x [m/s] (default 8.3333)")
    sp.add_argument("--angle-of-attack", dest="angle_of_attack", type=float,
                    help="angle of attack alpha [rad] (default 0.011)")
    sp.add_argument("--normal-load", dest="normal_load", type=float, help="normal load N [N] (default 51000)")
    sp.add_argument("--mu0", type=float, help="static friction coefficient [-] (default 0.3)")
    sp.add_argument("--kappa", type=float, help="friction-law parameter kappa [-] (default 0.05)")
    sp.add_argument("--lam", type=float, help="falling ratio lambda [-] (default 0.2)")
    sp.add_argument("--contact-position", dest="contact_position", type=float, metavar="M",
                    help="lateral contact position [m] in the base's phi@Y table (default 0)")
    sp.add_argument("--longitudinal-creepage", dest="longitudinal_creepage", type=float, metavar="XI",
                    help="held longitudinal creepage xi [-] in [-0.1, 0.1] (default 0): the combined creep law")
    sp.add_argument("--spin-creepage", dest="spin_creepage", type=float, metavar="PHI",
                    help="held spin creepage phi [1/m] in [-5, 5] (default 0): the combined creep law")


def cmd_stability(args):
    from .physics.stability import stability
    base = _load_base(args.base)
    if args.track_position is not None and args.track is None:
        raise ValidationError([f"--track-position = {args.track_position} without --track: give the track"], "stability")
    args.track_position = args.track_position or "mid_span"
    if args.track is not None:
        if args.normal_contact or args.contact_angle is not None:
            return _coupled_track_stability(args, base)
        return _track_stability(args, base)
    if args.normal_contact or args.contact_angle is not None:
        return _coupled_stability(args, base)
    params = _params(args, base)
    res = stability(base, params)
    if args.json:
        print(json.dumps(res.to_dict(), indent=1))
    else:
        op = params.operating
        law = (f" (the combined law at the held xi = {op.longitudinal_creepage:g}, phi = {op.spin_creepage:g} 1/m)"
               if op.has_creepages else "")
        print(res.table())
        print(f"\nmu_st = {res.mu_static:.5f}, dmu/ds = {res.dmu_ds:.4f}{law}; unstable: "
              f"{', '.join(res.unstable_modes) or 'none'}")


def _track_stability(args, base):
    from .physics.track_coupling import stability_on_track
    from .track.fit import rail_states
    params = _params(args, base)
    rail = rail_states(args.track, "lateral", args.track_position)
    res = stability_on_track(base, params, rail)
    if args.json:
        print(json.dumps(res.to_dict(), indent=1))
        return
    print(res.table())
    extra = "" if rail is None else (f"; the rail: {rail.n_states} states, fitted within {rail.max_error_db:.2f} dB "
                                     f"and {rail.max_error_deg:.1f} deg")
    print(f"\ntrack {args.track} ({args.track_position}){extra}; unstable: {', '.join(res.unstable_modes) or 'none'} "
          f"(rigid rail: {', '.join(res.rigid.unstable_modes) or 'none'})")
    for lam in res.rail_unstable:   # a root nearer no wheel mode: the rail's, or a wheel-rail merged pair's
        print(f"growing root of the rail: {abs(lam.imag) / (2 * math.pi):.2f} Hz, growth {lam.real:.3f} 1/s")


def _coupled_track_stability(args, base):
    import numpy as np
    from .physics.track_coupling import coupled_stability_on_track
    from .track.fit import rail_states
    params = _params(args, base)
    if args.normal_stiffness is not None:
        raise ValidationError(["--normal-stiffness with --track: the rail's coupled analysis takes Hertz's"], "stability")
    rails = [rail_states(args.track, d, args.track_position) for d in ("lateral", "vertical")]
    lam, growth, freq, rigid = coupled_stability_on_track(base, params, args.contact_angle, *rails)
    rows = [{"name": rigid.name[i], "frequency_hz": float(freq[i]), "growth_rate": float(growth[i]),
             "rigid_frequency_hz": float(rigid.frequency_hz[i]), "rigid_growth_rate": float(rigid.growth_rate[i]),
             "rigid_mechanism": rigid.mechanism[i]} for i in range(len(growth))]
    if args.json:
        print(json.dumps({"contact_angle_rad": rigid.contact_angle, "track": args.track,
                          "track_position": args.track_position, "modes": rows}, indent=1))
        return
    print(f"{'name':>8} {'f rail [Hz]':>12} {'sigma rail':>11} {'f rigid [Hz]':>13} {'sigma rigid':>12}  mechanism (rigid)")
    for r in rows:
        print(f"{r['name']:>8} {r['frequency_hz']:>12.2f} {r['growth_rate']:>11.3f} {r['rigid_frequency_hz']:>13.2f} "
              f"{r['rigid_growth_rate']:>12.3f}  {r['rigid_mechanism']}")
    grow = [r["name"] for r in rows if r["growth_rate"] > 0]
    print(f"\ntrack {args.track} ({args.track_position}), lateral and vertical, contact angle "
          f"{rigid.contact_angle:g} rad; growing on the rail: {', '.join(grow) or 'none'} (rigid: "
          f"{', '.join(rigid.unstable_modes) or 'none'})")
    picked = growth + 2j * math.pi * freq
    grows = (lam.real > 1e-9 * np.abs(lam) + 1e-9) & (lam.imag >= 0)     # above round-off (the integrators: 0)
    for root in lam[grows]:   # a root no wheel mode took: the rail's, or a merged pair's
        if not any(abs(root - x) <= 1e-9 * abs(root) for x in picked):
            print(f"growing root of the rail: {root.imag / (2 * math.pi):.2f} Hz, growth {root.real:.3f} 1/s")


def _coupled_stability(args, base):
    from .physics.mode_coupling import coupled_stability
    params = _params(args, base)
    res = coupled_stability(base, params, contact_angle=args.contact_angle, normal_stiffness=args.normal_stiffness)
    if args.json:
        print(json.dumps(res.to_dict(), indent=1))
    else:
        print(res.table())
        print(f"\ncontact angle {res.contact_angle:g} rad, normal stiffness {res.normal_stiffness:.4g} N/m, "
              f"g = {res.g:.4g} N s/m, h = dF/dN = {res.h:.4f}; unstable: "
              + (", ".join(f"{n} ({m})" for n, m in zip(res.name, res.mechanism) if m) or "none"))


def cmd_cases(args):
    from .physics.initial_conditions import case_names
    print("\n".join(case_names()))


def run_summary(res, lc) -> dict:
    d = lc.to_dict()
    d.update({"energy_balance_residual": res.energy_balance_residual,
              "energy_balance_residual_consistent": res.energy["residual_consistent"],
              "integration_seconds": res.integration_seconds, "duration": res.settings.duration,
              "dt": res.settings.dt, "scheme": res.settings.scheme,
              "newton_iterations_per_step": res.newton_iterations_per_step})
    return d


def cmd_run(args):
    from .physics.analysis import analyse
    from .physics.integrate import simulate
    from .parameters import IntegrationSettings
    from .studies.sweep import DEFAULT_DT
    dt = DEFAULT_DT[args.scheme] if args.dt is None else args.dt
    settings = IntegrationSettings(dt=dt, duration=args.duration, output_interval=args.output_interval,
                                   record_modes=bool(args.out), scheme=args.scheme).validate()
    from .physics.analysis import too_short
    short = too_short(args.duration, settings.output_interval, "--duration", "--output-interval")
    if short:
        raise ValidationError(short, "run")
    from .physics.initial_conditions import resolve
    base = _load_base(args.base)
    params = _params(args, base)
    modes = [m.strip() for m in args.modes.split(",") if m.strip()] if args.modes else None
    ic = resolve(args.case, base, params, epsilon=args.epsilon, kind=args.kind, modes=modes)
    res = simulate(ic, base, params, settings, track=args.track, track_position=args.track_position or "mid_span",
                   normal_contact=args.normal_contact, contact_angle=args.contact_angle)
    lc = analyse(res)
    summary = run_summary(res, lc)
    summary["track"] = "rigid" if res.rail is None else res.rail.label
    if res.normal_load is not None:
        summary.update(normal_contact=True, contact_angle_rad=res.contact_angle, lost_steps=res.lost_steps,
                       normal_load_min_n=float(res.normal_load.min()), normal_load_max_n=float(res.normal_load.max()))
    if args.out:
        import numpy as np
        np.savez_compressed(args.out, t=res.t, u=res.u, ud=res.ud, F=res.F,
                            modal_projections=res.modal_projections, mode_names=np.array(res.base.names))
        summary["out"] = args.out
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        funds = ", ".join(f"{f:.1f}" for f in lc.fundamentals_hz)
        print(f"case {lc.name}: {lc.regime}, " + (f"fundamentals {funds} Hz, " if funds else "no fundamental, ") +
              f"peak-to-peak contact velocity {lc.peak_to_peak_velocity:.4f} m/s"
              f"{'' if lc.settled else ' (not settled)'}")
        print(f"energy-balance residual {res.energy_balance_residual:.2e}; integration {res.integration_seconds:.3f} s "
              f"({settings.scheme}, dt = {settings.dt:g} s)"
              + ("" if res.rail is None else f"; on the rail {res.rail.label} ({len(res.final_rail_state[0])} blocks)"))
        if res.normal_load is not None:
            print(f"normal contact at {res.contact_angle:g} rad: normal load {res.normal_load.min():.6g} to "
                  f"{res.normal_load.max():.6g} N, " + (f"out of contact for {res.lost_steps} steps"
                                                        if res.lost_steps else "always in contact"))
        if args.out:
            print(f"wrote {args.out}")


def add_track_options(sp, what: str):
    """--track and --track-position (docs/track.md), for every command that takes the rail."""
    sp.add_argument("--track", metavar="PRESET|FILE.json|rigid",
                    help=f"the rail under the contact, {what} (a track preset, a track file, or rigid: the paper's "
                         "rigid rail, the default); docs/track.md")
    sp.add_argument("--track-position", dest="track_position", choices=("mid_span", "above_sleeper"),
                    default=None, help="with --track: where along the rail the wheel stands (default mid_span)")


def add_normal_contact_options(sp, what: str):
    """--normal-contact and --contact-angle RAD (docs/mode_coupling.md), for the commands that run the coupled
    contact in time (run, sweep) or balance its cycle (hb)."""
    sp.add_argument("--normal-contact", dest="normal_contact", action="store_true",
                    help=f"the contact in its normal and lateral directions, {what}: the nonlinear Hertz normal force "
                         "on the modes, loss of contact allowed, the creep force at the varying load (needs the "
                         "base's phi_normal column; docs/mode_coupling.md)")
    sp.add_argument("--contact-angle", dest="contact_angle", type=float, metavar="RAD",
                    help="contact angle beta [rad] in [-1.5, 1.5] (implies --normal-contact; default the base's)")


def build_parser():
    ap = argparse.ArgumentParser(prog="python -m squeal_model",
                                 description="Falling-friction railway curve squeal model (Arango Montoya et al. 2025)")
    sub = ap.add_subparsers(dest="command", required=True)
    sp = sub.add_parser("stability", help="complex-eigenvalue stability table (Table 2); with --normal-contact the "
                        "coupled normal and lateral contact and each unstable mode's mechanism")
    _add_model_options(sp)
    sp.add_argument("--json", action="store_true", help="print JSON")
    sp.add_argument("--normal-contact", dest="normal_contact", action="store_true",
                    help="couple the normal contact (Hertz spring, friction following the normal load): needs the "
                         "base's phi_normal column for mode coupling (docs/mode_coupling.md)")
    sp.add_argument("--contact-angle", dest="contact_angle", type=float, metavar="RAD",
                    help="contact angle beta [rad] in (-pi/2, pi/2) (implies --normal-contact; default the base's)")
    add_track_options(sp, "fitted to states: its lateral mobility, and with --normal-contact its vertical one too")
    sp.add_argument("--normal-stiffness", dest="normal_stiffness", type=float, metavar="N_PER_M",
                    help="normal contact stiffness [N/m] in [0, 1e12] (default Hertz's at the normal load)")
    sp.set_defaults(func=cmd_stability)
    sp = sub.add_parser("cases", help="list the 22 initial-condition cases (Table 3)")
    sp.set_defaults(func=cmd_cases)
    sp = sub.add_parser("run", help="integrate one case and analyse its limit cycle")
    sp.add_argument("case", help="a Table 3 case (see `cases`), quasi_static, a mode of the base (name or number: "
                                 "a modal disturbance of it), or custom (with --kind, --epsilon, --modes)")
    sp.add_argument("--epsilon", type=float, default=None, help="disturbance ratio eps [-] (default: the case's; "
                                                                "0.1 for a mode or custom)")
    sp.add_argument("--kind", choices=("velocity", "displacement", "modal"), default=None,
                    help="custom: the kind of disturbance (default velocity)")
    sp.add_argument("--modes", default=None, help="custom modal: comma-separated mode names or numbers")
    sp.add_argument("--duration", type=_positive_float("duration"), default=2.0, help="simulated time [s] (default 2)")
    sp.add_argument("--scheme", choices=("newmark", "exponential", "hermite"), default="newmark",
                    help="time integration: newmark (average acceleration, the paper's; default), exponential "
                         "(each mode exact, contact force held first-order over the step) or hermite (cubic "
                         "Hermite hold of the force; docs/exponential.md)")
    sp.add_argument("--dt", type=_positive_float("dt"), default=None,
                    help="time step [s] (default 1e-6 with newmark, 1e-5 with exponential, 2.5e-5 with hermite)")
    sp.add_argument("--output-interval", dest="output_interval", type=_positive_float("output_interval"),
                    default=None, help="recording interval [s] (default 1e-5, or the smallest multiple of "
                                       "--dt above it: 2.5e-5 with hermite)")
    sp.add_argument("--json", action="store_true", help="print one JSON object")
    sp.add_argument("--out", metavar="FILE.npz", help="save time histories and modal projections")
    _add_model_options(sp)
    add_track_options(sp, "in the time step: its lateral mobility fitted to states beside the wheel's modes; "
                          "the exact schemes (hermite, exponential) are the ones to use on a rail")
    add_normal_contact_options(sp, "in the time step, every scheme")
    sp.set_defaults(func=cmd_run)
    import importlib
    for module in COMMAND_MODULES:  # each registers its own subcommands with add_cli(sub)
        importlib.import_module(f"squeal_model.{module}").add_cli(sub)
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        args.func(args)
    except (ValidationError, CliError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    except OSError as exc:   # a file the user named: cannot be read or written (no such folder, permissions, ...)
        where = f" {exc.filename!r}" if getattr(exc, "filename", None) else ""
        print(f"error: cannot use the file{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the CLI never shows a traceback
        from .physics.integrate import SimulationError
        kind = "run failed" if isinstance(exc, SimulationError) else f"unexpected {type(exc).__name__}"
        print(f"error: {kind}: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
