"""modelDescription.xml of the FMI 2.0 and FMI 3.0 FMUs, generated from the variable table.

Every variable of ``variables.Model`` becomes one ScalarVariable (FMI 2.0) or one typed
variable (FMI 3.0, Float64 / Boolean / String) with its value reference (its position in the
table), causality, variability, unit, min/max, start (inputs and parameters) and description;
outputs are ``initial="calculated"`` and listed in the ModelStructure with their dependencies
(``variables.Model.direct_dependencies``: none, no output feeds an input through in a step;
``initial_dependencies``: the inputs and parameters an output reads in initialization mode). Units are defined with
their SI base-unit exponents (``variables.UNITS``). The log categories are those the native
wrappers log under (fmu_src/native/sq_fmi_common.h, SQ_CATEGORY_NAMES); the FMI 2.0 FMUs may list
their source files (``<SourceFiles>``, for hosts that compile them).
"""
from __future__ import annotations

import datetime
from xml.etree.ElementTree import Element, SubElement, indent, tostring

from ..variables import UNITS, Model

__all__ = ["model_description_fmi2", "model_description_fmi3"]

GENERATION_TOOL = "squeal_model build-fmu"

# (name, description) of every log category of the native FMUs, in the order of sq_fmi_common.h
LOG_CATEGORIES = (
    ("logStatusError", "Errors: a refused call (wrong state, null argument, unknown value reference), a bad "
                       "parameter or input; always on unless switched off with SetDebugLogging"),
    ("logStatusWarning", "Warnings of the model (wheel lift, creepage regularized at low speed); on by default"),
    ("logEvents", "State transitions of the instance (instantiated, initialization, step, terminated) and the "
                  "model's information messages; on when the instance is created with loggingOn"),
)


def _num(x) -> str:
    return repr(float(x))


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def _units(root: Element, model: Model) -> None:
    used = sorted({v.unit for v in model.variables if v.unit})
    node = SubElement(root, "UnitDefinitions")
    for name in used:
        SubElement(SubElement(node, "Unit", {"name": name}), "BaseUnit", {k: str(e) for k, e in UNITS[name].items()})


def _experiment(root: Element, model: Model) -> None:
    SubElement(root, "DefaultExperiment", {"startTime": _num(model.start_time), "stopTime": _num(model.stop_time),
                                           "stepSize": _num(model.step_size)})


def _real_attributes(v) -> dict:
    """unit, min and max of a Real variable (the same attributes in FMI 2.0 and 3.0)."""
    attrs = {}
    if v.unit:
        attrs["unit"] = v.unit
    if v.min is not None:
        attrs["min"] = _num(v.min)
    if v.max is not None:
        attrs["max"] = _num(v.max)
    return attrs


def _log_categories(root: Element) -> None:
    node = SubElement(root, "LogCategories")
    for name, description in LOG_CATEGORIES:
        SubElement(node, "Category", {"name": name, "description": description})


def _xml(root: Element) -> bytes:
    indent(root, "  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8") + b"\n"


def model_description_fmi2(model: Model, guid: str, source_files=()) -> bytes:
    """The FMI 2.0 co-simulation modelDescription.xml; ``source_files``: the .c files of
    ``sources/`` (listed in ``<SourceFiles>``)."""
    root = Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": model.identifier, "guid": guid, "description": model.description,
        "author": "squeal_model developers", "version": model.version, "generationTool": GENERATION_TOOL,
        "generationDateAndTime": _now(), "variableNamingConvention": "flat", "numberOfEventIndicators": "0"})
    cs = SubElement(root, "CoSimulation", {
        "modelIdentifier": model.identifier, "needsExecutionTool": "false",
        "canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "false",
        "maxOutputDerivativeOrder": "0", "canRunAsynchronuously": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true", "providesDirectionalDerivative": "false"})
    if source_files:
        files = SubElement(cs, "SourceFiles")
        for name in source_files:
            SubElement(files, "File", {"name": name})
    _units(root, model)
    _log_categories(root)
    _experiment(root, model)
    mv = SubElement(root, "ModelVariables")
    outputs = []
    for vr, v in enumerate(model.variables):
        attrs = {"name": v.name, "valueReference": str(vr), "description": v.description,
                 "causality": v.causality, "variability": v.variability}
        if v.causality == "output":
            attrs["initial"] = "calculated"
            outputs.append(vr + 1)
        sv = SubElement(mv, "ScalarVariable", attrs)
        t = _real_attributes(v) if v.type == "Real" else {}
        if v.causality != "output":
            t["start"] = v.start if v.type == "String" else ("true" if v.start else "false") \
                if v.type == "Boolean" else _num(v.start)
        SubElement(sv, v.type, t)
    ms = SubElement(root, "ModelStructure")
    index = {v.name: vr + 1 for vr, v in enumerate(model.variables)}   # FMI 2.0: 1-based ScalarVariable index
    outs = SubElement(ms, "Outputs")
    for i in outputs:
        SubElement(outs, "Unknown", {"index": str(i), "dependencies": _deps(model.direct_dependencies(
            model.variables[i - 1]), index)})
    init = SubElement(ms, "InitialUnknowns")
    for i in outputs:
        SubElement(init, "Unknown", {"index": str(i), "dependencies": _deps(model.initial_dependencies(
            model.variables[i - 1]), index)})
    return _xml(root)


def _deps(variables, index) -> str:
    """The dependencies attribute: the variables' indices (FMI 2.0) or value references (FMI 3.0), "" for none."""
    return " ".join(str(index[v.name]) for v in variables)


def model_description_fmi3(model: Model, token: str) -> bytes:
    """The FMI 3.0 co-simulation modelDescription.xml."""
    root = Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": model.identifier, "instantiationToken": token,
        "description": model.description, "author": "squeal_model developers", "version": model.version,
        "generationTool": GENERATION_TOOL, "generationDateAndTime": _now(), "variableNamingConvention": "flat"})
    SubElement(root, "CoSimulation", {
        "modelIdentifier": model.identifier, "needsExecutionTool": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canGetAndSetFMUState": "true",
        "canSerializeFMUState": "true", "providesDirectionalDerivatives": "false",
        "providesAdjointDerivatives": "false", "canHandleVariableCommunicationStepSize": "true",
        "maxOutputDerivativeOrder": "0", "providesIntermediateUpdate": "false",
        "canReturnEarlyAfterIntermediateUpdate": "false", "hasEventMode": "false",
        "providesEvaluateDiscreteStates": "false"})
    _units(root, model)
    _log_categories(root)
    _experiment(root, model)
    mv = SubElement(root, "ModelVariables")
    SubElement(mv, "Float64", {"name": "time", "valueReference": str(len(model.variables)),
                               "causality": "independent", "variability": "continuous", "unit": "s",
                               "description": "Simulation time [s]"})
    outputs = []
    for vr, v in enumerate(model.variables):
        tag = {"Real": "Float64", "Boolean": "Boolean", "String": "String"}[v.type]
        attrs = {"name": v.name, "valueReference": str(vr), "description": v.description,
                 "causality": v.causality, "variability": v.variability}
        if v.causality == "output":
            attrs["initial"] = "calculated"
            outputs.append(vr)
        if v.type == "Real":
            attrs.update(_real_attributes(v))
        if v.causality != "output" and v.type != "String":
            attrs["start"] = ("true" if v.start else "false") if v.type == "Boolean" else _num(v.start)
        node = SubElement(mv, tag, attrs)
        if v.causality != "output" and v.type == "String":
            SubElement(node, "Start", {"value": v.start})
    ms = SubElement(root, "ModelStructure")
    refs = {v.name: vr for vr, v in enumerate(model.variables)}
    for vr in outputs:
        SubElement(ms, "Output", {"valueReference": str(vr), "dependencies": _deps(model.direct_dependencies(
            model.variables[vr]), refs)})
    for vr in outputs:
        SubElement(ms, "InitialUnknown", {"valueReference": str(vr), "dependencies": _deps(
            model.initial_dependencies(model.variables[vr]), refs)})
    return _xml(root)
