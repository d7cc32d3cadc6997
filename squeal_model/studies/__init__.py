"""Studies beyond one run: squeal maps (squeal_map.py: linear stability; coupled_map.py: the coupled
contact's mechanism and the map on the rail; nonlinear_map.py: the
final states of the time integration from several initial conditions), periodic orbits by shooting and the
orbit study (shooting.py, its data in orbit_result.py, orbit_study.py), initial-condition and operating-point sweeps on a
process pool or Dask (sweep.py, sweep_table.py), the curve negotiation as SSP (curve.py,
curve_cli.py).

May import: squeal_model.parameters, .variables, .optional, ._kernel, .physics, .fmu (the curve
builds and runs FMUs), .track (the map on the rail's states), and each other (no circle).
"""
