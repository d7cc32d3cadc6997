"""The FMUs: their modelDescription.xml (description.py), their build from the one C core and
the one variable table (build.py: native FMI 2.0 and 3.0, pythonfmu, CurvingBogie), and the
Python holder of the core's wheel model that every FMU runs (cosim.py). The FMI wrappers
themselves are C, in fmu_src/ (installed as squeal_model.fmu_src).

May import: squeal_model.parameters, .variables, ._kernel, .physics.
"""
