"""modelDescription.xml of the FMI 2.0 and FMI 3.0 FMUs, generated from the variable table.

Every variable of ``variables.Model`` becomes one ScalarVariable (FMI 2.0) or one typed
variable (FMI 3.0, Float64 / Boolean / String) with its value reference (its position in the
table), causality, variability, unit, min/max, start (inputs and parameters) and description;
outputs are ``initial="calculated"`` and listed in the ModelStructure. Units are defined with
their SI base-unit exponents (``variables.UNITS``).
"""
from __future__ import annotations

import datetime
from xml.etree.ElementTree import Element, SubElement, indent, tostring

from ..variables import UNITS, Model

__all__ = ["model_description_fmi2", "model_description_fmi3"]

GENERATION_TOOL = "squeal_model build-fmu"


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


def _xml(root: Element) -> bytes:
    indent(root, "  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8") + b"\n"


def model_description_fmi2(model: Model, guid: str) -> bytes:
    """The FMI 2.0 co-simulation modelDescription.xml."""
    root = Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": model.identifier, "guid": guid, "description": model.description,
        "author": "squeal_model developers", "version": model.version, "generationTool": GENERATION_TOOL,
        "generationDateAndTime": _now(), "variableNamingConvention": "flat", "numberOfEventIndicators": "0"})
    SubElement(root, "CoSimulation", {
        "modelIdentifier": model.identifier, "needsExecutionTool": "false",
        "canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "false",
        "maxOutputDerivativeOrder": "0", "canRunAsynchronuously": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true", "providesDirectionalDerivative": "false"})
    _units(root, model)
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
    outs = SubElement(ms, "Outputs")
    for i in outputs:
        SubElement(outs, "Unknown", {"index": str(i)})
    init = SubElement(ms, "InitialUnknowns")
    for i in outputs:
        SubElement(init, "Unknown", {"index": str(i)})
    return _xml(root)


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
    for vr in outputs:
        SubElement(ms, "Output", {"valueReference": str(vr)})
    for vr in outputs:
        SubElement(ms, "InitialUnknown", {"valueReference": str(vr)})
    return _xml(root)
