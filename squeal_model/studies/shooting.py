"""Periodic limit cycles by shooting, with their Floquet stability.

Relative state x = (q, q_dot) = (Q - Q_st, Q_dot) and, for the numerics, the energy-scaled
state z = (omega_i sqrt(m_i) q_i, sqrt(m_i) q_dot_i) [sqrt(kg) m/s]. With Psi_h one step
of the time integration's kernel (docs/model.md §8, ``core/sq_step.h``; ``scheme`` "newmark",
the default, "exponential" or "hermite": the orbit is a fixed point of the same discrete map
the time integration runs), the period map is n steps of h = T / n (n fixed from the first guess, h
close to ``dt``):

    P(z, T) = Psi_(T/n)^n (z).

Shooting: Newton-Raphson on the 2n + 1 unknowns (z0, T) of

    P(z0, T) - z0 = 0,     p(z0) = u_dot(0) = Phi q_dot0 = 0     (phase condition),
    [[M - I, dP/dT], [dp/dz, 0]] [dz; dT] = -[P(z0, T) - z0; p(z0)],

with the monodromy M = dP/dz0 and dP/dT by central differences (step 1e-6 |z0| and
1e-6 T: 4n + 2 period integrations per iteration).

Floquet stability: the multipliers are the eigenvalues of M at the converged orbit. The
trivial one belongs to the flow direction f(z0) and equals 1; the orbit is stable when
every other |mu| < 1. The central differences need nothing of the scheme but that the
period map be a function of z0 alone: a run restarted at z0 recomputes F_0 = F(u_dot(z0)) (and the
Hermite hold's rate Fd_0 = D (S F_0 - L(z0)), which is what its implicit step leaves anyway),
and the exponential branch's Newton guess, which uses the forces of the previous steps,
restarts from the step count (core/sq_step.h); the guess only moves Newton's start, not the
root. Check (discrete Liouville, ``map_determinant.py``): sum log|mu| equals the log of the
discrete map's Jacobian determinant along the orbit, which each scheme gives in closed form
from its step coefficients and the friction law's slopes.

On a rail (``track``: its blocks, track/blocks.py) z gains the blocks' states relative to their rest under
F_st (a pole-pair block's q and q', a real-pole block's q' alone: its q is read by nothing), scaled by
their output weights (|b| sqrt(k) and |b|), and the period map steps them with the wheel (Stepper on the
rail); the multipliers are then the eigenvalues of the whole map's M. The discrete Liouville check is the
wheel's map's closed form and is not made there (liouville_error None).

Guesses. From a linear mode i: the describing function of the one-mode system fixes the
contact-velocity amplitude W [m/s], u_dot = W sin(theta), by the energy balance

    pi c_i W / Phi_i^2 = -N int_0^2pi mu(alpha + W sin(theta) / V_x) sin(theta) dtheta;

the one-mode orbit is then shot and embedded into the full base, every other mode at its
static response to the mean force, q_j = Phi_j (<F> - F_st) / k_j. From a time integration:
the state at an upward zero crossing of u_dot after a run, T = 1 / fundamental.
"""
from __future__ import annotations

import time

import numpy as np

from ..physics.analysis import analyse
from ..physics.creep import law_at
from .map_determinant import discrete_liouville, map_determinant_terms
from ..physics.initial_conditions import CASES, static_equilibrium
from ..physics.integrate import SimulationError, Stepper, simulate
from ..physics.modal import ModalBase, default_base
from ..parameters import SCHEMES, IntegrationSettings, ModelParameters, ValidationError, check_range
from .orbit_result import OrbitGuess, PeriodicOrbit, peak_to_peak

__all__ = ["PeriodicOrbit", "OrbitGuess", "periodic_orbit", "guess_from_mode", "guess_from_time",
           "orbit", "peak_to_peak", "map_determinant_terms"]


class _PeriodMap:
    """z0, T -> z(T) with n steps of T / n of ``scheme`` (absolute kernel state, relative output)."""

    def __init__(self, base: ModalBase, params: ModelParameters, n_steps: int, scheme: str = "newmark", rail=None):
        self.base, self.params, self.n, self.scheme = base, params, int(n_steps), scheme
        sq = np.sqrt(base.modal_mass)
        self.sz = np.concatenate([base.omega * sq, sq])
        op = params.operating
        self.inputs = (op.angle_of_attack, op.speed, op.normal_load)
        self.q_ref = static_equilibrium(base, params)[0]
        self._cache: dict = {}
        self.rail = rail
        if rail is not None:   # the blocks' states relative to their rest under F_st, scaled by their output
            k, b = np.asarray(rail.k, float), np.asarray(rail.b, float)
            self.pair = k > 0   # a real-pole block's q is read by nothing: its q' alone is a state
            w = np.where(b != 0, np.abs(b), 1.0)
            self.rail_rest = Stepper(base, params, 1e-5, scheme="exponential", track=rail).rail_state()
            self.sz = np.concatenate([self.sz, w[self.pair] * np.sqrt(k[self.pair]), w])

    def stepper(self, T: float) -> Stepper:
        if T not in self._cache:
            self._cache = {k: v for k, v in list(self._cache.items())[-4:]}
            self._cache[T] = Stepper(self.base, self.params, T / self.n, scheme=self.scheme, track=self.rail)
        return self._cache[T]

    def _rail_z(self, st: Stepper) -> np.ndarray:
        q, v = st.rail_state()
        return np.concatenate([(q - self.rail_rest[0])[self.pair], v - self.rail_rest[1]])

    def start(self, st: Stepper, z: np.ndarray) -> None:
        nm = self.base.n_modes
        x = z / self.sz
        st.reset(self.q_ref + x[:nm], x[nm:2 * nm], *self.inputs)
        if self.rail is not None:
            q = self.rail_rest[0].copy()
            npair = int(self.pair.sum())
            q[self.pair] += x[2 * nm:2 * nm + npair]
            st.set_rail_state(q, self.rail_rest[1] + x[2 * nm + npair:])

    def __call__(self, z: np.ndarray, T: float, steps: int | None = None) -> np.ndarray:
        """z after ``steps`` (default n, one period) steps of T / n."""
        st = self.stepper(T)
        self.start(st, z)
        st.advance(self.n if steps is None else steps, *self.inputs)
        if st.status != 0:
            raise SimulationError(f"period integration failed (status {st.status}) at T = {T:.6g} s")
        out = np.concatenate([st.Q - self.q_ref, st.V])
        if self.rail is not None:
            out = np.concatenate([out, self._rail_z(st)])
        return out * self.sz

    def jacobians(self, z: np.ndarray, T: float, rel: float = 1e-6):
        """(M = dP/dz, dP/dT) by central differences."""
        d, dT, eye = rel * np.linalg.norm(z), rel * T, np.eye(len(z))
        J = np.column_stack([(self(z + d * e, T) - self(z - d * e, T)) / (2 * d) for e in eye])
        return J, (self(z, T + dT) - self(z, T - dT)) / (2 * dT)

    def flow(self, z: np.ndarray, T: float) -> np.ndarray:
        """Vector field dz/dt at z [scaled units / s] (on a rail: the forward difference of one step of
        the map, which only picks the trivial multiplier's direction)."""
        b, st = self.base, self.stepper(T)
        if self.rail is not None:
            return (self(z, T, steps=1) - z) / (T / self.n)
        q, v = np.split(z / self.sz, 2)
        F = st.force(float(b.phi @ v), *self.inputs)[0]
        return np.concatenate([v, (-b.damping * v - b.stiffness * q + b.phi * (F - st.f_ref)) / b.modal_mass]) * self.sz

    def states(self, z: np.ndarray, T: float):
        """(Q, V) [modal, absolute] at the first n instants of one period, step by step."""
        st = Stepper(self.base, self.params, T / self.n, scheme=self.scheme, track=self.rail)
        self.start(st, z)
        Q, V = np.empty((self.n, self.base.n_modes)), np.empty((self.n, self.base.n_modes))
        for j in range(self.n):
            Q[j], V[j] = st.Q, st.V
            st.advance(1, *self.inputs)
        return Q, V

    def record(self, z: np.ndarray, T: float):
        """(u [m] absolute, u_dot [m/s], F [N]) at the n + 1 instants of one period."""
        st = Stepper(self.base, self.params, T / self.n, scheme=self.scheme, track=self.rail)
        self.start(st, z)
        rec = np.zeros((3, self.n))
        st.set_recording(1, rec)
        first = np.array([[st.contact_displacement], [st.contact_velocity], [st.contact_force]])
        st.advance(self.n, *self.inputs)
        return np.hstack([first, rec])


def periodic_orbit(base: ModalBase, params: ModelParameters, guess: OrbitGuess, *, dt: float = 1e-6,
                   tol: float = 1e-10, max_iter: int = 25, name: str = "", scheme: str = "newmark",
                   rail=None) -> PeriodicOrbit:
    """Shoot the periodic orbit nearest ``guess`` of the ``scheme``'s discrete map (steps near
    ``dt`` [s]); see the module docstring. ``rail``: the rail's blocks under the contact (track/blocks.py;
    None: rigid): its blocks' states join z (module doc, "On a rail")."""
    base = base.at_contact_position(params.contact.contact_position)   # phi at the contact position
    t0 = time.perf_counter()
    params.validate()
    p: list = []
    check_range(p, "dt", dt, 1e-8, 1e-4, unit="s")
    check_range(p, "period", guess.period, 8 * dt, 10.0, unit="s")
    check_range(p, "tol", tol, 1e-15, 1e-3)
    if len(guess.q) != base.n_modes or len(guess.v) != base.n_modes:
        p.append(f"guess has {len(guess.q)} modes; the base has {base.n_modes}")
    if scheme not in SCHEMES:
        p.append(f"scheme = {scheme!r} is not one of {', '.join(SCHEMES)}")
    if p:
        raise ValidationError(p, "shooting")
    pm = _PeriodMap(base, params, max(8, int(round(guess.period / dt))), scheme, rail)
    nm = base.n_modes
    zr = np.zeros(len(pm.sz) - 2 * nm)
    if rail is not None and guess.rail is not None:
        q, v = (np.asarray(a, float) for a in guess.rail)
        zr = np.concatenate([(q - pm.rail_rest[0])[pm.pair], v - pm.rail_rest[1]])
    z = np.concatenate([guess.q, guess.v, zr]) * pm.sz
    T = float(guess.period)
    c = np.concatenate([np.zeros(nm), base.phi / np.sqrt(base.modal_mass), np.zeros(len(zr))])  # u_dot = c . z
    res, converged, it = np.inf, False, 0
    for it in range(1, max_iter + 1):
        R = pm(z, T) - z
        res = float(np.linalg.norm(R) / np.linalg.norm(z))
        J, dPdT = pm.jacobians(z, T)
        if res <= tol and abs(c @ z) <= tol * np.linalg.norm(c) * np.linalg.norm(z):
            converged = True
            break
        K = np.block([[J - np.eye(len(z)), dPdT[:, None]], [c[None, :], np.zeros((1, 1))]])
        step = np.linalg.solve(K, -np.concatenate([R, [c @ z]]))
        scale = min(1.0, 0.3 * np.linalg.norm(z) / max(np.linalg.norm(step[:-1]), 1e-300),
                    0.05 * T / max(abs(step[-1]), 1e-300))
        z, T = z + scale * step[:-1], T + scale * step[-1]
        if not (np.isfinite(T) and pm.n * 1e-8 < T <= 10.0 and np.all(np.isfinite(z))):
            break
    mult, vec = np.linalg.eig(J)
    order = np.argsort(-np.abs(mult))
    mult, vec = mult[order], vec[:, order]
    f = pm.flow(z, T)
    align = np.abs(vec.conj().T @ f) / (np.linalg.norm(vec, axis=0) * np.linalg.norm(f))
    near = np.abs(mult - 1.0) < 1e-2
    trivial = int(np.argmax(np.where(near, align, -1.0))) if near.any() else int(np.argmin(np.abs(mult - 1)))
    top = 1 if trivial == 0 and len(mult) > 1 else 0
    energy = np.abs(vec[:nm]) ** 2 + np.abs(vec[nm:2 * nm]) ** 2
    names = tuple(base.names)
    if rail is not None:   # a multiplier whose eigenvector lies mostly in the rail's states is the rail's
        energy = np.vstack([energy, np.sum(np.abs(vec[2 * nm:]) ** 2, axis=0)])
        names = names + ("rail",)
    mode_of = np.argmax(energy, axis=0)
    u, ud, F = pm.record(z, T)
    if rail is None:
        QV = pm.states(z, T) if scheme == "hermite" else (None, None)
        liou = discrete_liouville(base, params, ud[:-1], T / pm.n, scheme, F[:-1], *QV)
    else:   # the closed-form determinant is the wheel's map's; the rail's blocks are not in it
        liou = float("nan")
    x = z / pm.sz
    rail_state = None
    if rail is not None:   # the blocks' (q, v) at the start (as _PeriodMap.start sets them)
        npair = int(pm.pair.sum())
        q = pm.rail_rest[0].copy()
        q[pm.pair] += x[2 * nm:2 * nm + npair]
        rail_state = (q, pm.rail_rest[1] + x[2 * nm + npair:])
    return PeriodicOrbit(name=name, period=T, q0=x[:nm], v0=x[nm:2 * nm], u=u - pm.stepper(T).u_ref, ud=ud, F=F,
                         peak_to_peak_velocity=peak_to_peak(ud[:-1], periodic=True), multipliers=mult,
                         trivial=trivial, max_multiplier=float(np.abs(mult[top])), mode_of=mode_of,
                         liouville_error=float(abs(np.sum(np.log(np.abs(mult))) - liou)), converged=converged,
                         iterations=it, residual=res, n_steps=pm.n, seconds=time.perf_counter() - t0,
                         source=guess.source, mode_names=names, vectors=vec, scheme=scheme, rail=rail,
                         rail_state=rail_state)


def _describing_amplitude(base: ModalBase, params: ModelParameters, i: int):
    """(W [m/s], <mu> - mu_st [-]) of the one-mode describing function of mode i, or None."""
    op = params.operating
    th = np.linspace(0, 2 * np.pi, 512, endpoint=False)
    mu_st, _ = law_at(op.angle_of_attack, params)
    lhs = np.pi * base.damping[i] / base.phi[i] ** 2

    def bal(W):
        mu, _ = law_at(op.angle_of_attack + W * np.sin(th) / op.speed, params)
        return -op.normal_load * np.mean(mu * np.sin(th)) * 2 * np.pi / W - lhs, np.mean(mu) - mu_st

    Ws = np.geomspace(1e-4, 5.0, 400) * abs(op.angle_of_attack * op.speed)
    vals = np.array([bal(W)[0] for W in Ws])
    hits = np.flatnonzero((vals[:-1] > 0) & (vals[1:] <= 0))
    if not len(hits):
        return None
    from scipy.optimize import brentq
    k = hits[-1]
    W = brentq(lambda w: bal(w)[0], Ws[k], Ws[k + 1], xtol=1e-14)
    return W, bal(W)[1]


def guess_from_mode(base: ModalBase, params: ModelParameters, mode, dt: float = 1e-6,
                    scheme: str = "newmark") -> OrbitGuess:
    """Start from a linear mode: describing function, one-mode orbit (shot with ``scheme``),
    embedding (module doc)."""
    i = base.index(mode)
    one = base.select([base.numbers[i]])
    df = _describing_amplitude(one, params, 0)
    if df is None:
        raise ValidationError([f"mode = {base.names[i]!r}: the one-mode describing function has no limit "
                               "cycle (the mode does not self-excite at this operating point)"], "mode")
    W, dmu_mean = df
    op = params.operating
    k1, phi = one.stiffness[0], one.phi[0]
    qbar = -phi * op.normal_load * dmu_mean / k1
    g1 = OrbitGuess(np.array([qbar - W / (phi * one.omega[0])]), np.zeros(1), 1.0 / one.frequency_hz[0], "mode")
    orb1 = periodic_orbit(one, params, g1, dt=dt, name=base.names[i], scheme=scheme)
    dF = float(np.mean(orb1.F[:-1])) - static_equilibrium(one, params)[2]
    q = base.phi * dF / base.stiffness
    v = np.zeros(base.n_modes)
    q[i], v[i] = orb1.q0[0], orb1.v0[0]
    return OrbitGuess(q, v, orb1.period, f"linear mode {base.names[i]} (one-mode orbit {orb1.frequency_hz:.2f} Hz)")


def guess_from_time(base: ModalBase, params: ModelParameters, ic, duration: float = 2.0,
                    dt: float = 1e-6, scheme: str = "newmark", rail=None) -> OrbitGuess:
    """State at an upward zero crossing of u_dot after a run of ``duration`` [s] from ``ic``
    (integrated with ``scheme`` at ``dt``; on ``rail``, the rail's blocks' states with it)."""
    r = 1e-5 / dt
    oi = 1e-5 if abs(r - round(r)) <= 1e-9 * r and r >= 1 else dt * max(1, round(r))  # ~1e-5 s, a multiple of dt
    res = simulate(ic, base, params, IntegrationSettings(dt=dt, duration=duration, output_interval=oi,
                                                         scheme=scheme), track=rail)
    lc = analyse(res, window=min(1.25, 0.6 * duration))
    if lc.regime != "periodic":
        raise ValidationError([f"case = {res.name!r} ends on a {lc.regime} state after duration = {duration} s: "
                               "no periodic guess (try the linear-mode guess)"], "shooting")
    st = Stepper(base, params, dt, scheme=scheme, track=rail)
    st.set_state(res.final_state, rail_state=res.final_rail_state)
    op = params.operating
    inp = (op.angle_of_attack, op.speed, op.normal_load)
    T = 1.0 / lc.fundamentals_hz[0]
    prev = st.contact_velocity
    for _ in range(int(2 * T / dt) + 2):
        st.advance(1, *inp)
        if prev < 0.0 <= st.contact_velocity:
            break
        prev = st.contact_velocity
    return OrbitGuess(st.Q - st.q_ref, st.V.copy(), T, f"time integration of {res.name} ({duration:g} s)",
                      None if rail is None else st.rail_state())


def orbit(what, base: ModalBase | None = None, params: ModelParameters | None = None, guess: str = "auto",
          duration: float = 2.0, dt: float = 1e-6, scheme: str = "newmark", track=None,
          track_position: str = "mid_span") -> PeriodicOrbit:
    """Periodic orbit from a mode (name or number: linear-mode guess) or a Table 3 case
    (time-integration guess). ``guess``: "auto" (mode if ``what`` names a self-exciting mode,
    else the case), "mode", "time"; ``duration`` [s] of the guess run, ``dt`` target step [s],
    ``scheme`` of the time integration whose discrete map is shot ("newmark", "exponential",
    "hermite"); ``params`` default: ``ModelParameters.for_base(base)``; ``track``: the rail under the
    contact (track/blocks.py's track_blocks), the guess's run and the period map on it."""
    from ..track.blocks import track_blocks
    rail = track_blocks(None if track == "rigid" else track, track_position)
    base = default_base() if base is None else base
    params = ModelParameters.for_base(base) if params is None and isinstance(base, ModalBase) else params
    if guess not in ("auto", "mode", "time"):
        raise ValidationError([f"guess = {guess!r} is not one of auto, mode, time"], "shooting")
    if scheme not in SCHEMES:
        raise ValidationError([f"scheme = {scheme!r} is not one of {', '.join(SCHEMES)}"], "shooting")
    is_mode = str(what) in base.names or (str(what).isdigit() and int(what) in set(base.numbers.tolist()))
    g = None
    if guess == "mode" or (guess == "auto" and is_mode):
        try:
            g = guess_from_mode(base, params, what, dt, scheme)
        except ValidationError:
            if guess == "mode" or str(what) not in CASES:
                raise
    if g is None:
        if str(what) not in CASES:
            raise ValidationError([f"case = {what!r} is not a Table 3 case nor a mode of the base; allowed: "
                                   + ", ".join(CASES) + ", or a mode name/number"], "shooting")
        g = guess_from_time(base, params, str(what), duration, dt, scheme, rail)
    return periodic_orbit(base, params, g, dt=dt, name=str(what), scheme=scheme, rail=rail)

