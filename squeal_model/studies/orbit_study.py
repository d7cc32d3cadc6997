"""Orbit study: periodic orbits from the linear modes, checked against time integration; the
``orbit`` command line.

For each mode i of ``modes`` (default :data:`STUDY_MODES`) the orbit is shot from the
linear-mode guess (:func:`squeal_model.studies.shooting.orbit`, guess="mode"), then checked two ways,
all with one ``scheme`` ("newmark", default, "exponential" or "hermite") and step ``dt``
(default 1e-6 s; ``ORBIT_DT`` for the command):

    on-orbit run:  q0 = q0_orbit (1 + 1e-4 r_q), q_dot0 = v0_orbit (1 + 1e-4 r_v), r ~ N(0, 1)
                   (numpy default_rng(seed = position of the mode)), steps h = dt
                   over ``duration``; p-p u_dot over its last 0.05 s (every step, extrema
                   refined by parabolas) equals the orbit's within 1e-3: the run "stays";
    case run:      the Table 3 case of the same name over ``duration`` (samples every ~1e-5 s),
                   its regime and fundamentals, p-p u_dot from the samples and from every
                   step of 0.05 s more.

The table of :meth:`OrbitStudy.to_markdown` lists per orbit f = 1/T, p-p u_dot, the largest
non-trivial |mu| (stable when < 1, with the modes of the multipliers outside the unit
circle), both runs; and, over all orbits, max |mu_trivial - 1| and the discrete-Liouville
error of sum log|mu| (see :mod:`squeal_model.studies.shooting`).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..physics.analysis import analyse
from ..physics.initial_conditions import CASES
from ..physics.integrate import SC, Stepper, simulate
from ..physics.modal import ModalBase, default_base
from ..parameters import IntegrationSettings, ModelParameters, ValidationError
from .shooting import PeriodicOrbit, orbit, peak_to_peak

__all__ = ["OrbitStudy", "orbit_study", "add_cli", "cmd_orbit", "STUDY_MODES"]

STUDY_MODES = ("0L2", "0L4", "0L5", "0L6", "0L3", "0L7", "0L8", "0L0", "mode16", "mode26")
# The orbit command's step when none is given, per scheme (docs/exponential.md): 1e-6 s for
# both. With the exponential scheme 1e-5 s keeps the orbits near 0L2 .. 0L8 (f within 0.01 Hz
# and p-p within 0.1 % of 1e-6 s, the same Floquet verdicts), but the weak mode26 orbit of the
# study no longer converges; the shooting's cost is small anyway (~2 s for the 10 orbits).
# The Hermite hold (the FMUs' scheme) at 1e-5 s gives the study's orbits of 1e-6 s (f within
# 0.01 Hz, p-p within 3e-4, the same Floquet verdicts) in a third of the time; its default
# co-simulation step 2.5e-5 s is too coarse for the shooting of the 0L8 one-mode orbit
# (period < 8 steps).
ORBIT_DT = {"newmark": 1e-6, "exponential": 1e-6, "hermite": 1e-5}


@dataclass(eq=False)
class OrbitStudy:
    """Orbits started from linear modes, checked against time integration.

    orbits: PeriodicOrbit per mode; runs: per mode, the ``duration`` run of the same-named
    Table 3 case (regime, fundamentals [Hz], peak-to-peak u_dot [m/s] from its 1e-5 s samples
    and from every step of 0.05 s more, refined extrema) and the run started on the orbit
    with a 1e-4 relative perturbation (``on_orbit_ptp`` [m/s] over its last 0.05 s);
    seconds, orbit_seconds: wall time of the whole study and of the shooting alone [s];
    scheme, dt [s]: the time integration of the orbits and of the runs; rail: the rail's blocks
    everything ran on (track/blocks.py; None: the rigid rail).
    """
    orbits: list
    runs: list
    seconds: float
    orbit_seconds: float
    scheme: str = "newmark"
    dt: float = 1e-6
    rail: object = None

    def __iter__(self):
        return iter(self.orbits)

    def to_dict(self) -> dict:
        return {"orbits": [o.to_dict() for o in self.orbits], "runs": self.runs, "seconds": self.seconds,
                "orbit_seconds": self.orbit_seconds, "scheme": self.scheme, "dt": self.dt,
                "track": None if self.rail is None else self.rail.label}

    def to_markdown(self) -> str:
        rows = ["| orbit near | f [Hz] | p-p [m/s] | max non-trivial abs(mu) | Floquet | run from the orbit "
                "(+1e-4): p-p at the end [m/s] | case run: final state, f [Hz] | case run p-p: 1e-5 s samples / "
                "every step [m/s] |", "|---|---|---|---|---|---|---|---|"]
        for o, r in zip(self.orbits, self.runs):
            um = o.unstable_modes
            fl = "stable" if o.stable else "**unstable**: " + ", ".join(um[:3]) + (f" +{len(um) - 3}" if len(um) > 3 else "")
            fl = fl if o.converged else f"not converged (residual {o.residual:.1e})"
            case_txt = "no such case" if r["regime"] is None else \
                f"{r['regime']}, {', '.join(f'{f:.1f}' for f in r['fundamentals_hz'])}"
            pp_txt = "-" if r["regime"] is None else f"{r['ptp_sampled']:.5f} / {r['ptp_every_step']:.5f}"
            stay = "stays" if abs(r["on_orbit_ptp"] / o.peak_to_peak_velocity - 1) < 1e-3 else "leaves"
            rows.append(f"| {o.name} | {o.frequency_hz:.2f} | {o.peak_to_peak_velocity:.5f} | {o.max_multiplier:.6f} "
                        f"| {fl} | {r['on_orbit_ptp']:.5f} ({stay}) | {case_txt} | {pp_txt} |")
        worst = max(o.liouville_error for o in self.orbits)
        triv = max(abs(o.trivial_multiplier - 1) for o in self.orbits)
        liou = (f"sum log abs(mu) matches the {self.scheme.capitalize()} map's determinant (discrete Liouville) within "
                f"{worst:.1e}" if self.rail is None else
                "the discrete Liouville check is the wheel's map's and is not made on the rail")
        rows += ["", f"Shooting from each linear mode: {self.orbit_seconds:.1f} s for the {len(self.orbits)} orbits "
                 f"({self.seconds:.1f} s with the time integrations). Checks: abs(trivial multiplier - 1) <= "
                 f"{triv:.1e}; {liou}."
                 + ("" if (self.scheme, self.dt) == ("newmark", 1e-6) else f" Scheme {self.scheme}, dt = {self.dt:g} s.")
                 + ("" if self.rail is None else f" On the rail {self.rail.label}.")]
        return "\n".join(rows)

    def plot(self, axes=None):
        """Phase plots of all orbits, and each orbit's largest non-trivial multiplier."""
        import matplotlib.pyplot as plt
        if axes is None:
            _, axes = plt.subplots(1, 2, figsize=(12, 4.5), constrained_layout=True)
        for j, o in enumerate(self.orbits):
            axes[0].plot(o.u * 1e6, o.ud, lw=1, ls="-" if o.stable else "--", label=f"{o.name} {o.frequency_hz:.0f} Hz")
            axes[1].bar(j, o.max_multiplier - 1.0, color="C0" if o.stable else "C3")
        axes[0].set(xlabel=r"$u - U_{st}$ [$\mu$m]", ylabel=r"$\dot u$ [m/s]", title="periodic orbits (dashed: unstable)")
        axes[0].legend(fontsize=8)
        axes[1].set_xticks(range(len(self.orbits)), [o.name for o in self.orbits])
        axes[1].axhline(0, color="k", lw=0.6)
        axes[1].set(ylabel=r"max $|\mu|$ - 1 (non-trivial)", title="Floquet stability (red: unstable)")
        return axes


def _ptp_after(st: Stepper, inp, n: int) -> float:
    """Peak-to-peak u_dot over the next n steps of ``st`` (every step, refined) [m/s]."""
    st.sc[SC["rec_idx"]] = 0.0
    rec = np.zeros((3, n))
    st.set_recording(1, rec)
    st.advance(n, *inp)
    return peak_to_peak(rec[1])


def _output_interval(dt: float) -> float:
    """1e-5 s when it is a multiple of dt (newmark at 1e-6 s: the library default), else the
    multiple of dt nearest to it."""
    r = 1e-5 / dt
    return 1e-5 if r >= 1 and abs(r - round(r)) <= 1e-9 * r else dt * max(1, round(r))


def _runs(base: ModalBase, params: ModelParameters, o: PeriodicOrbit, duration: float, seed: int,
          scheme: str = "newmark", dt: float = 1e-6) -> dict:
    """The two runs of orbit ``o`` (module doc), on its rail when it has one: the run from the orbit starts
    the rail's blocks at the orbit's own start state (the perturbation is the wheel's)."""
    op = params.operating
    inp = (op.angle_of_attack, op.speed, op.normal_load)
    n = int(round(0.05 / dt))
    st = Stepper(base, params, dt, scheme=scheme, track=o.rail)
    rng = np.random.default_rng(seed)
    st.reset(st.q_ref + o.q0 * (1 + 1e-4 * rng.standard_normal(base.n_modes)),
             o.v0 * (1 + 1e-4 * rng.standard_normal(base.n_modes)), *inp)
    if o.rail is not None:
        st.set_rail_state(*o.rail_state)
    st.advance(int(round(duration / dt)) - n, *inp)
    out = {"case": o.name, "on_orbit_ptp": _ptp_after(st, inp, n), "regime": None}
    if o.name in CASES:
        res = simulate(o.name, base, params, IntegrationSettings(duration=duration, dt=dt, scheme=scheme,
                                                                 output_interval=_output_interval(dt)), track=o.rail)
        lc = analyse(res)
        st.set_state(res.final_state, rail_state=res.final_rail_state)
        out.update(regime=lc.regime, fundamentals_hz=[float(f) for f in lc.fundamentals_hz],
                   ptp_sampled=lc.peak_to_peak_velocity, ptp_every_step=_ptp_after(st, inp, n), settled=lc.settled)
    return out


def orbit_study(base: ModalBase | None = None, params: ModelParameters = ModelParameters(),
                modes=STUDY_MODES, duration: float = 2.0, scheme: str = "newmark", dt: float = 1e-6, track=None,
                track_position: str = "mid_span") -> OrbitStudy:
    """Orbits from each linear mode in ``modes``, each checked by a ``duration`` [s] run started
    on it and compared with the run of the same-named case (about 6 s with the default base),
    all with ``scheme`` at steps near ``dt`` [s]; on ``track`` (track/blocks.py's track_blocks at
    ``track_position``; None or "rigid": the rigid rail) the orbits, their multipliers and both runs."""
    from ..track.blocks import track_blocks
    rail = track_blocks(None if track == "rigid" else track, track_position)
    base = default_base() if base is None else base
    t0 = time.perf_counter()
    orbits = [orbit(m, base, params, guess="mode", dt=dt, scheme=scheme, track=rail) for m in modes]
    t1 = time.perf_counter()
    runs = [_runs(base, params, o, duration, seed, scheme, dt) for seed, o in enumerate(orbits)]
    return OrbitStudy(orbits, runs, time.perf_counter() - t0, t1 - t0, scheme, dt, rail)


# -- command line -------------------------------------------------------------------------
def cmd_orbit(args):
    import json
    from ..bases import load_base
    base = load_base(args.base)
    changes = {k: getattr(args, k) for k in ("speed", "angle_of_attack", "normal_load", "mu0", "kappa", "lam")
               if getattr(args, k) is not None}
    params = ModelParameters.for_base(base, **changes).validate()   # the base's wheel (its file's geometry)
    if not (0.01 <= args.duration <= 100.0):
        raise ValidationError([f"duration = {args.duration!r} s is outside the allowed range [0.01, 100] s"], "orbit")
    scheme = getattr(args, "scheme", "newmark")
    dt = getattr(args, "dt", None)
    dt = ORBIT_DT[scheme] if dt is None else dt
    if not (1e-8 <= dt <= 1e-4):
        raise ValidationError([f"dt = {dt!r} s is outside the allowed range [1e-08, 0.0001] s"], "orbit")
    track = None if args.track in (None, "rigid") else args.track
    if args.target == "study":
        res = orbit_study(base, params, duration=args.duration, scheme=scheme, dt=dt, track=track,
                          track_position=args.track_position or "mid_span")
        text = res.to_markdown()
    else:
        res = orbit(args.target, base, params, guess=args.guess, duration=args.duration, dt=dt, scheme=scheme,
                    track=track, track_position=args.track_position or "mid_span")
        on = "" if res.rail is None else f" on the rail {res.rail.label}"
        text = (f"orbit {res.name}{on}: {res.frequency_hz:.3f} Hz, peak-to-peak contact velocity "
                f"{res.peak_to_peak_velocity:.5f} m/s, {'stable' if res.stable else 'UNSTABLE'} (max non-trivial "
                f"|mu| = {res.max_multiplier:.6f}, mode {res.unstable_mode})\n"
                f"{'converged' if res.converged else 'NOT converged'} in {res.iterations} Newton iterations, "
                f"residual {res.residual:.1e}, {res.n_steps} {res.scheme} steps of {res.dt:.4e} s, {res.seconds:.2f} s; "
                f"trivial multiplier {res.trivial_multiplier.real:.9f}; guess: {res.source}")
    print(json.dumps(res.to_dict(), indent=1) if args.json else text)
    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        res.plot()
        plt.savefig(args.out, dpi=120)
        plt.close("all")


def add_cli(sub) -> None:
    """Add the ``orbit`` subcommand to the CLI's subparsers."""
    sp = sub.add_parser("orbit", help="periodic limit cycle by shooting, with Floquet stability")
    sp.add_argument("target", metavar="CASE_OR_MODE",
                    help="a mode (0L2, or a number: start from the linear mode), a Table 3 case (start from its "
                         "time integration), or 'study' (the orbits near 0L0-0L8 against time integration)")
    sp.add_argument("--guess", choices=("auto", "mode", "time"), default="auto",
                    help="starting point: auto (mode if the name is a self-exciting mode), mode, time")
    sp.add_argument("--duration", type=float, default=2.0, help="time integration for the guess / study [s]")
    sp.add_argument("--scheme", choices=tuple(ORBIT_DT), default="newmark",
                    help="time integration scheme whose discrete map is shot (default newmark)")
    sp.add_argument("--dt", type=float, default=None,
                    help="target step of the period map [s] (default: "
                         + ", ".join(f"{v:g} with {k}" for k, v in ORBIT_DT.items()) + ")")
    sp.add_argument("--base", metavar="CSV", help="modal base CSV file (default: the shipped reconstruction)")
    for opt, unit in (("speed", "m/s"), ("angle-of-attack", "rad"), ("normal-load", "N"), ("mu0", "-"),
                      ("kappa", "-"), ("lam", "-")):
        sp.add_argument(f"--{opt}", dest=opt.replace("-", "_"), type=float, help=f"[{unit}] (default Table 1)")
    sp.add_argument("--json", action="store_true", help="print JSON")
    sp.add_argument("--out", metavar="FILE.png", help="save the figure")
    from ..cli import add_track_options
    add_track_options(sp, "its lateral blocks' states in the shot state and the period map (not with 'study')")
    sp.set_defaults(func=cmd_orbit)
