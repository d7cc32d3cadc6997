"""The variable table of every FMU, written once, and what is generated from it.

One :class:`Var` per FMU variable (name, type, causality, start, unit, range, description).
From the table are generated, at build time:

  * ``sq_vars_<model>.h``: the C struct of the variables, their value references and the
    descriptor table (name, type, offset, start, min, max) that the C core validates against
    and the native FMI 2.0 / 3.0 wrappers map value references with;
  * the ``modelDescription.xml`` of the FMI 2.0 and FMI 3.0 FMUs (fmu_build.py);
  * the JSON table the pythonfmu slave registers its variables from.

Value references are the positions in the table (0, 1, 2, ...). Ranges are closed unless
``lo_open`` / ``hi_open``. Units are SI; "1" is dimensionless. This module imports nothing
but the standard library: setup.py loads it by path to generate the header before the
package is built.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass

__all__ = ["VERSION", "Var", "Model", "WHEEL", "CURVING", "MODELS", "c_header", "table_json", "UNITS", "STRING_CAPACITY"]

VERSION = "0.2.0"  # the one version string: the package (pyproject's dynamic version), __version__, every FMU
STRING_CAPACITY = 4096  # bytes of a String variable in the C struct, terminator included


@dataclass(frozen=True)
class Var:
    """One FMU variable. ``type``: Real, Boolean or String; ``causality``: input, output or
    parameter; ``start``; ``unit`` (SI, "1" dimensionless); ``min``/``max`` with
    ``lo_open``/``hi_open``; ``choices``: allowed values of a String ('' = free text)."""
    name: str
    type: str
    causality: str
    start: object
    unit: str = ""
    min: float | None = None
    max: float | None = None
    description: str = ""
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple = ()
    initial_depends: tuple | None = None

    # An output's dependencies (FMI ModelStructure). In a step no output depends directly on an
    # input: the outputs are the model's values at the end of the last step (states and the
    # monitor's sums), which a new input changes only through the next step. In initialization
    # mode an output is computed at the values set so far: ``initial_depends`` names the inputs
    # and parameters it reads there (None: every input and parameter, the conservative default;
    # (): none, an output that is 0 at the start whatever the values).

    @property
    def variability(self) -> str:
        if self.causality == "parameter":
            return "fixed"
        return "discrete" if self.type == "Boolean" else "continuous"


@dataclass(frozen=True)
class Model:
    """An FMU's identity and its variable table."""
    identifier: str
    c_prefix: str
    description: str
    variables: tuple
    start_time: float = 0.0
    stop_time: float = 2.0
    step_size: float = 5e-5
    version: str = VERSION

    def var(self, name: str) -> Var:
        return next(v for v in self.variables if v.name == name)

    @property
    def inputs(self):
        return tuple(v for v in self.variables if v.causality == "input")

    @property
    def outputs(self):
        return tuple(v for v in self.variables if v.causality == "output")

    @property
    def parameters(self):
        return tuple(v for v in self.variables if v.causality == "parameter")

    def direct_dependencies(self, output: Var) -> tuple:
        """The inputs ``output`` depends on directly in a step (FMI ModelStructure/Outputs): none,
        for every output of these models (no direct feedthrough)."""
        return ()

    def initial_dependencies(self, output: Var) -> tuple:
        """The inputs and parameters ``output`` depends on in initialization mode, in table order
        (FMI ModelStructure/InitialUnknowns)."""
        knowns = tuple(v for v in self.variables if v.causality in ("input", "parameter"))
        if output.initial_depends is None:
            return knowns
        return tuple(v for v in knowns if v.name in output.initial_depends)


def _r(name, causality, start, unit, lo=None, hi=None, desc="", lo_open=False, hi_open=False, initial_depends=None):
    return Var(name, "Real", causality, float(start), unit, lo, hi, desc, lo_open, hi_open,
               initial_depends=initial_depends)


def _s(name, start, desc, choices=()):
    return Var(name, "String", "parameter", start, description=desc, choices=tuple(choices))


WHEEL_VARIABLES = (
    # inputs
    _r("angle_of_attack", "input", 0.011, "rad", -0.2, 0.2, "Angle of attack alpha of the wheelset [rad]"),
    _r("rolling_speed", "input", 30.0 / 3.6, "m/s", -100.0, 100.0, "Rolling speed V_x [m/s]"),
    _r("normal_load", "input", 51e3, "N", -1e6, 1e6, "Normal load N on the wheel [N]; <= 0 is wheel lift"),
    _r("contact_position", "input", 0.0, "m", -1.0, 1.0,
       "Lateral contact position y on the tread from the nominal rolling circle, positive towards the flange [m]; "
       "phi is interpolated in the modal base's phi@Y table, whose range it must stay in (a base without a table: "
       "0 only)"),
    # outputs
    _r("contact_velocity", "output", 0.0, "m/s", desc="Lateral contact velocity u_dot of the wheel [m/s]"),
    _r("contact_force", "output", 0.0, "N", desc="Lateral friction force F = -N mu on the wheel [N]"),
    _r("contact_displacement", "output", 0.0, "m", desc="Lateral contact displacement u = Phi Q (absolute) [m]"),
    _r("creepage", "output", 0.0, "1", desc="Lateral creepage s = (alpha V_x + u_dot) / max(|V_x|, min_speed) [-]"),
    _r("friction_coefficient", "output", 0.0, "1", desc="Friction coefficient mu(s, N) [-]"),
    _r("contact_velocity_rms", "output", 0.0, "m/s", desc="RMS of u_dot over monitor_window [m/s]"),
    _r("squeal_frequency", "output", 0.0, "Hz",
       desc="Dominant frequency of u_dot over monitor_window, 0 when quiet [Hz]", initial_depends=()),
    _r("sound_power_level", "output", 0.0, "dB",
       desc="Radiated sound power level L_W of the wheel over monitor_window, 0 until the first full "
            "window [dB re 1 pW]", initial_depends=()),
    _r("sound_power_level_a", "output", 0.0, "dB",
       desc="A-weighted radiated sound power level L_WA over monitor_window [dB(A) re 1 pW]", initial_depends=()),
    _r("energy_balance_residual", "output", 0.0, "1",
       desc="Relative power-balance residual |dE - (W - D)| / max(|W|, |D|, |dE|) since the start [-]", initial_depends=()),
    Var("squeal_active", "Boolean", "output", False, description="True when contact_velocity_rms >= squeal_threshold"),
    # parameters
    _r("mu0", "parameter", 0.3, "1", 0.0, 2.0, "Static friction coefficient mu0 [-]; 0: no friction"),
    _r("kappa", "parameter", 0.05, "1", 0.0, 10.0, "Falling-friction creepage scale kappa [-]; 0: constant "
                                                   "friction mu0 (1 - falling_ratio)"),
    _r("falling_ratio", "parameter", 0.2, "1", 0.0, 1.0, "Falling ratio lambda in the saturated regime [-]"),
    _r("wheel_radius", "parameter", 0.43, "m", 0.05, 5.0, "Wheel rolling radius R_w [m]"),
    _r("rail_radius", "parameter", 0.3, "m", 0.01, 10.0, "Rail transverse radius R_r [m]"),
    _r("youngs_modulus", "parameter", 210e9, "Pa", 1e9, 1e12, "Young's modulus E of wheel and rail [Pa]"),
    _r("poisson_ratio", "parameter", 0.3, "1", 0.0, 0.5, "Poisson's ratio nu [-]"),
    _r("time_step", "parameter", 2.5e-5, "s", 1e-7, 1e-4, "Internal time step dt of the integrator [s]; a "
       "communication step of any size h takes floor(h / dt) steps of dt and one step of the rest"),
    _r("min_speed", "parameter", 0.1, "m/s", 1e-3, 10.0, "Speed below which the creepage is regularized [m/s]"),
    _r("initial_epsilon", "parameter", 0.1, "1", -100.0, 100.0, "Disturbance ratio eps of a custom initial condition [-]"),
    _r("monitor_window", "parameter", 0.05, "s", 0.001, 1.0, "Sliding window of the rms and frequency monitor [s]"),
    _r("monitor_update_interval", "parameter", 0.01, "s", 0.0, 1.0, "Update interval of squeal_frequency [s]"),
    _r("squeal_threshold", "parameter", 1e-3, "m/s", 0.0, 10.0, "RMS contact velocity above which squeal_active [m/s]"),
    _r("air_density", "parameter", 1.21, "kg/m3", 0.0, 10.0, "Air density rho0 of the radiation model [kg/m^3]; 0: "
                                                            "no radiation (sound power levels 0)"),
    _r("sound_speed", "parameter", 343.0, "m/s", 100.0, 2000.0, "Speed of sound c0 of the radiation model [m/s]"),
    _r("wheel_mass", "parameter", 300.0, "kg", 1.0, 1e4, "Vibrating mass M_w of the wheel (radiation model) [kg]"),
    _r("hub_radius", "parameter", 0.1, "m", 0.0, 5.0, "Inner radius of the radiating web, at most wheel_radius: "
                                                     "S = 2 pi (wheel_radius^2 - hub_radius^2) [m]"),
    _s("modal_base_file", "", "Modal base CSV path; empty for the built-in base"),
    _s("initial_condition", "V_0.01", "quasi_static, a Table 3 case name (e.g. V_0.01, 0L2) or custom"),
    _s("initial_kind", "velocity", "Custom initial condition: velocity, displacement or modal",
       ("velocity", "displacement", "modal")),
    _s("initial_modes", "", "Custom modal initial condition: comma-separated mode names or numbers"),
    _s("scheme", "hermite", "Time integration scheme: hermite (exact modal step, cubic Hermite hold of the "
                            "contact force; the co-simulation default), exponential (exact modal step, first-order "
                            "hold) or newmark (average acceleration, the paper's scheme)",
       ("newmark", "exponential", "hermite")),
    # inputs of the combined creep law (after the others: the earlier value references stay)
    _r("longitudinal_creepage", "input", 0.0, "1", -0.1, 0.1,
       "Longitudinal creepage xi of the contact [-], held as the vehicle model gives it; with spin_creepage it "
       "enters the lateral force through the combined Shen-Hedrick-Elkins law (Kalker's C11; 0: the lateral law)"),
    _r("spin_creepage", "input", 0.0, "1/m", -5.0, 5.0,
       "Spin creepage phi of the contact [1/m], held as the vehicle model gives it (Kalker's C23 in the lateral "
       "force; 0 with longitudinal_creepage 0: the lateral law, the paper's numbers)"),
    _r("contact_force_longitudinal", "output", 0.0, "N",
       desc="Longitudinal creep force F_x = -N mu_x of the combined law at the held creepages and the lateral "
            "creepage [N]; 0 without them. For the vehicle model: not applied to the wheel's modes (the modal "
            "base has no circumferential shape at the contact)"),
    # the track (after the others: the earlier value references stay)
    _s("track", "rigid", "The rail under the contact: rigid (the paper's rigid rail), or a track this FMU carries "
                         "(its lateral point receptance fitted to states, in the creepage's relative velocity; with "
                         "normal_contact its vertical one too, in the relative normal approach): a "
                         "preset's name at mid-span, NAME@above_sleeper above a sleeper; the FMU's "
                         "documentation/tracks.json lists them"),
    # the coupled normal contact (after the others: the earlier value references stay)
    Var("normal_contact", "Boolean", "parameter", False,
        description="The contact in its normal and lateral directions: the wheel's modes also take the nonlinear "
                    "Hertz normal force at the contact (loss of contact allowed, normal_force 0 then), and the "
                    "creep force follows the normal load; needs a modal base with a phi_normal column; on a track the "
                    "rail moves in both directions. false: the paper's lateral contact"),
    _r("contact_angle", "input", 0.0, "rad", -1.5, 1.5,
       "Contact angle beta of the contact plane [rad] (tread rising towards the flange: > 0), held as the vehicle "
       "model gives it; with normal_contact the base's lateral and normal shapes are turned from the base's own "
       "angle to it. Not used without normal_contact"),
    _r("normal_force", "output", 0.0, "N",
       desc="Normal contact force N on the wheel [N]: with normal_contact the Hertz force of the wheel's motion "
            "(0 out of contact), else the held normal_load (0 at wheel lift)"),
)

WHEEL = Model(
    identifier="CurveSquealWheel", c_prefix="sq_wheel",
    description=("Railway curve squeal: wheel modal base with one lateral contact DOF, Shen-Hedrick-Elkins "
                 "falling friction, Hermite-hold (default), exponential or Newmark integration (Arango Montoya et al., "
                 "Appl. Sci. 2025)"),
    variables=WHEEL_VARIABLES)

_OUT = "output"
CURVING_VARIABLES = (
    # outputs: the inputs of the leading axle's wheels
    _r("angle_of_attack", _OUT, 0.0, "rad", desc="Angle of attack alpha of the leading wheelset [rad]"),
    _r("rolling_speed", _OUT, 0.0, "m/s", desc="Rolling speed V_x of the leading wheels [m/s]"),
    _r("normal_load_inner", _OUT, 0.0, "N", desc="Normal load N of the inner leading wheel [N]"),
    _r("normal_load_outer", _OUT, 0.0, "N", desc="Normal load N of the outer leading wheel [N]"),
    _r("position", _OUT, 0.0, "m", desc="Track position x of the leading axle along the route [m]"),
    _r("curvature", _OUT, 0.0, "1/m", desc="Track curvature k = 1/R at the leading axle [1/m]"),
    _r("track_cant", _OUT, 0.0, "m", desc="Cant h (superelevation of the outer rail) at the leading axle [m]"),
    _r("lateral_acceleration", _OUT, 0.0, "m/s2", desc="Uncompensated lateral acceleration a_nc = V^2 k - g h / "
                                                        "gauge [m/s^2]"),
    _r("angle_of_attack_trailing", _OUT, 0.0, "rad", desc="Angle of attack of the trailing wheelset [rad]"),
    # parameters: vehicle
    _r("speed", "parameter", 30.0 / 3.6, "m/s", 0.1, 100.0, "Vehicle speed V [m/s]"),
    _r("start_position", "parameter", 0.0, "m", -1e5, 1e5, "Track position of the leading axle at the start [m]"),
    _r("semi_wheelbase", "parameter", 1.0, "m", 0.2, 3.0, "Half the bogie wheelbase a [m]"),
    _r("contact_distance", "parameter", 1.5, "m", 0.9, 2.0, "Lateral distance 2 b0 of the contact points [m]"),
    _r("wheel_radius", "parameter", 0.43, "m", 0.1, 1.5, "Nominal rolling radius r0 [m]"),
    _r("conicity", "parameter", 0.2, "1", 0.0, 1.0, "Equivalent conicity lambda [-]"),
    _r("flangeway_clearance", "parameter", 0.004, "m", 0.0, 0.03, "Lateral play y0 to flange contact [m]"),
    _r("creep_ratio", "parameter", 0.9, "1", 0.01, 10.0, "Lateral over longitudinal creep coefficient f22/f11 "
                                                        "(> conicity contact_distance / (2 wheel_radius)) [-]"),
    _r("static_wheel_load", "parameter", 51e3, "N", 1.0, 1e6, "Static wheel load N0 [N]"),
    _r("cg_height", "parameter", 1.4, "m", 0.0, 5.0, "Centre-of-gravity height above the rail plane [m]"),
    # parameters: route
    _r("tangent_length", "parameter", 50.0, "m", 0.0, 1e5, "Tangent track before the curve [m]"),
    _r("transition_length", "parameter", 20.0, "m", 0.0, 1e4, "Entry clothoid (curvature and cant linear) [m]"),
    _r("curve_length", "parameter", 100.0, "m", 0.0, 1e5, "Circular curve at full radius and cant [m]"),
    _r("radius", "parameter", 150.0, "m", 1.0, 1e5, "Curve radius R [m]"),
    _r("cant", "parameter", 0.0, "m", 0.0, 0.2, "Cant h_t of the circular curve [m]"),
    _r("exit_transition_length", "parameter", -1.0, "m", -1.0, 1e4, "Exit clothoid [m]; -1: no exit, the curve "
                                                                   "goes on"),
    _r("exit_tangent_length", "parameter", 0.0, "m", 0.0, 1e5, "Tangent after the exit transition [m]"),
    # outputs for the wheels' combined creep law (after the others: the earlier value references stay)
    _r("longitudinal_creepage_inner", _OUT, 0.0, "1", desc="Longitudinal creepage xi of the inner leading wheel "
       "[-]: -(lambda y1 / r0 - b0 k), y1 the leading axle's lateral shift"),
    _r("longitudinal_creepage_outer", _OUT, 0.0, "1", desc="Longitudinal creepage xi of the outer leading wheel "
       "[-]: lambda y1 / r0 - b0 k"),
)

CURVING = Model(
    identifier="CurvingBogie", c_prefix="sq_curving",
    description=("Quasi-static curving of a two-axle rigid bogie on a route of tangent, clothoid transition and "
                 "circular curve with cant: angle of attack, rolling speed and normal loads of the leading wheels "
                 "(squeal_model.physics.curving)"),
    variables=CURVING_VARIABLES, stop_time=20.0, step_size=1e-3)

MODELS = {WHEEL.identifier: WHEEL, CURVING.identifier: CURVING}

# SI base-unit exponents of every unit used (FMI BaseUnit attributes).
UNITS = {"1": {}, "s": {"s": 1}, "m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "N": {"kg": 1, "m": 1, "s": -2},
         "Pa": {"kg": 1, "m": -1, "s": -2}, "rad": {"rad": 1}, "Hz": {"s": -1}, "dB": {},
         "m/s2": {"m": 1, "s": -2}, "kg": {"kg": 1}, "kg/m3": {"kg": 1, "m": -3}, "N/m": {"kg": 1, "s": -2}, "1/m": {"m": -1}}

_TYPES = {"Real": "SQ_REAL", "Boolean": "SQ_BOOLEAN", "String": "SQ_STRING"}
_CAUS = {"input": "SQ_INPUT", "output": "SQ_OUTPUT", "parameter": "SQ_PARAMETER"}


def _cnum(x) -> str:
    if x is None:
        return "0.0"
    return repr(float(x)).replace("inf", "HUGE_VAL")


def _cstr(s: str) -> str:
    return json.dumps(s)  # a JSON string literal is a valid C string literal for ASCII text


def c_header(model: Model = WHEEL) -> str:
    """The C header of the model's variables (struct, value references, descriptor table)."""
    p, P = model.c_prefix, model.c_prefix.upper()
    lines = [f"/* GENERATED from squeal_model/variables.py ({model.identifier}); do not edit. */",
             f"#ifndef {P}_VARS_H", f"#define {P}_VARS_H", "#include <stddef.h>", "#include <math.h>",
             '#include "sq_var.h"', "", f"#define {P}_N_VARS {len(model.variables)}", "",
             "typedef struct {"]
    for v in model.variables:
        ctype = {"Real": "double", "Boolean": "int"}.get(v.type)
        if ctype:
            lines.append(f"    {ctype} {v.name};  /* {v.description} */")
        else:
            lines.append(f"    char {v.name}[SQ_STRING_CAPACITY];  /* {v.description} */")
    lines += [f"}} {p}_vars;", "", "enum {"]
    lines += [f"    {P}_VR_{v.name.upper()} = {i}," for i, v in enumerate(model.variables)]
    lines += ["};", "", f"static const sq_var_info {P}_VARS[{P}_N_VARS] = {{"]
    for v in model.variables:
        start_d = 0.0 if v.type == "String" else float(v.start)
        start_s = v.start if v.type == "String" else ""
        choices = "|".join(v.choices)
        lines.append(
            f"    {{{_cstr(v.name)}, {_TYPES[v.type]}, {_CAUS[v.causality]}, offsetof({p}_vars, {v.name}), "
            f"{_cnum(start_d)}, {_cstr(start_s)}, {int(v.min is not None)}, {_cnum(v.min)}, "
            f"{int(v.max is not None)}, {_cnum(v.max)}, {int(v.lo_open)}, {int(v.hi_open)}, "
            f"{_cstr('' if v.unit == '1' else v.unit)}, {_cstr(choices)}}},")
    lines += ["};", "", "#endif", ""]
    return "\n".join(lines)


def table_json(model: Model = WHEEL) -> str:
    """The table as JSON (for the pythonfmu slave, which registers its variables from it)."""
    return json.dumps({"identifier": model.identifier, "description": model.description,
                       "version": model.version,
                       "default_experiment": [model.start_time, model.stop_time, model.step_size],
                       "variables": [_json_var(model, v) for v in model.variables], "units": UNITS}, indent=1)


def _json_var(model: Model, v: Var) -> dict:
    d = asdict(v)
    if v.causality == "output":   # positions in the table (value references) of its initial dependencies
        d["initial_dependency_indices"] = [model.variables.index(k) for k in model.initial_dependencies(v)]
    return d


if __name__ == "__main__":  # python variables.py OUT_DIR: write every model's header
    import os
    import sys
    out = sys.argv[1] if len(sys.argv) > 1 else "."
    for m in MODELS.values():
        with open(os.path.join(out, f"{m.c_prefix}_vars.h"), "w") as fh:
            fh.write(c_header(m))
