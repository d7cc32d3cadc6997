"""Build of the compiled kernel (squeal_model._kernel): the Cython holder of the C
co-simulation core in squeal_model/core/, compiled together with the core's sources.

The variable table (squeal_model/variables.py, standard library only) is loaded by path and
generates the core's variable header before compiling, so the table is written once; the core's
files come from the one list of sources (squeal_model/core/sources.txt, read by
squeal_model/c_sources.py, loaded by path too), the list the FMU build reads.
"""
import importlib.util
import os
import sys
from pathlib import Path

from Cython.Build import cythonize
from setuptools import Extension, setup

HERE = Path(__file__).resolve().parent
CORE = HERE / "squeal_model" / "core"
GEN = HERE / "build" / "sq_generated"



def _load(name, file):
    spec = importlib.util.spec_from_file_location(name, HERE / "squeal_model" / file)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses resolve annotations through sys.modules
    spec.loader.exec_module(module)
    return module


variables = _load("_sq_variables", "variables.py")
c_sources = _load("_sq_c_sources", "c_sources.py")
GEN.mkdir(parents=True, exist_ok=True)
for model in variables.MODELS.values():
    target = GEN / f"{model.c_prefix}_vars.h"
    text = variables.c_header(model)
    if not target.exists() or target.read_text() != text:
        target.write_text(text)

# The core's flags: no FMA contraction, so the library and every FMU binary round alike.
CFLAGS = ["-O3", "-fno-math-errno", "-ffp-contract=off"]
try:
    core_files = c_sources.model_sources(CORE, "kernel")
except ValueError as exc:
    sys.exit(f"squeal_model build: {exc}")
sources = ["squeal_model/_kernel.pyx"] + [os.path.relpath(CORE / name, HERE) for name in core_files]

extensions = [
    Extension(
        "squeal_model._kernel",
        sources,
        include_dirs=[str(d) for d in c_sources.include_dirs(CORE)] + [str(GEN)],
        extra_compile_args=CFLAGS,
        depends=[os.path.relpath(p, HERE) for p in CORE.rglob("*.h")] + [os.path.relpath(CORE / c_sources.MANIFEST, HERE)],
    )
]

setup(ext_modules=cythonize(extensions, language_level=3,
                            compiler_directives={"boundscheck": False, "wraparound": False,
                                                 "cdivision": True, "initializedcheck": False}))
