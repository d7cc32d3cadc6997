"""The FMUs: their modelDescription.xml (description.py), the files they are compiled from and
the sources/ they carry (sources.py: plain C from the package, generated data only), their
build from the one C core and the one variable table (build.py: native FMI 2.0 and 3.0 for
linux64, win64 and aarch64-linux, pythonfmu, CurvingBogie), and the Python holder of the core's
wheel model that every FMU runs (cosim.py). The FMI wrappers themselves are C, in
fmu_src/native/ (installed as squeal_model.fmu_src; their state machine in sq_fmi_common.h).

May import: squeal_model.parameters, .variables, .c_sources, .bases, ._kernel, .physics.
"""
