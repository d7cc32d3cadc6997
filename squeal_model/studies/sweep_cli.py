"""The ``sweep`` command: a grid (default) or random (``--random N``) study of initial conditions
and operating points (sweep.py), its table and basin map.

    python -m squeal_model sweep [--kind ...] [--modes ...] [--epsilon ...] [--speed ...]
        [--angle-of-attack ...] [--normal-load ...] [--contact-position ...] [--random N] ...

Numeric options take a list of grid values; with --random their min and max bound a uniform draw.
"""
from __future__ import annotations

import os

from ..parameters import IntegrationSettings, ValidationError
from .sweep import DEFAULT_DT, KINDS, SWEEP_SCHEME, ProgressPrinter, grid_study, random_study, run_study

__all__ = ["add_cli", "cmd_sweep"]


def add_cli(sub) -> None:
    """Add the ``sweep`` subcommand to the CLI's subparsers."""
    sp = sub.add_parser("sweep", help="initial-condition / operating-point study: table and basin map",
                        description="Grid (default) or random (--random N) study. Numeric options take a list "
                        "of grid values; with --random their min and max bound a uniform draw.")
    a = sp.add_argument
    a("--kind", nargs="+", default=["velocity"], choices=KINDS, help="disturbance kinds (default velocity)")
    a("--modes", nargs="+", default=["all_unstable"],
      help="mode sets of modal runs: names joined by '+', e.g. 0L2 0L4+0L7 all_unstable")
    for opt, dest, default, txt in (("epsilon", "epsilon", 0.1, "disturbance ratios eps [-]"),
                                    ("speed", "speed", 30 / 3.6, "rolling speeds V_x [m/s]"),
                                    ("angle-of-attack", "angle_of_attack", 0.011, "angles of attack alpha [rad]"),
                                    ("normal-load", "normal_load", 51e3, "normal loads N [N]"),
                                    ("contact-position", "contact_position", 0.0,
                                     "lateral contact positions y [m] (in the base's phi table)")):
        a(f"--{opt}", dest=dest, nargs="+", type=float, default=[default], help=f"{txt} (default {default:g})")
    a("--random", type=int, metavar="N", help="N random runs instead of the grid")
    a("--seed", type=int, default=0, help="random seed (default 0)")
    a("--log-epsilon", action="store_true", help="draw epsilon log-uniformly (with --random)")
    a("--scheme", choices=tuple(DEFAULT_DT), default=SWEEP_SCHEME,
      help=f"time integration scheme (default {SWEEP_SCHEME}; see docs/exponential.md)")
    for opt, dest, default, txt in (("duration", "duration", 2.0, "simulated time per run [s]"),
                                    ("dt", "dt", None, "time step [s] (default: "
                                     + ", ".join(f"{v:g} with {k}" for k, v in DEFAULT_DT.items()) + ")"),
                                    ("output-interval", "output_interval", None, "recording interval [s] "
                                     "(default 1e-5, or the smallest multiple of --dt above it)"),
                                    ("mu0", "mu0", None, "static friction coefficient [-]"),
                                    ("kappa", "kappa", None, "friction-law kappa [-]"),
                                    ("lam", "lam", None, "falling ratio lambda [-]"),
                                    ("longitudinal-creepage", "longitudinal_creepage", None,
                                     "held longitudinal creepage xi [-] of every run (the combined creep law)"),
                                    ("spin-creepage", "spin_creepage", None,
                                     "held spin creepage phi [1/m] of every run")):
        a(f"--{opt}", dest=dest, type=float, default=default, help=txt + ("" if default is None else f" ({default:g})"))
    a("--base", metavar="CSV", help="modal base CSV file (default: the shipped reconstruction)")
    a("--out", default="sweep.csv", help="table: .csv (default sweep.csv) or .parquet (needs pyarrow)")
    a("--figure", help="basin map PNG (default: <out>_basin.png)")
    a("--no-figure", action="store_true", help="do not draw the basin map")
    a("--workers", type=int, help="local worker processes (default: all cores)")
    a("--scheduler", help="Dask scheduler address, e.g. tcp://10.0.0.5:8786 (default: local pool)")
    a("--overwrite", action="store_true", help="discard an existing table instead of resuming it")
    a("--quiet", action="store_true", help="no progress line")
    from ..cli import add_track_options
    add_track_options(sp, "of every run, in the time step (the study's families are labelled by the rigid rail's "
                          "stability)")
    from ..cli import add_normal_contact_options
    add_normal_contact_options(sp, "in every run (the families named by the coupled stability)")
    sp.set_defaults(func=cmd_sweep)


def cmd_sweep(args) -> None:
    scheme = getattr(args, "scheme", SWEEP_SCHEME)
    dt = DEFAULT_DT[scheme] if args.dt is None else args.dt
    settings = IntegrationSettings(dt=dt, duration=args.duration, output_interval=args.output_interval,
                                   scheme=scheme)
    from ..physics.analysis import too_short
    short = too_short(args.duration, settings.output_interval, "--duration", "--output-interval")
    if short:
        raise ValidationError(short, "sweep")
    friction = {k: getattr(args, k) for k in ("mu0", "kappa", "lam", "longitudinal_creepage", "spin_creepage")
                if getattr(args, k) is not None}
    base_csv = None
    if args.base:
        from ..bases import load_base
        base_csv = load_base(args.base).to_csv_text()
    common = dict(kinds=args.kind, modes=args.modes, settings=settings, friction=friction, base_csv=base_csv,
                  track=args.track, track_position=args.track_position or "mid_span")
    if args.random is not None:
        study = random_study(args.random, args.seed, epsilon_range=args.epsilon, log_epsilon=args.log_epsilon,
                             speed_range=args.speed, angle_of_attack_range=args.angle_of_attack,
                             normal_load_range=args.normal_load, contact_position_range=args.contact_position,
                             **common)
    else:
        study = grid_study(epsilons=args.epsilon, speeds=args.speed, angles_of_attack=args.angle_of_attack,
                           normal_loads=args.normal_load, contact_positions=args.contact_position, **common)
    if args.normal_contact or args.contact_angle is not None:
        from .sweep import with_normal_contact
        study = with_normal_contact(study, args.contact_angle)
    if not (args.out.endswith(".csv") or args.out.endswith(".parquet")):
        raise ValidationError([f"out = {args.out!r} must end in .csv or .parquet"], "output")
    import signal

    def on_term(signum, frame):
        raise KeyboardInterrupt  # a killed job stops its workers too, and resumes later
    previous = signal.signal(signal.SIGTERM, on_term)
    try:
        table = run_study(study, args.out, workers=args.workers, scheduler=args.scheduler, overwrite=args.overwrite,
                          progress=None if args.quiet else ProgressPrinter())
    finally:
        signal.signal(signal.SIGTERM, previous)
    print(f"wrote {args.out}: {len(table)} runs; families: "
          + ", ".join(f"{k} {v}" for k, v in table.family_counts().items()))
    if not args.no_figure:
        fig_path = args.figure or os.path.splitext(args.out)[0] + "_basin.png"
        if table.save_plot(fig_path):
            print(f"wrote {fig_path}")
