"""squeal_model.wheel: a wheel's modes from its cross-section (axisymmetric finite elements,
one circumferential harmonic at a time) and the modal base at the contact point.

What lives here, one module per concern (each states its equations):

- ``profile``       the cross-section polygon (r, z), its CSV, tread and mid-line geometry
- ``mesh``          gmsh / structured meshes of the section (scikit-fem meshes)
- ``assembly``      K(n), M of 3-D elasticity for harmonic n, quadratic elements (scikit-fem)
- ``solve``         shift-invert eigen-solution of one harmonic (scipy / ARPACK, SuperLU)
- ``classify``      families L/R/C, nodal circles, the paper's names (``0L2``)
- ``modes``         ``wheel_modes``: all harmonics -> ``WheelModes`` (arrays, ``.plot()``)
- ``contact_point`` phi at the tread point in the contact's tangential direction, the phi(Y)
                    table, ``wheel_base`` -> ``WheelBase`` (a ModalBase plus the table)
- ``base_csv``      ``write_base_csv`` / ``read_base_csv``: the modal-base CSV with ``phi@Y`` columns
- ``bem``           the axisymmetric boundary-element method of sound radiation, per harmonic
- ``radiation``     each mode's radiation from its own shape at its frequency (the base's
                    ``radiation_area_m2`` column) -> ``ModeRadiation`` (arrays, ``.plot()``)
- ``settings``      WheelMaterial, FESettings, DampingModel (frozen dataclasses, validate())
- ``generic``       the shipped generic wheel section and its tuning script
- ``generic_base``  the generic wheel's precomputed FE base (``--base fe-generic``)
- ``cli``           the ``wheel`` command

Imports: numpy at import time; scikit-fem, gmsh, scipy.sparse.linalg and matplotlib only inside
the functions that need them (``import squeal_model`` never imports this package). Within
squeal_model it may import ``parameters``, ``modal`` (the ModalBase), ``geometry`` and ``radiation``
(the radiation model, for the rigid wheelset modes' level); nothing outside
``cli.py``, ``bases.py`` and ``fmu_build`` imports it (no import circles).
"""
from .base_csv import read_base_csv, write_base_csv
from .contact_point import WheelBase, phi_at, phi_table, tread_positions, wheel_base
from .generic import TABLE2_AXIAL_HZ, generic_profile, make_profile
from .generic_base import generic_base, generic_wheel_base
from .modes import WheelModes, wheel_modes
from .profile import Profile, load_profile, read_profile_text
from .settings import DampingModel, FESettings, WheelMaterial

__all__ = ["read_base_csv", "write_base_csv", "WheelBase", "phi_at", "phi_table", "tread_positions", "wheel_base",
           "TABLE2_AXIAL_HZ", "generic_profile", "make_profile", "generic_base", "generic_wheel_base",
           "WheelModes", "wheel_modes", "Profile", "load_profile", "read_profile_text", "DampingModel",
           "FESettings", "WheelMaterial"]
