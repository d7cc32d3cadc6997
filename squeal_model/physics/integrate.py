"""Nonlinear time integration: Newmark average acceleration (gamma = 1/2, beta = 1/4, the
paper's scheme) or the exponential scheme (each mode advanced exactly, the contact force
held first-order over the step; ``IntegrationSettings(scheme=...)``, see core/sq_step.h).

Absolute equations of motion (docs/model.md §4), integrated for every run:

    M Q_dd + C Q_d + K Q = Phi^T F(s, N),   F = -N mu(s),   s = (alpha V_x + u_dot) / V_x.

A library run starts at Q = Q_st + q0, Q_d = q_dot0 and reports u, u_dot relative to the
quasi-static point, which gives the same motion as the paper's relative form. Each step's
implicit friction force is one scalar Newton solve (see ``core/sq_step.h`` and ``core/sq_law.h``,
which derive the step; the loop is the C core's, the one every FMU runs). Power balance of every run (relative to the quasi-static state):

    E(T) - E(0) = int (F - F_st) u_dot dt - int Q_d^T C Q_d dt,
    residual = |dE - (W - D)| / max(|W|, |D|, |dE|, 1e-10 E_st)   (trapezoidal quadrature,
    E_st = 1/2 Q_st' K Q_st: flows below 1e-10 E_st are round-off of the absolute form)

Operating-point edge cases, used by the FMU (inputs that vary in time):
  * |V_x| < v_min: the creepage is regularized, s = (alpha V_x + u_dot) / v_min, so the
    friction becomes a stiff creep spring on the lateral slip velocity (no division by 0);
    a negative V_x (rolling backwards) reverses the slip alpha V_x.
  * N <= 0 (wheel lift): no contact, F = 0; the wheel vibrates freely.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import _kernel
from .contact import creep_stiffness
from .initial_conditions import InitialCondition, case, initial_state, static_equilibrium
from .modal import ModalBase, default_base
from ..parameters import IntegrationSettings, ModelParameters, ValidationError, check_range
from ..variables import WHEEL

__all__ = ["Stepper", "simulate", "SimulationResult", "SimulationError", "step_coefficients"]

SC = {name: i for i, name in enumerate(_kernel.SCALARS)}


class SimulationError(RuntimeError):
    """A run stopped early; ``result`` holds what was computed up to then."""

    def __init__(self, message, result=None):
        super().__init__(message)
        self.result = result


def step_coefficients(base: ModalBase, dt: float, scheme: str = "newmark"):
    """(coef (12, n), Ga, Gb) of the step map of ``scheme`` (core/sq_step.h)."""
    out = _kernel.coefficients(scheme, np.ascontiguousarray(base.modal_mass), np.ascontiguousarray(base.damping),
                               np.ascontiguousarray(base.stiffness), np.ascontiguousarray(base.phi), float(dt))
    if out is None:
        raise ValidationError([f"the {scheme} coefficients of the modal base at dt = {dt!r} s are not finite"],
                              "integration settings")
    return out


class Stepper:
    """Time stepper around the compiled kernel: the core's step loop (core/sq_step.h, the loop
    every FMU runs inside its wheel model) on the library's arrays, for :func:`simulate`, the
    shooting method and the orbit study.

    ``base``: modal base; ``params``: model parameters (the operating point there is the
    reference for f22 and the energy diagnostic; ``params.contact.contact_position`` [m] the
    start contact position unless ``contact_position`` is given); ``dt``: internal step [s];
    ``v_min``: speed below which the creepage is regularized [m/s]; ``scheme``: "newmark" or
    "exponential". ``self.base`` is the base at the contact position; with a phi table,
    :meth:`move_contact` moves the contact point between steps.
    """

    def __init__(self, base: ModalBase, params: ModelParameters, dt: float, v_min: float = 0.1,
                 scheme: str = "newmark", contact_position: float | None = None):
        params.validate()
        y0 = params.contact.contact_position if contact_position is None else contact_position
        self.table_base = base if base.has_phi_table else None
        self.contact_position = float(y0)
        base = base.at_contact_position(y0)
        p = []
        for name, value, var in (("dt", dt, "time_step"), ("v_min", v_min, "min_speed")):
            v = WHEEL.var(var)  # the ranges of the FMU's parameters, from the one variable table
            check_range(p, name, value, v.min, v.max, lo_open=v.lo_open, hi_open=v.hi_open, unit=v.unit)
        if scheme not in _kernel.SCHEMES:
            p.append(f"scheme = {scheme!r} is not one of {', '.join(_kernel.SCHEMES)}")
        if p:
            raise ValidationError(p, "integration settings")
        self.base, self.params, self.dt, self.v_min = base, params, float(dt), float(v_min)
        self.scheme = scheme
        self.coef, self.Ga, self.Gb = step_coefficients(base, self.dt, scheme)
        self.n = base.n_modes
        self.Q = np.zeros(self.n)
        self.V = np.zeros(self.n)
        self.sc = np.zeros(_kernel.N_SCALARS)
        fr = params.friction
        self._k = _kernel.Kernel(self.coef, self.Q, self.V, self.sc, self.Ga, self.Gb, self.dt, scheme,
                                 fr.mu0, fr.kappa, fr.lam)
        self.n_ref = params.operating.normal_load
        self.f22_ref = creep_stiffness(params.contact, self.n_ref)
        self.q_ref, self.u_ref, self.f_ref, _ = static_equilibrium(base, params)
        self._m_arr = np.ascontiguousarray(base.modal_mass, dtype=float)
        self._k_arr = np.ascontiguousarray(base.stiffness, dtype=float)
        self._q_ref_arr = np.ascontiguousarray(self.q_ref, dtype=float)
        self._q_ref0 = self._q_ref_arr      # the floor's reference stays the start's (as the core's)
        self._last_inputs = None
        self._scal = None
        self._unit = None
        self._held = None         # the inputs (alpha, speed, load) last stepped with
        self.energy_shift = 0.0   # sum of the jumps of energy() at contact moves [J]

    # -- the contact position ----------------------------------------------------------
    def move_contact(self, y: float) -> None:
        """Move the contact point to lateral position y [m] (the base's phi@Y table): the step's
        coefficients, the contact velocity and force follow (``sq_loop_move_contact``, the FMU's
        code), Q and V stay; the energy reference Q_ref = Phi F_ref / K follows and its jump is
        kept in ``energy_shift``. ValidationError naming the table's range when y is outside."""
        if float(y) == self.contact_position:
            return
        src = self.table_base if self.table_base is not None else self.base
        phi = src.phi_at(y)
        if self._unit is None:
            self._unit = _kernel.coefficients(self.scheme, np.ascontiguousarray(self.base.modal_mass),
                                              np.ascontiguousarray(self.base.damping),
                                              np.ascontiguousarray(self.base.stiffness), np.ones(self.n), self.dt)[0]
        e_old = self.energy()
        self.base = ModalBase(numbers=self.base.numbers, names=self.base.names, frequency_hz=self.base.frequency_hz,
                              damping_ratio=self.base.damping_ratio, modal_mass=self.base.modal_mass, phi=phi,
                              description=self.base.description, contact_position=float(y))
        self.q_ref, u_ref = _kernel.static_point(np.ascontiguousarray(self.base.phi, dtype=float),
                                                 self._k_arr, float(self.f_ref))
        self._q_ref_arr = np.ascontiguousarray(self.q_ref, dtype=float)
        self.u_ref = float(u_ref)
        self.energy_shift += self.energy() - e_old
        if self._held is None:
            raise ValidationError(["move_contact needs a state: call reset() first"], "stepper")
        self._k.move_contact(self._unit, np.ascontiguousarray(phi), *self.contact_inputs(*self._held))
        self.Ga, self.Gb = self._k.gains
        self.contact_position = float(y)

    # -- inputs --------------------------------------------------------------------------
    def contact_inputs(self, alpha: float, speed: float, load: float):
        """(s0, inv_v, N, f22) of the creepage s = s0 + u_dot inv_v and the force law (C core)."""
        if self._last_inputs == (alpha, speed, load):
            return self._scal
        self._scal = _kernel.contact_inputs(alpha, speed, load, self.v_min, self.f22_ref, self.n_ref)
        self._last_inputs = (alpha, speed, load)
        return self._scal

    def force(self, w: float, alpha: float, speed: float, load: float):
        """(F [N], mu [-], s [-]) at contact velocity w [m/s] and the given inputs."""
        s0, inv_v, n_eff, f22 = self.contact_inputs(alpha, speed, load)
        F, mu = _kernel.force(w, s0, inv_v, n_eff, f22, *self._fr())
        return F, mu, s0 + w * inv_v

    def _fr(self):
        fr = self.params.friction
        return fr.mu0, fr.kappa, fr.lam

    # -- state ---------------------------------------------------------------------------
    def reset(self, Q0, V0, alpha: float, speed: float, load: float):
        """Start from absolute modal displacement Q0 and velocity V0 at the given inputs."""
        self.Q[:] = Q0
        self.V[:] = V0
        self.sc[:] = 0.0
        self._last_inputs = None
        self._held = (alpha, speed, load)
        self._k.reset(*self.contact_inputs(alpha, speed, load), np.ascontiguousarray(self.base.damping))

    def get_state(self) -> np.ndarray:
        """Copy of the full state (Q, V and kernel scalars), for save/restore."""
        return np.concatenate([self.Q, self.V, self.sc])

    def set_state(self, state) -> None:
        state = np.asarray(state, dtype=float)
        if state.shape != (2 * self.n + len(self.sc),):
            raise ValidationError([f"state has shape {state.shape}; expected ({2 * self.n + len(self.sc)},)"],
                                  "stepper state")
        self.Q[:] = state[:self.n]
        self.V[:] = state[self.n:2 * self.n]
        self.sc[:] = state[2 * self.n:]
        self._last_inputs = None

    # -- stepping ------------------------------------------------------------------------
    def advance(self, nsteps: int, alpha: float, speed: float, load: float) -> int:
        """Advance ``nsteps`` internal steps at constant inputs; returns the steps done."""
        changed = self._last_inputs != (alpha, speed, load)
        self._held = (alpha, speed, load)
        s0, inv_v, n_eff, f22 = self.contact_inputs(alpha, speed, load)
        if changed:  # the force at t_n follows the new inputs (sample and hold)
            self._k.resample_force(s0, inv_v, n_eff, f22)
        return self._k.advance(nsteps, s0, inv_v, n_eff, f22, self.f_ref)

    @property
    def status(self) -> int:
        return int(self.sc[SC["status"]])

    @property
    def steps(self) -> int:
        return int(self.sc[SC["step"]])

    @property
    def contact_velocity(self) -> float:
        return float(self.sc[SC["w"]])

    @property
    def contact_force(self) -> float:
        return float(self.sc[SC["F"]])

    @property
    def contact_displacement(self) -> float:
        return float(self.base.phi @ self.Q)

    def round_off_energy(self) -> float:
        """1e-10 of the static strain energy 1/2 Q_st' K Q_st [J]: the energy flows below it are
        round-off of the absolute-form integration (the floor of the residual's scale; core/sq_energy.h)."""
        return _kernel.energy_floor(self._k_arr, self._q_ref0)

    def energy(self) -> float:
        """Mechanical energy relative to the quasi-static state [J] (the core's, core/sq_energy.h)."""
        return _kernel.energy(self._m_arr, self._k_arr, self.Q, self.V, self._q_ref_arr)


@dataclass(eq=False)
class SimulationResult:
    """A run: arrays sampled every ``output_interval``.

    t [s]; u: contact displacement relative to U_st [m]; ud: contact velocity [m/s];
    F: lateral contact force on the wheel [N]; modal_velocity: q_dot_i (None unless
    recorded) [per unit modal coordinate / s]; u_static [m], F_static [N];
    energy: power-balance terms [J] and residuals [-] ("residual": trapezoidal quadrature,
    O(dt^2), either scheme; "residual_consistent" and the "..._consistent" terms: the
    scheme-consistent endpoint means, round-off for Newmark, NaN for the exponential and Hermite schemes,
    whose map those sums do not follow); integration_seconds: wall time of the kernel alone [s]; name: case name.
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
    message: str = "ok"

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


def simulate(ic: InitialCondition | str = "0L2", base: ModalBase | None = None,
             params: ModelParameters = ModelParameters(),
             settings: IntegrationSettings = IntegrationSettings(), contact_position=None) -> SimulationResult:
    """Integrate one run at constant operating inputs from the quasi-static point plus ``ic``.

    ``contact_position`` [m]: None (``params.contact.contact_position``), a number, or a
    schedule (times [s], positions [m]): the contact point moves to positions[k] at times[k]
    and stays until the next (sample and hold, as an FMU input held over a communication
    step; times on the dt grid, times[0] = 0). Positions other than 0 need a base with a phi
    table. ``u`` is then relative to the quasi-static displacement at the current position.
    """
    base = default_base() if base is None else base
    problems = params.problems() + settings.problems()
    if isinstance(ic, str):
        ic = case(ic)
    problems += ic.problems()
    if problems:
        raise ValidationError(problems)
    sched = _schedule(contact_position, params, settings)
    for _, y in sched:
        base.phi_at(y)   # every position in range, before the run
    op = params.operating
    st = Stepper(base, params, settings.dt, scheme=settings.scheme, contact_position=sched[0][1])
    base = st.base
    q0, v0 = initial_state(ic, base, params)
    st.reset(st.q_ref + q0, v0, op.angle_of_attack, op.speed, op.normal_load)
    n_steps, every = settings.n_steps, settings.record_every
    cap = n_steps // every
    rec = np.zeros((3, cap))
    recm = np.zeros((cap, base.n_modes)) if settings.record_modes else None
    st._k.set_recording(every, rec, recm)
    e0 = st.energy()
    u0, f0, w0 = st.contact_displacement, st.contact_force, st.contact_velocity
    u_ref0 = st.u_ref
    u_refs = np.full(cap, st.u_ref)
    t0 = time.perf_counter()
    bounds = [k for k, _ in sched[1:] if k < n_steps] + [n_steps]
    done = 0
    for j, end in enumerate(bounds):
        if j:
            st.move_contact(sched[j][1])
            u_refs[done // every:] = st.u_ref
        seg = st.advance(end - done, op.angle_of_attack, op.speed, op.normal_load)
        done += seg
        if done < end:
            break
    seconds = time.perf_counter() - t0
    nrec = int(st.sc[SC["rec_idx"]])
    t = np.arange(nrec + 1) * (every * settings.dt)
    u = np.concatenate([[u0 - u_ref0], rec[0, :nrec] - u_refs[:nrec]])
    ud = np.concatenate([[w0], rec[1, :nrec]])
    F = np.concatenate([[f0], rec[2, :nrec]])
    mv = None if recm is None else np.vstack([v0, recm[:nrec]])
    dE = st.energy() - e0 - st.energy_shift
    W, D = st.sc[SC["work_trap"]], st.sc[SC["diss_trap"]]
    # newmark's scheme-consistent sums; the exponential loop does not accumulate them (sq_step.c)
    Wc, Dc = ((st.sc[SC["work_cons"]], st.sc[SC["diss_cons"]]) if settings.scheme == "newmark"
              else (math.nan, math.nan))
    floor = st.round_off_energy()
    energy = {"delta_energy": dE, "friction_work": W, "damping_dissipation": D,
              "friction_work_consistent": Wc, "damping_dissipation_consistent": Dc,
              "static_energy": floor * 1e10,
              "residual": _kernel.energy_residual(dE, W, D, floor),
              "residual_consistent": (_kernel.energy_residual(dE, Wc, Dc, floor)
                                      if settings.scheme == "newmark" else math.nan)}
    res = SimulationResult(t=t, u=u, ud=ud, F=F, modal_velocity=mv, base=base, params=params, settings=settings,
                           initial_condition=ic, u_static=st.u_ref, F_static=st.f_ref, energy=energy,
                           integration_seconds=seconds,
                           newton_iterations_per_step=st.sc[SC["newton_iterations"]] / max(done, 1),
                           final_state=st.get_state())
    if st.status != 0:
        t_fail = st.sc[SC["fail_step"]] * settings.dt
        res.message = f"run stopped at t = {t_fail:.6g} s: {_kernel.status_text(st.status)}"
        raise SimulationError(res.message, res)
    return res
