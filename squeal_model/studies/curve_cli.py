"""The ``curve`` command: a curve negotiation for one or several radii (see curve.py).

    python -m squeal_model curve [--radius M ...] [--speed KMH] [--cant MM] [--tangent M]
        [--transition M] [--length M] [--out DIR] [--json] [--master libcosim|ecos|fmpy]
        [--step S] [--scheme hermite|exponential|newmark] [--time-step S]
        [--wheel-fmu FMU | --base CSV] [--wheelbase M] [--wheel-load N] [--wheel-radius M] [--track NAME]
        [--contact-distance M] [--conicity X] [--flangeway-clearance M] [--creep-ratio X] [--cg-height M]

Every option is checked first (one message naming it, exit status 2); each radius writes its
SSP archive ``DIR/curve_R<radius>.ssp``, runs it in the master, and writes a plot and a summary
row. The wheels' scheme defaults to hermite, the wheel FMU's; ``--time-step`` to the scheme's own
default (curve.default_time_step: 2.5e-5 s hermite, 1e-5 s exponential, 1e-6 s newmark), as ``run``
does. ``--wheel-fmu`` runs another wheel FMU (FMI 2.0 co-simulation with the wheel's inputs and
outputs: one of ``build-fmu --base CSV --name NAME``), ``--base`` builds one from a modal base into
``DIR`` first (named ``Wheel_<file stem>``). The bogie's parameters are options (the variable
table's by default); its rolling radius is the wheel's: the ``--base`` file's (physics/geometry.py)
or the ``--wheel-fmu``'s start value of ``wheel_radius``, unless ``--wheel-radius`` is given.
"""
from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

from .curve import CURVE_SCHEME, _fmus, default_time_step, run_curve, step_problems
from ..physics.curving import BogieParameters, Route
from .ssp_run import require_master
from ..parameters import SCHEMES, ValidationError, check_range

__all__ = ["add_cli"]


def add_cli(sub):
    sp = sub.add_parser("curve", help="a curve negotiation: CurvingBogie and two CurveSquealWheel FMUs (SSP)")
    sp.add_argument("--radius", type=float, nargs="+", default=[150.0], metavar="M", help="curve radius [m] (150)")
    sp.add_argument("--speed", type=float, default=30.0, metavar="KMH", help="vehicle speed [km/h] (30)")
    sp.add_argument("--cant", type=float, default=0.0, metavar="MM", help="cant of the curve [mm] (0)")
    sp.add_argument("--tangent", type=float, default=20.0, metavar="M", help="tangent before the curve [m] (20)")
    sp.add_argument("--transition", type=float, default=10.0, metavar="M", help="entry transition [m] (10)")
    sp.add_argument("--length", type=float, default=90.0, metavar="M", help="route length simulated [m] (90)")
    sp.add_argument("--out", default="curve", metavar="DIR", help="output folder (default curve/)")
    sp.add_argument("--json", action="store_true", help="print the summary as JSON")
    sp.add_argument("--master", choices=("libcosim", "ecos", "fmpy"), default="libcosim",
                    help="co-simulation master that runs the .ssp archive (libcosim)")
    sp.add_argument("--step", type=float, default=1e-3, metavar="S", help="communication step [s] (1e-3)")
    sp.add_argument("--creepages", action="store_true",
                    help="connect the bogie's longitudinal creepages to the wheels (the combined creep law; a "
                         "linear tread-contact estimate, weakest in flange contact: studies/curve.py)")
    sp.add_argument("--scheme", choices=SCHEMES, default=CURVE_SCHEME,
                    help=f"the wheels' integration scheme ({CURVE_SCHEME})")
    sp.add_argument("--time-step", dest="time_step", type=float, default=None, metavar="S",
                    help="the wheels' internal time step [s] (default the scheme's: "
                         f"{default_time_step('hermite'):g} hermite, {default_time_step('exponential'):g} exponential, "
                         f"{default_time_step('newmark'):g} newmark)")
    g = sp.add_mutually_exclusive_group()
    g.add_argument("--wheel-fmu", dest="wheel_fmu", metavar="FMU", default=None,
                   help="the wheels' FMU (FMI 2.0 co-simulation, e.g. from build-fmu --base CSV --name NAME; "
                        "default: the shipped one)")
    g.add_argument("--base", metavar="CSV", default=None,
                   help="build the wheels' FMU with this modal base baked in (into --out) and run it")
    bg = sp.add_argument_group("bogie (default: the variable table's, the paper's vehicle)")
    bg.add_argument("--wheelbase", type=float, default=None, metavar="M",
                    help=f"bogie wheelbase 2a [m] ({2 * BogieParameters().semi_wheelbase:g})")
    bg.add_argument("--wheel-load", dest="static_wheel_load", type=float, default=None, metavar="N",
                    help=f"static wheel load N0 [N] ({BogieParameters().static_wheel_load:g}; half the axle load)")
    bg.add_argument("--wheel-radius", dest="wheel_radius", type=float, default=None, metavar="M",
                    help=f"nominal rolling radius r0 [m] (the --base file's or the --wheel-fmu's wheel_radius; "
                         f"else {BogieParameters().wheel_radius:g})")
    for opt, field, unit in (("--contact-distance", "contact_distance", "m"), ("--conicity", "conicity", "-"),
                             ("--flangeway-clearance", "flangeway_clearance", "m"),
                             ("--creep-ratio", "creep_ratio", "-"), ("--cg-height", "cg_height", "m")):
        bg.add_argument(opt, dest=field, type=float, default=None, metavar=unit.upper() if unit != "-" else "X",
                        help=f"{field.replace('_', ' ')} [{unit}] ({getattr(BogieParameters(), field):g})")
    sp.add_argument("--track", default=None, metavar="NAME",
                    help="the rail under both wheels: a track the wheel FMU carries (a preset at mid-span, or "
                         "PRESET@above_sleeper: the FMU parameter track; default rigid); docs/track.md")
    sp.add_argument("--normal-contact", dest="normal_contact", action="store_true",
                    help="the wheels' coupled normal contact (the FMU parameter normal_contact: the Hertz normal force "
                         "on the modes, with --track the rail in both directions; docs/mode_coupling.md); needs a base "
                         "with the normal shapes: --base fe-generic, a file written by wheel, or a --wheel-fmu built "
                         "with one")
    sp.add_argument("--squeal-level", dest="squeal_level", type=float, default=90.0, metavar="DBA",
                    help="radiated L_WA [dB(A) re 1 pW] above which an active wheel counts as squealing (90)")
    sp.set_defaults(func=_cmd)


def _wheel_problems(args) -> list:
    """--wheel-fmu: an FMI 2.0 co-simulation FMU with the wheel's inputs and recorded outputs; --base: a
    modal base the core reads (its own messages)."""
    from .curve import RECORD_BOOL, RECORD_WHEEL, WHEEL_INPUTS
    p = []
    if args.wheel_fmu is not None:
        path = Path(args.wheel_fmu)
        try:
            from fmpy import read_model_description
            md = read_model_description(str(path))
        except Exception as exc:  # noqa: BLE001 - any unreadable file: one message naming it
            return [f"--wheel-fmu = {args.wheel_fmu!r} cannot be read as an FMU ({type(exc).__name__}: {exc})"]
        have = {v.name: v.causality for v in md.modelVariables}
        need = {**{n: "input" for n in WHEEL_INPUTS}, **{n: "output" for n in RECORD_WHEEL + RECORD_BOOL}}
        missing = sorted(n for n, c in need.items() if have.get(n) != c)
        if md.fmiVersion != "2.0" or md.coSimulation is None:
            p.append(f"--wheel-fmu = {args.wheel_fmu!r} is FMI {md.fmiVersion}"
                     f"{'' if md.coSimulation else ' without co-simulation'}; the SSP masters take the FMI 2.0 "
                     "co-simulation wheel FMU")
        elif missing:
            p.append(f"--wheel-fmu = {args.wheel_fmu!r} is not a wheel FMU of this model: it lacks "
                     f"{', '.join(missing)}")
    if args.base is not None:
        from ..bases import load_base
        try:
            b = load_base(args.base)
            if getattr(args, "normal_contact", False) and b.phi_normal is None:
                p.append(f"--normal-contact with --base = {args.base!r}: the base has no phi_normal column (the shapes "
                         "along the contact normal); give fe-generic or a base written by wheel or import-modes")
        except (ValidationError, OSError, ValueError) as exc:
            p.append(f"--base = {args.base!r}: {exc}")
    elif getattr(args, "normal_contact", False) and args.wheel_fmu is None:
        p.append("--normal-contact needs the wheels' normal shapes, which the shipped wheel FMU's base lacks: give "
                 "--base fe-generic (or a base written by wheel or import-modes), or a --wheel-fmu built with one")
    return p


def _wheel_fmu(args, out: Path):
    """The wheels' FMU: --wheel-fmu, one built from --base into out (its own name), or None (the shipped)."""
    if args.wheel_fmu is not None:
        return Path(args.wheel_fmu)
    if args.base is None:
        return None
    from ..fmu.build import build_all, wheel_identifier
    name = wheel_identifier(Path(args.base).stem)
    return build_all(out, base=args.base, quiet=True, kinds=("fmi2",), name=name)["fmi2"]


BOGIE_OPTIONS = ("static_wheel_load", "wheel_radius", "contact_distance", "conicity", "flangeway_clearance",
                 "creep_ratio", "cg_height")


def _wheel_radius(args):
    """The wheels' rolling radius [m] the bogie takes: --wheel-radius, else the --base file's
    (physics/geometry.py), else the --wheel-fmu's start value of wheel_radius, else None."""
    if args.wheel_radius is not None:
        return args.wheel_radius
    if args.base is not None:
        from ..bases import load_base
        return load_base(args.base).geometry.wheel_radius
    if args.wheel_fmu is not None:
        from fmpy import read_model_description
        for v in read_model_description(str(args.wheel_fmu)).modelVariables:
            if v.name == "wheel_radius" and v.start is not None:
                return float(v.start)
    return None


def bogie_of(args) -> BogieParameters:
    """The bogie of the options (the table's for every option not given); ValidationError naming
    the options out of range."""
    kw = {k: getattr(args, k) for k in BOGIE_OPTIONS if getattr(args, k, None) is not None}
    if getattr(args, "wheelbase", None) is not None:
        kw["semi_wheelbase"] = 0.5 * args.wheelbase
    r0 = _wheel_radius(args)
    if r0 is not None:
        kw["wheel_radius"] = r0
    bogie = BogieParameters(**kw)
    p = bogie.problems("")
    opt = {"semi_wheelbase": "--wheelbase", "static_wheel_load": "--wheel-load",
           **{k: "--" + k.replace("_", "-") for k in BOGIE_OPTIONS if k != "static_wheel_load"}}
    out = []
    for line in p:
        name = line.split(" ", 1)[0]
        if name == "semi_wheelbase":
            out.append(f"--wheelbase = {2 * bogie.semi_wheelbase!r} m: semi_wheelbase = {line.split(' = ', 1)[1]}")
        else:
            out.append(f"{opt.get(name, name)}: {line}")
    if out:
        raise ValidationError(out, "curve options")
    return bogie


def _options(args):
    """Check every option (one message each, naming it), then the route and bogie."""
    p = []
    for r in args.radius:
        check_range(p, "--radius", r, 0.0, 1e5, lo_open=True, unit="m")
    check_range(p, "--speed", args.speed, 0.0, 360.0, lo_open=True, unit="km/h")
    check_range(p, "--cant", args.cant, 0.0, 200.0, unit="mm")
    check_range(p, "--tangent", args.tangent, 0.0, 1e5, unit="m")
    check_range(p, "--transition", args.transition, 0.0, 1e4, unit="m")
    check_range(p, "--length", args.length, 0.0, 1e5, lo_open=True, unit="m")
    args.time_step = default_time_step(args.scheme) if args.time_step is None else args.time_step
    p += step_problems(args.step, args.time_step, args.scheme,
                       {"step": "--step", "time_step": "--time-step", "scheme": "--scheme"})
    check_range(p, "--squeal-level", args.squeal_level, 0.0, 200.0, unit="dB(A)")
    names = [f"curve_R{r:g}" for r in args.radius]   # the files of each radius
    same = sorted({n for n in names if names.count(n) > 1})
    if same:
        p.append(f"--radius: {', '.join(same)} would be written by more than one radius (radii that agree to 6 "
                 "digits, or repeated); give each radius once")
    if not p and args.length / (args.speed / 3.6) < args.step:
        p.append(f"--length = {args.length!r} m at --speed = {args.speed!r} km/h takes "
                 f"{args.length / (args.speed / 3.6):.4g} s, less than one --step = {args.step!r} s")
    if not p and args.tangent >= args.length:
        p.append(f"--tangent = {args.tangent!r} m is not shorter than the route, --length = {args.length!r} m "
                 "(the route is the tangent, the transition and the full curve)")
    elif not p and args.tangent + args.transition >= args.length:
        p.append(f"--transition = {args.transition!r} m is longer than the route after the tangent "
                 f"(--length - --tangent = {args.length - args.tangent!r} m); allowed range "
                 f"[0, {args.length - args.tangent!r}) m")
    wheel = _wheel_problems(args)
    p += wheel
    if args.track is not None and args.track != "rigid" and args.wheel_fmu is None:
        from ..physics.wheel_model import carried_tracks
        names = ["rigid"] + [n for n, *_ in carried_tracks()]
        if args.track not in names:
            p.append(f"--track = {args.track!r} is not a track the wheel FMU carries; allowed: {', '.join(names)}")
    if not wheel:
        try:
            args.bogie = bogie_of(args)
        except ValidationError as exc:
            p += exc.problems
    if p:
        raise ValidationError(p, "curve options")
    require_master(args.master, "--master", "curve options")
    routes = [Route(tangent_length=args.tangent, transition_length=args.transition,
                    curve_length=args.length - args.tangent - args.transition, radius=r, cant=args.cant / 1e3)
              for r in args.radius]
    for r in routes:
        r.validate()
    return routes


def _wheel_options(args):
    """The wheel FMUs' parameters the options set (--track, --normal-contact), or None."""
    d = ({} if args.track is None else {"track": args.track}) | ({"normal_contact": True} if args.normal_contact else {})
    return d or None


def _cmd(args):
    routes = _options(args)
    bogie = args.bogie
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fmus = _fmus(out)
    own = _wheel_fmu(args, out)
    if own is not None:
        fmus = (own, fmus[1])
    rows = []
    from tqdm.auto import tqdm
    for route in tqdm(routes, desc="curve", unit="radius", file=sys.stderr, disable=len(routes) < 2):
        run = run_curve(route, bogie=bogie, speed=args.speed / 3.6, folder=out, master=args.master, step=args.step,
                        scheme=args.scheme, time_step=args.time_step, fmus=fmus, creepages=args.creepages,
                        wheel=_wheel_options(args))
        s = run.summary(args.squeal_level)
        s.update(bogie=dataclasses.asdict(bogie), wheel_fmu=str(fmus[0]), creepages=bool(args.creepages),
                 track=args.track or "rigid", normal_contact=bool(args.normal_contact))
        run.plot(out / f"curve_R{route.radius:g}.png")
        rows.append(s)
    keys = ("radius_m", "speed_kmh", "squeal", "onset_position_m", "curve_start_m", "squeal_frequency_hz",
            "max_sound_power_level_dba", "max_angle_of_attack_rad", "master", "scheme", "time_step_s",
            "communication_step_s", "ssp")
    public = [{k: r[k] for k in keys + ("normal_force_range_n",) if k in r} for r in rows]
    (out / "summary.json").write_text(json.dumps(rows, indent=1))
    if args.json:
        print(json.dumps(public[0] if len(public) == 1 else public, indent=1))
        return
    print(f"speed {args.speed:g} km/h, cant {args.cant:g} mm, master {args.master}, wheels {args.scheme} at "
          f"{args.time_step:g} s, communication step {args.step:g} s:")
    print(f"{'radius [m]':>10}  {'alpha max [mrad]':>16}  {'squeal':>6}  {'onset [m]':>9}  {'f [Hz]':>7}  "
          f"{'L_WA max [dB(A)]':>16}")
    for r in rows:
        onset = "-" if r["onset_position_m"] is None else f"{r['onset_position_m']:.1f}"
        f = "-" if r["squeal_frequency_hz"] is None else f"{r['squeal_frequency_hz']:.1f}"
        print(f"{r['radius_m']:>10g}  {1e3 * r['max_angle_of_attack_rad']:>16.2f}  {'yes' if r['squeal'] else 'no':>6}  "
              f"{onset:>9}  {f:>7}  {r['max_sound_power_level_dba']:>16.1f}")
    print(f"wrote {out / 'summary.json'}, the plots and the .ssp archive of each radius in {out}")
