"""Which modal base a ``--base`` argument names: one resolver for every command.

    None          -> the shipped calibrated reconstruction (``default_base()``, the default)
    "fe-generic"  -> the finite-element base of the shipped generic wheel (``wheel.generic_base()``)
    a file path   -> that modal-base CSV (``ModalBase.from_csv``; a file with ``phi@Y`` tread columns,
                     as ``wheel --out`` writes, is read at its ``phi`` column if the reader refuses them)
"""
from __future__ import annotations

__all__ = ["load_base", "NAMED_BASES"]

NAMED_BASES = ("fe-generic",)


def load_base(spec=None):
    """The ModalBase that ``spec`` names (see the module docstring)."""
    from .modal import ModalBase, default_base
    from .parameters import ValidationError
    if spec is None:
        return default_base()
    if str(spec) == "fe-generic":
        from .wheel.generic_base import generic_base
        return generic_base()
    try:
        return ModalBase.from_csv(spec)
    except ValidationError as exc:
        if not any("unknown column" in p and "phi@" in p for p in exc.problems):
            raise
        from .wheel.base_csv import read_base_csv
        return read_base_csv(spec)[0]
