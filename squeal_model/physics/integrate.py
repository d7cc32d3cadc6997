"""A run of the model: :func:`simulate` on the core's wheel model (core/wheel/sq_wheel.h, the
model every FMU runs) with a recording hook, and its :class:`SimulationResult`.

Absolute equations of motion (docs/model.md §4), integrated for every run:

    M Q_dd + C Q_d + K Q = Phi^T F(s, N),   F = -N mu(s),   s = (alpha V_x + u_dot) / V_x,

by Newmark average acceleration (gamma = 1/2, beta = 1/4, the paper's scheme), the
exponential scheme (each mode exact, the contact force held first-order over the step) or the
Hermite hold (``IntegrationSettings(scheme=...)``; core/common/sq_step.h, sq_hermite.c derive the
steps; each step's implicit friction force is one scalar Newton solve, core/common/sq_law.h).

Who does what: the wheel model's set-up (core/wheel/sq_wheel.c) does all of a run's
preparation, the same for the library and every FMU: the base at the start contact position,
the creep stiffness, the quasi-static point Q_st = Phi F_st / K (the run starts at
Q = Q_st + q0, Q_d = q_dot0 and reports u relative to U_st = Phi Q_st, the same motion as the
paper's relative form), the step coefficients and the energy reference; a move of the contact
point between steps (sq_loop_move_contact) shifts the reference and E0 by the jump of E.
Python here only validates (the library's messages), sets the variables by their
variable-table names (``wheel_model.set_up``), sets the recording buffers
(``sq_wheel_set_recording``), steps in chunks of at most ``_kernel.MAX_INTERNAL_STEPS`` internal
steps, setting the ``contact_position`` input at the schedule's times between them, and packs
the result. Power balance of every run (relative to the quasi-static state, sq_energy.h):

    E(T) - E0 = int (F - F_st) u_dot dt - int Q_d^T C Q_d dt,
    residual = |dE - (W - D)| / max(|W|, |D|, |dE|, 1e-10 E_st)   (trapezoidal quadrature,
    E_st = 1/2 Q_st' K Q_st: flows below 1e-10 E_st are round-off of the absolute form)

Operating-point edge cases, used by the FMU (inputs that vary in time):
  * |V_x| < v_min: the creepage is regularized, s = (alpha V_x + u_dot) / v_min, so the
    friction becomes a stiff creep spring on the lateral slip velocity (no division by 0);
    a negative V_x (rolling backwards) reverses the slip alpha V_x.
  * N <= 0 (wheel lift): no contact, F = 0; the wheel vibrates freely.
The same wheel model driven state by state (states set and read between steps, for shooting
and the orbit study) is :class:`~squeal_model.physics.stepper.Stepper`; docs/runs.md says who
does what.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import _kernel
from .initial_conditions import InitialCondition, case, modal_selection
from .modal import ModalBase, default_base
from .stepper import SC, Stepper, loop_state, step_coefficients
from .wheel_model import set_up
from ..parameters import IntegrationSettings, ModelParameters, ValidationError, type_problems

__all__ = ["Stepper", "simulate", "SimulationResult", "SimulationError", "step_coefficients"]


class SimulationError(RuntimeError):
    """A run stopped early; ``result`` holds what was computed up to then."""

    def __init__(self, message, result=None):
        super().__init__(message)
        self.result = result


@dataclass(eq=False)
class SimulationResult:
    """A run: arrays sampled every ``output_interval``.

    t [s]; u: contact displacement relative to U_st [m]; ud: contact velocity [m/s];
    F: lateral contact force on the wheel [N]; modal_velocity: q_dot_i (None unless
    recorded) [per unit modal coordinate / s]; base: the base at the start contact position;
    u_static [m] (at the final contact position), F_static [N]: the quasi-static point;
    energy: power-balance terms [J] and residuals [-] ("residual": trapezoidal quadrature,
    O(dt^2), either scheme; "residual_consistent" and the "..._consistent" terms: the
    scheme-consistent endpoint means, round-off for Newmark, NaN for the exponential and Hermite schemes,
    whose map those sums do not follow); integration_seconds: wall time of the steps alone [s];
    newton_iterations_per_step [-]; final_state: (Q, V, the loop scalars of core/common/sq_step.h)
    at the end (``stepper.loop_state``: the monitor's ring slots 0), for :meth:`Stepper.set_state`;
    final_rail_state: on a rail its blocks' (q, v) at the end (Stepper.set_state's rail_state), else None;
    message: "ok" or why the run stopped; name: case name; rail: the rail's blocks under the
    contact (``simulate(track=...)``; None: the rigid rail). On a rail, ud is the wheel's contact
    velocity Phi q_dot (the creepage takes the relative one) and the power balance is the wheel's.
    With ``simulate(normal_contact=True)``: normal_load [N] at the same times, lost_steps (out of
    contact), contact_angle [rad]; ud and F are the lateral direction's at that angle.
    """
    t: np.ndarray
    u: np.ndarray
    ud: np.ndarray
    F: np.ndarray
    modal_velocity: np.ndarray | None
    base: ModalBase
    params: ModelParameters
    settings: IntegrationSettings
    initial_condition: InitialCondition
    u_static: float
    F_static: float
    energy: dict
    integration_seconds: float
    newton_iterations_per_step: float
    final_state: np.ndarray = field(repr=False, default=None)
    final_rail_state: tuple | None = field(repr=False, default=None)   # on a rail: its blocks' (q, v) at the end
    message: str = "ok"
    rail: object = None   # the rail's blocks the run was on (track/blocks.py's RailBlocks); None: rigid
    normal_load: np.ndarray | None = None   # the coupled contact's normal load N [N] (None: the lateral contact)
    lost_steps: int = 0                     # the coupled contact's steps out of contact (N = 0)
    contact_angle: float | None = None      # the coupled contact's contact angle [rad]

    @property
    def name(self) -> str:
        return self.initial_condition.name

    @property
    def energy_balance_residual(self) -> float:
        return self.energy["residual"]

    @property
    def modal_projections(self):
        """q_dot_i Phi_i [m/s], shape (samples, modes), or None."""
        if self.modal_velocity is None:
            return None
        return self.modal_velocity * self.base.phi

    def analyse(self, **kw):
        from .analysis import analyse
        return analyse(self, **kw)

    def plot(self, axes=None):
        """Contact velocity, displacement and force over time."""
        import matplotlib.pyplot as plt
        if axes is None:
            _, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
        axes[0].plot(self.t, self.ud, lw=0.5)
        axes[0].set_ylabel(r"$\dot u$ [m/s]")
        axes[1].plot(self.t, self.u * 1e6, lw=0.5)
        axes[1].set_ylabel(r"$u - U_{st}$ [$\mu$m]")
        axes[2].plot(self.t, self.F / 1e3, lw=0.5)
        axes[2].set_ylabel("F [kN]")
        axes[2].set_xlabel("t [s]")
        axes[0].set_title(f"case {self.name}")
        for ax in axes:
            ax.grid(alpha=0.3)
        return axes


def _schedule(contact_position, params: ModelParameters, settings: IntegrationSettings):
    """[(first step, y [m]), ...] of a contact position: None (``params``'), a number, or
    (times [s], positions [m]) held from each time on (times[0] = 0, increasing, on the dt grid)."""
    if contact_position is None:
        return [(0, float(params.contact.contact_position))]
    if np.ndim(contact_position) == 0:
        return [(0, float(contact_position))]
    try:
        times, ys = (np.asarray(a, dtype=float) for a in contact_position)
    except (TypeError, ValueError):
        raise ValidationError([f"contact_position = {contact_position!r}: expected a number [m] or a pair "
                               "(times [s], positions [m])"], "contact position") from None
    p = []
    if times.ndim != 1 or times.shape != ys.shape or len(times) == 0:
        p.append(f"contact_position: times {times.shape} and positions {ys.shape} must be 1-D of one length >= 1")
    elif not (np.all(np.isfinite(times)) and np.all(np.isfinite(ys))):
        p.append("contact_position: times and positions must be finite")
    else:
        steps = np.rint(times / settings.dt)
        if times[0] != 0.0:
            p.append(f"contact_position: times[0] = {times[0]!r} s; the schedule must start at 0 s")
        if np.any(np.abs(steps * settings.dt - times) > 1e-6 * settings.dt):
            p.append(f"contact_position: every time must be a multiple of dt = {settings.dt!r} s")
        if np.any(np.diff(steps) <= 0):
            p.append("contact_position: times must be strictly increasing")
    if p:
        raise ValidationError(p, "contact position")
    return [(int(k), float(y)) for k, y in zip(steps, ys)]


def _advance(wheel, start: int, nsteps: int, dt: float) -> int:
    """Advance the wheel ``nsteps`` internal steps from step ``start`` at its held inputs, in
    communication steps of at most ``_kernel.MAX_INTERNAL_STEPS`` (the most one may take), each a
    whole multiple of dt; returns 0, or the core's status of the step that failed."""
    done = 0
    while done < nsteps:
        n = min(nsteps - done, _kernel.MAX_INTERNAL_STEPS)
        rc = wheel.step((start + done) * dt, n * dt)
        if rc != 0:
            return rc
        done += n
    return 0


def simulate(ic: InitialCondition | str = "0L2", base: ModalBase | None = None,
             params: ModelParameters | None = None,
             settings: IntegrationSettings = IntegrationSettings(), contact_position=None, track=None,
             track_position: str = "mid_span", normal_contact: bool = False,
             contact_angle: float | None = None) -> SimulationResult:
    """Integrate one run at constant operating inputs from the quasi-static point plus ``ic``;
    ``params`` default: ``ModelParameters.for_base(base)`` (the base file's wheel).

    ``contact_position`` [m]: None (``params.contact.contact_position``), a number, or a
    schedule (times [s], positions [m]): the contact point moves to positions[k] at times[k]
    and stays until the next (sample and hold, as an FMU input held over a communication
    step; times on the dt grid, times[0] = 0). Positions other than 0 need a base with a phi
    table. ``u`` is then relative to the quasi-static displacement at the current position.

    ``track``: the rail under the contact (core/common/sq_rail.h): None or ``"rigid"`` (the
    paper's rigid rail, bit for bit), a preset's name, a track file (.json), a Track, or the
    rail's states or blocks (track/fit.py's RailStates, track/blocks.py's RailBlocks); a track is
    fitted laterally at ``track_position`` ('mid_span' or 'above_sleeper') without its DC mobility.
    The rail starts at rest under the quasi-static force.

    ``normal_contact``: the contact in its normal and lateral directions (core/common/sq_normal.h: the
    Hertz normal force on the modes, loss of contact allowed, the creep force at the varying load), at
    ``contact_angle`` [rad] (None: the base's own); needs a base with ``phi_normal`` (every scheme). On a
    track the rail then moves in both directions (core/common/sq_normal.h, "On a rail"): its lateral and
    vertical blocks (hb/coupled_rail.py's coupled_rail; a CoupledRail may be given as ``track``), the
    creepage taking the relative velocity and the normal approach the relative displacement; the
    result's ``final_rail_state`` then holds the lateral blocks' states followed by the vertical ones'.
    The result's ``normal_load`` [N] and ``lost_steps`` hold the normal load and the steps out of contact
    (physics/coupled_run.py has the detailed run).
    """
    base = default_base() if base is None else base
    if params is None and isinstance(base, ModalBase):
        params = ModelParameters.for_base(base)
    wrong = type_problems(ic=(ic, (InitialCondition, str)), base=(base, ModalBase), params=(params, ModelParameters),
                          settings=(settings, IntegrationSettings))
    if wrong:
        raise ValidationError(wrong, "simulate arguments")
    problems = params.problems() + settings.problems()
    if isinstance(ic, str):
        ic = case(ic)
    problems += ic.problems()
    if normal_contact or contact_angle is not None:
        from .coupled_run import coupled_problems
        problems += coupled_problems(base, track, contact_angle, params.operating.normal_load)
    if problems:
        raise ValidationError(problems)
    sched = _schedule(contact_position, params, settings)
    for _, y in sched:
        base.phi_at(y)   # every position in range, before the run
    base0 = base.at_contact_position(sched[0][1])
    modes = modal_selection(ic, base0)
    coupled = bool(normal_contact or contact_angle is not None)
    from .coupled_run import rails_of
    rail, rail_v = rails_of(track, track_position, coupled)
    extra = {"normal_contact": True, "contact_angle": float(base0.contact_angle or 0.0) if contact_angle is None
             else float(contact_angle)} if coupled else None
    wheel = set_up(base, params, ic, modes, sched[0][1], time_step=settings.dt, scheme=settings.scheme, rail=rail,
                   rail_vertical=rail_v, extra=extra)
    n_steps, every, dt = settings.n_steps, settings.record_every, settings.dt
    cap = n_steps // every
    rec = np.zeros((3, cap))
    recm = np.zeros((cap, base0.n_modes)) if settings.record_modes else None
    recn = np.zeros((2, cap)) if coupled else None
    if cap:
        wheel.set_recording(every, rec, recm)
        if coupled:
            wheel.set_normal_recording(recn)
    n_start = wheel.get("normal_force")
    Q0, V0 = wheel.modal_state()
    sc = wheel.scalars()
    u_ref0 = wheel.static_displacement
    # on a rail the wheel's contact velocity as the core's output has it (the relative one is sc's w)
    u0, w0, f0 = float(base0.phi @ Q0), (sc[SC["w"]] if rail is None else wheel.get("contact_velocity")), sc[SC["F"]]
    u_refs = np.full(cap, u_ref0)
    t0 = time.perf_counter()
    bounds = [k for k, _ in sched[1:] if k < n_steps] + [n_steps]
    done, rc = 0, 0
    for j, end in enumerate(bounds):
        if j and base.has_phi_table:   # the wheel moves the contact point at its next step
            wheel.set("contact_position", sched[j][1])
        rc = _advance(wheel, done, end - done, dt)
        if j:
            u_refs[done // every:] = wheel.static_displacement
        if rc != 0:
            break
        done = end
    seconds = time.perf_counter() - t0
    sc = wheel.scalars()
    done = int(sc[SC["step"]])
    nrec = int(sc[SC["rec_idx"]])
    t = np.arange(nrec + 1) * (every * dt)
    u = np.concatenate([[u0 - u_ref0], rec[0, :nrec] - u_refs[:nrec]])
    ud = np.concatenate([[w0], rec[1, :nrec]])
    F = np.concatenate([[f0], rec[2, :nrec]])
    mv = None if recm is None else np.vstack([V0, recm[:nrec]])
    e_now, e_start, floor, f_ref = wheel.balance()
    dE = e_now - e_start
    W, D = sc[SC["work_trap"]], sc[SC["diss_trap"]]
    # newmark's scheme-consistent sums; the other loops do not accumulate them (sq_step.c)
    newmark = settings.scheme == "newmark"
    Wc, Dc = (sc[SC["work_cons"]], sc[SC["diss_cons"]]) if newmark else (math.nan, math.nan)
    energy = {"delta_energy": dE, "friction_work": W, "damping_dissipation": D,
              "friction_work_consistent": Wc, "damping_dissipation_consistent": Dc,
              "static_energy": floor * 1e10,
              "residual": _kernel.energy_residual(dE, W, D, floor),
              "residual_consistent": _kernel.energy_residual(dE, Wc, Dc, floor) if newmark else math.nan}
    Q, V = wheel.modal_state()
    res = SimulationResult(t=t, u=u, ud=ud, F=F, modal_velocity=mv, base=base0, params=params, settings=settings,
                           initial_condition=ic, u_static=wheel.static_displacement, F_static=f_ref, energy=energy,
                           integration_seconds=seconds,
                           newton_iterations_per_step=sc[SC["newton_iterations"]] / max(done, 1),
                           final_state=loop_state(Q, V, sc), rail=rail,
                           final_rail_state=None if rail is None else wheel.rail_state())
    if coupled:
        res.normal_load = np.concatenate([[n_start], recn[0, :nrec]])
        res.lost_steps = int(sc[SC["lost_steps"]])
        res.contact_angle = extra["contact_angle"]
    status = int(sc[SC["status"]])
    if status != 0:
        t_fail = sc[SC["fail_step"]] * dt
        res.message = f"run stopped at t = {t_fail:.6g} s: {_kernel.status_text(status)}"
        raise SimulationError(res.message, res)
    if rc != 0:   # refused by the wheel model (not expected after the checks above)
        res.message = f"run stopped at t = {done * dt:.6g} s: {wheel.last_error}"
        raise SimulationError(res.message, res)
    return res
