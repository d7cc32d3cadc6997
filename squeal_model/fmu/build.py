"""Builds every FMU of the wheel model from the one C core and the one variable table.

    dist/CurveSquealWheel.fmu         FMI 2.0 co-simulation, native: binaries/linux64 (gcc) and
                                      binaries/win64 (x86_64-w64-mingw32-gcc, when installed)
    dist/CurveSquealWheel_fmi3.fmu    FMI 3.0 co-simulation, native: x86_64-linux, x86_64-windows
    dist/CurveSquealWheel_python.fmu  FMI 2.0 through pythonfmu: the thin slave
                                      (fmu_src/CurveSquealWheel.py) over the same core, loaded
                                      with ctypes from the FMU's resources (linux64)
    dist/CurvingBogie.fmu             FMI 2.0, native: the vehicle side of a curve negotiation
                                      (core/sq_curving.h), linux64 and win64

The build generates, from ``variables.py`` and the library, the core's variable header, the
FMU's data (the built-in base, Kalker's table, the Table 3 cases) as C source, and the
modelDescription.xml files (``fmu_description.py``); compiles the core's sources with the FMI
2.0 / 3.0 headers of the installed fmpy package (``fmpy/c-code``); and zips. The binaries
need only the C runtime. Everything it reads is package data, so an installed package (wheel
or ``pip install .``) builds the FMUs as well as a source checkout. The GUID / instantiation
token is a hash of everything compiled in: two different builds never share it.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from importlib import resources
from pathlib import Path

from ..parameters import ValidationError
from ..variables import CURVING, WHEEL, Model, c_header, table_json

__all__ = ["build_fmu", "build_all", "default_fmu_path", "default_dist", "is_stale", "SLAVE_NAME", "FMU_KINDS",
           "fmu_token"]

SLAVE_NAME = WHEEL.identifier
FMU_KINDS = ("fmi2", "fmi3", "python", "bogie")
FILE_NAMES = {"fmi2": f"{SLAVE_NAME}.fmu", "fmi3": f"{SLAVE_NAME}_fmi3.fmu", "python": f"{SLAVE_NAME}_python.fmu",
              "bogie": f"{CURVING.identifier}.fmu"}
# the core's sources of each model (the wheel's: all but the bogie's)
BOGIE_SOURCES = ("sq_bogie.c", "sq_curving.c")
MODEL_SOURCES = {WHEEL.identifier: lambda name: name not in BOGIE_SOURCES,
                 CURVING.identifier: lambda name: name in BOGIE_SOURCES + ("sq_var.c", "sq_model.c")}
CFLAGS = ["-std=gnu11", "-O3", "-fno-math-errno", "-ffp-contract=off", "-fvisibility=hidden", "-Wall", "-Wno-psabi"]
MINGW = "x86_64-w64-mingw32-gcc"
PLATFORMS = {  # platform: (compiler, fmi2 dir, fmi3 dir, suffix, extra flags)
    "linux64": ("gcc", "linux64", "x86_64-linux", ".so", ["-fPIC", "-shared", "-static-libgcc", "-Wl,-Bsymbolic"]),
    "win64": (MINGW, "win64", "x86_64-windows", ".dll", ["-shared", "-static", "-static-libgcc"]),
}


def _core_dir() -> Path:
    return Path(str(resources.files("squeal_model") / "core"))


def _native_dir() -> Path:
    return Path(str(resources.files("squeal_model.fmu_src") / "native"))


def _slave_source() -> Path:
    return Path(str(resources.files("squeal_model.fmu_src") / f"{SLAVE_NAME}.py"))


def _fmi_headers() -> Path:
    import fmpy
    d = Path(fmpy.__file__).parent / "c-code"
    if not (d / "fmi2Functions.h").exists() or not (d / "fmi3Functions.h").exists():
        raise ValidationError([f"the FMI headers are not in the installed fmpy package ({d})"], "FMU build")
    return d


def _checkout_root() -> Path | None:
    root = Path(__file__).resolve().parents[2]
    return root if (root / "pyproject.toml").exists() and (root / "fmu_src").is_dir() else None


def default_dist() -> Path:
    """dist/ of a source checkout; otherwise a user cache folder (never site-packages)."""
    root = _checkout_root()
    if root is not None:
        return root / "dist"
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(cache) / "squeal_model" / "fmu"


def default_fmu_path(kind: str = "fmi2") -> Path:
    return default_dist() / FILE_NAMES[kind]


# -- generated sources ----------------------------------------------------------------------

def _c_str(s: str) -> str:
    return json.dumps(s)


def _c_doubles(xs) -> str:
    return ", ".join(repr(float(x)) for x in xs)


def _glue_c(model: Model, base=None) -> str:
    from .cosim import wheel_data
    d = wheel_data(base)
    k = d["kalker"]
    kal = []
    for cs in (0, 1):
        gs, nus, c22 = k[cs]
        kal.append((gs, nus, c22))
    ng = ", ".join(str(len(kal[cs][0])) for cs in (0, 1))
    g = ", ".join("{" + _c_doubles(kal[cs][0]) + "}" for cs in (0, 1))
    c22 = ", ".join("{" + ", ".join("{" + _c_doubles(row) + "}" for row in kal[cs][2]) + "}" for cs in (0, 1))
    if d["pos"] is None:
        table_c, table_ref = "", "0, NULL, NULL"
    else:
        table_c = (f"static const double POS[] = {{{_c_doubles(d['pos'])}}};\n"
                   f"static const double TABLE[] = {{{_c_doubles(d['table'].ravel())}}};\n")
        table_ref = f"{len(d['pos'])}, POS, TABLE"
    cases = ",\n    ".join(f"{{{_c_str(n)}, {kind}, {eps!r}, {_c_str(modes)}}}" for n, kind, eps, modes in d["cases"])
    return f"""/* GENERATED by squeal_model.fmu.build: the FMU's data and its model operations. */
#include "sq_fmu_glue.h"
#include "sq_wheel.h"

static const int NUMBER[] = {{{", ".join(str(int(x)) for x in d["numbers"])}}};
static const char *const NAMES[] = {{{", ".join(_c_str(s) for s in d["names"])}}};
static const double F[] = {{{_c_doubles(d["f"])}}};
static const double ZETA[] = {{{_c_doubles(d["zeta"])}}};
static const double M[] = {{{_c_doubles(d["m"])}}};
static const double PHI[] = {{{_c_doubles(d["phi"])}}};
static const sq_kalker KALKER = {{{{{ng}}}, {{{g}}}, {{{_c_doubles(kal[0][1])}}}, {{{c22}}}}};
static const sq_case CASES[] = {{
    {cases}
}};
{table_c}static const sq_wheel_data DATA = {{{len(d["numbers"])}, NUMBER, NAMES, F, ZETA, M, PHI, &KALKER,
    {len(d["cases"])}, CASES, "built-in base", {table_ref}}};

static void *op_create(sq_log_fn log, void *env) {{ return sq_wheel_new(&DATA, log, env); }}
static void op_destroy(void *m) {{ sq_wheel_free(m); }}
static void *op_vars(void *m) {{ return sq_wheel_vars_of(m); }}
static void op_reset(void *m) {{ sq_wheel_reset(m); }}
static int op_init(void *m, double t0) {{ return sq_wheel_init(m, t0); }}
static int op_step(void *m, double t, double h) {{ return sq_wheel_step(m, t, h); }}
static size_t op_size(void *m) {{ return sq_wheel_state_size(m); }}
static int op_ser(void *m, unsigned char *b, size_t n) {{ return sq_wheel_serialize(m, b, n); }}
static int op_deser(void *m, const unsigned char *b, size_t n) {{ return sq_wheel_deserialize(m, b, n); }}
static double op_time(void *m) {{ return sq_wheel_time(m); }}

static const sq_model_ops OPS = {{{_c_str(model.identifier)}, SQ_WHEEL_VARS, SQ_WHEEL_N_VARS, op_create, op_destroy,
    op_vars, op_reset, op_init, op_step, op_size, op_ser, op_deser, op_time, NULL}};

const sq_model_ops *sq_fmu_ops(void) {{ return &OPS; }}
"""


def _glue_curving_c(model: Model) -> str:
    return f"""/* GENERATED by squeal_model.fmu.build: the CurvingBogie FMU's model operations. */
#include "sq_fmu_glue.h"
#include "sq_curving.h"

static void *op_create(sq_log_fn log, void *env) {{ return sq_curving_new(log, env); }}
static void op_destroy(void *m) {{ sq_curving_free(m); }}
static void *op_vars(void *m) {{ return sq_curving_vars_of(m); }}
static void op_reset(void *m) {{ sq_curving_reset(m); }}
static int op_init(void *m, double t0) {{ return sq_curving_init(m, t0); }}
static int op_step(void *m, double t, double h) {{ return sq_curving_step(m, t, h); }}
static size_t op_size(void *m) {{ return sq_curving_state_size(m); }}
static int op_ser(void *m, unsigned char *b, size_t n) {{ return sq_curving_serialize(m, b, n); }}
static int op_deser(void *m, const unsigned char *b, size_t n) {{ return sq_curving_deserialize(m, b, n); }}
static double op_time(void *m) {{ return sq_curving_time(m); }}
static void op_init_outputs(void *m) {{ sq_curving_init_outputs(m); }}

static const sq_model_ops OPS = {{{_c_str(model.identifier)}, SQ_CURVING_VARS, SQ_CURVING_N_VARS, op_create, op_destroy,
    op_vars, op_reset, op_init, op_step, op_size, op_ser, op_deser, op_time, op_init_outputs}};

const sq_model_ops *sq_fmu_ops(void) {{ return &OPS; }}
"""


def _glue_h(token: str) -> str:
    return f"""/* GENERATED by squeal_model.fmu.build. */
#ifndef SQ_FMU_GLUE_H
#define SQ_FMU_GLUE_H
#include "sq_model.h"
#define SQ_FMU_TOKEN {_c_str(token)}
const sq_model_ops *sq_fmu_ops(void);
#endif
"""


def _sources(model: Model, base=None) -> dict:
    """Every file the binaries of ``model`` are compiled from, by name (generated ones included)."""
    keep = MODEL_SOURCES[model.identifier]
    files = {f"core/{p.name}": p.read_text() for p in sorted(_core_dir().iterdir())
             if p.suffix == ".h" or (p.suffix == ".c" and keep(p.name))}
    files.update({f"native/{p.name}": p.read_text() for p in sorted(_native_dir().iterdir())
                  if p.suffix in (".c", ".h")})
    files[f"gen/{model.c_prefix}_vars.h"] = c_header(model)
    files["table.json"] = table_json(model)
    if model is WHEEL:
        files["gen/sq_fmu_glue.c"] = _glue_c(model, base)
        files["slave.py"] = _slave_source().read_text()
    else:
        files["gen/sq_fmu_glue.c"] = _glue_curving_c(model)
    return files


def fmu_token(files: dict) -> str:
    """{uuid-shaped hash} of everything compiled into (or shipped with) the FMU."""
    h = hashlib.sha256()
    for name in sorted(files):
        h.update(name.encode() + b"\0" + files[name].encode() + b"\0")
    x = h.hexdigest()
    return f"{{{x[:8]}-{x[8:12]}-{x[12:16]}-{x[16:20]}-{x[20:32]}}}"


# -- compiling ------------------------------------------------------------------------------

def _compile(platform: str, src: Path, out_dir: Path, quiet: bool, cflags=(), fmi3=True, capi=True) -> dict:
    """The binaries for one platform: fmi2, fmi3 and the core library of the pythonfmu slave."""
    cc, d2, d3, suffix, extra = PLATFORMS[platform]
    inc = ["-I", str(src / "core"), "-I", str(src / "gen"), "-I", str(src / "native"), "-I", str(_fmi_headers())]
    core = [str(p) for p in sorted((src / "core").glob("*.c"))] + [str(src / "gen" / "sq_fmu_glue.c")]
    jobs = {"fmi2": (out_dir / platform / f"fmi2{suffix}", [str(src / "native" / "fmi2.c")])}
    if fmi3:
        jobs["fmi3"] = (out_dir / platform / f"fmi3{suffix}", [str(src / "native" / "fmi3.c")])
    if capi:
        jobs["capi"] = (out_dir / platform / f"sqcore{suffix}", [str(src / "native" / "sq_capi.c")])
    (out_dir / platform).mkdir(parents=True, exist_ok=True)
    procs = {}
    for key, (target, wrapper) in jobs.items():
        cmd = [cc, *CFLAGS, *cflags, *extra, *inc, *core, *wrapper, "-o", str(target), "-lm"]
        procs[key] = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for key, p in procs.items():
        log, _ = p.communicate()
        if p.returncode != 0:
            raise ValidationError([f"compiling the {key} binary for {platform} with {cc} failed:\n{log}"], "FMU build")
        if log.strip() and not quiet:
            print(log, file=sys.stderr)
    return {k: v[0] for k, v in jobs.items()}


def _have(cc: str) -> bool:
    return shutil.which(cc) is not None


def _zip(path: Path, members: dict) -> Path:
    """Write members {arcname: bytes or Path} atomically into path."""
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(f".{path.name}.{os.getpid()}.part")
    with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            if isinstance(data, Path):
                z.write(data, name)
            else:
                z.writestr(name, data)
    os.replace(part, path)  # a reader never sees a half-written FMU
    return path


def _fmu_token_of(path: Path) -> str | None:
    try:
        with zipfile.ZipFile(path) as z:
            text = z.read("modelDescription.xml").decode("utf-8")
    except (OSError, KeyError, zipfile.BadZipFile):
        return None
    import re
    m = re.search(r'(?:guid|instantiationToken)="([^"]+)"', text)
    return m.group(1) if m else None


def is_stale(fmu: Path | None = None, kind: str = "fmi2", base=None) -> bool:
    """True when the FMU is missing or was not built from the current sources and data."""
    fmu = Path(fmu or default_fmu_path(kind))
    model = CURVING if kind == "bogie" else WHEEL
    return not fmu.exists() or _fmu_token_of(fmu) != fmu_token(_sources(model, base))


def build_all(dest=None, base=None, quiet: bool = False, kinds=FMU_KINDS, platforms=None, cflags=()) -> dict:
    """Build the FMUs ``kinds`` into the folder ``dest`` (default :func:`default_dist`); with
    ``base`` (a ModalBase or a CSV path) that base and its cases are the built-in ones.
    ``platforms``: subset of linux64, win64 (default: those with a compiler here); ``cflags``:
    extra compiler flags (the tests build sanitized binaries with them).
    Returns {kind: path}. win64 binaries need Debian's gcc-mingw-w64-x86-64."""
    if isinstance(base, (str, os.PathLike)):
        from ..bases import load_base
        base = load_base(base)
    bad = [k for k in kinds if k not in FMU_KINDS]
    if bad:
        raise ValidationError([f"kind = {k!r} is not one of {', '.join(FMU_KINDS)}" for k in bad], "FMU build")
    dest = Path(dest) if dest else default_dist()
    if platforms is None:
        platforms = ["linux64"] + (["win64"] if _have(MINGW) else [])
    if not _have("gcc"):
        raise ValidationError(["gcc is not installed: building the native FMU needs a C compiler"], "FMU build")
    if "win64" not in platforms and not quiet:
        print(f"note: {MINGW} not found; the FMUs get linux64 binaries only", file=sys.stderr)
    from .description import model_description_fmi2, model_description_fmi3
    out = {}
    for model in (WHEEL, CURVING):
        mine = [k for k in kinds if (k == "bogie") == (model is CURVING)]
        if not mine:
            continue
        files = _sources(model, base)
        token = fmu_token(files)
        files["gen/sq_fmu_glue.h"] = _glue_h(token)
        with tempfile.TemporaryDirectory(prefix="squeal_fmu_build_") as tmp:
            src = Path(tmp) / "src"
            for name, text in files.items():
                (src / name).parent.mkdir(parents=True, exist_ok=True)
                (src / name).write_text(text)
            fmi3 = "fmi3" in mine
            bins = {pf: _compile(pf, src, Path(tmp) / "bin", quiet, cflags if pf == "linux64" else (), fmi3=fmi3,
                                 capi="python" in mine and pf == "linux64") for pf in platforms}
            ident = model.identifier
            doc = {"documentation/variables.json": files["table.json"]}
            for kind in ("fmi2", "bogie"):
                if kind in mine:
                    members = {"modelDescription.xml": model_description_fmi2(model, token), **doc}
                    for pf in platforms:
                        members[f"binaries/{PLATFORMS[pf][1]}/{ident}{PLATFORMS[pf][3]}"] = bins[pf]["fmi2"]
                    out[kind] = _zip(dest / FILE_NAMES[kind], members)
            if fmi3:
                members = {"modelDescription.xml": model_description_fmi3(model, token), **doc}
                for pf in platforms:
                    members[f"binaries/{PLATFORMS[pf][2]}/{ident}{PLATFORMS[pf][3]}"] = bins[pf]["fmi3"]
                out["fmi3"] = _zip(dest / FILE_NAMES["fmi3"], members)
            if "python" in mine and "linux64" in platforms:
                out["python"] = _build_python(dest, Path(tmp), files, token, bins["linux64"]["capi"])
    if not quiet:
        for k, p in out.items():
            print(f"built {p}", file=sys.stderr)
    return out


def _build_python(dest: Path, tmp: Path, files: dict, token: str, capi: Path) -> Path:
    """The pythonfmu FMU: slave module named after the build token (a second build in one
    process never reuses the first's module), the table and the core library in resources."""
    from pythonfmu import FmuBuilder
    stage = tmp / "python"
    stage.mkdir()
    module = f"{SLAVE_NAME}_{token[1:9]}"
    slave = stage / f"{module}.py"
    slave.write_text(files["slave.py"])
    (stage / "variables.json").write_text(files["table.json"])
    lib = stage / "sqcore_linux64.so"
    shutil.copy2(capi, lib)
    (stage / "token.txt").write_text(token)
    built = FmuBuilder.build_FMU(slave, dest=tmp / "python_out", project_files=[stage / "variables.json", lib,
                                                                               stage / "token.txt"],
                                 canGetAndSetFMUstate=True, canSerializeFMUstate=True)
    target = dest / FILE_NAMES["python"]
    members = {}
    with zipfile.ZipFile(built) as z:  # the linux64 wrapper only: the core library is built for linux64
        for item in z.infolist():
            if item.filename.startswith("binaries/") and not item.filename.startswith("binaries/linux64/"):
                continue
            data = z.read(item.filename)
            if item.filename == "modelDescription.xml":
                import re
                data = re.sub(rb'guid="[^"]*"', f'guid="{token}"'.encode(), data, count=1)
            members[item.filename] = data
    return _zip(target, members)


def build_fmu(dest=None, quiet: bool = False, kind: str = "fmi2", base=None) -> Path:
    """Build every FMU into ``dest`` (a folder; default dist/ or the user cache) and return the
    path of the one of ``kind`` (fmi2, fmi3 or python)."""
    if kind not in FMU_KINDS:
        raise ValidationError([f"kind = {kind!r} is not one of {', '.join(FMU_KINDS)}"], "FMU build")
    return build_all(dest, base, quiet)[kind]


def add_cli(sub):
    sp = sub.add_parser("build-fmu", help="build the native FMI 2.0 / 3.0 FMUs and the pythonfmu FMU")
    sp.add_argument("--out", default=None, help="output folder (default: dist/ in a checkout, else the user cache)")
    sp.add_argument("--base", metavar="CSV", help="bake this modal base (and its Table 3 cases) in as the built-in one")
    sp.add_argument("--kind", nargs="+", choices=FMU_KINDS, default=list(FMU_KINDS), help="which FMUs (default all)")
    sp.set_defaults(func=_cmd)


def _cmd(args):
    out = build_all(args.out, args.base, kinds=tuple(args.kind))
    for p in out.values():
        print(p)
