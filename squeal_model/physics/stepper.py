"""The bare step loop on the library's arrays: :class:`Stepper`, the core's loop (core/common/sq_step.h,
the loop every FMU runs inside its wheel model) without the wheel model's monitor, input checks
and outputs, for the studies that set and read the state between steps (shooting and the orbit
study, the harmonic-balance checks, benchmarks of the bare loop).

One step of the chosen scheme maps the modal state and the two end forces (sq_step.h),

    x_{n+1} = P x_n + g0 Phi F_n + g1 Phi F_{n+1},   w_{n+1} = Phi v_{n+1} = H + Ga F_n + Gb F(w_{n+1}),

one scalar Newton solve per step for the new contact velocity (core/common/sq_law.h). Every
number comes from the core: the coefficients (``sq_coefficients``), the quasi-static point
(``sq_static_point``, through ``static_equilibrium``), the energy (``sq_energy``), the move of
the contact point (``sq_loop_move_contact``). :func:`~squeal_model.physics.integrate.simulate`
does not use it: a run goes through the wheel model itself (``wheel_model.py``).
"""
from __future__ import annotations

import numpy as np

from .. import _kernel
from .contact import creep_stiffness
from .initial_conditions import static_equilibrium
from .modal import ModalBase
from ..parameters import ModelParameters, ValidationError, check_range
from ..variables import WHEEL

__all__ = ["Stepper", "step_coefficients", "SC"]

SC = {name: i for i, name in enumerate(_kernel.SCALARS)}


def step_coefficients(base: ModalBase, dt: float, scheme: str = "newmark"):
    """(coef (12, n), Ga, Gb) of the step map of ``scheme`` (core/sq_step.h)."""
    out = _kernel.coefficients(scheme, np.ascontiguousarray(base.modal_mass), np.ascontiguousarray(base.damping),
                               np.ascontiguousarray(base.stiffness), np.ascontiguousarray(base.phi), float(dt))
    if out is None:
        raise ValidationError([f"the {scheme} coefficients of the modal base at dt = {dt!r} s are not finite"],
                              "integration settings")
    return out


class Stepper:
    """Time stepper around the compiled kernel: the core's step loop (core/common/sq_step.h, the
    loop every FMU runs inside its wheel model) on the library's arrays, for the shooting method,
    the orbit study and the harmonic-balance checks (states set and read between steps).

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
