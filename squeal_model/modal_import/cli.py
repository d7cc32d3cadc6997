"""The ``import-modes`` command: an FE or test file's eigenmodes to a modal-base CSV.

    python -m squeal_model import-modes FILE (--uff | --frd | --nastran) (--contact-node N | --contact-point R,Z | X,Y,Z)
        [--lateral X,Y,Z] [--direction X,Y,Z | --contact-angle RAD] [--contact-positions Y1,Y2,...]
        [--damping RATIO | L=..,R=..,C=..[,default=..]] [--damping-override] [--keep-modal-mass]
        [--fmin HZ] [--fmax HZ] [--dat FILE.dat] [--bdf FILE.bdf] [--f06 FILE.f06] [--units SI|mm-t-s]
        --out base.csv [--json]

``--contact-point R,Z`` is the point (x, y, z) = (R, 0, Z) of a model whose wheel axis is its
z axis (the contact at angle 0, on the +x side); three numbers are (x, y, z) [m]. The nearest
node is used and its distance reported. Equations and conventions: ``modeset.py``.
"""
from __future__ import annotations

import json
import math

from ..parameters import ValidationError

__all__ = ["add_cli"]


def _floats(name, text, counts):
    try:
        vals = [float(x) for x in str(text).replace(" ", "").split(",") if x != ""]
    except ValueError:
        raise ValidationError([f"{name} = {text!r} is not a comma-separated list of numbers"], name) from None
    if len(vals) not in counts or not all(math.isfinite(v) for v in vals):
        want = " or ".join(str(c) for c in counts) if len(counts) < 4 else "at least 2"
        bad = sum(not math.isfinite(v) for v in vals)
        got = f"{len(vals)}" + (f", {bad} of them not finite" if bad else "")
        raise ValidationError([f"{name} = {text!r}: {want} finite numbers expected, got {got}"], name)
    return vals


def _cmd(args):
    from .frd import read_frd
    from .modeset import DampingModel, to_modal_base
    from .nastran import read_nastran
    from .uff import read_uff
    if args.nastran:
        ms = read_nastran(args.file, bdf=args.bdf, f06=args.f06, units=args.units)
    else:
        ms = read_frd(args.file, dat=args.dat) if args.frd else read_uff(args.file)
    point = None
    if args.contact_point is not None:
        v = _floats("--contact-point", args.contact_point, (2, 3))
        point = (v[0], 0.0, v[1]) if len(v) == 2 else tuple(v)
    positions = None
    if args.contact_positions is not None:
        positions = _floats("--contact-positions", args.contact_positions, range(2, 257))
    damping = None if args.damping is None else DampingModel.parse(args.damping, override=args.damping_override)
    res = to_modal_base(ms, contact_node=args.contact_node, contact_point=point,
                        lateral=_floats("--lateral", args.lateral, (3,)),
                        direction=None if args.direction is None else _floats("--direction", args.direction, (3,)),
                        contact_angle=args.contact_angle, positions=positions, damping=damping,
                        contact_tolerance=args.contact_tolerance,
                        normalize=not args.keep_modal_mass, fmin=args.fmin, fmax=args.fmax)
    res.base.to_csv(args.out)
    summary = dict(res.summary(), source=ms.source, kind=ms.kind, out=args.out,
                   contact_point_m=None if point is None else list(point))
    if args.json:
        print(json.dumps(summary, indent=1))
        return
    b = res.base
    how = ("by number" if point is None else
           f"nearest to ({point[0]:g}, {point[1]:g}, {point[2]:g}) m, at {res.contact_distance:.3g} m from it")
    print(f"{ms.kind} {ms.source}: {ms.n_modes} modes read, {b.n_modes} written to {args.out} "
          f"({b.frequency_hz.min():.2f}-{b.frequency_hz.max():.2f} Hz)")
    print(f"contact node {res.contact_node} ({how}); tangential direction "
          f"({', '.join(f'{x:.4g}' for x in res.direction)})")
    print(res.mass_note)
    print(f"damping: {res.damping_source.count('file')} modes from the file, {res.damping_source.count('model')} "
          "from the damping model")
    if res.position_offsets is not None:
        print("phi table: " + ", ".join(f"y = {y * 1e3:.3f} mm (node {n}, {d * 1e3:.3f} mm off the lateral line)"
                                        for y, n, d in zip(res.position_offsets, res.position_nodes,
                                                           res.position_distances)))


def add_cli(sub):
    sp = sub.add_parser("import-modes",
                        help="eigenmodes of a UFF 55, CalculiX .frd or Nastran punch file to a modal-base CSV")
    sp.add_argument("file", help="the result file")
    fmt = sp.add_mutually_exclusive_group(required=True)
    fmt.add_argument("--uff", action="store_true", help="Universal File Format, datasets 55 (+ 2411/15 nodes)")
    fmt.add_argument("--frd", action="store_true", help="CalculiX .frd (with the .dat beside it when present)")
    fmt.add_argument("--nastran", action="store_true",
                     help="Nastran punch file of a SOL 103 run (DISPLACEMENT(PUNCH)), with the GRID cards of --bdf")
    where = sp.add_mutually_exclusive_group(required=True)
    where.add_argument("--contact-node", dest="contact_node", type=int, metavar="N", help="contact node number")
    sp.add_argument("--contact-tolerance", dest="contact_tolerance", type=float, default=0.01, metavar="M",
                    help="--contact-point: the farthest the mesh's nearest node may lie from it [m] (0.01)")
    where.add_argument("--contact-point", dest="contact_point", metavar="R,Z|X,Y,Z",
                       help="contact point [m]: R,Z is (R, 0, Z) with the wheel axis along z; the nearest node")
    sp.add_argument("--lateral", default="0,0,1", metavar="X,Y,Z",
                    help="lateral direction, positive towards the flange (the wheel axis; default 0,0,1)")
    tang = sp.add_mutually_exclusive_group()
    tang.add_argument("--direction", metavar="X,Y,Z", help="tangential direction of the contact (default: lateral)")
    tang.add_argument("--contact-angle", dest="contact_angle", type=float, metavar="RAD",
                      help="contact angle [rad]: t = cos(b) lateral + sin(b) radial")
    sp.add_argument("--contact-positions", dest="contact_positions", metavar="Y1,Y2,...",
                    help="lateral contact positions [m] of a phi@Y table (nearest nodes along the lateral line)")
    sp.add_argument("--damping", metavar="RATIO|L=..,R=..,C=..",
                    help="damping ratio [-] for modes the file gives none: one, or per family (default=.. the rest)")
    sp.add_argument("--damping-override", dest="damping_override", action="store_true",
                    help="use --damping for every mode, also where the file carries a ratio")
    sp.add_argument("--keep-modal-mass", dest="keep_modal_mass", action="store_true",
                    help="keep the file's modal masses (default: normalize to 1 kg)")
    sp.add_argument("--fmin", type=float, help="drop modes below this frequency [Hz] (e.g. rigid-body modes)")
    sp.add_argument("--fmax", type=float, help="drop modes above this frequency [Hz]")
    sp.add_argument("--dat", metavar="FILE.dat", help="CalculiX .dat (default: beside the .frd)")
    sp.add_argument("--bdf", metavar="FILE.bdf", help="Nastran bulk data with the GRID cards (default: a .bdf, .nas "
                                                       "or .blk beside the punch file)")
    sp.add_argument("--f06", metavar="FILE.f06", help="Nastran .f06 with the REAL EIGENVALUES table (generalized "
                                                       "masses; default: the modes are mass-normalized)")
    sp.add_argument("--units", choices=("SI", "mm-t-s"), default="SI", help="the Nastran model's units (default SI)")
    sp.add_argument("--out", required=True, metavar="base.csv", help="modal-base CSV to write")
    sp.add_argument("--json", action="store_true", help="print a JSON summary")
    sp.set_defaults(func=_cmd)
