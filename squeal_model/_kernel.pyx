# cython: language_level=3
"""Private compiled kernel: the thin Cython holder of the C co-simulation core (``core/``).

It passes arrays and floats to the core and keeps references to the caller's float64
buffers; the validation happens in the library (``physics/``, ``fmu/cosim.py``), a run's set-up
in the core's wheel model. ``Wheel`` holds one instance of the co-simulation model
(``sq_wheel.h``), the same code every FMU runs, which ``simulate``, ``Stepper`` and ``cosim.py``
run on (with its library hooks: recording, balance, state setters, the loop as arrays);
``Kernel`` is the bare step loop (``sq_step.h``) on the caller's arrays, for the tests' reference.
"""
from libc.stdlib cimport malloc, free, calloc
from libc.string cimport memcpy, memset, strncpy, strlen
from cpython.bytes cimport PyBytes_FromStringAndSize

include "kernel/decl.pxi"
include "kernel/physics.pxi"
include "kernel/monitor.pxi"
include "kernel/detmath.pxi"
include "kernel/wheel.pxi"
