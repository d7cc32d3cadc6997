"""Initial conditions: quasi-static point plus a disturbance (the paper's Table 3).

With u_dot0 = eps alpha V_x [m/s], relative to Q_st = -K^-1 Phi^T N mu_st:

    velocity     ("V_eps"): q0 = 0,          q_dot0 = u_dot0 M^-1 Phi^T / (Phi M^-1 Phi^T)
    displacement ("U_eps"): q0 = eps Q_st,   q_dot0 = 0           (U0 = (1 + eps) U_st)
    modal        (n modes): q0 = 0,          q_dot0,i = u_dot0 / (Phi_i n) for the selected i

Each gives Phi q_dot0 = u_dot0 (velocity and modal kinds). ``quasi_static`` is no
disturbance at all. The 22 cases of Table 3 are in :data:`CASES`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .contact import creep_stiffness
from .. import _kernel
from .modal import ModalBase
from ..parameters import ModelParameters, ValidationError

__all__ = ["InitialCondition", "CASES", "case", "case_names", "case_table", "initial_state", "modal_selection",
           "static_equilibrium", "UNSTABLE_MODES", "resolve"]

UNSTABLE_MODES = ("0L0", "0L2", "0L3", "0L4", "mode16", "0L5", "0L6", "mode26", "0L7", "0L8")
KINDS = ("velocity", "displacement", "modal", "quasi_static")


@dataclass(frozen=True)
class InitialCondition:
    """A disturbance of the quasi-static point.

    kind:    "velocity", "displacement", "modal" or "quasi_static"
    epsilon: disturbance ratio eps [-] (u_dot0 = eps alpha V_x; U0 = (1 + eps) U_st)
    modes:   modes (names or numbers) of a modal disturbance
    name:    label used in reports
    """
    kind: str
    epsilon: float = 0.1
    modes: tuple = ()
    name: str = ""

    def problems(self) -> list[str]:
        p = []
        if self.kind not in KINDS:
            p.append(f"kind = {self.kind!r} is not one of {', '.join(KINDS)}")
        if not (isinstance(self.epsilon, (int, float)) and math.isfinite(self.epsilon)
                and -100.0 <= self.epsilon <= 100.0):
            p.append(f"epsilon = {self.epsilon!r} is outside the allowed range [-100, 100]")
        if self.kind == "modal" and not self.modes:
            p.append("modes = () is empty; a modal disturbance needs at least one mode")
        return p

    def validate(self):
        p = self.problems()
        if p:
            raise ValidationError(p, "initial condition")
        return self


def _table3():
    cases = {}
    for eps in (0.1, 1.0, 2.0):
        n = f"All_unstable_V{eps:.1f}"
        cases[n] = InitialCondition("modal", eps, UNSTABLE_MODES, n)
    for m in ("0L0", "0L1", "0L2", "0L3", "0L4", "0L5", "0L6", "0L7", "0L8"):
        cases[m] = InitialCondition("modal", 0.1, (m,), m)
    for eps in ("-1.0", "-0.5", "0.01", "0.1", "0.2", "0.3", "0.5", "1.0"):
        cases[f"V_{eps}"] = InitialCondition("velocity", float(eps), (), f"V_{eps}")
    cases["U_0.5"] = InitialCondition("displacement", 0.005, (), "U_0.5")
    cases["U_-0.5"] = InitialCondition("displacement", -0.005, (), "U_-0.5")
    return cases


CASES: dict[str, InitialCondition] = _table3()


def case_names() -> list[str]:
    """The 22 case names of Table 3."""
    return list(CASES)


def case(name: str) -> InitialCondition:
    """The Table 3 case ``name`` (or ``quasi_static``)."""
    if name == "quasi_static":
        return InitialCondition("quasi_static", 0.0, (), "quasi_static")
    try:
        return CASES[name]
    except KeyError:
        raise ValidationError([f"case = {name!r} is not a Table 3 case; allowed: quasi_static, "
                               + ", ".join(CASES)], "initial condition") from None


def resolve(spec: str, base: ModalBase, params: ModelParameters | None = None, epsilon: float | None = None,
            kind: str | None = None, modes=None) -> InitialCondition:
    """The initial condition ``spec`` names for ``base``: a Table 3 case or quasi_static (its
    All_unstable_* cases: this base's unstable modes at ``params`` where the base lacks the paper's
    ten), a mode of the base (its name or number: a modal disturbance of that mode, eps 0.1 or
    ``epsilon``), or ``custom`` (``kind``, ``epsilon``, ``modes``: names or numbers). An unknown name is
    a ValidationError listing what is allowed. ``params`` default: ModelParameters.for_base(base)."""
    params = ModelParameters.for_base(base) if params is None else params
    if spec == "custom":
        ic = InitialCondition(kind or "velocity", 0.1 if epsilon is None else float(epsilon),
                              tuple(modes or ()), "custom")
        return ic.validate()
    if kind is not None or modes:
        raise ValidationError([f"kind and modes go with case = 'custom', not {spec!r}"], "initial condition")
    if spec == "quasi_static" or spec in CASES:
        ic = case(spec)
        if ic.name.startswith("All_unstable") and not set(ic.modes) <= set(base.names):
            from .stability import stability
            st = stability(base, params)
            own = tuple(st.unstable_modes)
            if not own:
                raise ValidationError([f"case = {spec!r}: this base has no unstable mode at the operating point, "
                                       "so there is nothing to disturb"], "initial condition")
            ic = InitialCondition("modal", ic.epsilon, own, ic.name)
        if epsilon is not None:
            ic = InitialCondition(ic.kind, float(epsilon), ic.modes, ic.name)
        return ic.validate()
    try:
        i = base.index(spec)
    except (KeyError, ValueError, IndexError, ValidationError):
        names = ", ".join(base.names[:12]) + (", ..." if base.n_modes > 12 else "")
        raise ValidationError([f"case = {spec!r} is neither quasi_static, custom, a Table 3 case ({', '.join(CASES)}) "
                               f"nor a mode of the base (names {names}, or numbers {base.numbers[0]}.."
                               f"{base.numbers[-1]})"], "initial condition") from None
    return InitialCondition("modal", 0.1 if epsilon is None else float(epsilon), (base.names[i],),
                            base.names[i]).validate()


def static_equilibrium(base: ModalBase, params: ModelParameters):
    """Quasi-static point: (Q_st [modal], U_st [m], F_st [N], mu_st [-]), Q_st = Phi F_st / K
    with the C core's friction law (the FMUs compute the same point the same way)."""
    op, fr = params.operating, params.friction
    f22 = creep_stiffness(params.contact, op.normal_load)
    q_st, u_st, f_st, mu_st = _kernel.static_equilibrium(
        np.ascontiguousarray(base.phi, dtype=float), np.ascontiguousarray(base.stiffness, dtype=float),
        op.angle_of_attack, f22, op.normal_load, fr.mu0, fr.kappa, fr.lam)
    return q_st, float(u_st), float(f_st), float(mu_st)


def modal_selection(ic: InitialCondition, base: ModalBase) -> list[int]:
    """Indices in ``base`` of the modes of a modal disturbance ([] for the other kinds);
    ValidationError naming a mode that is not in the base, named twice, or has phi = 0."""
    if ic.kind != "modal":
        return []
    sel = [base.index(m) for m in ic.modes]
    if len(set(sel)) != len(sel):
        raise ValidationError([f"modes = {ic.modes!r} names a mode twice"], "initial condition")
    bad = [base.names[i] for i in sel if base.phi[i] == 0.0]
    if bad:
        raise ValidationError([f"mode {b} has phi = 0: it cannot carry a contact velocity"
                               for b in bad], "initial condition")
    return sel


def initial_state(ic: InitialCondition | str, base: ModalBase, params: ModelParameters = ModelParameters()):
    """Relative initial state (q0, q_dot0) of ``ic`` (a case name or an InitialCondition)."""
    if isinstance(ic, str):
        ic = case(ic)
    ic.validate()
    params.validate()
    op = params.operating
    ud0 = ic.epsilon * op.angle_of_attack * op.speed
    sel = modal_selection(ic, base)
    q_st = static_equilibrium(base, params)[0] if ic.kind == "displacement" else np.zeros(base.n_modes)
    try:  # the core's formulas, which the FMUs use
        return _kernel.initial_state(ic.kind, float(ic.epsilon), float(ud0), np.ascontiguousarray(base.phi),
                                     np.ascontiguousarray(base.modal_mass), q_st, sel)
    except ValueError as exc:
        raise ValidationError([str(exc)], "initial condition") from None


def case_table(base: ModalBase | None = None) -> list:
    """The Table 3 cases as (name, kind code of the C core, epsilon, 'mode,mode') for the core; with
    ``base``, its All_unstable_* cases are that base's own unstable modes where it lacks the paper's ten
    (:func:`resolve`), so that the FMU built with it and the library's holder run them too."""
    own = base is not None and not set(UNSTABLE_MODES) <= set(base.names)
    rows = []
    for c in CASES.values():
        if own and c.name.startswith("All_unstable"):
            try:
                c = resolve(c.name, base)
            except ValidationError:   # no unstable mode: the case names the paper's modes, refused at set-up
                pass
        rows.append((c.name, _kernel.IC_KINDS[c.kind], float(c.epsilon), ",".join(map(str, c.modes))))
    return rows
