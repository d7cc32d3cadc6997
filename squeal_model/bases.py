"""Which modal base a ``--base`` argument names: one resolver for every command.

    None          -> the shipped calibrated reconstruction (``default_base()``, the default)
    "fe-generic"  -> the finite-element base of the shipped generic wheel (``wheel.generic_base()``)
    a file path   -> that modal-base CSV (``ModalBase.from_csv``, with its ``phi@Y`` table if it has one)
"""
from __future__ import annotations

__all__ = ["load_base", "NAMED_BASES"]

NAMED_BASES = ("fe-generic",)


def load_base(spec=None):
    """The ModalBase that ``spec`` names (see the module docstring)."""
    from .physics.modal import ModalBase, default_base
    if spec is None:
        return default_base()
    if str(spec) == "fe-generic":
        from .wheel.generic_base import generic_base
        return generic_base()
    return ModalBase.from_csv(spec)
