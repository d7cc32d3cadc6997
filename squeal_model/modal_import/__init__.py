"""Importers of eigenmode results into the modal-base format (``modal.py``'s CSV).

What lives here, one module per concern:

  * ``modeset.py``: :class:`ModeSet`, the modes of a file as arrays (node numbers and
    coordinates [m], frequencies [Hz], translational shapes [m per unit modal coordinate],
    modal masses [kg] and damping ratios where the file carries them), and
    :func:`to_modal_base`, which picks the contact node, projects the shapes on the
    tangential direction, applies the mass normalization and the damping model, and returns
    an :class:`ImportResult` (the :class:`~squeal_model.modal.ModalBase`, checked by the core's
    reader checks, and what was chosen);
  * ``uff.py``: Universal File Format dataset 55 (modal data at nodes; with 2411 or 15 for
    the node coordinates), read with ``pyuff``;
  * ``frd.py``: CalculiX ``.frd`` eigenmode results (``*FREQUENCY`` steps, ``DISP`` blocks)
    and the ``.dat`` eigenvalue table with participation factors and effective modal masses
    (the mass-normalization check);
  * ``nastran.py``: Nastran punch files of SOL 103 eigenvectors, with the GRID cards of the
    bulk data and the .f06's generalized masses (written here: pyNastran pins numpy < 2);
  * ``cli.py``: the ``import-modes`` command.

May import: numpy, pyuff (``uff.py`` only), and from the package ``physics.modal`` and ``parameters``
only (nothing imports this package but ``cli.py``'s registry), so no circle.
Nastran's binary .op2 is not read (the punch file is the text form of the same eigenvectors).
"""
from .frd import read_frd
from .modeset import DampingModel, ImportResult, ModeSet, to_modal_base
from .nastran import read_nastran
from .uff import read_uff

__all__ = ["ModeSet", "DampingModel", "ImportResult", "to_modal_base", "read_uff", "read_frd", "read_nastran"]
