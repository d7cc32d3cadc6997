"""squeal_model: the falling-friction railway curve squeal model of Arango Montoya,
Chiello, Sinou and Tufano (Appl. Sci. 15(2), 509, 2025) as a library and an FMI 2.0
co-simulation FMU.

Quick start::

    from squeal_model import simulate, analyse, stability, default_base
    res = simulate("0L2")                 # 2 s of case 0L2 with the default base
    lc = analyse(res)                     # limit cycle: amplitude, spectrum, regime
    print(lc.peak_to_peak_velocity, lc.regime, lc.fundamentals_hz)
"""
from .physics.analysis import LimitCycle, analyse
from .physics.contact import contact_patch, creep_stiffness
from .physics.friction import friction_law
from .physics.initial_conditions import CASES, InitialCondition, case, case_names, initial_state
from .physics.integrate import SimulationError, SimulationResult, Stepper, simulate
from .physics.modal import ModalBase, default_base
from .parameters import (ContactParameters, FrictionParameters, IntegrationSettings, ModelParameters,
                         OperatingPoint, ValidationError)
from .physics.stability import StabilityResult, stability
from .studies.curve import CurveRun, run_curve
from .studies.ssp import SystemStructure, read_ssp, write_ssp
from .studies.ssp_run import SspRun, run_ssp

from .variables import VERSION as __version__

__all__ = ["LimitCycle", "analyse", "contact_patch", "creep_stiffness", "friction_law", "CASES",
           "InitialCondition", "case", "case_names", "initial_state", "SimulationError", "SimulationResult",
           "Stepper", "simulate", "ModalBase", "default_base", "ContactParameters", "FrictionParameters",
           "IntegrationSettings", "ModelParameters", "OperatingPoint", "ValidationError", "StabilityResult",
           "stability", "CurveRun", "run_curve", "SystemStructure", "read_ssp", "write_ssp", "SspRun", "run_ssp",
           "__version__"]

# The wheel's FE modal analysis (squeal_model.wheel), imported on first use so that
# ``import squeal_model`` does not load it: generic_base() is the generic wheel's FE base
# (``--base fe-generic``), wheel_modes() the modes of a cross-section.
_LAZY = {"generic_base": "squeal_model.wheel", "wheel_modes": "squeal_model.wheel"}


def __getattr__(name):
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'squeal_model' has no attribute {name!r}")
