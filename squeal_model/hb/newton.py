"""Damped Newton-Raphson on a square system, shared by the periodic, continuation and torus
solvers, and the errors they raise.

    J(y_j) dy = -r(y_j),   y_(j+1) = y_j + t dy,   t = 1, 1/2, 1/4, ... until
    |r(y_j + t dy)| < |r(y_j)|  (backtracking on the scaled residual norm),

stopping when |dy|_s <= xtol (scaled step) and |r|_s <= rtol (scaled residual).
Written here rather than taken from scipy.optimize.root because the solvers need the
analytical Jacobian of the last iterate back (Hill's matrix and the continuation's tangent
are built from it) and a precise reason when it fails.
"""
from __future__ import annotations

import numpy as np

from ..parameters import ValidationError

__all__ = ["HBError", "newton"]


class HBError(RuntimeError):
    """A harmonic-balance or continuation solve failed; the message says what and where.

    ``info`` keeps the last iterate's diagnostics (residual, iterations, ...)."""

    def __init__(self, message: str, **info):
        super().__init__(message)
        self.info = info


def newton(fun, y0, *, rscale, yscale, rtol=1e-10, xtol=1e-10, max_iter=40, what="harmonic balance",
           max_step=None):
    """Solve fun(y) = (r, J) = 0 from y0. ``rscale``/``yscale``: scales of r and y (norms are of
    r / rscale, dy / yscale); ``max_step``: bound on |dy / yscale|_inf per iteration.
    Returns (y, r, J, iterations, scaled residual)."""
    y = np.array(y0, dtype=float)
    r, J = fun(y)
    nr = float(np.linalg.norm(r / rscale))
    for it in range(1, max_iter + 1):
        if not np.all(np.isfinite(r)) or not np.all(np.isfinite(J)):
            raise HBError(f"{what}: the residual or Jacobian is not finite at iteration {it}", residual=nr)
        try:
            dy = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            raise HBError(f"{what}: singular Jacobian at iteration {it} (residual {nr:.2e})", residual=nr) from None
        ds = float(np.max(np.abs(dy / yscale)))
        if max_step is not None and ds > max_step:
            dy *= max_step / ds
        t = 1.0
        for _ in range(30):
            r_new, J_new = fun(y + t * dy)
            nr_new = float(np.linalg.norm(r_new / rscale))
            if np.isfinite(nr_new) and (nr_new < nr or nr_new <= rtol):
                break
            t *= 0.5
        else:
            raise HBError(f"{what}: Newton diverged (no step reduces the residual {nr:.2e}) at iteration {it}",
                          residual=nr, iterations=it)
        y, r, J, nr = y + t * dy, r_new, J_new, nr_new
        if t * ds <= xtol and nr <= rtol:
            return y, r, J, it, nr
        if nr <= 0.1 * rtol:
            return y, r, J, it, nr
    raise HBError(f"{what}: Newton did not converge in {max_iter} iterations (residual {nr:.2e})",
                  residual=nr, iterations=max_iter)


def require(problems, context):
    if problems:
        raise ValidationError(problems, context)
