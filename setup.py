"""Build of the compiled kernel (squeal_model._kernel): the Cython holder of the C
co-simulation core in squeal_model/core/, compiled together with the core's sources.

The variable table (squeal_model/variables.py, standard library only) is loaded by path and
generates the core's variable header before compiling, so the table is written once.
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

spec = importlib.util.spec_from_file_location("_sq_variables", HERE / "squeal_model" / "variables.py")
variables = importlib.util.module_from_spec(spec)
sys.modules[spec.name] = variables  # dataclasses resolve annotations through sys.modules
spec.loader.exec_module(variables)
GEN.mkdir(parents=True, exist_ok=True)
for model in variables.MODELS.values():
    target = GEN / f"{model.c_prefix}_vars.h"
    text = variables.c_header(model)
    if not target.exists() or target.read_text() != text:
        target.write_text(text)

# The core's flags: no FMA contraction, so the library and every FMU binary round alike.
CFLAGS = ["-O3", "-fno-math-errno", "-ffp-contract=off"]
sources = ["squeal_model/_kernel.pyx"] + sorted(
    os.path.relpath(p, HERE) for p in CORE.glob("*.c") if p.name != "sq_curving.c")

extensions = [
    Extension(
        "squeal_model._kernel",
        sources,
        include_dirs=[str(CORE), str(GEN)],
        extra_compile_args=CFLAGS,
        depends=[os.path.relpath(p, HERE) for p in CORE.glob("*.h")],
    )
]

setup(ext_modules=cythonize(extensions, language_level=3,
                            compiler_directives={"boundscheck": False, "wraparound": False,
                                                 "cdivision": True, "initializedcheck": False}))
