"""Complex-eigenvalue stability of the quasi-static sliding point (docs/model.md §5).

    C_lin = C + (N / V_x) (dmu/ds)|_alpha Phi^T Phi,     M q_dd + C_lin q_d + K q = 0,

solved in the mass-normalized state x = (Omega q~, q~_dot), x_dot = A x, with its eigenvectors;
each mode takes the two eigenvalues whose eigenvectors it dominates, then omega =
sqrt(lambda_1 lambda_2), xi_eq = -(lambda_1 + lambda_2) / (2 omega). The linearization, the
state matrix and the pairing are linearization.py's, shared with the squeal maps. A mode is
unstable when xi_eq < 0; its growth rate is sigma = -Re(lambda) [1/s] of the eigenvalue with
the larger real part.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .linearization import coupling, energy_from_vectors, pair_modes, state_matrix
from .modal import ModalBase
from ..parameters import ModelParameters, ValidationError, type_problems

__all__ = ["StabilityResult", "stability"]


@dataclass(frozen=True, eq=False)
class StabilityResult:
    """Per-mode result of the complex-eigenvalue analysis.

    mode, name:      mode number and name of the base
    frequency_free:  free-mode frequency [Hz]
    damping_free:    free-mode damping ratio [-]
    frequency_hz:    frequency of the coupled eigenvalue pair, omega / 2 pi [Hz]
    damping_ratio:   equivalent damping ratio xi_eq [-]
    growth_rate:     sigma = max Re(lambda) of the pair [1/s] (> 0 grows)
    unstable:        xi_eq < 0
    eigenvalues:     all 2n eigenvalues [1/s]
    mu_static, dmu_ds: mu and dmu/ds at s = alpha [-]
    """
    mode: np.ndarray
    name: tuple
    frequency_free: np.ndarray
    damping_free: np.ndarray
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    growth_rate: np.ndarray
    unstable: np.ndarray
    eigenvalues: np.ndarray
    mu_static: float
    dmu_ds: float

    @property
    def unstable_modes(self) -> list[str]:
        return [self.name[i] for i in np.flatnonzero(self.unstable)]

    @property
    def most_unstable(self) -> int | None:
        """Index of the mode with the largest growth rate, or None when all are stable."""
        if not self.unstable.any():
            return None
        return int(np.argmax(np.where(self.unstable, self.growth_rate, -np.inf)))

    def to_dict(self) -> dict:
        return {"mu_static": self.mu_static, "dmu_ds": self.dmu_ds, "modes": [
            {"mode": int(self.mode[i]), "name": self.name[i],
             "frequency_free_hz": float(self.frequency_free[i]),
             "damping_free": float(self.damping_free[i]),
             "frequency_hz": float(self.frequency_hz[i]),
             "damping_ratio": float(self.damping_ratio[i]),
             "growth_rate": float(self.growth_rate[i]),
             "unstable": bool(self.unstable[i])} for i in range(len(self.mode))]}

    def table(self, only_unstable: bool = False) -> str:
        rows = [f"{'mode':>4} {'name':>8} {'f free [Hz]':>12} {'xi free':>9} {'f [Hz]':>11} "
                f"{'xi_eq':>11} {'sigma [1/s]':>11}  unstable"]
        for i in range(len(self.mode)):
            if only_unstable and not self.unstable[i]:
                continue
            rows.append(f"{int(self.mode[i]):>4} {self.name[i]:>8} {self.frequency_free[i]:>12.2f} "
                        f"{self.damping_free[i]:>9.2e} {self.frequency_hz[i]:>11.3f} "
                        f"{self.damping_ratio[i]:>11.3e} {self.growth_rate[i]:>11.3f}  "
                        f"{'yes' if self.unstable[i] else ''}")
        return "\n".join(rows)

    def plot(self, ax=None):
        """Equivalent damping of every mode against frequency, unstable modes highlighted."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(8, 4.5))
        st = ~self.unstable
        ax.semilogy(self.frequency_hz[st], np.abs(self.damping_ratio[st]), "o", color="0.5",
                    label=r"stable, $\xi_{eq}>0$")
        ax.semilogy(self.frequency_hz[self.unstable], np.abs(self.damping_ratio[self.unstable]), "s",
                    color="C3", label=r"unstable, $|\xi_{eq}|$ with $\xi_{eq}<0$")
        for i in np.flatnonzero(self.unstable):
            ax.annotate(self.name[i], (self.frequency_hz[i], abs(self.damping_ratio[i])),
                        textcoords="offset points", xytext=(4, 4), fontsize=8, color="C3")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(r"$|\xi_{eq}|$ [-]")
        ax.set_title("Complex-eigenvalue stability at the quasi-static point")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        return ax


def stability(base: ModalBase, params: ModelParameters | None = None,
              contact_position: float | None = None) -> StabilityResult:
    """Complex-eigenvalue analysis of ``base`` linearized at ``params.operating``, with phi at
    the lateral contact position [m] ``contact_position`` (default
    ``params.contact.contact_position``; positions other than 0 need a phi table). ``params``
    default: ``ModelParameters.for_base(base)`` (the base file's wheel; the table's for the shipped
    base)."""
    from scipy.linalg import eig  # here: the FMU never runs the stability analysis
    if params is None and isinstance(base, ModalBase):
        params = ModelParameters.for_base(base)
    wrong = type_problems(base=(base, ModalBase), params=(params, ModelParameters))
    if wrong:
        raise ValidationError(wrong, "stability arguments")
    params.validate()
    base = base.at_contact_position(params.contact.contact_position if contact_position is None
                                    else contact_position)
    g, mu_st, dmu = coupling(params)
    lam, vec = eig(state_matrix(base, g))
    omega, xi, growth, _ = pair_modes(lam, energy_from_vectors(vec))
    return StabilityResult(mode=base.numbers.copy(), name=base.names, frequency_free=base.frequency_hz.copy(),
                           damping_free=base.damping_ratio.copy(), frequency_hz=omega / (2 * np.pi),
                           damping_ratio=xi, growth_rate=growth, unstable=xi < 0,
                           eigenvalues=lam, mu_static=float(mu_st), dmu_ds=float(dmu))
