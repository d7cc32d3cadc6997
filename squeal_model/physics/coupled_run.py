"""A run of the coupled contact: the wheel's modes under the lateral creep force and the nonlinear
Hertz normal force, loss of contact allowed (core/common/sq_normal.h; docs/mode_coupling.md, "In
the time step"). Issue 28 item 2.

    M Q'' + C Q' + K Q = phi_t F + phi_n P,
    F = -N mu(alpha + phi_t Q' / V_x)  at the load N (f22 ~ N^(2/3)),      the lateral creep force [N]
    P = -(N - N0),  N = c_H max(delta0 + e, 0)^(3/2),  e = phi_n (Q - Q_st)   the normal force's change [N]

phi_t, phi_n: the base's lateral and normal shapes at the contact angle (mode_coupling.contact_directions);
N0 [N] the held normal load, delta0 [m] its Hertz approach (contact.normal_contact), Q_st the
quasi-static point of the lateral force (the run's reference, as the paper's). Each step is the
scheme's map of the modes (newmark, exponential, or the Hermite hold of both forces) with two implicit
contact unknowns, solved in the C core (one implementation: this module sets up and packs).

The run is the core's wheel model with ``normal_contact`` on (core/wheel/sq_wheel_normal.c), the model
the wheel FMUs run with that parameter: this module validates, sets the variables up
(``wheel_model.set_up``), records and packs. The bare loop on Python's own set-up
(``_kernel.Kernel.set_normal``) is the tests' second implementation of the set-up.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _kernel
from ..parameters import IntegrationSettings, ModelParameters, ValidationError
from .initial_conditions import InitialCondition, case, modal_selection
from .modal import ModalBase, default_base
from .mode_coupling import at_position, contact_directions
from .wheel_model import set_up

__all__ = ["CoupledRunResult", "coupled_problems", "rails_of", "simulate_coupled"]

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


def coupled_problems(base: ModalBase, track=None, contact_angle=None, normal_load=None) -> list:
    """What the coupled normal contact cannot take, each named with the allowed values (the library's
    messages for simulate, simulate_coupled and the studies; the wheel model's set-up checks the same,
    core/wheel/sq_wheel_normal.c). ``normal_load`` [N]: None where the runs hold their own."""
    p = []
    if base.phi_normal is None:
        p.append("normal_contact: the modal base has no phi_normal column (the shapes along the contact normal); "
                 "write the base with `wheel` or `import-modes`, or use fe-generic")
    from ..track.blocks import RailBlocks
    from ..track.fit import RailStates
    if isinstance(track, (RailBlocks, RailStates)):
        p.append(f"normal_contact with track = {type(track).__name__} (one direction's blocks): the coupled contact "
                 "takes the rail in both directions; give a track (a preset's name, a track file, a Track) or a "
                 "CoupledRail (hb/coupled_rail.py)")
    if normal_load is not None and not normal_load > 0:
        p.append(f"normal_load = {normal_load!r} N must be > 0 for the coupled normal contact")
    if contact_angle is not None and not (math.isfinite(contact_angle) and abs(contact_angle) <= 1.5):
        p.append(f"contact_angle = {contact_angle!r} rad is outside the allowed range [-1.5, 1.5]")
    return p


def rails_of(track, position: str, coupled: bool):
    """The (lateral, vertical) blocks of ``track`` under the contact at ``position``: the lateral one alone
    (track/blocks.py's track_blocks; vertical None) for the lateral contact, both (hb/coupled_rail.py's
    coupled_rail, or a CoupledRail given) for the coupled one; (None, None) on the rigid rail."""
    if not coupled:
        from ..track.blocks import track_blocks
        return track_blocks(None if track == "rigid" else track, position), None
    import dataclasses
    from ..hb.coupled_rail import CoupledRail, coupled_rail
    cr = track if isinstance(track, CoupledRail) else coupled_rail(track, position)
    # the lateral blocks carry the pair's label (the result's rail names both directions)
    return (None, None) if cr is None else (dataclasses.replace(cr.lateral, label=cr.label), cr.vertical)


def simulate_coupled(ic: InitialCondition | str = "0L2", base: ModalBase | None = None,
                     params: ModelParameters | None = None, settings: IntegrationSettings | None = None,
                     contact_angle: float | None = None, q0: np.ndarray | None = None, track=None,
                     track_position: str = "mid_span") -> CoupledRunResult:
    """Integrate the coupled contact from the quasi-static point disturbed by ``ic`` (a Table 3 case or
    an InitialCondition; ``q0`` [modal displacement] adds a displacement, for a base with no lateral
    motion to disturb). ``contact_angle`` [rad]: default the base's own. ``track``: the rail under the
    contact in both directions (as simulate's: a preset's name, a track file, a Track or a CoupledRail;
    None or "rigid": the rigid rail), at ``track_position``; ``e`` is then the relative approach.
    Raises ValidationError for bad input, RuntimeError when the core stops (the result so far in its
    ``.result``)."""
    base = default_base() if base is None else base
    params = ModelParameters() if params is None else params
    settings = IntegrationSettings(scheme="exponential") if settings is None else settings
    problems = coupled_problems(base, track, contact_angle=contact_angle, normal_load=params.operating.normal_load)
    if problems:
        raise ValidationError(problems, "coupled run")
    params.validate()
    y = params.contact.contact_position
    b = at_position(base, y)
    beta = (b.contact_angle or 0.0) if contact_angle is None else float(contact_angle)
    ic_obj = case(ic) if isinstance(ic, str) else ic
    ic_obj.validate()
    dt, scheme = settings.dt, settings.scheme
    rail, rail_v = rails_of(track, track_position, True)
    w = set_up(base, params, ic_obj, modal_selection(ic_obj, base), y if base.has_phi_table else 0.0, time_step=dt,
               scheme=scheme, rail=rail, rail_vertical=rail_v, extra={"normal_contact": True, "contact_angle": beta})
    if q0 is not None:
        Q, V = (np.array(a) for a in w.modal_state())
        w.set_modal_state(np.ascontiguousarray(Q + np.asarray(q0, float)), np.ascontiguousarray(V))
    u_ref = w.static_displacement
    n_steps, every = settings.n_steps, settings.record_every
    cap = n_steps // every
    rec, recn = np.zeros((3, cap)), np.zeros((2, cap))
    w.set_recording(every, rec)
    w.set_normal_recording(recn)
    sc = w.scalars()
    pt, pn = contact_directions(b, beta)
    q_now = np.array(w.modal_state()[0])
    e0 = float(pn @ q_now - pn @ (pt * w.balance()[3] / b.stiffness))   # phi_n (Q - Q_st) at the start
    first = [w.get("contact_displacement") - u_ref, w.get("contact_velocity"), w.get("contact_force"),
             w.get("normal_force"), e0]
    done, status, chunk_max = 0, 0, int(_kernel.MAX_INTERNAL_STEPS)
    while done < n_steps:
        chunk = min(n_steps - done, chunk_max)
        status = w.step(done * dt, chunk * dt)
        sc = w.scalars()
        done = int(sc[_SC["step"]])
        if status != 0:
            break
    nrec = int(sc[_SC["rec_idx"]])
    cols = np.hstack([np.array([first]).T, np.vstack([rec[0, :nrec] - u_ref, rec[1:, :nrec], recn[:, :nrec]])])
    result = CoupledRunResult(t=np.arange(nrec + 1) * (every * dt), u=cols[0], ud=cols[1], F=cols[2],
                              normal_load=cols[3], e=cols[4], lost_steps=int(sc[_SC["lost_steps"]]),
                              contact_angle=beta, dt=dt, scheme=scheme,
                              newton_per_step=float(sc[_SC["newton_iterations"]]) / max(done, 1),
                              static_load=params.operating.normal_load)
    if status != 0:
        err = RuntimeError(f"coupled run stopped: {w.last_error}")
        err.result = result
        raise err
    return result

