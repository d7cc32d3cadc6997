"""The wheel FMUs' defaults agree everywhere they are written: the variable table
(squeal_model/variables.py), the modelDescription.xml of the FMI 2.0 and FMI 3.0 FMUs, the
pythonfmu slave's table, the core's compiled defaults and the README's FMU variable table. The
co-simulation default is the Hermite-hold scheme at 2.5e-5 s (docs/exponential.md: at least as close
to the converged solution as the first-order hold at 1e-5 s); `run` and `reproduce` keep the
paper's Newmark at 1e-6 s."""
import json
import re
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from squeal_model.fmu.cosim import CoSimModel
from squeal_model.variables import WHEEL, table_json

README = Path(__file__).resolve().parent.parent / "README.md"


def _readme_fmu_table():
    """{name: (causality, unit, start text)} of the README's "### FMU variables" table."""
    text = README.read_text()
    section = text.split("### FMU variables", 1)[1].split("\n#", 1)[0]
    rows = {}
    for line in section.splitlines():
        m = re.match(r"\|\s*`([a-z_0-9]+)`\s*\|([^|]*)\|([^|]*)\|([^|]*)\|", line)
        if m:
            rows[m.group(1)] = tuple(x.strip() for x in m.groups()[1:])
    return rows


def _same(text: str, var) -> bool:
    if var.type == "String":
        return text.strip('"') == var.start
    if var.type == "Boolean":
        return text in ("", "false", "true")
    return float(text) == pytest.approx(float(var.start), rel=1e-5)  # the README rounds to 6 digits


def test_the_co_simulation_default_is_the_hermite_scheme_at_2_5e_5_s():
    assert WHEEL.var("scheme").start == "hermite" and WHEEL.var("time_step").start == 2.5e-5
    # the DefaultExperiment's step and the usual master steps are multiples of it
    for h in (WHEEL.step_size, 1e-4, 1e-3):
        assert abs(h / WHEEL.var("time_step").start - round(h / WHEEL.var("time_step").start)) < 1e-9


def test_readme_fmu_table_lists_every_variable_with_the_table_start_values():
    rows = _readme_fmu_table()
    assert set(rows) == {v.name for v in WHEEL.variables}
    for v in WHEEL.variables:
        causality, unit, start = rows[v.name]
        assert causality.split()[0] == v.causality, v.name
        if v.causality in ("input", "parameter"):
            assert _same(start, v), (v.name, start, v.start)
        if v.unit and v.unit != "1":
            assert unit == v.unit, (v.name, unit, v.unit)


@pytest.mark.parametrize("kind", ["fmi2", "fmi3", "python"])
def test_model_descriptions_carry_the_table_start_values(fmus, kind):
    md = read_model_description(str(fmus[kind]))
    by_name = {sv.name: sv for sv in md.modelVariables}
    for v in WHEEL.variables:
        if v.causality not in ("input", "parameter"):
            continue
        start = by_name[v.name].start
        if v.type == "String":
            assert start == v.start, v.name
        elif v.type == "Real":
            assert float(start) == float(v.start), v.name  # written exactly (repr)
    assert float(md.defaultExperiment.stepSize) == WHEEL.step_size


def test_the_pythonfmu_table_and_the_compiled_core_use_the_table_defaults(fmus):
    with zipfile.ZipFile(fmus["python"]) as z:
        tables = [n for n in z.namelist() if n.endswith(".json") and "resources" in n]
        shipped = [json.loads(z.read(n)) for n in tables]
    from squeal_model.fmu.sources import declared
    table = json.loads(table_json(declared(WHEEL)))   # the table as the FMU declares it (contact_position: the base's)
    assert any(t.get("variables") == table["variables"] for t in shipped), tables
    m = CoSimModel()  # the C core's defaults come from the header generated from the same table
    for v in WHEEL.variables:
        if v.causality == "parameter":
            assert m._w.get(v.name) == v.start, v.name
