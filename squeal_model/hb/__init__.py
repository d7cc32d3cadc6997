"""Direct computation of the limit cycles (issue 17): harmonic balance, Hill's Floquet
multipliers, continuation over operating conditions, the quasi-periodic torus.

Modules (each opens with the equations it implements):

- ``receptance``: the modal base condensed onto the contact coordinate, R(Omega) = sum Phi_i^2 /
  (m_i (omega_i^2 - Omega^2) + i Omega c_i);
- ``aft``: the contact force by alternating frequency-time, with its Jacobian;
- ``newton``: the damped Newton shared by the solvers, ``HBError``;
- ``periodic``: harmonic balance of a periodic cycle (``solve_cycle``, ``HBCycle``);
- ``hill``: Floquet multipliers by Hill's method;
- ``continuation``: pseudo-arclength continuation in one operating parameter; ``branch``: its result;
- ``bifurcations``: the test functions from the multipliers, their location, the Hopf point;
- ``coupled``, ``coupled_continuation``: the coupled normal and lateral contact's cycle, its multipliers,
  its branch in one parameter and the branch's Hopf end;
- ``torus``: two-frequency harmonic balance of the quasi-periodic regime;
- ``study``: the entry points ``hb_cycle`` (case or mode), ``torus_from_case``, ``shooting_multipliers``;
- ``report``: the reproduction report's section;
- ``cli``: the ``hb`` and ``bifurcation`` commands.

May import: numpy/scipy; the library's public top-level names (``squeal_model``);
``squeal_model.parameters`` (check_range), ``squeal_model.physics.integrate`` (SC, the
recording index), ``squeal_model.studies.shooting`` (peak_to_peak, the period map of the
cross-check) and ``squeal_model.cli`` (its model options, from ``hb.cli`` only). Imported by
``squeal_model.cli`` (the command registry, by name) and ``squeal_model.report.reproduce``
(its report section, inside a function); nothing else, so there is no import circle.
"""
from .newton import HBError
from .periodic import DEFAULT_HARMONICS, HBCycle, solve_cycle

__all__ = ["HBError", "HBCycle", "solve_cycle", "DEFAULT_HARMONICS"]
