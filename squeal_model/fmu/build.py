"""Builds every FMU of the wheel model from the one C core and the one variable table.

    dist/CurveSquealWheel.fmu         FMI 2.0 co-simulation, native: binaries/linux64 (gcc) and
                                      binaries/win64 (x86_64-w64-mingw32-gcc, when installed),
                                      sources/ with <SourceFiles> in the modelDescription
    dist/CurveSquealWheel_fmi3.fmu    FMI 3.0 co-simulation, native: x86_64-linux, x86_64-windows,
                                      aarch64-linux (aarch64-linux-gnu-gcc, when installed),
                                      sources/ with sources/buildDescription.xml
    dist/CurveSquealWheel_python.fmu  FMI 2.0 through pythonfmu: the thin slave
                                      (fmu_src/CurveSquealWheel.py) over the same core, loaded
                                      with ctypes from the FMU's resources (linux64)
    dist/CurvingBogie.fmu             FMI 2.0, native: the vehicle side of a curve negotiation
                                      (core/sq_curving.h), linux64 and win64, sources/

The build writes the files of ``sources.sources`` (plain C from the package, three
generated files holding only data: the variable header, the wheel's built-in base, Kalker's
table and cases, the token) into one flat folder, compiles each binary from its list
(``sources.compile_units``: the core's list in ``core/sources.txt``, the glue, the FMI
wrapper) with the FMI 2.0 / 3.0 headers of the installed fmpy package (``fmpy/c-code``), writes
the modelDescription.xml files (``description.py``) and zips. The binaries need only the C
runtime. Everything it reads is package data, so an installed package (wheel or ``pip install
.``) builds the FMUs as well as a source checkout. The GUID / instantiation token is a hash of
everything compiled in: two different builds never share it.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from importlib import resources
from pathlib import Path

from dataclasses import replace

from . import sources as fmu_sources
from ..parameters import ValidationError
from ..variables import CURVING, WHEEL

__all__ = ["build_fmu", "build_all", "default_fmu_path", "default_dist", "is_stale", "SLAVE_NAME", "FMU_KINDS",
           "fmu_token"]

SLAVE_NAME = WHEEL.identifier
FMU_KINDS = ("fmi2", "fmi3", "python", "bogie")
FILE_NAMES = {"fmi2": f"{SLAVE_NAME}.fmu", "fmi3": f"{SLAVE_NAME}_fmi3.fmu", "python": f"{SLAVE_NAME}_python.fmu",
              "bogie": f"{CURVING.identifier}.fmu"}
CFLAGS = [*fmu_sources.SOURCE_FLAGS, "-O3", "-fvisibility=hidden", "-Wall", "-Wno-psabi"]
fmu_token = fmu_sources.token
MINGW = "x86_64-w64-mingw32-gcc"
AARCH64 = "aarch64-linux-gnu-gcc"
_ELF = ["-fPIC", "-shared", "-static-libgcc", "-Wl,-Bsymbolic"]
PLATFORMS = {  # platform: (compiler, fmi2 dir, fmi3 dir, suffix, extra flags); FMI 2.0 names no ARM platform
    "linux64": ("gcc", "linux64", "x86_64-linux", ".so", _ELF),
    "win64": (MINGW, "win64", "x86_64-windows", ".dll", ["-shared", "-static", "-static-libgcc"]),
    "aarch64-linux": (AARCH64, None, "aarch64-linux", ".so", _ELF),
}
CROSS = {"win64": ("gcc-mingw-w64-x86-64", "binaries/win64, binaries/x86_64-windows"),
         "aarch64-linux": ("gcc-aarch64-linux-gnu", "the FMI 3.0 FMU's binaries/aarch64-linux")}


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


# -- compiling ------------------------------------------------------------------------------

def _compile(platform: str, model, src: Path, out_dir: Path, quiet: bool, cflags=(), wrappers=("fmi2",)) -> dict:
    """The binaries ``wrappers`` (fmi2, fmi3, capi: the core library of the pythonfmu slave)
    for one platform from the flat source folder ``src``, each from its list
    (fmu_sources.compile_units). Every unit is compiled once into an object (the binaries share
    all but their wrapper), as many at a time as the machine has cores, and each binary is linked
    from its objects: the same code as one compiler call per binary (gcc compiles each unit on its
    own either way), in about a third of the time."""
    cc, d2, d3, suffix, extra = PLATFORMS[platform]
    inc = ["-I", str(src), "-I", str(_fmi_headers())]
    names = {"fmi2": "fmi2", "fmi3": "fmi3", "capi": "sqcore"}
    jobs = {w: out_dir / platform / f"{names[w]}{suffix}" for w in wrappers}
    objs = out_dir / platform / "obj"
    objs.mkdir(parents=True, exist_ok=True)
    lists = {key: fmu_sources.compile_units(model, key) for key in jobs}
    units = list(dict.fromkeys(u for us in lists.values() for u in us))
    obj = {u: objs / (Path(u).stem + ".o") for u in units}
    flags = [*CFLAGS, *cflags, *extra]

    def run(cmd, what):
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if p.returncode != 0:
            raise ValidationError([f"compiling {what} for {platform} with {cc} failed:\n{p.stdout}"], "FMU build")
        if p.stdout.strip() and not quiet:
            print(p.stdout, file=sys.stderr)

    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 1)) as pool:   # threads waiting on compilers
        for f in [pool.submit(run, [cc, *flags, *inc, "-c", str(src / u), "-o", str(obj[u])], u) for u in units]:
            f.result()
        for f in [pool.submit(run, [cc, *flags, *[str(obj[u]) for u in lists[key]], "-o", str(target), "-lm"],
                              f"the {key} binary") for key, target in jobs.items()]:
            f.result()
    return jobs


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
    return not fmu.exists() or _fmu_token_of(fmu) != fmu_token(fmu_sources.sources(model, base))


NAME_PATTERN = r"[A-Za-z_][A-Za-z0-9_]{0,63}"


def file_names(name: str | None = None) -> dict:
    """{kind: file name} of the FMUs; ``name`` (a wheel FMU's own model identifier): the wheel FMUs'."""
    if not name:
        return dict(FILE_NAMES)
    return {**FILE_NAMES, "fmi2": f"{name}.fmu", "fmi3": f"{name}_fmi3.fmu"}


def wheel_identifier(stem: str) -> str:
    """A wheel FMU's own model identifier for a base named ``stem``: ``Wheel_<stem>`` in identifier
    characters (``curve --base`` and ``reproduce --base`` build theirs with it)."""
    import re
    return "Wheel_" + re.sub(r"[^A-Za-z0-9_]", "_", stem)[:56]


def name_problems(name, kinds=FMU_KINDS) -> list:
    """The problems of a wheel FMU's own model identifier ``name`` (None: the default)."""
    import re
    if name is None:
        return []
    p = []
    if not isinstance(name, str) or not re.fullmatch(NAME_PATTERN, name):
        p.append(f"name = {name!r} is not a model identifier: a letter or '_', then letters, digits or '_', "
                 "at most 64 characters (it names the binaries and the C-visible model)")
    elif name in (CURVING.identifier,):
        p.append(f"name = {name!r} is the bogie FMU's identifier; choose another")
    if "python" in kinds:
        p.append("name: the pythonfmu FMU keeps its identifier (pythonfmu names it after its slave class): "
                 "build the named wheel with --kind fmi2 fmi3")
    return p


def build_all(dest=None, base=None, quiet: bool = False, kinds=FMU_KINDS, platforms=None, cflags=(),
              name: str | None = None, tracks=()) -> dict:
    """Build the FMUs ``kinds`` into the folder ``dest`` (default :func:`default_dist`); with
    ``base`` (a ModalBase or a CSV path) that base and its cases are the built-in ones.
    ``platforms``: subset of linux64, win64, aarch64-linux (default: those with a compiler here;
    aarch64-linux: the FMI 3.0 FMU only); ``cflags``: extra compiler flags of the linux64
    binaries (the tests build sanitized binaries with them). Every native FMU carries its
    ``sources/`` (fmu_sources.source_tree). ``name``: the wheel FMUs' own model identifier (their
    binaries, modelIdentifier, file names ``<name>.fmu`` and ``<name>_fmi3.fmu``, a GUID of their
    own), so that two different wheels load in one host. ``tracks``: track files (JSON) the wheel FMUs
    carry besides the presets, named by their stems (physics/wheel_model.file_tracks; their parameter
    ``track``, listed in documentation/tracks.json). Returns {kind: path}. win64 binaries need
    Debian's gcc-mingw-w64-x86-64, aarch64-linux ones gcc-aarch64-linux-gnu."""
    if isinstance(base, (str, os.PathLike)):
        from ..bases import load_base
        base = load_base(base)
    bad = [k for k in kinds if k not in FMU_KINDS]
    if bad:
        raise ValidationError([f"kind = {k!r} is not one of {', '.join(FMU_KINDS)}" for k in bad], "FMU build")
    bad = name_problems(name, kinds)
    if bad:
        raise ValidationError(bad, "FMU build")
    names = file_names(name)
    from ..physics.wheel_model import file_tracks
    tracks = file_tracks(tracks)   # fitted once, for every wheel FMU of the build
    dest = Path(dest) if dest else default_dist()
    if platforms is None:
        platforms = [pf for pf in PLATFORMS if _have(PLATFORMS[pf][0])]
        if not quiet:
            for pf, (package, what) in CROSS.items():
                if pf not in platforms:
                    print(f"note: {PLATFORMS[pf][0]} not found (Debian package {package}): no {what}", file=sys.stderr)
    bad = [pf for pf in platforms if pf not in PLATFORMS]
    if bad:
        raise ValidationError([f"platform = {pf!r} is not one of {', '.join(PLATFORMS)}" for pf in bad], "FMU build")
    if not _have("gcc"):
        raise ValidationError(["gcc is not installed: building the native FMU needs a C compiler"], "FMU build")
    from .description import model_description_fmi2, model_description_fmi3
    out = {}
    wheel = replace(WHEEL, identifier=name) if name else WHEEL
    for model in (wheel, CURVING):
        mine = [k for k in kinds if (k == "bogie") == (model is CURVING)]
        if not mine:
            continue
        files = fmu_sources.sources(model, base, tracks if model is not CURVING else ())
        token = fmu_token(files)
        files[fmu_sources.GLUE_H] = fmu_sources.glue_header(model, token)
        with tempfile.TemporaryDirectory(prefix="squeal_fmu_build_") as tmp:
            src = Path(tmp) / "src"
            for name, text in files.items():
                (src / name).parent.mkdir(parents=True, exist_ok=True)
                (src / name).write_text(text)
            fmi3 = "fmi3" in mine
            bins = {}
            for pf in platforms:
                cc, d2, d3 = PLATFORMS[pf][:3]
                wrappers = [w for w, ok in (("fmi2", d2 and ("fmi2" in mine or "bogie" in mine)), ("fmi3", d3 and fmi3),
                                            ("capi", "python" in mine and pf == "linux64")) if ok]
                if wrappers:
                    bins[pf] = _compile(pf, model, src, Path(tmp) / "bin", quiet, cflags if pf == "linux64" else (),
                                        wrappers)
            ident = model.identifier
            doc = {"documentation/variables.json": files["table.json"]}
            if base is not None and model is not CURVING:   # the wheel it carries, as a file (geometry, provenance)
                doc["documentation/modal_base.csv"] = base.to_csv_text()
            if model is not CURVING:   # the tracks its parameter track names
                doc["documentation/tracks.json"] = fmu_sources.tracks_json(tracks)
            for kind in ("fmi2", "bogie"):
                if kind in mine:
                    units = fmu_sources.compile_units(model, "fmi2")
                    members = {"modelDescription.xml": model_description_fmi2(fmu_sources.declared(model, base), token,
                                                                              units), **doc,
                               **fmu_sources.source_tree(model, files, "fmi2")}
                    for pf in bins:
                        if "fmi2" in bins[pf]:
                            members[f"binaries/{PLATFORMS[pf][1]}/{ident}{PLATFORMS[pf][3]}"] = bins[pf]["fmi2"]
                    out[kind] = _zip(dest / names[kind], members)
            if fmi3:
                members = {"modelDescription.xml": model_description_fmi3(fmu_sources.declared(model, base), token),
                           **doc,
                           **fmu_sources.source_tree(model, files, "fmi3")}
                for pf in bins:
                    if "fmi3" in bins[pf]:
                        members[f"binaries/{PLATFORMS[pf][2]}/{ident}{PLATFORMS[pf][3]}"] = bins[pf]["fmi3"]
                out["fmi3"] = _zip(dest / names["fmi3"], members)
            if "python" in mine and "linux64" in platforms:
                out["python"] = _build_python(dest, Path(tmp), files, token, bins["linux64"]["capi"], doc)
    if not quiet:
        for k, p in out.items():
            print(f"built {p}", file=sys.stderr)
    return out


def python_guid(token: str) -> str:
    """The pythonfmu FMU's GUID: derived from the build token (the core library's, which the slave
    checks), but not equal to the native FMI 2.0 FMU's, so that a tool caching FMUs by GUID keeps
    the two apart."""
    return fmu_token({"pythonfmu slave of": token})


def _build_python(dest: Path, tmp: Path, files: dict, token: str, capi: Path, doc=None) -> Path:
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
            if item.filename == "modelDescription.xml":   # a GUID of its own: another FMU than the native one
                import re
                data = re.sub(rb'guid="[^"]*"', f'guid="{python_guid(token)}"'.encode(), data, count=1)
            members[item.filename] = data
    for k, v in (doc or {}).items():   # the native FMUs' documentation (the table, the base, the tracks)
        members.setdefault(k, v)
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
    sp.add_argument("--kind", nargs="+", choices=FMU_KINDS, default=None,
                    help="which FMUs (default all; with --name: fmi2 fmi3)")
    sp.add_argument("--name", default=None, help="the wheel FMUs' own model identifier (binaries, file names "
                    "NAME.fmu and NAME_fmi3.fmu, a GUID of their own), so that two different wheels load in one host")
    sp.add_argument("--track", action="append", default=[], metavar="FILE.json",
                    help="a track file the wheel FMUs carry besides the presets (repeatable): their parameter track "
                         "names it by its stem (mid-span) or STEM@above_sleeper (docs/track.md)")
    sp.set_defaults(func=_cmd)


def _cmd(args):
    kinds = tuple(args.kind) if args.kind else (("fmi2", "fmi3") if args.name else FMU_KINDS)
    out = build_all(args.out, args.base, kinds=kinds, name=args.name, tracks=args.track)
    for p in out.values():
        print(p)
