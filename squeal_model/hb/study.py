"""Entry points of the direct methods: the cycle near a Table 3 case or a linear mode, with
its Hill stability (and, on request, the shooting monodromy at the HB state as a check).

    hb_cycle(what): a mode (name or number) -> describing-function guess (:mod:`.periodic`);
                    a Table 3 case -> its time integration, the harmonics of the final
                    periods' contact velocity as guess;
                    then Newton on H harmonics and Hill's multipliers (:mod:`.hill`).

shooting_multipliers(cycle): the eigenvalues of the shooting module's monodromy
(:mod:`squeal_model.studies.shooting`, central differences of the period map of the exponential
scheme at steps near 1e-6 s) evaluated at the HB cycle's modal state, without a Newton
correction: the independent check of Hill's method.
"""
from __future__ import annotations

import numpy as np

from .. import CASES, IntegrationSettings, ModalBase, ModelParameters, ValidationError, default_base
from .hill import with_stability
from .newton import HBError
from .periodic import DEFAULT_HARMONICS, HBCycle, guess_from_mode, guess_from_samples, solve_cycle

__all__ = ["hb_cycle", "with_stability", "shooting_multipliers", "cycle_from_run", "torus_from_case"]


def cycle_from_run(res, harmonics: int = DEFAULT_HARMONICS, name: str = "") -> HBCycle:
    """HB cycle started from the final periods of a SimulationResult ``res`` (periodic)."""
    from .. import analyse
    lc = analyse(res)
    if lc.regime == "quiet":
        raise HBError(f"case {res.name}: the time integration ends on a quiet state (no limit cycle at this operating "
                      "point: the stability command shows whether any mode is unstable there)")
    if lc.regime != "periodic":
        raise HBError(f"case {res.name}: the time integration ends on a {lc.regime} state, not a periodic cycle "
                      "(one frequency cannot represent it: use the torus, hb CASE --torus)")
    f = lc.fundamentals_hz[0]
    n = int(round(10.0 / f / (res.t[1] - res.t[0])))
    W, om = guess_from_samples(res.t[-n:], res.ud[-n:], f, H=min(8, harmonics))   # the wheel's: a guess on a rail
    return solve_cycle(res.base, res.params, W, om, harmonics=harmonics, name=name or res.name, rail=res.rail)


def hb_cycle(what, base: ModalBase | None = None, params: ModelParameters | None = None, *,
             harmonics: int = DEFAULT_HARMONICS, duration: float = 2.0, stability: bool = True,
             guess: str = "auto", track=None, track_position: str = "mid_span") -> HBCycle:
    """The periodic cycle near a mode (``guess`` "mode") or near a Table 3 case's final state
    (``guess`` "time", its ``duration`` [s] run, Newmark at 1e-6 s, on a rail the Hermite hold at
    2.5e-5 s); "auto": the mode when ``what`` names one that self-excites, else the case. ``track``:
    the rail under the contact (track/blocks.py's track_blocks: a preset, a track file, ...; the
    cycle's Floquet multipliers then come from its monodromy matrix, hill.with_stability)."""
    from ..track.blocks import track_blocks
    rail = track_blocks(None if track == "rigid" else track, track_position)
    from .. import simulate
    base = default_base() if base is None else base
    params = ModelParameters.for_base(base) if params is None else params   # the base file's wheel
    params.validate()
    if guess not in ("auto", "mode", "time"):
        raise ValidationError([f"guess = {guess!r} is not one of auto, mode, time"], "harmonic balance")
    is_mode = str(what) in base.names or (str(what).isdigit() and int(what) in set(base.numbers.tolist()))
    cyc = None
    if guess == "mode" or (guess == "auto" and is_mode):
        try:
            W, om = guess_from_mode(base, params, what)
            for h in sorted({1, min(8, harmonics)}):        # a ladder in H: Newton starts close
                c1 = solve_cycle(base, params, W, om, harmonics=h, name=str(what), rail=rail)
                W, om = c1.W, c1.omega
            cyc = solve_cycle(base, params, W, om, harmonics=harmonics, name=str(what), rail=rail)
        except (ValidationError, HBError):
            if guess == "mode" or str(what) not in CASES:
                raise
    if cyc is None:
        if str(what) not in CASES:
            raise ValidationError([f"case = {what!r} is not a Table 3 case nor a mode of the base; allowed: "
                                   + ", ".join(CASES) + ", or a mode name/number"], "harmonic balance")
        settings = IntegrationSettings(duration=duration) if rail is None else \
            IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=duration, output_interval=2.5e-5)
        res = simulate(str(what), base, params, settings, track=rail)
        cyc = cycle_from_run(res, harmonics, str(what))
    return with_stability(cyc) if stability else cyc


def shooting_multipliers(cycle: HBCycle, dt: float = 1e-6, scheme: str = "exponential"):
    """Eigenvalues of the shooting monodromy at the HB cycle's state (module doc), largest
    modulus first, and the index of the mode dominating each eigenvector."""
    from ..studies.shooting import _PeriodMap
    q, v = cycle.modal_state(0.0)
    pm = _PeriodMap(cycle.base, cycle.params, max(8, int(round(cycle.period / dt))), scheme)
    M, _ = pm.jacobians(np.concatenate([q, v]) * pm.sz, cycle.period)
    mu, vec = np.linalg.eig(M)
    o = np.argsort(-np.abs(mu))
    n = cycle.base.n_modes
    return mu[o], np.argmax(np.abs(vec[:n, o]) ** 2 + np.abs(vec[n:, o]) ** 2, axis=0)


def torus_from_case(case: str = "All_unstable_V2.0", base: ModalBase | None = None,
                    params: ModelParameters = ModelParameters(), *, K: int = 12, N: int = 64, duration: float = 2.0,
                    scheme: str = "exponential", track=None, track_position: str = "mid_span"):
    """The quasi-periodic torus (:mod:`.torus`) near the final state of ``case``: a
    ``duration`` [s] run (``scheme`` at 1e-6 s), 0.02 s more recorded at every step, the
    least-squares fit (every 4th step) on the combinations of its two highest fundamentals, Newton.
    ``track``: on that rail (track/blocks.py's track_blocks; the run and the recording on the rail too).
    Returns (TorusSolution, reference dict of the run: f1, f2 [Hz], p-p over the 0.02 s [m/s])."""
    from .. import Stepper, analyse, simulate
    from ..physics.integrate import SC
    from ..track.blocks import track_blocks
    from .torus import solve_torus, torus_from_run
    base = default_base() if base is None else base
    params.validate()
    if str(case) not in CASES:
        raise ValidationError([f"case = {case!r} is not a Table 3 case; allowed: " + ", ".join(CASES)], "torus")
    rail = track_blocks(None if track == "rigid" else track, track_position)
    res = simulate(str(case), base, params, IntegrationSettings(duration=duration, scheme=scheme), track=rail)
    lc = analyse(res)
    if lc.regime != "quasi-periodic" or len(lc.fundamentals_hz) < 2:
        raise HBError(f"case {case}: the time integration ends on a {lc.regime} state, not the quasi-periodic one "
                      "(no torus to start from)")
    op = params.operating
    inp = (op.angle_of_attack, op.speed, op.normal_load)
    st = Stepper(base, params, 1e-6, scheme=scheme, track=rail)
    st.set_state(res.final_state, rail_state=res.final_rail_state)
    st.sc[SC["rec_idx"]] = 0.0
    n = 20000
    rec = np.zeros((3, n))
    st.set_recording(1, rec)
    st.advance(n, *inp)
    w = rec[1]   # the wheel's contact velocity (on a rail the guess of the relative one, the unknowns)
    f2, f1 = sorted(lc.fundamentals_hz[:2], reverse=True)
    # every 4th step (a 125 kHz Nyquist frequency, above K f2 for K <= 20) keeps the fit cheap
    W0 = torus_from_run(np.arange(0, n, 4) * 1e-6, w[::4], f1, f2, K)
    ts = solve_torus(base, params, W0, f1, f2, K=K, N=N, rail=rail)
    ref = {"case": str(case), "f1_hz": float(f1), "f2_hz": float(f2), "fundamentals_hz": list(lc.fundamentals_hz),
           "peak_to_peak_velocity": float(w.max() - w.min()), "scheme": scheme,
           "track": None if rail is None else rail.label}
    return ts, ref
