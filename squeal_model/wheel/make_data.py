"""Regenerate the generic wheel's shipped files (run from a source checkout):

    python -m squeal_model.wheel.make_data [--tune]

writes ``squeal_model/data/generic_wheel_profile.csv`` (the section of ``GENERIC_DIMENSIONS``,
or with ``--tune`` of a new least-squares fit to Table 2's 0L2 ... 0L8, printed) and
``squeal_model/data/fe_generic_base.csv`` (its FE modal base, ``generic_base.build_generic_base``).
"""
from __future__ import annotations

import sys
from pathlib import Path

from .base_csv import write_base_csv
from .generic import GENERIC_DIMENSIONS, GENERIC_PROFILE_FILE, generic_profile, tune, write_generic_profile
from .generic_base import FE_GENERIC_FILE, build_generic_base


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    data = Path(__file__).resolve().parent.parent / "data"
    d = tune() if "--tune" in argv else GENERIC_DIMENSIONS
    print(d)
    write_generic_profile(data / GENERIC_PROFILE_FILE, d)
    generic_profile.cache_clear()
    wb = build_generic_base()
    write_base_csv(wb, data / FE_GENERIC_FILE)
    print(f"wrote {data / GENERIC_PROFILE_FILE} and {data / FE_GENERIC_FILE} ({wb.base.n_modes} modes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
