"""Optional pieces of the package, named before the work starts.

The main job (``reproduce``) and the library need only the declared dependencies. A few
commands use a package that a plain ``pip install squeal_model`` does not bring (a second
co-simulation master, a Dask cluster, Parquet tables); :func:`require_module` checks for it
when the options are read, so a missing piece is a ``ValidationError`` naming the option,
the package and the install line, never an ImportError after minutes of work.
"""
from __future__ import annotations

import importlib.util

from .parameters import ValidationError

__all__ = ["OPTIONAL", "have_module", "require_module"]

# module -> (pip requirement, extra of this package that brings it)
OPTIONAL = {
    "libcosimpy": ("libcosimpy", "cosim"),
    "ecospy": ("ecospy", "cosim"),
    "distributed": ("dask[distributed]", "cluster"),
    "pyarrow": ("pyarrow", "parquet"),
}


def have_module(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def require_module(module: str, option: str, context: str = "options") -> None:
    """Raise ValidationError when ``module`` (needed by ``option``) is not installed."""
    if have_module(module):
        return
    req, extra = OPTIONAL.get(module, (module, None))
    how = f"pip install '{req}'" + (f" (or pip install 'squeal_model[{extra}]')" if extra else "")
    raise ValidationError([f"{option} needs the Python package {module}, which is not installed: {how}"], context)
