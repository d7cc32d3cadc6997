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
from setuptools.command.build_ext import build_ext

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



class parallel_build_ext(build_ext):
    """setuptools compiles an extension's sources one after the other; the kernel's ~40 (the
    Cython module and the core) are independent, so they are compiled as many at a time as the
    machine has cores (the same compiler calls, the same objects; SQUEAL_BUILD_JOBS=1: serial)."""

    def build_extension(self, ext):
        compiler = self.compiler
        serial = compiler.compile
        jobs = int(os.environ.get("SQUEAL_BUILD_JOBS", "0") or 0) or (os.cpu_count() or 1)

        def compile_parallel(sources, output_dir=None, macros=None, include_dirs=None, debug=0,
                             extra_preargs=None, extra_postargs=None, depends=None):
            if jobs <= 1 or len(sources) <= 1:
                return serial(sources, output_dir, macros, include_dirs, debug, extra_preargs, extra_postargs, depends)
            from concurrent.futures import ThreadPoolExecutor
            with ThreadPoolExecutor(max_workers=jobs) as pool:   # threads waiting on compiler processes
                parts = [pool.submit(serial, [src], output_dir, macros, include_dirs, debug, extra_preargs,
                                     extra_postargs, depends) for src in sources]
                objects = [o for f in parts for o in f.result()]
            return objects

        compiler.compile = compile_parallel
        try:
            super().build_extension(ext)
        finally:
            compiler.compile = serial


setup(cmdclass={"build_ext": parallel_build_ext},
      ext_modules=cythonize(extensions, language_level=3,
                            compiler_directives={"boundscheck": False, "wraparound": False,
                                                 "cdivision": True, "initializedcheck": False}))
