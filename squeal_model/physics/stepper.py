"""The wheel model driven state by state: :class:`Stepper`, for the studies that set and read the
state between steps (shooting and the orbit study, the harmonic-balance checks, benchmark dumps).

It runs on the core's wheel model (core/wheel/sq_wheel.h, the model every FMU runs) through
``_kernel.Wheel``: the set-up (the base at the contact position, f22(N), the quasi-static point
Q_st = Phi F_st / K, the step coefficients, the energy reference) is the model's, set up by
variable name (``wheel_model.set_up``, a quasi-static start); :meth:`Stepper.reset` and
:meth:`Stepper.set_state` replace its state (``sq_wheel_set_modal_state``,
``sq_wheel_set_loop_state``), :meth:`Stepper.advance` is one communication step of n internal
steps of the scheme (core/common/sq_step.h),

    x_{n+1} = P x_n + g0 Phi F_n + g1 Phi F_{n+1},   w_{n+1} = Phi v_{n+1} = H + Ga F_n + Gb F(w_{n+1}),

one scalar Newton solve per step for the new contact velocity (core/common/sq_law.h), with the
inputs held over it; :meth:`Stepper.move_contact` is the model's move of the contact point
(``sq_wheel_move_contact``). ``step_coefficients`` is the core's ``sq_coefficients`` for a base.
"""
from __future__ import annotations

import numpy as np

from .. import _kernel
from .initial_conditions import InitialCondition
from .modal import ModalBase
from .wheel_model import set_up
from ..parameters import ModelParameters, ValidationError, check_range
from ..variables import WHEEL

__all__ = ["Stepper", "step_coefficients", "SC", "loop_state"]

SC = {name: i for i, name in enumerate(_kernel.SCALARS)}
# the wheel model's monitor ring of block means (sq_step_impl.h): bookkeeping of the outputs, not of the motion
MONITOR_SLOTS = tuple(SC[k] for k in ("blk_count", "blk_sum", "blk_sumsq", "ring_pos", "ring_filled", "ring_ms_sum"))


def loop_state(Q, V, sc) -> np.ndarray:
    """The state of the motion as one array: (Q, V, the loop scalars of core/common/sq_step.h with
    the monitor's ring slots 0), what :meth:`Stepper.get_state` and ``SimulationResult.final_state``
    hold and :meth:`Stepper.set_state` restores."""
    sc = np.array(sc, dtype=float)
    sc[list(MONITOR_SLOTS)] = 0.0
    return np.concatenate([Q, V, sc])


def step_coefficients(base: ModalBase, dt: float, scheme: str = "newmark"):
    """(coef (12, n), Ga, Gb) of the step map of ``scheme`` (core/sq_step.h)."""
    out = _kernel.coefficients(scheme, np.ascontiguousarray(base.modal_mass), np.ascontiguousarray(base.damping),
                               np.ascontiguousarray(base.stiffness), np.ascontiguousarray(base.phi), float(dt))
    if out is None:
        raise ValidationError([f"the {scheme} coefficients of the modal base at dt = {dt!r} s are not finite"],
                              "integration settings")
    return out


class Stepper:
    """Time stepper on the core's wheel model (core/wheel/sq_wheel.h, the model every FMU runs),
    driven state by state for the shooting method, the orbit study and the harmonic-balance checks
    (states set and read between steps).

    ``base``: modal base; ``params``: model parameters (the operating point there is the
    reference for f22 and the energy diagnostic; ``params.contact.contact_position`` [m] the
    start contact position unless ``contact_position`` is given); ``dt``: internal step [s];
    ``v_min``: speed below which the creepage is regularized [m/s]; ``scheme``: "newmark",
    "exponential" or "hermite". ``self.base`` is the base at the contact position; with a phi
    table, :meth:`move_contact` moves the contact point between steps. ``track``: the rail under
    the contact (track/blocks.py's track_blocks: a preset, a track file, blocks; None or "rigid": the
    rigid rail) at ``track_position``; its blocks' states are :meth:`rail_state` and
    :meth:`set_rail_state`, and ``contact_velocity`` is then the relative velocity the law sees.

    The set-up (coefficients, creep stiffness, quasi-static point ``q_ref``/``u_ref``/``f_ref``,
    energy reference) is the wheel model's (sq_wheel.c); ``Q``, ``V`` [modal], ``sc`` (the loop
    scalars, ``SC``) and ``coef`` are views of its memory: write them between steps only through
    :meth:`reset` and :meth:`set_state` (``sc[SC["rec_idx"]]``, the recording counter, may be
    written directly). Inputs are held over each :meth:`advance` (sample and hold) and checked
    against the variable table's ranges, as an FMU's.
    """

    def __init__(self, base: ModalBase, params: ModelParameters, dt: float, v_min: float = 0.1,
                 scheme: str = "newmark", contact_position: float | None = None, track=None,
                 track_position: str = "mid_span"):
        params.validate()
        from ..track.blocks import track_blocks
        self.rail = track_blocks(None if track == "rigid" else track, track_position)
        y0 = params.contact.contact_position if contact_position is None else contact_position
        self.table_base = base if base.has_phi_table else None
        self.contact_position = float(y0)
        at = base.at_contact_position(y0)
        p = []
        for name, value, var in (("dt", dt, "time_step"), ("v_min", v_min, "min_speed")):
            v = WHEEL.var(var)  # the ranges of the FMU's parameters, from the one variable table
            check_range(p, name, value, v.min, v.max, lo_open=v.lo_open, hi_open=v.hi_open, unit=v.unit)
        if scheme not in _kernel.SCHEMES:
            p.append(f"scheme = {scheme!r} is not one of {', '.join(_kernel.SCHEMES)}")
        if p:
            raise ValidationError(p, "integration settings")
        self.base, self.params, self.dt, self.v_min, self.scheme = at, params, float(dt), float(v_min), scheme
        self._k = set_up(base, params, InitialCondition("quasi_static", 0.0), (), y0, time_step=self.dt,
                         scheme=scheme, min_speed=self.v_min, rail=self.rail)
        loop = self._k.loop()
        self.n = at.n_modes
        self.Q, self.V, self.sc, self.coef, self._q_ref = loop["Q"], loop["V"], loop["sc"], loop["coef"], loop["q_ref"]
        # the step's coefficients are read-only here: the Hermite loop reads its own copy of them in blocks
        # (core/common/sq_step.h, sq_loop_pack), which only the model's set-up and contact moves refresh
        self.coef = np.asarray(self.coef)
        self.coef.flags.writeable = False
        self.f22_ref, self.n_ref = loop["f22_ref"], loop["n_ref"]
        self.f_ref = self._k.balance()[3]
        self._last_inputs = None
        self._scal = None
        self._held = None         # the inputs (alpha, speed, load) of the last reset or advance

    # -- the step and the references -----------------------------------------------------
    @property
    def Ga(self) -> float:
        """Gain of the step's contact velocity on the force at its start [m/(N s)] (sq_step.h)."""
        return self._k.loop()["Ga"]

    @property
    def Gb(self) -> float:
        """Gain of the step's contact velocity on the force at its end [m/(N s)] (sq_step.h)."""
        return self._k.loop()["Gb"]

    @property
    def q_ref(self) -> np.ndarray:
        """Quasi-static modal displacement Q_st = Phi F_st / K at the current contact position (a copy)."""
        return self._q_ref.copy()

    @property
    def u_ref(self) -> float:
        """Quasi-static contact displacement U_st [m] at the current contact position."""
        return self._k.static_displacement

    @property
    def simd(self) -> str:
        """The code path of the mode loop: "avx2" or "portable" (chosen at set-up)."""
        return self._k.loop()["simd"]

    def set_recording(self, every: int, rec, recm=None) -> None:
        """Record (u [m] absolute, u_dot [m/s], F [N]) every ``every`` steps into rec (3, cap) and the
        modal velocities into recm (cap, n), from ``sc[SC["rec_idx"]]`` on (sq_wheel_set_recording)."""
        self._k.set_recording(int(every), rec, recm)

    # -- the contact position ----------------------------------------------------------
    def move_contact(self, y: float) -> None:
        """Move the contact point to lateral position y [m] (the base's phi@Y table): the step's
        coefficients, the contact velocity and force follow (the wheel model's move, the FMU's
        code), Q and V stay; the energy reference Q_ref = Phi F_ref / K follows (the power
        balance's E0 by the jump of E). ValidationError naming the table's range when y is outside."""
        if float(y) == self.contact_position:
            return
        src = self.table_base if self.table_base is not None else self.base
        phi = src.phi_at(y)
        if self._held is None:
            raise ValidationError(["move_contact needs a state: call reset() first"], "stepper")
        self.base = ModalBase(numbers=self.base.numbers, names=self.base.names, frequency_hz=self.base.frequency_hz,
                              damping_ratio=self.base.damping_ratio, modal_mass=self.base.modal_mass, phi=phi,
                              description=self.base.description, contact_position=float(y))
        self._k.set_inputs(*self._held)
        self._k.move_contact(float(y))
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
        fr = self.params.friction
        F, mu = _kernel.force(w, s0, inv_v, n_eff, f22, fr.mu0, fr.kappa, fr.lam)
        return F, mu, s0 + w * inv_v

    # -- state ---------------------------------------------------------------------------
    def reset(self, Q0, V0, alpha: float, speed: float, load: float):
        """Start from absolute modal displacement Q0 and velocity V0 at the given inputs (step 0)."""
        Q0, V0 = (np.ascontiguousarray(a, dtype=float).reshape(self.n) for a in (Q0, V0))
        self.sc[:] = 0.0
        self._held = (alpha, speed, load)
        self._k.set_inputs(alpha, speed, load)
        self._k.set_modal_state(Q0, V0)

    def get_state(self) -> np.ndarray:
        """Copy of the full state (Q, V and the loop scalars, :func:`loop_state`), for save/restore."""
        return loop_state(self.Q, self.V, self.sc)

    def rail_state(self):
        """(q, v) copies of the rail's blocks' states (track/blocks.py: unit-mass blocks driven by the
        force on the rail) now; empty arrays on the rigid rail."""
        return self._k.rail_state()

    def set_rail_state(self, q, v) -> None:
        """Replace the rail's blocks' states by q, v between steps (the loop scalars follow: the relative
        velocity through the rail's feedthrough; the power balance restarts). A ValidationError on the
        rigid rail, for a wrong length or a value that is not finite."""
        q, v = (np.ascontiguousarray(a, dtype=float).reshape(-1) for a in (q, v))
        try:
            self._k.set_rail_state(q, v)
        except ValueError as exc:
            raise ValidationError([str(exc).replace("ERROR: ", "")], "stepper rail state") from None

    def set_state(self, state, rail_state=None) -> None:
        """Restore a state of :meth:`get_state` (or a ``SimulationResult.final_state``); the force
        is re-evaluated at the next advance's inputs. On a rail ``rail_state``: the blocks' (q, v) of
        that moment (:meth:`rail_state`, ``SimulationResult.final_rail_state``), restored first."""
        state = np.asarray(state, dtype=float)
        if state.shape != (2 * self.n + len(self.sc),):
            raise ValidationError([f"state has shape {state.shape}; expected ({2 * self.n + len(self.sc)},)"],
                                  "stepper state")
        state = np.ascontiguousarray(state)
        if rail_state is not None:
            self.set_rail_state(*rail_state)
        self._k.set_loop_state(state[:self.n].copy(), state[self.n:2 * self.n].copy(), state[2 * self.n:].copy())
        if self._held is None:
            op = self.params.operating
            self._held = (op.angle_of_attack, op.speed, op.normal_load)

    # -- stepping ------------------------------------------------------------------------
    def advance(self, nsteps: int, alpha: float, speed: float, load: float) -> int:
        """Advance ``nsteps`` internal steps at constant inputs (held: the force at the start
        follows new inputs); returns the steps done (fewer when a step fails: ``status``)."""
        self._held = (alpha, speed, load)
        self._k.set_inputs(alpha, speed, load)
        before = self.steps
        done = 0
        while done < nsteps:
            n = min(int(nsteps) - done, _kernel.MAX_INTERNAL_STEPS)
            if self._k.step(self._k.time, n * self.dt) != 0:
                break
            done += n
        return self.steps - before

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
        """1e-10 of the static strain energy 1/2 Q_st' K Q_st [J] of the start's Q_st: the energy
        flows below it are round-off of the absolute-form integration (core/sq_energy.h)."""
        return self._k.balance()[2]

    def energy(self) -> float:
        """Mechanical energy relative to the quasi-static state [J] (the core's, core/sq_energy.h)."""
        return self._k.balance()[0]
