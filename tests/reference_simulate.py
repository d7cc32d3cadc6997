"""Slow reference of a run's set-up in Python (the library's simulate before it ran on the core's
wheel model): the bare step loop of the kernel (``_kernel.Kernel``, core/common/sq_step.h) on
Python arrays, with the set-up done here, step by step from docs/model.md:

    Q_st = Phi F_st / K,  F_st = -N mu(alpha)              (quasi-static point, §4)
    Q(0) = Q_st + q0, Q_d(0) = q_dot0                        (Table 3 initial state, §7)
    E = 1/2 V'MV + 1/2 (Q - Q_st)'K(Q - Q_st),  dE = W - D   (power balance, relative)

and a move of the contact point between steps: the coefficients at the new phi, Q_st' = Phi' F_st
/ K, and the jump of E booked so that the balance holds across the move. ``simulate`` must give
the same arrays bit for bit (tests/test_wheel_simulate.py)."""
import math

import numpy as np

from squeal_model import _kernel
from squeal_model.physics.contact import creep_stiffness
from squeal_model.physics.initial_conditions import case, initial_state, static_equilibrium
from squeal_model.variables import WHEEL

SC = {name: i for i, name in enumerate(_kernel.SCALARS)}


def reference_simulate(ic, base, params, settings, schedule=((0, None),)):
    """dict(t, u, ud, F, mv, energy, final_state, u_static, F_static) of the run; ``schedule``:
    [(first step, y [m]), ...] (y None: params' contact position)."""
    ic = case(ic) if isinstance(ic, str) else ic
    schedule = [(k, params.contact.contact_position if y is None else y) for k, y in schedule]
    dt, scheme, fr, op = settings.dt, settings.scheme, params.friction, params.operating
    table = base
    b = base.at_contact_position(schedule[0][1])
    n = b.n_modes
    m, k, c = (np.ascontiguousarray(a, dtype=float) for a in (b.modal_mass, b.stiffness, b.damping))
    coef, Ga, Gb = _kernel.coefficients(scheme, m, c, k, np.ascontiguousarray(b.phi), dt)
    unit = _kernel.coefficients(scheme, m, c, k, np.ones(n), dt)[0]
    Q, V, sc = np.zeros(n), np.zeros(n), np.zeros(_kernel.N_SCALARS)
    kern = _kernel.Kernel(coef, Q, V, sc, Ga, Gb, dt, scheme, fr.mu0, fr.kappa, fr.lam)
    f22 = creep_stiffness(params.contact, op.normal_load)
    inputs = _kernel.contact_inputs(op.angle_of_attack, op.speed, op.normal_load, WHEEL.var("min_speed").start, f22,
                                    op.normal_load)
    q_ref, u_ref, f_ref, _ = static_equilibrium(b, params)
    q_ref0 = q_ref
    q0, v0 = initial_state(ic, b, params)
    Q[:] = q_ref + q0
    V[:] = v0
    w0 = _kernel.dot(np.ascontiguousarray(b.phi), V)   # the loop scalars of the start state
    lanes = [0.0] * 4
    for i in range(n):
        lanes[i & 3] += c[i] * (V[i] * V[i])
    sc[SC["w"]] = sc[SC["w_prev"]] = w0
    sc[SC["F"]] = _kernel.force(w0, *inputs, fr.mu0, fr.kappa, fr.lam)[0]
    sc[SC["cv2"]] = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])
    n_steps, every = settings.n_steps, settings.record_every
    cap = n_steps // every
    rec = np.zeros((3, cap))
    recm = np.zeros((cap, n)) if settings.record_modes else None
    kern.set_recording(every, rec, recm)
    energy = lambda: _kernel.energy(m, k, Q, V, np.ascontiguousarray(q_ref))  # noqa: E731
    e0, shift = energy(), 0.0
    u0, w0, f0, u_ref0 = float(b.phi @ Q), sc[SC["w"]], sc[SC["F"]], u_ref
    u_refs = np.full(cap, u_ref)
    bounds = [s for s, _ in schedule[1:] if s < n_steps] + [n_steps]
    done, y_now = 0, schedule[0][1]
    for j, end in enumerate(bounds):
        if j and schedule[j][1] != y_now:
            y_now = schedule[j][1]
            phi = table.phi_at(y_now)
            e_old = energy()
            q_ref, u_ref = _kernel.static_point(phi, k, f_ref)
            shift += energy() - e_old
            kern.move_contact(unit, np.ascontiguousarray(phi), *inputs)
        if j:
            u_refs[done // every:] = u_ref
        got = kern.advance(end - done, *inputs, f_ref)
        done += got
        if done < end:
            break
    nrec = int(sc[SC["rec_idx"]])
    dE = energy() - e0 - shift
    W, D = sc[SC["work_trap"]], sc[SC["diss_trap"]]
    Wc, Dc = (sc[SC["work_cons"]], sc[SC["diss_cons"]]) if scheme == "newmark" else (math.nan, math.nan)
    floor = _kernel.energy_floor(k, np.ascontiguousarray(q_ref0))
    return {"t": np.arange(nrec + 1) * (every * dt),
            "u": np.concatenate([[u0 - u_ref0], rec[0, :nrec] - u_refs[:nrec]]),
            "ud": np.concatenate([[w0], rec[1, :nrec]]), "F": np.concatenate([[f0], rec[2, :nrec]]),
            "mv": None if recm is None else np.vstack([v0, recm[:nrec]]),
            "energy": {"delta_energy": dE, "friction_work": W, "damping_dissipation": D,
                       "friction_work_consistent": Wc, "damping_dissipation_consistent": Dc,
                       "residual": _kernel.energy_residual(dE, W, D, floor)},
            "final_state": np.concatenate([Q, V, sc]), "u_static": u_ref, "F_static": f_ref,
            "newton": sc[SC["newton_iterations"]], "status": int(sc[SC["status"]])}
