"""Build the FMUs from a source checkout: ``python build_fmu.py [DEST_DIR] [--base CSV]``
(default dist/): CurveSquealWheel.fmu (FMI 2.0, native), CurveSquealWheel_fmi3.fmu (FMI 3.0,
native) and CurveSquealWheel_python.fmu (pythonfmu). The same as ``python -m squeal_model build-fmu``."""
import argparse

from squeal_model.fmu.build import build_all

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("dest", nargs="?", default=None, help="output folder (default dist/)")
    ap.add_argument("--base", metavar="CSV", help="bake this modal base in as the built-in one")
    args = ap.parse_args()
    build_all(args.dest, args.base)   # it names each FMU it builds (on stderr)
