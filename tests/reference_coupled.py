"""Slow reference of the coupled run's set-up in Python (what physics/coupled_run.simulate_coupled did
before it ran on the core's wheel model): the bare step loop of the kernel with the coupled contact
(``_kernel.Kernel.set_normal``, core/common/sq_normal.h) on Python arrays, the set-up done here from
docs/mode_coupling.md: the shapes turned by the contact angle (math.cos, math.sin), Q_st = phi_t F_st / K,
u_st = phi_n Q_st, delta0 the Hertz approach of N0, the start state of the initial condition. Returns
(t, ud, F, normal_load, lost_steps) at the recorded steps after the start."""
import dataclasses

import numpy as np

from squeal_model import _kernel
from squeal_model.parameters import IntegrationSettings, ModelParameters
from squeal_model.physics.contact import creep_stiffness, normal_contact
from squeal_model.physics.initial_conditions import case, initial_state, static_equilibrium
from squeal_model.physics.modal import default_base
from squeal_model.physics.mode_coupling import at_position, contact_directions

_SC = {name: i for i, name in enumerate(_kernel.SCALARS)}


def reference_coupled(ic="0L2", base=None, params=None, settings=None, contact_angle=None, q0=None):
    """The run of simulate_coupled's arguments on the bare loop (see the module's docstring)."""
    base = default_base() if base is None else base
    params = ModelParameters() if params is None else params
    settings = IntegrationSettings(scheme="exponential") if settings is None else settings
    b = at_position(base, params.contact.contact_position)
    pt, pn = contact_directions(b, contact_angle)
    bt = dataclasses.replace(b, phi=pt)
    op, fr = params.operating, params.friction
    n0 = op.normal_load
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
    kern.set_normal(unit, np.ascontiguousarray(pt), np.ascontiguousarray(pn), n0, delta0, u_st, m, c, k)
    f22 = creep_stiffness(params.contact, n0)
    from squeal_model.variables import WHEEL
    inputs = _kernel.contact_inputs(op.angle_of_attack, op.speed, n0, WHEEL.var("min_speed").start, f22, n0)
    s0, inv_v, load, f22e = inputs
    nl0 = kern.normal_load()
    w0 = float(pt @ V)
    sc[_SC["w"]] = sc[_SC["w_prev"]] = w0
    sc[_SC["P_normal"]] = -(nl0 - n0)
    sc[_SC["F"]] = _kernel.force(w0, s0, inv_v, nl0, f22e * (nl0 / n0) ** (2.0 / 3.0), fr.mu0, fr.kappa,
                                 fr.lam)[0] if nl0 > 0 else 0.0
    sc[_SC["cv2"]] = float(np.sum(c * V * V))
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
    return (np.arange(1, nrec + 1) * every * dt, rec[1, :nrec].copy(), rec[2, :nrec].copy(), recn[0, :nrec].copy(),
            int(sc[_SC["lost_steps"]]))
