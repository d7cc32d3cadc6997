"""Two-frequency harmonic balance of the quasi-periodic regime (an invariant 2-torus).

The contact velocity is a function on the torus, theta_1 = omega_1 t, theta_2 = omega_2 t:

    w(theta_1, theta_2) = sum_(k in S) Re(W_k e^(i (k_1 theta_1 + k_2 theta_2))),
    S = {(k_1, k_2) : |k_1| + |k_2| <= K, k_1 > 0 or (k_1 = 0, k_2 > 0)}     (half a diamond),

each combination Omega_k = k_1 omega_1 + k_2 omega_2 (of either sign: R(Omega) holds for Omega < 0, R(-Omega) = conj R(Omega))
answering through the contact receptance as in the periodic case (:mod:`.periodic`):

    r_k = W_k - i Omega_k R(Omega_k) F_k(W) = 0     (k in S),
    Re W_(1,0) = 0,  Re W_(0,1) = 0                  (the two phase conditions),

2 |S| + 2 real unknowns (W_k, omega_1, omega_2). F_k by a two-dimensional AFT on an N x N grid
of the torus (numpy.fft.fft2), F_k = (2 / N^2) sum F(w_ab) e^(-i (k_1 theta_1a + k_2 theta_2b));
its Jacobian the same transform of F'(w_ab) times each basis function; dr/domega_j =
-i k_j (R + Omega R') F_k. Newton (:mod:`.newton`) from the least-squares fit of a time
integration's final contact velocity (every step, 0.02 s) on the combinations of its two
largest fundamentals near the linearly unstable modes 0L7 and 0L8 (f_1 ~ 4763 Hz,
f_2 ~ 5793 Hz). The paper's third fundamental f_0 ~ 385 Hz is on this torus: 5 f_2 - 6 f_1 =
384.8 Hz, the combination (-6, 5) of S when K >= 11.

On a rail (``rail``: its blocks, track/blocks.py) R is the relative motion's, R + Y / s (receptance.py),
the unknowns W_k are the relative velocity's, and the wheel's are W_k - Y(i Omega_k) F_k (``wheel_W``,
which ``peak_to_peak_velocity`` takes, as the runs record the wheel's contact velocity).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .. import ModalBase, ModelParameters
from .aft import ContactForce
from .newton import HBError, newton
from .receptance import Receptance

__all__ = ["TorusSolution", "torus_indices", "solve_torus", "torus_from_run"]


def torus_indices(K: int) -> np.ndarray:
    """The set S (module doc) as an (m, 2) integer array, (1, 0) and (0, 1) first."""
    out = [(1, 0), (0, 1)]
    for k1 in range(0, K + 1):
        for k2 in range(-K, K + 1):
            if abs(k1) + abs(k2) <= K and (k1 > 0 or (k1 == 0 and k2 > 0)) and (k1, k2) not in out:
                out.append((k1, k2))
    return np.array(out, dtype=int)


@dataclass(eq=False)
class TorusSolution:
    """omega [rad/s] (2), indices S, W [m/s] per index, residual (|r| / |W|), history (the
    scaled residual of each Newton iterate), converged, K, N, seconds [s], message."""
    omega: np.ndarray
    indices: np.ndarray
    W: np.ndarray
    residual: float
    history: list
    converged: bool
    K: int
    N: int
    seconds: float
    message: str = ""
    guess_W: np.ndarray | None = field(repr=False, default=None)
    guess_residual: float = float("nan")
    rail: object = field(repr=False, default=None)   # the rail's blocks (track/blocks.py); None: rigid. On a rail
    F: np.ndarray | None = field(repr=False, default=None)   # W is the relative velocity; F the force harmonics [N]

    @property
    def frequencies_hz(self):
        return self.omega / (2 * np.pi)

    @property
    def wheel_W(self) -> np.ndarray:
        """The wheel's contact-velocity harmonics [m/s]: W on the rigid rail; on a rail W - Y(i Omega_k) F_k
        (the rail's velocity under the force on it, -F, taken out; as periodic.HBCycle.wheel_W)."""
        if self.rail is None or self.F is None:
            return self.W
        return self.W - self.rail.laplace(1j * (self.indices @ self.omega)) * self.F

    def velocity_grid(self, n: int = 256) -> np.ndarray:
        """The wheel's contact velocity [m/s] on an n x n grid of the torus."""
        c = np.zeros((n, n), complex)
        for (k1, k2), w in zip(self.indices, self.wheel_W):
            c[k1 % n, k2 % n] += w / 2
            c[-k1 % n, -k2 % n] += np.conj(w) / 2
        return np.real(np.fft.ifft2(c)) * n * n

    @property
    def peak_to_peak_velocity(self) -> float:
        """max - min of w over a 256 x 256 grid of the torus [m/s]."""
        g = self.velocity_grid()
        return float(g.max() - g.min())

    def to_dict(self) -> dict:
        return {"frequencies_hz": [float(f) for f in self.frequencies_hz], "K": self.K, "N": self.N,
                "harmonics": int(len(self.indices)), "residual": self.residual, "converged": self.converged,
                "residual_history": [float(h) for h in self.history], "guess_residual": self.guess_residual,
                "peak_to_peak_velocity": self.peak_to_peak_velocity, "seconds": self.seconds,
                "message": self.message, "track": None if self.rail is None else self.rail.label}

    def plot(self, ax=None):
        """Amplitudes |W_k| against the combination frequency."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
        f = np.abs(self.indices @ self.frequencies_hz)
        ax.semilogy(f, np.abs(self.W), "o", ms=3)
        ax.set(xlabel="combination frequency [Hz]", ylabel=r"$|W_k|$ [m/s]",
               title=f"torus HB, K = {self.K}: {'converged' if self.converged else 'NOT converged'}")
        ax.grid(alpha=0.3)
        return ax


class _TorusSystem:
    def __init__(self, base: ModalBase, params: ModelParameters, K: int, N: int, rail=None):
        self.S = torus_indices(K)
        self.m = len(self.S)
        self.N = N
        self.rec = Receptance(base, rail)   # on a rail R + Y / s (receptance.py)
        self.law = ContactForce(params)
        th = 2 * np.pi * np.arange(N) / N
        self.phase = self.S[:, 0][:, None, None] * th[None, :, None] + self.S[:, 1][:, None, None] * th[None, None, :]
        self.E = np.exp(1j * self.phase)                  # m x N x N basis

    def synth(self, W):
        c = np.zeros((self.N, self.N), complex)
        np.add.at(c, (self.S[:, 0] % self.N, self.S[:, 1] % self.N), W / 2)
        np.add.at(c, (-self.S[:, 0] % self.N, -self.S[:, 1] % self.N), np.conj(W) / 2)
        return np.real(np.fft.ifft2(c)) * self.N * self.N

    def coeffs(self, f):
        """F_k, k in S, of grid samples f (last two axes)."""
        c = np.fft.fft2(f, axes=(-2, -1)) * (2.0 / self.N ** 2)
        return c[..., self.S[:, 0] % self.N, self.S[:, 1] % self.N]

    def fun(self, y):
        m = self.m
        W = y[0:2 * m:2] + 1j * y[1:2 * m:2]
        om = y[2 * m:]
        w = self.synth(W)
        F, dF = self.law(w)
        Fk = self.coeffs(F)
        # dw/da_j = Re E_j = cos, dw/db_j = -Im... w = Re(W E): d/da = Re E, d/db = -Im E
        JA = self.coeffs(dF[None] * self.E.real)          # m(j) x m(k)
        JB = self.coeffs(-dF[None] * self.E.imag)
        Om = self.S @ om
        R = self.rec(Om)                                   # valid for Omega < 0 too
        D = 1j * Om * R
        rc = W - D * Fk
        Jc = np.empty((m, 2 * m), complex)
        Jc[:, 0::2] = -D[:, None] * JA.T
        Jc[:, 1::2] = -D[:, None] * JB.T
        Jc[np.arange(m), 2 * np.arange(m)] += 1.0
        Jc[np.arange(m), 2 * np.arange(m) + 1] += 1j
        dD_dO = 1j * (R + Om * self.rec.derivative(Om))
        dw = -(dD_dO * Fk)[:, None] * self.S                                  # m x 2
        r = np.empty(2 * m + 2)
        J = np.zeros((2 * m + 2, 2 * m + 2))
        r[0:2 * m:2], r[1:2 * m:2] = rc.real, rc.imag
        J[0:2 * m:2, :2 * m], J[1:2 * m:2, :2 * m] = Jc.real, Jc.imag
        J[0:2 * m:2, 2 * m:], J[1:2 * m:2, 2 * m:] = dw.real, dw.imag
        r[2 * m], r[2 * m + 1] = y[0], y[2]               # Re W_(1,0), Re W_(0,1)
        J[2 * m, 0] = J[2 * m + 1, 2] = 1.0
        return r, J


def torus_from_run(t, w, f1: float, f2: float, K: int):
    """W_k (k in S) by least squares of samples w(t) [m/s] on the combinations of f1, f2 [Hz],
    the phases turned so that W_(1,0) and W_(0,1) are imaginary."""
    S = torus_indices(K)
    t = np.asarray(t, float) - t[0]
    w = np.asarray(w, float) - np.mean(w)
    Om = 2 * np.pi * (S @ np.array([f1, f2]))
    B = np.hstack([np.cos(np.outer(t, Om)), -np.sin(np.outer(t, Om))])
    c, *_ = np.linalg.lstsq(B, w, rcond=None)
    W = c[:len(S)] + 1j * c[len(S):]
    ph1, ph2 = np.pi / 2 - np.angle(W[0]), np.pi / 2 - np.angle(W[1])
    return W * np.exp(1j * (S[:, 0] * ph1 + S[:, 1] * ph2))


def solve_torus(base: ModalBase, params: ModelParameters, W0, f1: float, f2: float, *, K: int = 12, N: int = 64,
                tol: float = 1e-9, max_iter: int = 40, rail=None) -> TorusSolution:
    """Newton on the torus balance (module doc) from W0 (on torus_indices(K)) and f1, f2 [Hz].
    Never raises on non-convergence: the result says ``converged`` and keeps the history.
    ``rail``: the rail's blocks under the contact (track/blocks.py; None: rigid): the receptance gains
    Y(s)/s and W0 and W are the relative velocity's harmonics."""
    t0 = time.perf_counter()
    params.validate()
    base = base.at_contact_position(params.contact.contact_position)   # phi at the contact position
    sysm = _TorusSystem(base, params, K, N, rail)
    m = sysm.m
    y0 = np.empty(2 * m + 2)
    W0 = np.asarray(W0, complex)
    y0[0:2 * m:2], y0[1:2 * m:2] = W0.real, W0.imag
    y0[2 * m:] = 2 * np.pi * np.array([f1, f2])
    amp = float(np.linalg.norm(W0))
    history = []

    def fun(y):
        r, J = sysm.fun(y)
        history.append(float(np.linalg.norm(r[:2 * m]) / amp))
        return r, J

    r0, _ = sysm.fun(y0)
    g_res = float(np.linalg.norm(r0[:2 * m]) / amp)
    yscale = np.concatenate([np.full(2 * m, amp), y0[2 * m:]])
    try:
        y, r, _, it, nr = newton(fun, y0, rscale=np.full(2 * m + 2, amp), yscale=yscale, rtol=tol, xtol=tol,
                                 max_iter=max_iter, max_step=0.2, what=f"torus harmonic balance (K = {K}, N = {N})")
        ok, msg = True, f"converged in {it} iterations"
    except HBError as exc:
        ok, msg = False, str(exc)
        y = y0
        nr = history[-1] if history else g_res
    W = y[0:2 * m:2] + 1j * y[1:2 * m:2]
    res = float(np.linalg.norm(sysm.fun(y)[0][:2 * m]) / max(np.linalg.norm(W), 1e-300))
    Fk = None if rail is None else sysm.coeffs(sysm.law(sysm.synth(W))[0])
    return TorusSolution(omega=y[2 * m:].copy(), indices=sysm.S, W=W, residual=res if ok else float(nr),
                         history=history, converged=ok, K=K, N=N, seconds=time.perf_counter() - t0, message=msg,
                         guess_W=W0, guess_residual=g_res, rail=rail, F=Fk)


def continue_torus(base: ModalBase, start: TorusSolution, params: ModelParameters, parameter: str, values,
                   max_iter: int = 15, halvings: int = 3) -> list:
    """Natural-parameter continuation of the torus over ``values`` of ``parameter`` (an
    operating or friction parameter, its SI unit): each solve starts from the previous
    solution extrapolated linearly from the last two; a failed step is retried through
    intermediate values (up to ``halvings`` halvings); stops at the first value still failing
    (that solution is returned with ``converged`` False). Returns the solutions at ``values``."""
    from .bifurcations import params_at
    hist = [start]

    def step(v):
        prev = hist[-1]
        W0, om0 = prev.W, prev.omega
        if len(hist) > 1 and hist[-2].params_value != prev.params_value:
            s = (v - prev.params_value) / (prev.params_value - hist[-2].params_value)
            W0, om0 = prev.W + s * (prev.W - hist[-2].W), prev.omega + s * (prev.omega - hist[-2].omega)
        ts = solve_torus(base, params_at(params, parameter, v), W0, *(om0 / (2 * np.pi)), K=start.K, N=start.N,
                         max_iter=max_iter, rail=start.rail)
        ts.params_value = float(v)
        return ts

    def reach(v, depth):
        ts = step(v)
        if ts.converged or depth == 0:
            return ts
        mid = reach(0.5 * (hist[-1].params_value + v), depth - 1)
        if not mid.converged:
            return mid
        hist.append(mid)
        return reach(v, depth - 1)

    out = []
    for v in values:
        ts = reach(float(v), halvings)
        out.append(ts)
        if not ts.converged:
            break
        hist.append(ts)
    return out
