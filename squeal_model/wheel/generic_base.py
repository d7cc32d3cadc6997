"""The generic wheel's FE modal base (``--base fe-generic``), shipped precomputed.

``data/fe_generic_base.csv`` is ``build_generic_base()`` written by ``write_base_csv``: the
shipped generic section (``generic.generic_profile``), steel (E 210 GPa, nu 0.3, rho 7800
kg/m^3), clamped bore, harmonics 0..10, modes up to 7 kHz, contact at the nominal rolling
circle (Y = 0) with beta = 0 (phi = the axial mode shape W), phi tabulated every 5 mm over
the tread, damping 1e-4 for every FE mode (Table 2's free damping), and the shipped base's
three rigid 10 Hz wheelset modes WS1-WS3 (xi = 0.8), and each mode's own radiation (the
``radiation_area_m2`` column, wheel/radiation.py, as ``wheel`` writes it). Regenerate it with
``python -m squeal_model.wheel.make_data`` (tests/test_wheel_generic.py checks that the
shipped file equals a fresh computation).
"""
from __future__ import annotations

from functools import lru_cache
from importlib import resources

__all__ = ["generic_base", "generic_wheel_base", "build_generic_base", "FE_GENERIC_FILE"]

FE_GENERIC_FILE = "fe_generic_base.csv"


def build_generic_base(**wheel_base_kw):
    """Compute the generic wheel's WheelBase from scratch (about 10 s, half of it the BEM)."""
    from .contact_point import wheel_base
    from .generic import generic_profile
    from .modes import wheel_modes
    from .radiation import mode_radiation
    from .settings import FESettings
    modes = wheel_modes(generic_profile(), settings=FESettings(max_harmonic=10, fmax=7000.0))
    wheel_base_kw.setdefault("radiation", mode_radiation(modes))
    return wheel_base(modes, **wheel_base_kw)


@lru_cache(maxsize=1)
def _shipped():
    from .base_csv import read_base_csv_text
    text = resources.files("squeal_model").joinpath("data/" + FE_GENERIC_FILE).read_text()
    return read_base_csv_text(text, FE_GENERIC_FILE)


def generic_base():
    """The generic wheel's FE ModalBase (phi at the nominal contact point Y = 0 and its phi@Y
    table every 5 mm across the tread: ``at_contact_position(y)``, or the contact_position of
    ``simulate`` / the FMU)."""
    return _shipped()[0]


def generic_wheel_base():
    """The generic wheel's WheelBase (the base with its table; ``.plot()`` draws phi(Y))."""
    from .contact_point import WheelBase
    base, _, _, comments = _shipped()
    return WheelBase(base, float(comments.get("contact_angle_rad", 0.0)), comments.get("source", FE_GENERIC_FILE))

