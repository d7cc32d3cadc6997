"""Co-simulation model: the Python holder of the C core's CurveSquealWheel (core/sq_wheel.h).

The model every FMU runs (the native FMI 2.0 and 3.0 binaries and the pythonfmu slave) is
the C core's: inputs alpha(t) [rad], V_x(t) [m/s], N(t) [N] held over each communication
step H (of any size: floor(H / dt) internal steps of dt and one of the rest), the absolute equations of
motion advanced by the chosen scheme,

    M Q_dd + C Q_d + K Q = Phi F(s, N),   F = -N mu(s),   s = (alpha V_x + u_dot) / V_x,

and the monitor outputs (RMS over the window, squeal frequency, sound power, energy-balance
residual) computed inside from every internal step. This module only holds one instance of
it (as ``_kernel.pyx`` holds the step loop), with the built-in base, Kalker's table and the
Table 3 cases passed from the library (``physics/wheel_model.py``, which the library's
``simulate`` runs on too); the variable table is ``variables.py``.
"""
from __future__ import annotations

import numpy as np

from .. import _kernel
from ..physics.modal import ModalBase
from ..physics.wheel_model import new_wheel, wheel_data
from ..variables import WHEEL

__all__ = ["CoSimModel", "CoSimError", "INPUTS", "OUTPUTS", "PARAMETERS", "dominant_frequency", "wheel_data"]

INPUTS, OUTPUTS, PARAMETERS = WHEEL.inputs, WHEEL.outputs, WHEEL.parameters
_LEVEL_WARNING, _LEVEL_ERROR = 1, 2


class CoSimError(RuntimeError):
    """A co-simulation step or set-up cannot proceed; the message names variable and value."""


class CoSimModel:
    """One instance of the core's wheel model. ``initialize(params, inputs, start_time)``, then
    ``do_step``; outputs as attributes (``model.contact_velocity``)."""

    def __init__(self, base: ModalBase | None = None):
        self._w = new_wheel(base)
        self._seen = 0
        # the start values a reset returns to: those of the FMU built with ``base`` (its file's geometry)
        self._start = {} if base is None else base.geometry.parameters()

    # -- variables ------------------------------------------------------------------------
    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self._w.get(name)
        except KeyError:
            raise AttributeError(name) from None

    def get(self, name: str):
        return self._w.get(name)

    def set(self, name: str, value) -> None:
        self._w.set(name, value)

    @property
    def messages(self) -> list:
        """(level, text) of every message the core logged (1 warning, 2 error)."""
        return self._w.messages

    @property
    def warnings(self) -> list:
        """Warnings logged since the last call (and clears them)."""
        new = [m for lvl, m in self._w.messages[self._seen:] if lvl == _LEVEL_WARNING]
        self._seen = len(self._w.messages)
        return new

    # -- set-up and stepping --------------------------------------------------------------
    def initialize(self, params: dict, inputs: tuple, start_time: float = 0.0) -> None:
        """Set parameters and start inputs, then set up; raises CoSimError listing every problem."""
        self._w.reset()
        for name, value in self._start.items():
            self._w.set(name, value, master=False)
        for name, value in params.items():
            try:
                self._w.set(name, value)
            except (TypeError, ValueError) as exc:
                raise CoSimError(f"invalid FMU set-up:\n  - {name} = {value!r}: {exc}") from None
        self._w.set_inputs(*map(float, inputs))
        if self._w.init(float(start_time)) != 0:
            raise CoSimError(self._w.last_error)

    def do_step(self, current_time: float, step_size: float, alpha: float, speed: float, load: float,
                contact_position: float | None = None) -> None:
        """Advance one communication step (inputs held over it; ``contact_position`` [m]: None keeps
        the last); raises CoSimError with the core's message."""
        self._w.set_inputs(alpha, speed, load)
        if contact_position is not None:
            self._w.set("contact_position", float(contact_position))
        if self._w.step(current_time, step_size) != 0:
            raise CoSimError(self._w.last_error)

    @property
    def time(self) -> float:
        return self._w.time

    @property
    def static_displacement(self) -> float:
        """U_st [m] of the reference operating point."""
        return self._w.static_displacement

    def window(self) -> np.ndarray:
        """Block means of u_dot over the monitor window, oldest first [m/s]."""
        return self._w.window()

    def modal_state(self):
        """(Q, V): absolute modal displacements and velocities."""
        return self._w.modal_state()

    # -- state ----------------------------------------------------------------------------
    def get_state(self) -> bytes:
        """The core's serialized state (versioned, size/layout/endianness checked on restore)."""
        blob = self._w.state()
        if blob is None:
            raise CoSimError(self._w.last_error or "no state: the model is not initialized")
        return blob

    def set_state(self, blob: bytes) -> None:
        if self._w.restore(bytes(blob)) != 0:
            raise CoSimError(self._w.messages[-1][1] if self._w.messages else "state not restored")


def dominant_frequency(x: np.ndarray, dt: float, f_min: float = 50.0) -> float:
    """Frequency [Hz] of the largest spectral peak above f_min of x (sampled every dt [s]):
    Hann window, no zero padding, Gaussian interpolation of the peak (the core's monitor)."""
    x = np.asarray(x, dtype=float)
    if len(x) < 16:
        return 0.0
    n = len(x)
    hann = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / (n - 1))
    power = _kernel.power_spectrum(np.ascontiguousarray((x - x.mean()) * hann))
    return float(_kernel.peak_frequency(power, 1.0 / (n * dt), f_min))
