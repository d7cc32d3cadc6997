"""The files an FMU is compiled from, and the ``sources/`` folder it carries for hosts that
compile it themselves.

Everything is plain C read from the package (``core/`` by the one list ``core/sources.txt``,
``fmu_src/native/``: the FMI 2.0 / 3.0 wrappers, the slave's C API and the two models' glue)
except three generated files, which hold data only:

  * ``<model>_vars.h``: the variable table as C (``variables.c_header``);
  * ``sq_fmu_data.c`` (wheel): the built-in base, Kalker's table and the Table 3 cases as
    arrays of numbers (``cosim.wheel_data``);
  * ``sq_fmu_glue.h``: the build token (GUID / instantiationToken) and the model identifier.

The token is a hash of every file (:func:`token`), so two different builds never share it.
The ``sources/`` folder is flat (one include directory); its build description, for FMI 3.0
``sources/buildDescription.xml`` and for FMI 2.0 ``<SourceFiles>`` in the modelDescription,
lists the files of one binary, and ``sources/README.md`` the compiler options that keep the
numbers of the shipped binaries (``-ffp-contract=off``: no fused multiply-add).
"""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import replace
from importlib import resources
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, indent, tostring

import numpy as np

from ..c_sources import model_sources
from ..parameters import ValidationError
from ..variables import CURVING, WHEEL, Model, c_header, table_json

__all__ = ["core_dir", "native_dir", "sources", "token", "glue_header", "compile_units", "source_tree",
           "build_description", "SOURCE_FLAGS", "C_STANDARD"]

# Options a compiler of the sources needs beyond optimization: C11 with GNU extensions (the
# core's fixed-lane sums use GCC vector extensions), no FMA contraction, no errno from libm.
C_STANDARD = "C11"
SOURCE_FLAGS = ("-std=gnu11", "-ffp-contract=off", "-fno-math-errno")
WRAPPERS = {"fmi2": ["fmi2.c"], "fmi3": ["fmi3.c", "fmi3_other.c"], "capi": ["sq_capi.c"]}
GLUE = {WHEEL.c_prefix: "sq_glue_wheel.c", CURVING.c_prefix: "sq_glue_bogie.c"}   # by model (c_prefix): a wheel
LISTS = {WHEEL.c_prefix: "wheel", CURVING.c_prefix: "bogie"}                        # FMU may carry its own name
DATA_C = "sq_fmu_data.c"
GLUE_H = "sq_fmu_glue.h"


def core_dir() -> Path:
    return Path(str(resources.files("squeal_model") / "core"))


def native_dir() -> Path:
    return Path(str(resources.files("squeal_model.fmu_src") / "native"))


def _slave_source() -> Path:
    return Path(str(resources.files("squeal_model.fmu_src") / f"{WHEEL.identifier}.py"))


def _c_str(s: str) -> str:
    return json.dumps(s)  # a JSON string literal is a valid C string literal for ASCII text


def _c_doubles(xs) -> str:
    return ", ".join(repr(float(x)) for x in xs)


def _data_c(base=None, tracks=()) -> str:
    """sq_fmu_data.c: the wheel FMU's data (built-in base, Kalker's table, cases, tracks) as arrays."""
    from .cosim import wheel_data
    d = wheel_data(base, tracks)
    kal = [tuple(d["kalker"][cs]) for cs in (0, 1)]  # (g, nu, c22, c11, c23) of both cases
    ng = ", ".join(str(len(kal[cs][0])) for cs in (0, 1))
    g = ", ".join("{" + _c_doubles(kal[cs][0]) + "}" for cs in (0, 1))

    def coef(k):   # one coefficient's table of both cases, as the C initializer of sq_kalker's field
        return ", ".join("{" + ", ".join("{" + _c_doubles(row) + "}" for row in kal[cs][k]) + "}" for cs in (0, 1))
    c22, c11, c23 = coef(2), coef(3), coef(4)
    if d["pos"] is None:   # the base's table of phi over the contact position, if it has one
        table_c, table_ref = "", "0, NULL, NULL"
    else:
        table_c = (f"static const double POS[] = {{{_c_doubles(d['pos'])}}};\n"
                   f"static const double TABLE[] = {{{_c_doubles(d['table'].ravel())}}};\n")
        table_ref = f"{len(d['pos'])}, POS, TABLE"
    rails_c = "".join(f"static const double RAIL{j}[] = {{{_c_doubles(np.concatenate([r.c, r.k, r.a, r.b]))}}};\n"
                      f"static const double RAILV{j}[] = {{{_c_doubles(np.concatenate([v.c, v.k, v.a, v.b]))}}};\n"
                      for j, (_, r, v) in enumerate(d["rails"]))
    rails_c += ("static const sq_rail_data RAILS[] = {" + ", ".join(
        f"{{{_c_str(name)}, {r.n_blocks}, RAIL{j}, {r.d!r}, {v.n_blocks}, RAILV{j}, {v.d!r}}}"
        for j, (name, r, v) in enumerate(d["rails"])) + "};\n" if d["rails"] else "")
    rails_ref = f"{len(d['rails'])}, RAILS" if d["rails"] else "0, NULL"
    if d["phi_normal"] is None:   # the base's normal shapes (the coupled contact), if it has them
        normal_c, normal_ref = "", "NULL, NULL, 0.0"
    else:
        normal_c = f"static const double PHI_NORMAL[] = {{{_c_doubles(d['phi_normal'])}}};\n"
        if d["normal_table"] is not None:
            normal_c += f"static const double NORMAL_TABLE[] = {{{_c_doubles(d['normal_table'].ravel())}}};\n"
        normal_ref = (f"PHI_NORMAL, {'NORMAL_TABLE' if d['normal_table'] is not None else 'NULL'}, "
                      f"{d['contact_angle']!r}")
    cases = ",\n    ".join(f"{{{_c_str(n)}, {kind}, {eps!r}, {_c_str(modes)}}}" for n, kind, eps, modes in d["cases"])
    return f"""/* GENERATED by squeal_model.fmu.sources: the wheel FMU's data, numbers only. */
#include "sq_fmu_data.h"

static const int NUMBER[] = {{{", ".join(str(int(x)) for x in d["numbers"])}}};
static const char *const NAMES[] = {{{", ".join(_c_str(s) for s in d["names"])}}};
static const double F[] = {{{_c_doubles(d["f"])}}};
static const double ZETA[] = {{{_c_doubles(d["zeta"])}}};
static const double M[] = {{{_c_doubles(d["m"])}}};
static const double PHI[] = {{{_c_doubles(d["phi"])}}};
static const sq_kalker KALKER = {{{{{ng}}}, {{{g}}}, {{{_c_doubles(kal[0][1])}}}, {{{c22}}}, {{{c11}}}, {{{c23}}}}};
static const sq_case CASES[] = {{
    {cases}
}};
{table_c}{rails_c}{normal_c}const sq_wheel_data sq_fmu_wheel_data = {{{len(d["numbers"])}, NUMBER, NAMES, F, ZETA, M, PHI,
    &KALKER, {len(d["cases"])}, CASES, "built-in base", {table_ref}, {rails_ref}, {normal_ref}}};
"""


def glue_header(model: Model, tok: str) -> str:
    """sq_fmu_glue.h: the token and the identifier (the only generated part of the glue)."""
    return f"""/* GENERATED by squeal_model.fmu.sources: the build's token and model identifier. */
#ifndef SQ_FMU_GLUE_H
#define SQ_FMU_GLUE_H
#include "sq_model.h"
#define SQ_FMU_TOKEN {_c_str(tok)}
#define SQ_FMU_IDENTIFIER {_c_str(model.identifier)}
const sq_model_ops *sq_fmu_ops(void);
#endif
"""


def started(model: Model, base=None) -> Model:
    """The variable table with the start values of the FMU built with ``base``: for the wheel, a
    base whose file gives the wheel's geometry (physics/geometry.py) starts ``wheel_radius``,
    ``wheel_mass`` and ``hub_radius`` at its values (the C core's start values and the
    modelDescription's alike); a base without geometry keeps the table's."""
    if model.c_prefix != WHEEL.c_prefix or base is None:
        return model
    from ..bases import load_base
    base = load_base(base) if isinstance(base, (str, os.PathLike)) else base
    geo = base.geometry.parameters()
    if not geo:
        return model
    variables = tuple(replace(v, start=geo[v.name]) if v.name in geo else v for v in model.variables)
    return replace(model, variables=variables)


def declared(model: Model, base=None) -> Model:
    """The variable table as the FMU built with ``base`` declares it (modelDescription.xml and
    the pythonfmu slave's table): for the wheel, ``contact_position``'s min/max are the range of
    the built-in base's phi table ([0, 0] for a base without one), the positions that FMU
    accepts; the core checks the table's [-1, 1] m and the base's own range, so a
    ``modal_base_file`` with a table of its own takes that table's range."""
    if model.c_prefix != WHEEL.c_prefix:
        return model
    from .cosim import wheel_data
    pos = wheel_data(base)["pos"]
    lo, hi = (0.0, 0.0) if pos is None else (float(pos[0]), float(pos[-1]))
    model = started(model, base)
    variables = tuple(replace(v, min=lo, max=hi) if v.name == "contact_position" else v for v in model.variables)
    return replace(model, variables=variables)


def tracks_json(tracks=()) -> str:
    """documentation/tracks.json of a wheel FMU: the tracks its parameter ``track`` names, each with its
    blocks' count and feedthrough, laterally and (the coupled normal contact's) vertically
    (physics/wheel_model.carried_tracks)."""
    from ..physics.wheel_model import carried_tracks
    return json.dumps({"rigid": "the paper's rigid rail (the default)",
                       "tracks": [{"name": n, "label": r.label, "blocks": r.n_blocks, "feedthrough_m_per_N_s": r.d,
                                   "vertical_blocks": v.n_blocks, "vertical_feedthrough_m_per_N_s": v.d}
                                  for n, r, v in carried_tracks(tracks)]}, indent=1)


def sources(model: Model, base=None, tracks=()) -> dict:
    """{file name: text} of everything the binaries of ``model`` are compiled from (flat: the
    core's headers and the model's list, the native wrappers and glue, the generated files),
    plus ``table.json`` and, for the wheel, the pythonfmu slave ``slave.py``. Without the token
    header (it is the hash of these)."""
    try:
        listed = model_sources(core_dir(), LISTS[model.c_prefix])
    except ValueError as exc:
        raise ValidationError([str(exc)], "FMU build") from None
    core = core_dir()
    files = {p.name: p.read_text() for p in sorted(core.rglob("*.h"))}   # flat: the file names are unique
    files.update({Path(name).name: (core / name).read_text() for name in listed})
    native = native_dir()
    keep = {f for files in WRAPPERS.values() for f in files} | {GLUE[model.c_prefix]}
    files.update({p.name: p.read_text() for p in sorted(native.iterdir())
                  if p.suffix == ".h" or (p.suffix == ".c" and p.name in keep)})
    files[f"{model.c_prefix}_vars.h"] = c_header(started(model, base))
    files["table.json"] = table_json(declared(model, base))
    if model.c_prefix == WHEEL.c_prefix:
        files[DATA_C] = _data_c(base, tracks)
        files["slave.py"] = _slave_source().read_text()
    return files


def token(files: dict) -> str:
    """{uuid-shaped hash} of everything compiled into (or shipped with) the FMU."""
    h = hashlib.sha256()
    for name in sorted(files):
        h.update(name.encode() + b"\0" + files[name].encode() + b"\0")
    x = h.hexdigest()
    return f"{{{x[:8]}-{x[8:12]}-{x[12:16]}-{x[16:20]}-{x[20:32]}}}"


def compile_units(model: Model, wrapper: str) -> list:
    """The .c files of one binary of ``model``: its core list, its glue, its data (wheel), and
    the wrapper (fmi2, fmi3 or capi)."""
    units = [Path(n).name for n in model_sources(core_dir(), LISTS[model.c_prefix])] + [GLUE[model.c_prefix]]
    if model.c_prefix == WHEEL.c_prefix:
        units.append(DATA_C)
    return units + WRAPPERS[wrapper]


def source_tree(model: Model, files: dict, wrapper: str) -> dict:
    """{path in the FMU: text} of its ``sources/`` folder: every header, the .c files of the
    ``wrapper`` binary, the build description (FMI 3.0) and the README."""
    units = compile_units(model, wrapper)
    out = {f"sources/{n}": t for n, t in sorted(files.items()) if n.endswith(".h") or n in units}
    if wrapper == "fmi3":
        out["sources/buildDescription.xml"] = build_description(model, units)
    out["sources/README.md"] = _readme(model, units, wrapper)
    return out


def build_description(model: Model, units: list) -> str:
    """sources/buildDescription.xml (FMI 3.0 build description): one configuration, one flat set."""
    root = Element("fmiBuildDescription", {"fmiVersion": "3.0"})
    bc = SubElement(root, "BuildConfiguration", {
        "modelIdentifier": model.identifier,
        "description": "Every platform with a C11 compiler with GCC extensions (gcc, clang)"})
    fs = SubElement(bc, "SourceFileSet", {"language": C_STANDARD, "compilerOptions": " ".join(SOURCE_FLAGS)})
    for n in units:
        SubElement(fs, "SourceFile", {"name": n})
    SubElement(fs, "IncludeDirectory", {"name": "."})
    SubElement(bc, "Library", {"name": "m", "external": "true", "description": "the C maths library (libm; part of the C runtime "
                                                          "elsewhere)"})
    indent(root, "  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="unicode") + "\n"


def _readme(model: Model, units: list, wrapper: str) -> str:
    fmi = "FMI 3.0" if wrapper == "fmi3" else "FMI 2.0"
    where = "sources/buildDescription.xml" if wrapper == "fmi3" else "the <SourceFiles> of modelDescription.xml"
    flags = " ".join(SOURCE_FLAGS)
    return f"""# Sources of {model.identifier} ({fmi} co-simulation)

Plain C: the squeal_model C core, the {fmi} wrapper and the model's glue, plus three generated
files holding data only (`{model.c_prefix}_vars.h`: the variable table; `sq_fmu_glue.h`: the
token of this build{"; `sq_fmu_data.c`: the built-in modal base, Kalker's table and the cases" if model.c_prefix == WHEEL.c_prefix else ""}).
One binary is all the `.c` files listed in {where}, this folder the only include directory
(plus the FMI {fmi[4:]} headers of the host), linked with the C maths library:

    cc -shared -fPIC -O2 {flags} -I. -I<fmi-headers> {" ".join(units)} -o {model.identifier}.so -lm

Keep `{flags}`: `-ffp-contract=off` forbids fused multiply-add (FMA) contraction, which
changes the rounding on CPUs with FMA (aarch64 always; x86-64 built for it), and the shipped
binaries and the library are compiled with it: with it, a binary built here gives the shipped
binaries' numbers bit for bit. `-std=gnu11`: the core's fixed-lane sums use GCC vector
extensions (gcc or clang). {"FMI 3.0's build description states these flags as compilerOptions; " if wrapper == "fmi3" else "FMI 2.0's <SourceFiles> cannot state compiler options: this file does. "}fmpy's `fmpy.build.build_platform_binary` does not pass them on: on x86-64
(no FMA in the base instruction set) its binaries equal the shipped ones all the same; on aarch64
pass them, e.g. `cmake_options={{"CMAKE_C_FLAGS": "{flags}"}}`.
"""
