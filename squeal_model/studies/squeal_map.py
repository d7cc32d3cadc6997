"""Squeal map: the complex-eigenvalue stability analysis swept over operating conditions.

At each point of a 2-D grid of two of (angle_of_attack alpha [rad], speed V_x [m/s],
normal_load N [N], mu0, kappa, lam [-]) the linearized damping of docs/model.md §5 is

    C_lin = C + g Phi^T Phi,     g = (N / V_x) (dmu/ds)|_(s = alpha)   [N s/m],

so the eigenvalues depend on the operating point only through the scalar g. In the
mass-normalized state x = (Omega q~, q~_dot) of :mod:`squeal_model.physics.stability`,

    A(g) = A0 - g b b^T,    A0 = [[0, Omega], [-Omega, -C~]],   b = (0, Phi~),

a rank-one change of the block-diagonal free-mode matrix A0. The map takes the eigenvalues
of A(g) (batched LAPACK, no eigenvectors) and the exact eigenvectors of a rank-one update,

    v(lambda) = (lambda I - A0)^-1 b,   per mode  Phi~_i / (lambda^2 + c~_i lambda + omega_i^2) (omega_i, lambda),

then pairs eigenvalues with modes as :func:`squeal_model.physics.stability.stability` does (the
linearization, the matrix and the pairing are linearization.py's) and gets omega = sqrt(lambda_1 lambda_2),
xi_eq = -(lambda_1 + lambda_2) / (2 omega) and the growth rate sigma = max Re(lambda) [1/s].
A point squeals when some mode has xi_eq < 0.

Known limit: below the friction peak, |alpha| < s_peak (dmu/ds(s_peak) = 0, the rising part
of the creep zone; s_peak ~ 0.99 s_sat, the saturation creepage, for Table 1), dmu/ds > 0,
so g > 0 and C_lin is positive definite: no mode can be unstable.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..physics.contact import creep_stiffness
from ..physics.creep import law_at
from ..physics.friction import saturation_creepage
from ..physics.linearization import coupling as _coupling
from ..physics.linearization import energy_rank_one, pair_modes, state_matrix
from ..physics.modal import ModalBase
from ..parameters import ModelParameters, ValidationError
from .output import emit

__all__ = ["SquealMap", "squeal_map", "coupling", "AXES", "add_cli"]

#: Sweepable parameters: name -> (unit, aliases).
AXES = {"angle_of_attack": ("rad", ("alpha",)), "speed": ("m/s", ()), "normal_load": ("N", ("load",)),
        "mu0": ("-", ()), "kappa": ("-", ()), "lam": ("-", ("lambda",)),
        "longitudinal_creepage": ("-", ("xi",)), "spin_creepage": ("1/m", ("phi",))}
MAX_POINTS = 250_000


def _axis_name(name: str) -> str:
    for key, (_, aliases) in AXES.items():
        if name == key or name in aliases:
            return key
    raise ValidationError([f"axis = {name!r} is not a sweepable parameter; allowed: {', '.join(AXES)}"], "map")


def coupling(params: ModelParameters) -> tuple[float, float]:
    """(g = (N / V_x) dmu/ds at s = alpha [N s/m], dmu/ds [-]) of one operating point."""
    g, _, dmu = _coupling(params)
    return g, dmu


@dataclass(eq=False)
class SquealMap:
    """Stability over a grid; 2-D arrays are indexed [i_y, i_x].

    x_name, y_name: swept parameters; x, y: their values [SI units of :data:`AXES`]
    unstable:       some mode has xi_eq < 0 (the contact squeals)
    n_unstable:     number of unstable modes [-]
    dominant:       index into ``mode_names`` of the most unstable mode (largest growth
                    rate), -1 where stable
    frequency_hz:   frequency of the dominant mode [Hz] (NaN where stable)
    growth_rate:    largest growth rate over all modes, sigma = max Re(lambda) [1/s]
                    (negative where stable: the slowest decay)
    damping_ratio:  xi_eq of the dominant mode [-] (NaN where stable)
    dmu_ds:         friction slope at s = alpha [-]; coupling: g = (N/V_x) dmu/ds [N s/m]
    saturation_creepage: end of the creep zone at the fixed parameters [-]
    peak_creepage:  creepage of the friction maximum, dmu/ds = 0 (<= saturation) [-]
    params:         the fixed parameters; seconds: wall time [s]
    """
    x_name: str
    x: np.ndarray
    y_name: str
    y: np.ndarray
    unstable: np.ndarray
    n_unstable: np.ndarray
    dominant: np.ndarray
    frequency_hz: np.ndarray
    growth_rate: np.ndarray
    damping_ratio: np.ndarray
    dmu_ds: np.ndarray
    coupling: np.ndarray
    mode_names: tuple
    saturation_creepage: float
    peak_creepage: float
    params: ModelParameters = field(repr=False, default=None)
    seconds: float = 0.0

    @property
    def unstable_fraction(self) -> float:
        return float(self.unstable.mean())

    def dominant_names(self) -> np.ndarray:
        """Name of the dominant mode at each point ('' where stable)."""
        names = np.array(list(self.mode_names) + [""], dtype=object)
        return names[self.dominant]

    def mode_counts(self) -> dict:
        """{mode name: number of grid points where it dominates}, most frequent first."""
        idx, cnt = np.unique(self.dominant[self.dominant >= 0], return_counts=True)
        return {self.mode_names[i]: int(c) for i, c in sorted(zip(idx, cnt), key=lambda t: -t[1])}

    def onset(self) -> np.ndarray:
        """For each y, the smallest x at which the contact squeals [x units] (NaN if never)."""
        out = np.full(len(self.y), np.nan)
        for j in range(len(self.y)):
            hit = np.flatnonzero(self.unstable[j])
            if len(hit):
                out[j] = self.x[hit[0]]
        return out

    def to_dict(self) -> dict:
        clean = lambda a: [[None if not np.isfinite(v) else float(v) for v in row] for row in a]  # noqa: E731
        return {"x_name": self.x_name, "x": self.x.tolist(), "y_name": self.y_name, "y": self.y.tolist(),
                "indexing": "[i_y][i_x]", "unstable": self.unstable.tolist(),
                "n_unstable": self.n_unstable.tolist(), "dominant_mode": self.dominant_names().tolist(),
                "frequency_hz": clean(self.frequency_hz), "growth_rate": clean(self.growth_rate),
                "damping_ratio": clean(self.damping_ratio), "dmu_ds": clean(self.dmu_ds),
                "unstable_fraction": self.unstable_fraction, "mode_counts": self.mode_counts(),
                "saturation_creepage": self.saturation_creepage, "peak_creepage": self.peak_creepage,
                "seconds": self.seconds}

    def summary(self) -> str:
        ux, uy = AXES[self.x_name][0], AXES[self.y_name][0]
        lines = [f"squeal map: {self.x_name} {self.x[0]:g}..{self.x[-1]:g} {ux} ({len(self.x)}) x "
                 f"{self.y_name} {self.y[0]:g}..{self.y[-1]:g} {uy} ({len(self.y)}), {self.seconds:.2f} s",
                 f"unstable at {100 * self.unstable_fraction:.1f} % of the points; saturation creepage "
                 f"{self.saturation_creepage:.4e}, friction peak at {self.peak_creepage:.4e}"]
        for name, c in self.mode_counts().items():
            sel = self.dominant_names() == name
            lines.append(f"  {name:>8}: dominant at {c:5d} points, f = {np.nanmin(self.frequency_hz[sel]):.1f}"
                         f"..{np.nanmax(self.frequency_hz[sel]):.1f} Hz, sigma up to "
                         f"{np.nanmax(self.growth_rate[sel]):.3g} 1/s")
        on = self.onset()
        step = max(1, len(self.y) // 10)
        lines.append(f"  onset {self.x_name} [{ux}] by {self.y_name} [{uy}]: " + ", ".join(
            f"{self.y[j]:.4g}: {'-' if np.isnan(on[j]) else f'{on[j]:.4g}'}" for j in range(0, len(self.y), step)))
        return "\n".join(lines)

    def plot(self, axes=None):
        """Growth rate with the squeal boundary, and the dominant mode's frequency."""
        import matplotlib.pyplot as plt
        if axes is None:
            _, axes = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
        X, Y = np.meshgrid(self.x, self.y)
        sig = np.where(self.unstable, self.growth_rate, np.nan)
        m = axes[0].pcolormesh(X, Y, sig, shading="auto", cmap="magma_r")
        plt.colorbar(m, ax=axes[0], label=r"growth rate $\sigma$ [1/s]")
        m = axes[1].pcolormesh(X, Y, self.frequency_hz, shading="auto", cmap="viridis")
        plt.colorbar(m, ax=axes[1], label="dominant mode frequency [Hz]")
        for ax in axes:
            if self.unstable.any() and not self.unstable.all():
                ax.contour(X, Y, self.unstable.astype(float), levels=[0.5], colors="k", linewidths=1)
            if self.x_name == "angle_of_attack" and self.y_name == "speed":  # s_peak is independent of V_x
                ax.axvline(self.peak_creepage, color="C0", ls="--", lw=1, label=r"friction peak, $d\mu/ds=0$")
                ax.legend(loc="upper right", fontsize=8)
            ax.set_xlabel(f"{self.x_name} [{AXES[self.x_name][0]}]")
            ax.set_ylabel(f"{self.y_name} [{AXES[self.y_name][0]}]")
            ax.set_facecolor("0.92")
        axes[0].set_title("squeal region (grey: stable)")
        axes[1].set_title("frequency of the most unstable mode")
        return axes


def _eig_stats(base: ModalBase, g: np.ndarray):
    """(omega [rad/s], xi_eq, growth [1/s]) per (point, mode) for the couplings g [N s/m]."""
    n = base.n_modes
    omg = np.empty((len(g), n))
    xi = np.empty((len(g), n))
    growth = np.empty((len(g), n))
    chunk = 256
    for start in range(0, len(g), chunk):
        gs = g[start:start + chunk]
        lam = np.linalg.eigvals(state_matrix(base, gs))                  # (k, 2n), no eigenvectors
        energy = energy_rank_one(base, lam)
        for k in range(len(gs)):
            omg[start + k], xi[start + k], growth[start + k], _ = pair_modes(lam[k], energy[k])
    return omg, xi, growth


def squeal_map(base: ModalBase, params: ModelParameters | None = None, x=None, y=None,
               x_name: str = "angle_of_attack", y_name: str = "speed",
               contact_position: float | None = None) -> SquealMap:
    """Stability of ``base`` on the grid ``x`` (of ``x_name``) by ``y`` (of ``y_name``).

    Defaults: alpha 0.5..30 mrad (50 points) by V_x 1..30 m/s (50 points). The parameters
    not swept keep their values in ``params``; phi is the base's at the lateral contact
    position ``contact_position`` [m] (default ``params.contact.contact_position``); ``params``
    default: ``ModelParameters.for_base(base)``.
    """
    if params is None and isinstance(base, ModalBase):
        params = ModelParameters.for_base(base)
    t0 = time.perf_counter()
    x_name, y_name = _axis_name(x_name), _axis_name(y_name)
    if x_name == y_name:
        raise ValidationError([f"x_name = y_name = {x_name!r}; the two axes must differ"], "map")
    x = np.linspace(0.0005, 0.03, 50) if x is None else np.atleast_1d(np.asarray(x, dtype=float))
    y = np.linspace(1.0, 30.0, 50) if y is None else np.atleast_1d(np.asarray(y, dtype=float))
    p = []
    for nm, arr in ((x_name, x), (y_name, y)):
        if arr.ndim != 1 or len(arr) == 0:
            p.append(f"{nm}: {arr.shape} values; a non-empty 1-D list is needed")
    if len(x) * len(y) > MAX_POINTS:
        p.append(f"grid of {len(x)} x {len(y)} = {len(x) * len(y)} points; allowed at most {MAX_POINTS}")
    if p:
        raise ValidationError(p, "map")
    params.validate()
    base = base.at_contact_position(params.contact.contact_position if contact_position is None
                                    else contact_position)
    problems = []
    for nm, arr in ((x_name, x), (y_name, y)):
        for v in arr:  # every axis value goes through the parameters' own range check
            problems += [f"{nm} axis: {m}" for m in params.replace(**{nm: float(v)}).problems()]
    if problems:
        raise ValidationError(sorted(set(problems)), "map")
    dmu = np.empty((len(y), len(x)))
    gg = np.empty_like(dmu)
    for j, yv in enumerate(y):
        py = params.replace(**{y_name: float(yv)})
        for i, xv in enumerate(x):
            gg[j, i], dmu[j, i] = coupling(py.replace(**{x_name: float(xv)}))
    omg, xi, growth = _eig_stats(base, gg.ravel())
    unstable_modes = xi < 0
    score = np.where(unstable_modes, growth, -np.inf)
    dom = np.argmax(score, axis=1)
    any_u = unstable_modes.any(axis=1)
    rows = np.arange(len(dom))
    shape = gg.shape
    op = params.operating
    f22 = creep_stiffness(params.contact, op.normal_load)
    s_sat = saturation_creepage(f22, op.normal_load, params.friction)
    slope = lambda s: law_at(s, params)[1]  # noqa: E731
    s_peak = s_sat if slope(s_sat) >= 0 else brentq(slope, 1e-6 * s_sat, s_sat, xtol=1e-15)
    return SquealMap(
        x_name=x_name, x=x, y_name=y_name, y=y, unstable=any_u.reshape(shape),
        n_unstable=unstable_modes.sum(axis=1).reshape(shape), dominant=np.where(any_u, dom, -1).reshape(shape),
        frequency_hz=np.where(any_u, omg[rows, dom] / (2 * np.pi), np.nan).reshape(shape),
        growth_rate=growth.max(axis=1).reshape(shape),
        damping_ratio=np.where(any_u, xi[rows, dom], np.nan).reshape(shape),
        dmu_ds=dmu, coupling=gg, mode_names=base.names, saturation_creepage=s_sat, peak_creepage=s_peak,
        params=params,
        seconds=time.perf_counter() - t0)


# -- command line -------------------------------------------------------------------------
def _range_or_value(name: str, text: str):
    """'MIN:MAX:N' -> array of N values (MIN < MAX for N >= 2, MIN = MAX for N = 1), 'VALUE' -> float."""
    parts = text.split(":")
    try:
        if len(parts) == 1:
            return float(parts[0])
        lo, hi, n = (float(parts[0]), float(parts[1]), int(parts[2])) if len(parts) == 3 else (None, None, 0)
    except ValueError:
        lo, hi, n = None, None, 0
    if lo is None or not (1 <= n <= 2000) or not (np.isfinite(lo) and np.isfinite(hi)):
        raise ValidationError([f"--{name} = {text!r} is not VALUE or MIN:MAX:N with finite MIN < MAX and "
                               "N in [1, 2000]"], "map")
    if not (lo == hi if n == 1 else lo < hi):
        raise ValidationError([f"--{name} = {text!r}: MIN:MAX:N needs MIN < MAX for N >= 2 (N = 1: MIN = MAX; "
                               "one value can also be given as VALUE)"], "map")
    return np.linspace(lo, hi, n)


def cmd_map(args):
    from .output import check_out
    check_out(args.out)   # before the map is computed
    coupled = args.normal_contact or args.contact_angle is not None
    if args.track_position is not None and args.track is None:
        raise ValidationError([f"--track-position = {args.track_position} without --track: give the track"], "map")
    args.track_position = args.track_position or "mid_span"
    if args.contact_position is not None and getattr(args, "nonlinear", False):
        raise ValidationError([f"--contact-position = {args.contact_position} with --nonlinear: the nonlinear map runs "
                               "at the nominal contact point (sweep --contact-position moves it)"], "map")
    if getattr(args, "nonlinear", False):
        from .nonlinear_map import cmd_nonlinear_map
        return cmd_nonlinear_map(args, _range_or_value)
    only = [f"--{o.replace('_', '-')}" for o in ("initial_conditions", "duration", "scheme", "dt", "jobs", "scheduler")
            if getattr(args, o, None) is not None]
    if only:   # options of the time integration: the linear map has none, they would do nothing
        raise ValidationError([f"{', '.join(only)}: only with --nonlinear (the linear map integrates nothing)"], "map")
    from ..bases import load_base
    base = load_base(args.base)
    fixed, ranges = {}, {}
    for nm in list(AXES) + ["contact_angle", "contact_position"] * coupled:
        text = getattr(args, nm, None)
        if text is None:
            continue
        v = _range_or_value("alpha" if nm == "angle_of_attack" else nm.replace("_", "-"), text)   # as --help and --nonlinear
        (ranges if isinstance(v, np.ndarray) else fixed)[nm] = v
    for nm, default in (("angle_of_attack", np.linspace(0.0005, 0.03, 50)), ("speed", np.linspace(1.0, 30.0, 50))):
        if len(ranges) < 2 and nm not in ranges and nm not in fixed:
            ranges[nm] = default
    if len(ranges) != 2:
        raise ValidationError([f"{len(ranges)} swept parameters ({', '.join(ranges) or 'none'}); give exactly "
                               "two as MIN:MAX:N (default --alpha and --speed)"], "map")
    if args.contact_position is not None and not coupled:
        v = _range_or_value("contact-position", args.contact_position)
        if isinstance(v, np.ndarray):
            raise ValidationError([f"--contact-position = {args.contact_position}: a contact-position axis needs the "
                                   "coupled contact (--normal-contact); the lateral map takes one value"], "map")
        fixed["contact_position"] = v
    beta = fixed.pop("contact_angle", None)
    params = ModelParameters.for_base(base, **fixed)   # the base's wheel (its file's geometry)
    (xn, xv), (yn, yv) = ranges.items()
    if coupled or args.track is not None:
        from .coupled_map import coupled_map
        rails = None
        if args.track is not None:
            from ..track.fit import rail_states
            rails = (rail_states(args.track, "lateral", args.track_position),
                     rail_states(args.track, "vertical", args.track_position) if coupled else None)
        res = coupled_map(base, params, xv, yv, xn, yn, contact_angle=beta, rails=rails, normal=coupled)
    else:
        res = squeal_map(base, params, xv, yv, xn, yn)
    emit(res, args.out, args.json, dpi=120)


def add_cli(sub) -> None:
    """Add the ``map`` subcommand to the CLI's subparsers."""
    sp = sub.add_parser("map", help="squeal map: stability over angle of attack and speed (or mu0, lam); "
                                    "--nonlinear: the final state of the time integration")
    sp.add_argument("--alpha", "--angle-of-attack", dest="angle_of_attack", metavar="MIN:MAX:N",
                    help="angle of attack [rad], a range or one value (default 0.0005:0.03:50)")
    sp.add_argument("--speed", metavar="MIN:MAX:N", help="rolling speed [m/s] (default 1:30:50)")
    sp.add_argument("--mu0", metavar="MIN:MAX:N", help="static friction coefficient [-] (default 0.3)")
    sp.add_argument("--lam", metavar="MIN:MAX:N", help="falling ratio lambda [-] (default 0.2)")
    sp.add_argument("--kappa", metavar="MIN:MAX:N", help="friction-law parameter kappa [-] (default 0.05)")
    sp.add_argument("--normal-load", dest="normal_load", metavar="MIN:MAX:N", help="normal load [N] (default 51000)")
    sp.add_argument("--longitudinal-creepage", dest="longitudinal_creepage", metavar="MIN:MAX:N",
                    help="held longitudinal creepage xi [-] (default 0: the lateral law; the combined law otherwise)")
    sp.add_argument("--spin-creepage", dest="spin_creepage", metavar="MIN:MAX:N",
                    help="held spin creepage phi [1/m] (default 0)")
    sp.add_argument("--base", metavar="CSV", help="modal base CSV file (default: the shipped reconstruction)")
    sp.add_argument("--contact-position", dest="contact_position", metavar="M",
                    help="lateral contact position [m] in the base's phi@Y table (default 0); with --normal-contact "
                         "also a range MIN:MAX:N (an axis; phi and phi_normal move together)")
    sp.add_argument("--normal-contact", dest="normal_contact", action="store_true",
                    help="the coupled normal and lateral contact: each point named by its mechanism, falling friction "
                         "or mode coupling (docs/mode_coupling.md; needs the base's phi_normal column)")
    sp.add_argument("--contact-angle", dest="contact_angle", metavar="MIN:MAX:N",
                    help="contact angle [rad] in (-pi/2, pi/2), one value or a range (an axis); implies "
                         "--normal-contact (default the base's)")
    sp.add_argument("--track", metavar="PRESET|FILE.json|rigid",
                    help="the rail under the contact, fitted to states (docs/track.md): lateral, and vertical too "
                         "with --normal-contact")
    sp.add_argument("--track-position", dest="track_position", choices=("mid_span", "above_sleeper"),
                    default=None, help="with --track: where along the rail the wheel stands (default mid_span)")
    sp.add_argument("--json", action="store_true", help="print the map as one JSON object")
    sp.add_argument("--out", metavar="FILE.png", help="save the figure")
    from .nonlinear_map import add_options
    add_options(sp)   # --nonlinear and its options (nonlinear_map.py)
    sp.set_defaults(func=cmd_map)
