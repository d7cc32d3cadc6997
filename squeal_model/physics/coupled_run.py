"""A run of the coupled contact: the wheel's modes under the lateral creep force and the nonlinear
Hertz normal force, loss of contact allowed (core/common/sq_normal.h; docs/mode_coupling.md, "In
the time step"). Issue 28 item 2.

    M Q'' + C Q' + K Q = phi_t F + phi_n P,
    F = -N mu(alpha + phi_t Q' / V_x)  at the load N (f22 ~ N^(2/3)),      the lateral creep force [N]
    P = -(N - N0),  N = c_H max(delta0 + e, 0)^(3/2),  e = phi_n (Q - Q_st)   the normal force's change [N]

phi_t, phi_n: the base's lateral and normal shapes at the contact angle (mode_coupling.contact_directions);
N0 [N] the held normal load, delta0 [m] its Hertz approach (contact.normal_contact), Q_st the
quasi-static point of the lateral force (the run's reference, as the paper's). Each step is the
scheme's map of the modes (newmark or exponential) with two implicit contact unknowns, solved in
the C core (one implementation: this module sets up and packs). The Hermite hold is not available
here (its end force rate would need the contact acceleration in both directions): a ValidationError.

The set-up is done here with the same core functions the wheel model uses (the quasi-static point,
the initial state of a Table 3 case, the step coefficients); the wheel FMUs do not run the coupled
contact yet.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import _kernel
from ..parameters import IntegrationSettings, ModelParameters, ValidationError
from .contact import creep_stiffness, normal_contact
from .initial_conditions import InitialCondition, case, initial_state, static_equilibrium
from .modal import ModalBase, default_base
from .mode_coupling import at_position, contact_directions

__all__ = ["CoupledRunResult", "simulate_coupled"]

_SC = {name: i for i, name in enumerate(_kernel.SCALARS)}


@dataclass
class CoupledRunResult:
    """Arrays of a coupled run at the recorded steps: ``t`` [s], ``u`` [m] the lateral displacement
    phi_t Q relative to the quasi-static point, ``ud`` [m/s] the lateral contact velocity, ``F`` [N]
    the lateral creep force, ``normal_load`` [N] (0 out of contact), ``e`` [m] the normal approach's
    change; ``lost_steps`` the steps taken out of contact, ``contact_angle`` [rad], ``dt`` [s]."""
    t: np.ndarray
    u: np.ndarray
    ud: np.ndarray
    F: np.ndarray
    normal_load: np.ndarray
    e: np.ndarray
    lost_steps: int
    contact_angle: float
    dt: float
    scheme: str
    newton_per_step: float
    static_load: float

    @property
    def lost_contact(self) -> bool:
        """True when the wheel left the rail (N = 0) at some step."""
        return self.lost_steps > 0

    def to_dict(self) -> dict:
        return {"lost_steps": self.lost_steps, "contact_angle_rad": self.contact_angle, "dt_s": self.dt,
                "scheme": self.scheme, "newton_per_step": self.newton_per_step,
                "normal_load_min_n": float(self.normal_load.min()) if self.normal_load.size else None,
                "normal_load_max_n": float(self.normal_load.max()) if self.normal_load.size else None,
                "ud_peak_to_peak_m_per_s": float(np.ptp(self.ud[self.ud.size // 2:])) if self.ud.size else None}

    def plot(self, axes=None):
        """The lateral contact velocity and the normal load over time (matplotlib imported here)."""
        import matplotlib.pyplot as plt
        if axes is None:
            _, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 5))
        axes[0].plot(self.t, self.ud)
        axes[0].set_ylabel("lateral contact velocity [m/s]")
        axes[1].plot(self.t, self.normal_load / 1e3)
        axes[1].axhline(self.static_load / 1e3, color="0.6", lw=0.8)
        axes[1].set_ylabel("normal load [kN]")
        axes[1].set_xlabel("time [s]")
        return axes


def simulate_coupled(ic: InitialCondition | str = "0L2", base: ModalBase | None = None,
                     params: ModelParameters | None = None, settings: IntegrationSettings | None = None,
                     contact_angle: float | None = None, q0: np.ndarray | None = None) -> CoupledRunResult:
    """Integrate the coupled contact from the quasi-static point disturbed by ``ic`` (a Table 3 case or
    an InitialCondition; ``q0`` [modal displacement] adds a displacement, for a base with no lateral
    motion to disturb). ``contact_angle`` [rad]: default the base's own. Raises ValidationError for bad
    input, SimulationError-like RuntimeError when the core stops (the result so far in ``.result``)."""
    base = default_base() if base is None else base
    params = ModelParameters() if params is None else params
    settings = IntegrationSettings(scheme="exponential") if settings is None else settings
    problems = []
    problems += params.problems() if hasattr(params, "problems") else []
    if settings.scheme == "hermite":
        problems.append("scheme = 'hermite' is not available with the coupled normal contact (its end force rate "
                        "needs the contact acceleration in both directions); give 'newmark' or 'exponential'")
    if problems:
        raise ValidationError(problems, "coupled run")
    params.validate()
    b = at_position(base, params.contact.contact_position)
    pt, pn = contact_directions(b, contact_angle)
    beta = (b.contact_angle or 0.0) if contact_angle is None else float(contact_angle)
    bt = dataclasses.replace(b, phi=pt)
    op, fr = params.operating, params.friction
    n0 = op.normal_load
    if not n0 > 0:
        raise ValidationError([f"normal_load = {n0!r} N must be > 0 for the coupled normal contact"], "coupled run")
    delta0 = normal_contact(params.contact, n0)[0]
    n = b.n_modes
    m, k, c = (np.ascontiguousarray(a, dtype=float) for a in (b.modal_mass, b.stiffness, b.damping))
    dt, scheme = settings.dt, settings.scheme
    coef, ga, gb = _kernel.coefficients(scheme, m, c, k, np.ascontiguousarray(pt), dt)
    unit = _kernel.coefficients(scheme, m, c, k, np.ones(n), dt)[0]
    q_st, _, f_st, _ = static_equilibrium(bt, params)
    u_st = float(np.dot(pn, q_st))
    ic_obj = case(ic) if isinstance(ic, str) else ic
    dq, dv = initial_state(ic_obj, bt, params)
    Q = np.ascontiguousarray(q_st + dq + (0.0 if q0 is None else np.asarray(q0, float)))
    V = np.ascontiguousarray(dv, dtype=float)
    sc = np.zeros(_kernel.N_SCALARS)
    kern = _kernel.Kernel(coef, Q, V, sc, ga, gb, dt, scheme, fr.mu0, fr.kappa, fr.lam)
    kern.set_normal(unit, np.ascontiguousarray(pt), np.ascontiguousarray(pn), n0, delta0, u_st)
    f22 = creep_stiffness(params.contact, n0)
    from ..variables import WHEEL
    inputs = _kernel.contact_inputs(op.angle_of_attack, op.speed, n0, WHEEL.var("min_speed").start, f22, n0)
    s0, inv_v, load, f22e = inputs
    nl0 = kern.normal_load()
    w0 = float(pt @ V)
    sc[_SC["w"]] = sc[_SC["w_prev"]] = w0
    sc[_SC["P_normal"]] = -(nl0 - n0)
    sc[_SC["F"]] = _kernel.force(w0, s0, inv_v, nl0, f22e * (nl0 / n0) ** (2.0 / 3.0), fr.mu0, fr.kappa,
                                 fr.lam)[0] if nl0 > 0 else 0.0
    sc[_SC["cv2"]] = float(np.sum(c * V * V))
    Q0, f0 = Q.copy(), sc[_SC["F"]]
    n_steps, every = settings.n_steps, settings.record_every
    cap = n_steps // every
    rec, recn = np.zeros((3, cap)), np.zeros((2, cap))
    kern.set_recording(every, rec, None, recn)
    done = 0
    while done < n_steps:
        chunk = min(n_steps - done, int(_kernel.MAX_INTERNAL_STEPS))
        got = kern.advance(chunk, s0, inv_v, load, f22e, f_st)
        done += got
        if got < chunk:
            break
    nrec = int(sc[_SC["rec_idx"]])
    u_ref = float(pt @ q_st)
    first = np.array([[float(pt @ (Q0 - q_st)), w0, f0, nl0, float(pn @ Q0) - u_st]]).T   # the start, t = 0
    cols = np.hstack([first, np.vstack([rec[0, :nrec] - u_ref, rec[1:, :nrec], recn[:, :nrec]])])
    result = CoupledRunResult(t=np.arange(nrec + 1) * (every * dt), u=cols[0], ud=cols[1], F=cols[2],
                              normal_load=cols[3], e=cols[4], lost_steps=int(sc[_SC["lost_steps"]]),
                              contact_angle=beta, dt=dt, scheme=scheme,
                              newton_per_step=float(sc[_SC["newton_iterations"]]) / max(done, 1), static_load=n0)
    status = int(sc[_SC["status"]])
    if status:
        err = RuntimeError(f"coupled run stopped at t = {done * dt:.9g} s: {_kernel.status_text(status)}")
        err.result = result
        raise err
    return result
