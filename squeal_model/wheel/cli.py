"""The ``wheel`` command: a wheel's modes and modal base from its cross-section.

    python -m squeal_model wheel (--profile FILE.csv | --generic) [--youngs-modulus PA]
        [--poisson-ratio NU] [--density KG_M3] [--bore clamped|free] [--harmonics 0:N]
        [--fmax HZ] [--contact-position M] [--contact-angle RAD] [--out base.csv] [--json]
        [--plot FILE.png]

Bad options exit with status 2 and a message naming the option, its value and the range.
"""
from __future__ import annotations

import argparse
import json
import math

import numpy as np

from .profile import UNITS

__all__ = ["add_cli", "cmd_wheel", "MIN_TREAD_STEP", "MAX_TREAD_POSITIONS"]

MIN_TREAD_STEP = 1e-4        # [m]: 0.1 mm
MAX_TREAD_POSITIONS = 401    # positions of the phi@Y table


def _float(name, lo=None, hi=None, lo_open=False):
    def conv(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r} is not a number") from None
        bad = not math.isfinite(v) or (lo is not None and (v <= lo if lo_open else v < lo)) \
            or (hi is not None and v > hi)
        if bad:
            rng = f"{'(' if lo_open else '['}{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}]"
            raise argparse.ArgumentTypeError(f"{name} = {text!r} is outside the allowed range {rng}")
        return v
    return conv


def _harmonics(text):
    parts = text.split(":")
    try:
        lo, hi = (0, int(parts[0])) if len(parts) == 1 else (int(parts[0]), int(parts[1]))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--harmonics = {text!r} is not 0:N with an integer N") from None
    if lo != 0 or not (0 <= hi <= 60) or len(parts) > 2:
        raise argparse.ArgumentTypeError(f"--harmonics = {text!r} must be 0:N with N in [0, 60]")
    return hi


def _damping(text):
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--damping = {text!r} is not XI or XI_L,XI_R,XI_C") from None
    v = v * 3 if len(v) == 1 else v
    if len(v) != 3 or not all(math.isfinite(x) and 0 <= x < 10 for x in v):
        raise argparse.ArgumentTypeError(f"--damping = {text!r}: one or three ratios in [0, 10)")
    return tuple(v)


def _mode_damping(text):
    out = []
    for item in text.split(","):
        sel, eq, value = item.partition("=")
        try:
            xi = float(value)
        except ValueError:
            xi = math.nan
        if not eq or not sel.strip() or not (math.isfinite(xi) and 0 <= xi < 10):
            raise argparse.ArgumentTypeError(f"--mode-damping = {text!r}: SEL=XI pairs, SEL a mode name or nK, "
                                             f"XI in [0, 10) (at {item!r})")
        out.append((sel.strip(), xi))
    return tuple(out)


def add_cli(sub) -> None:
    sp = sub.add_parser("wheel", help="a wheel's modes and modal base from its cross-section (axisymmetric FE)")
    src = sp.add_mutually_exclusive_group(required=True)
    src.add_argument("--profile", metavar="FILE.csv", help="cross-section polygon, columns r,z [m]")
    src.add_argument("--generic", action="store_true", help="the shipped generic wheel (rolling radius 0.43 m)")
    sp.add_argument("--youngs-modulus", dest="youngs_modulus", type=_float("--youngs-modulus", 1e6, 1e13),
                    default=2.1e11, metavar="PA", help="Young's modulus E [Pa] (default 2.1e11)")
    sp.add_argument("--poisson-ratio", dest="poisson_ratio", type=_float("--poisson-ratio", 0.0, 0.49),
                    default=0.3, metavar="NU", help="Poisson's ratio [-] (default 0.3)")
    sp.add_argument("--density", type=_float("--density", 1.0, 1e5), default=7800.0, metavar="KG_M3",
                    help="density [kg/m^3] (default 7800)")
    sp.add_argument("--bore", choices=("clamped", "free"), default="clamped", help="bore condition (default clamped)")
    sp.add_argument("--harmonics", type=_harmonics, default=10, metavar="0:N", help="harmonics 0..N (default 0:10)")
    sp.add_argument("--fmax", type=_float("--fmax", 0.0, 1e6, lo_open=True), default=7000.0, metavar="HZ",
                    help="highest frequency [Hz] (default 7000)")
    sp.add_argument("--element-size", dest="element_size", type=_float("--element-size", 0.0, 10.0, lo_open=True),
                    default=None, metavar="M", help="target element size [m] (default: 1/60 of the section)")
    sp.add_argument("--contact-position", dest="contact_position", type=_float("--contact-position", -1.0, 1.0),
                    default=0.0, metavar="M", help="lateral contact position Y [m] from the rolling circle, "
                    "+ towards the flange, of the printed / JSON phi (default 0); the written base has phi over the "
                    "tread (its table), the position is chosen where it is used (contact_position)")
    sp.add_argument("--contact-angle", dest="contact_angle", type=_float("--contact-angle", -0.5, 0.5),
                    default=0.0, metavar="RAD", help="contact angle beta [rad] (default 0: lateral = axial)")
    sp.add_argument("--damping", type=_damping, default=(1e-4, 1e-4, 1e-4), metavar="XI[,XI_R,XI_C]",
                    help="modal damping ratios of axial, radial, circumferential modes (default 1e-4, Table 2's)")
    sp.add_argument("--mode-damping", dest="mode_damping", type=_mode_damping, default=(), metavar="SEL=XI[,...]",
                    help="damping ratios per mode: SEL a mode name (0L2) or a harmonic (n0: every mode of nodal "
                         "diameter 0); over --damping's families, a name over a harmonic")
    sp.add_argument("--no-wheelset-modes", dest="wheelset_modes", action="store_false",
                    help="leave out the three rigid 10 Hz wheelset modes of the shipped base")
    sp.add_argument("--tread-step", dest="tread_step", type=_float("--tread-step", 0.0, 0.1), default=0.005,
                    metavar="M", help="spacing of the phi@Y table across the tread [m] (default 0.005; at least "
                    f"{MIN_TREAD_STEP:g}, at most {MAX_TREAD_POSITIONS} positions; the tread's edges are always in "
                    "the table, a tread narrower than the step has its edges and 0; 0: no table)")
    sp.add_argument("--units", choices=tuple(UNITS), default="m", help="unit of the profile's r, z (default m)")
    sp.add_argument("--radiation", choices=("bem", "formula"), default="bem",
                    help="each mode's sound radiation in the written base: bem (default), the FE shape on the "
                    "section's boundary by the axisymmetric boundary-element method at the mode's frequency (the "
                    "radiation_area_m2 column, ~0.2 s per mode), or formula (no column: the radiation model's "
                    "family formula with this wheel's radii)")
    sp.add_argument("--out", metavar="base.csv", help="write the modal base (with phi@Y columns)")
    sp.add_argument("--json", action="store_true", help="print the modes as JSON")
    sp.add_argument("--plot", metavar="FILE.png", help="draw the mode shapes on the cross-section")
    sp.set_defaults(func=cmd_wheel)


def cmd_wheel(args) -> None:
    from ..parameters import ValidationError
    from .base_csv import write_base_csv
    from .contact_point import phi_at, tread_positions, wheel_base
    from .generic import generic_profile
    from .modes import wheel_modes
    from .profile import load_profile
    from .settings import DampingModel, FESettings, WheelMaterial

    profile = generic_profile() if args.generic else load_profile(args.profile, units=args.units)
    lo, hi = profile.tread
    p = []   # every option against the profile, before any meshing
    if not lo <= args.contact_position <= hi:
        p.append(f"--contact-position = {args.contact_position!r} m is outside the profile's tread [{lo:g}, {hi:g}] m")
    elif args.contact_position != 0.0 and args.tread_step == 0 and args.out:
        p.append(f"--contact-position = {args.contact_position!r} m with --tread-step 0: a base without a phi table is "
                 "valid at Y = 0 only, so the file would not be at that position; keep the table (--tread-step) and "
                 "choose the position where the base is used (contact_position), or leave --contact-position 0")
    step = args.tread_step
    if step > 0 and step < MIN_TREAD_STEP:
        p.append(f"--tread-step = {step!r} m is outside the allowed range [{MIN_TREAD_STEP:g}, 0.1] m, or 0 for no "
                 "table")
    elif step > 0 and (hi - lo) / step > MAX_TREAD_POSITIONS - 3:
        p.append(f"--tread-step = {step!r} m gives {len(tread_positions(profile, step)) + 2} positions across the "
                 f"tread [{lo:.6g}, {hi:.6g}] m; at most {MAX_TREAD_POSITIONS}: --tread-step >= "
                 f"{(hi - lo) / (MAX_TREAD_POSITIONS - 3):.3g}")
    if args.bore == "clamped" and len(profile.bore_vertices) < 2:
        i = int(profile.bore_vertices[0])
        p.append(f"--bore clamped: the profile's bore is one point (vertex {i + 1}, r = {profile.r_min:g} m), so "
                 "nothing would hold the wheel (rigid-body modes at 0 Hz); give the bore as an edge (two vertices "
                 "at the smallest r) or use --bore free")
    if p:
        raise ValidationError(p, "wheel options")
    material = WheelMaterial(args.youngs_modulus, args.poisson_ratio, args.density).validate()
    settings = FESettings(bore=args.bore, max_harmonic=args.harmonics, fmax=args.fmax,
                          element_size=args.element_size).validate()
    modes = wheel_modes(profile, material, settings)
    if modes.n_modes == 0:   # a base of the wheelset modes alone has no wheel to squeal
        raise ValidationError([f"--fmax = {args.fmax!r} Hz: the wheel has no mode below it (its lowest is above); "
                               "the base would hold the wheelset modes only"], "wheel options")
    damping = DampingModel(*args.damping, per_mode=args.mode_damping)
    positions = None
    if args.tread_step > 0:   # the step's grid and the tread's two edges: the table spans what the command accepts
        grid = tread_positions(profile, args.tread_step)
        positions = np.unique(np.concatenate([[lo], grid[(grid > lo + 1e-9) & (grid < hi - 1e-9)], [hi]]))
    table_at = positions
    # the file's phi column is at the nominal contact point (Y = 0, the agreed format; phi@Y
    # carries the others); the JSON's phi is the FE shape at --contact-position
    rad = None
    if args.radiation == "bem" and (args.out or args.json):
        from .radiation import mode_radiation
        rad = mode_radiation(modes)
    wb = wheel_base(modes, args.contact_angle, damping, args.wheelset_modes, positions=table_at, radiation=rad)
    if args.out:
        write_base_csv(wb, args.out, positions=None if args.tread_step > 0 else [])
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        modes.plot().savefig(args.plot, dpi=120)
    phi = dict(zip(modes.names, phi_at(modes, [args.contact_position], args.contact_angle)[0]))
    if args.json:
        d = modes.to_dict()
        for m in d["modes"]:
            m["phi"] = float(phi.get(m["name"], 0.0))
        d.update({"contact_position_m": args.contact_position, "contact_angle_rad": args.contact_angle})
        if rad is not None:
            d["radiation"] = rad.to_dict()
        if args.out:
            d["out"] = args.out
        print(json.dumps(d, indent=1))
    else:
        print(modes.table())
        print(f"\n{modes.n_modes} modes (cos members; n >= 1 are pairs), {modes.n_elements} quadratic elements, "
              f"{modes.n_dofs} DOFs, {modes.seconds:.2f} s")
        if args.out:
            where = (f"phi at {len(positions)} tread positions, {positions[0]:.6g} to {positions[-1]:.6g} m"
                     if positions is not None else "phi at the nominal contact point only, no phi@Y table")
            print(f"wrote {args.out} ({wb.base.n_modes} modes, {where}"
                  + (f"; radiation by BEM for {len(rad.names)} modes in {rad.seconds:.1f} s)" if rad is not None
                     else "; radiation by the family formula)"))
        if args.plot:
            print(f"wrote {args.plot}")
