"""The variable table (squeal_model/variables.py) is the one source of the parameters'
defaults, ranges and units, and of the version (issue 19): a change there reaches the
library's dataclasses, both modelDescriptions, the C core's header and the pythonfmu slave's
table alike."""
import importlib.metadata
import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import squeal_model
from squeal_model.variables import CURVING, WHEEL

PROBE = textwrap.dedent("""
    import json, re
    from squeal_model import ModelParameters, ValidationError
    from squeal_model.physics.curving import BogieParameters
    from squeal_model.fmu.description import model_description_fmi2, model_description_fmi3
    from squeal_model.variables import CURVING, WHEEL, c_header, table_json
    out = {"mu0": ModelParameters().friction.mu0, "conicity": BogieParameters().conicity}
    try:
        ModelParameters().replace(mu0=1.8).validate()
        out["error"] = ""
    except ValidationError as e:
        out["error"] = str(e)
    md2 = model_description_fmi2(WHEEL, "{x}").decode()
    md3 = model_description_fmi3(WHEEL, "{x}").decode()
    out["md2"] = re.search(r'<ScalarVariable name="mu0".*?</ScalarVariable>', md2, re.S).group(0)
    out["md3"] = re.search(r'<Float64 name="mu0"[^>]*>', md3).group(0)
    out["header"] = next(l for l in c_header(WHEEL).splitlines() if l.strip().startswith('{"mu0"'))
    out["slave"] = next(v for v in json.loads(table_json(WHEEL))["variables"] if v["name"] == "mu0")
    out["bogie_md"] = re.search(r'<ScalarVariable name="conicity".*?</ScalarVariable>',
                                model_description_fmi2(CURVING, "{x}").decode(), re.S).group(0)
    print(json.dumps(out))
""")


def _probe(pkg_parent: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(pkg_parent))
    proc = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env, cwd=pkg_parent,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout)


def test_a_changed_default_and_range_reach_every_face(tmp_path):
    src = Path(squeal_model.__file__).parent
    pkg = tmp_path / "squeal_model"
    shutil.copytree(src, pkg, ignore=shutil.ignore_patterns("__pycache__", "_kernel.c"))
    table = pkg / "variables.py"
    text = table.read_text()
    mu0 = '_r("mu0", "parameter", 0.3, "1", 0.0, 2.0,'
    con = '_r("conicity", "parameter", 0.2, "1", 0.0, 1.0,'
    assert mu0 in text and con in text
    table.write_text(text.replace(mu0, '_r("mu0", "parameter", 0.31, "1", 0.0, 1.5,')
                     .replace(con, '_r("conicity", "parameter", 0.25, "1", 0.0, 1.0,'))
    got = _probe(tmp_path)
    assert got["mu0"] == 0.31 and got["conicity"] == 0.25
    assert "mu0 = 1.8 is outside the allowed range [0, 1.5]" in got["error"]
    assert 'start="0.31"' in got["md2"] and 'max="1.5"' in got["md2"]
    assert 'start="0.31"' in got["md3"] and 'max="1.5"' in got["md3"]
    assert ", 0.31, " in got["header"] and ", 1.5, " in got["header"]
    assert got["slave"]["start"] == 0.31 and got["slave"]["max"] == 1.5
    assert 'start="0.25"' in got["bogie_md"]


def test_the_unchanged_table_is_what_the_library_uses():
    from squeal_model import IntegrationSettings, ModelParameters
    from squeal_model.physics.curving import BogieParameters, Route
    p = ModelParameters()
    for field, var in (("mu0", "mu0"), ("kappa", "kappa"), ("lam", "falling_ratio")):
        assert getattr(p.friction, field) == WHEEL.var(var).start
    for field in ("wheel_radius", "rail_radius", "youngs_modulus", "poisson_ratio"):
        assert getattr(p.contact, field) == WHEEL.var(field).start
    assert p.operating.speed == WHEEL.var("rolling_speed").start
    assert IntegrationSettings().scheme in WHEEL.var("scheme").choices
    for field in ("semi_wheelbase", "conicity", "static_wheel_load", "cg_height"):
        assert getattr(BogieParameters(), field) == CURVING.var(field).start
    assert Route().radius == CURVING.var("radius").start


def test_one_version_string():
    assert squeal_model.__version__ == WHEEL.version == CURVING.version
    assert importlib.metadata.version("squeal_model") == squeal_model.__version__
    root = Path(squeal_model.__file__).resolve().parents[1]
    for path in [root / "pyproject.toml", root / "fmu_src" / "CurveSquealWheel.py"]:
        if path.exists():
            assert not re.search(r'version\s*=\s*"\d+\.\d+\.\d+"', path.read_text()), path


def test_the_readme_table_of_the_wheel_fmu_agrees_with_the_variable_table():
    """README's "FMU variables" table is written by hand: each row's causality, unit, start and
    range (with its open or closed ends) must be the table's (found by an integrator: it gave
    falling_ratio as [0, 1] where the FMU refuses 1)."""
    text = (Path(squeal_model.__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    section = text.split("### FMU variables", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in section.splitlines():
        m = re.match(r"\| `(\w+)` \|([^|]+)\|([^|]+)\|([^|]*)\|([^|]*)\|", line)
        if m:
            rows[m.group(1)] = [c.strip() for c in m.groups()[1:]]
    names = {v.name for v in WHEEL.variables}
    assert set(rows) == names, (set(rows) ^ names)
    number = r"(-?[0-9.]+(?:e-?[0-9]+)?)"
    checked = 0
    for v in WHEEL.variables:
        causality, unit, start, rng = rows[v.name]
        assert causality.split(" (")[0] == v.causality, v.name
        if v.type != "Real":
            continue
        assert unit == v.unit, (v.name, unit, v.unit)
        if v.causality != "output":
            assert abs(float(start) - v.start) <= 1e-5 * abs(v.start), (v.name, start, v.start)   # 6 digits written
        m = re.match(rf"([\[(]){number}, {number}([\])])$", rng)
        if v.min is None or not m:   # outputs, and ranges written in words (hub_radius, contact_position)
            continue
        lo, a, b, hi = m.groups()
        assert (float(a), float(b)) == (v.min, v.max), (v.name, rng)
        assert (lo == "(", hi == ")") == (v.lo_open, v.hi_open), (v.name, rng, v.lo_open, v.hi_open)
        checked += 1
    assert checked >= 15
