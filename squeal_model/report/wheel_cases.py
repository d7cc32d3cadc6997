"""The report of a user's wheel (``reproduce --base``): its own cases, through its own FMU.

Table 3 is the paper's wheel's: its modal cases name that wheel's unstable modes. For another
base the report runs the same kinds of disturbance on that wheel's own modes, at its own
parameters (``ModelParameters.for_base``: the file's rolling radius):

    All_unstable_V0.1, _V1.0, _V2.0   modal, eps 0.1 / 1 / 2, over the base's unstable modes at
                                      the operating point (initial_conditions.resolve)
    <mode name>                       modal, eps 0.1, one per unstable mode of the base
    V_eps, U_eps                      Table 3's velocity and displacement cases (they name no mode)

The FMU is built with the base baked in (``build_all(base=...)``: its Table 3 cases, the
All_unstable_* above, and its geometry as start values); a case Table 3 does not have runs as
``initial_condition = custom`` with ``initial_kind``, ``initial_epsilon`` and ``initial_modes``.
"""
from __future__ import annotations

from pathlib import Path

from ..parameters import ModelParameters, ValidationError
from ..physics.initial_conditions import CASES, InitialCondition, resolve

__all__ = ["WheelReport", "wheel_report", "fmu_start_values"]


class WheelReport:
    """A base, its name, parameters, own unstable modes and cases (name -> InitialCondition)."""

    def __init__(self, base, name: str, params: ModelParameters, unstable: tuple, cases: dict, source: str):
        self.base, self.name, self.params, self.unstable, self.cases, self.source = \
            base, name, params, unstable, cases, source

    @property
    def projection_cases(self) -> tuple:
        """The cases whose modal projections the report plots: the first of each kind."""
        own = [c for c in self.cases if c in self.unstable]
        return tuple(["All_unstable_V0.1"] + own[:2] + ["V_1.0"])

    @property
    def spectra_cases(self) -> tuple:
        own = [c for c in self.cases if c in self.unstable]
        return tuple(own[:4] + ["V_1.0"])


def wheel_report(spec) -> WheelReport:
    """The report's wheel of ``spec`` (a base file, ``fe-generic``, or a ModalBase); a base
    without an unstable mode at the operating point is a ValidationError (nothing would squeal)."""
    from ..bases import load_base
    from ..physics.modal import ModalBase
    from ..physics.stability import stability
    base = spec if isinstance(spec, ModalBase) else load_base(spec)
    source = "a ModalBase" if isinstance(spec, ModalBase) else str(spec)
    name = "wheel" if isinstance(spec, ModalBase) else Path(str(spec)).stem
    params = ModelParameters.for_base(base)
    st = stability(base, params)
    unstable = tuple(st.unstable_modes)
    if not unstable:
        raise ValidationError([f"base = {source!r}: no mode is unstable at the operating point (Table 1's), so no "
                               "case would squeal; the stability table: python -m squeal_model stability --base"],
                              "reproduce options")
    cases = {}
    for n in ("All_unstable_V0.1", "All_unstable_V1.0", "All_unstable_V2.0"):
        cases[n] = resolve(n, base, params)
    for m in unstable:   # a mode Table 3 disturbs by the same name is that case (the FMU's table has it)
        if m not in cases:
            same = m in CASES and CASES[m].kind == "modal" and CASES[m].modes == (m,)
            cases[m] = CASES[m] if same else InitialCondition("modal", 0.1, (m,), m)
    for n, ic in CASES.items():
        if ic.kind in ("velocity", "displacement"):
            cases[n] = ic
    return WheelReport(base, name, params, unstable, cases, source)


def fmu_start_values(ic: InitialCondition, base) -> dict:
    """{FMU variable: value} that start the wheel FMU built with ``base`` at the case ``ic``: a
    Table 3 name where the FMU's table has the same case (its All_unstable_* are the base's own),
    else ``custom`` with kind, epsilon and modes (names, or numbers where a name would not survive
    the comma-separated list: wheel_model.mode_token)."""
    from ..physics.wheel_model import mode_token
    if ic.name in CASES:
        return {"initial_condition": ic.name}
    modes = ",".join(mode_token(base, base.index(m)) for m in ic.modes)
    return {"initial_condition": "custom", "initial_kind": ic.kind, "initial_epsilon": float(ic.epsilon),
            "initial_modes": modes}
