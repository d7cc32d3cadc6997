"""The mode shapes at the contact point, in the contact's tangential (lateral) direction.

The contact point at lateral position Y [m] (from the nominal rolling circle, positive
towards the flange) is the tread point (r_s(Y), z = Y) of the section (``Profile``). The
contact plane is tilted by the contact angle beta [rad] about the rolling direction; its
lateral tangent, in the (r, z) plane, is

    t = cos(beta) e_z + sin(beta) e_r        (beta > 0: t rises in r towards the flange, as a
                                              tread that rises towards the flange does)

so the tangential mode shape of a mode with amplitudes (U, W) at the contact point is

    phi(Y) = cos(beta) W(r_s(Y), Y) + sin(beta) U(r_s(Y), Y)          [m per unit modal coordinate]

The contact is at theta = 0. A mode with n >= 1 is a pair; its cos member has u_r = U cos n theta,
u_z = W cos n theta, so at theta = 0 its displacement is (U, W) itself, while the sin member has
zero radial and axial displacement there (it moves the contact point only circumferentially,
which is not the lateral direction): of each pair only the cos member enters the base. Both are
mass-normalized with the 3-D kinetic energy, whose theta integral is c_n = 2 pi for n = 0 and pi
for n >= 1 (``assembly``); a mass-normalized cos member therefore has |U|, |W| larger by sqrt(2)
than an n = 0 mode of the same shape. The rigid wheelset's three 10 Hz modes (not in an FE
model of the wheel clamped at its bore) are added from the shipped base when asked.

The normal n = cos(beta) e_r - sin(beta) e_z (out of the wheel, into the rail) gives the normal
mode shape at the nominal contact point, the base's ``phi_normal`` column (the coupled
contact's, physics/mode_coupling.py):

    phi_n = cos(beta) U(r_s(0), 0) - sin(beta) W(r_s(0), 0)                [m per unit modal coordinate]

and the same at the table's positions (the ``phi_normal@Y`` columns). The rigid wheelset modes
WS1-WS3 are lateral: their phi_n is 0.

Between the positions of a table, phi is interpolated linearly (the agreed ``phi@Y`` columns;
the library's ModalBase carries the table and does the interpolation).
"""
from __future__ import annotations

import math

import numpy as np

from ..parameters import ValidationError, check_range
from .settings import DampingModel

__all__ = ["phi_at", "normal_at", "phi_table", "tread_positions", "WheelBase", "wheel_base"]


def _contact_points(modes, positions) -> np.ndarray:
    prof = modes.profile
    y = np.atleast_1d(np.asarray(positions, float))
    lo, hi = prof.tread
    p: list[str] = []
    for v in y:
        check_range(p, "contact position", v, lo, hi, unit="m")
    if p:
        raise ValidationError(p[:5], "contact position")
    inward = 1e-9 * prof.r_max
    r = np.array([prof.surface_radius(v) - inward for v in y])
    return np.vstack([r, prof.nominal_contact_z + y])


def phi_at(modes, positions, contact_angle: float = 0.0) -> np.ndarray:
    """(npositions, m) tangential mode shapes phi [m per unit modal coordinate] at lateral positions [m]."""
    p: list[str] = []
    check_range(p, "contact angle", contact_angle, -0.5, 0.5, unit="rad")
    if p:
        raise ValidationError(p, "contact angle")
    pts = _contact_points(modes, positions)
    val = modes.evaluate(pts)                      # (3, npos, m): U, W, V
    return math.cos(contact_angle) * val[1] + math.sin(contact_angle) * val[0]


def normal_at(modes, positions, contact_angle: float = 0.0) -> np.ndarray:
    """(npositions, m) normal mode shapes phi_n [m per unit modal coordinate] at lateral positions [m]."""
    p: list[str] = []
    check_range(p, "contact angle", contact_angle, -0.5, 0.5, unit="rad")
    if p:
        raise ValidationError(p, "contact angle")
    val = modes.evaluate(_contact_points(modes, positions))
    return math.cos(contact_angle) * val[0] - math.sin(contact_angle) * val[1]


def tread_positions(profile, step: float = 0.005) -> np.ndarray:
    """Lateral positions [m] every ``step`` across the profile's tread (0 included)."""
    lo, hi = profile.tread
    k0, k1 = math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)
    return np.round(np.arange(k0, k1 + 1) * step, 12)


def phi_table(modes, positions=None, contact_angle: float = 0.0):
    """(positions [m], phi (npositions, m)) across the tread (default: every 5 mm)."""
    y = tread_positions(modes.profile) if positions is None else np.asarray(positions, float)
    return y, phi_at(modes, y, contact_angle)


class WheelBase:
    """A modal base from an FE wheel, with phi tabulated over the tread.

    base:          the library's ModalBase (phi at the nominal contact point Y = 0, the phi(Y)
                   table in ``phi_table_positions`` / ``phi_table``) for stability, simulate, the FMUs
    modes:         the WheelModes it came from (None when read back from a file)
    contact_angle: beta [rad]
    source:        provenance text
    """

    def __init__(self, base, contact_angle, source, modes=None):
        self.base, self.contact_angle, self.source, self.modes = base, float(contact_angle), source, modes

    @property
    def positions(self) -> np.ndarray:
        """Lateral positions Y [m] of the table."""
        return self.base.phi_table_positions

    @property
    def table(self) -> np.ndarray:
        """(npositions, n_modes) phi(Y_j) [m per unit modal coordinate], columns in base order."""
        return self.base.phi_table.T

    def phi(self, y: float) -> np.ndarray:
        """phi at lateral position y [m], linear between the table's positions (the library's
        interpolation, ``ModalBase.phi_at``)."""
        return self.base.phi_at(y)

    def plot(self, modes=None):
        """phi(Y) of the named modes (default: the axial 0-circle ones) across the tread."""
        import matplotlib.pyplot as plt
        names = self.base.names
        modes = modes or [n for n in names if len(n) >= 3 and n[:2] == "0L"]
        fig, ax = plt.subplots(figsize=(6, 4))
        for nm in modes:
            ax.plot(self.positions * 1e3, self.table[:, names.index(nm)], marker=".", label=nm)
        ax.set_xlabel("lateral contact position Y [mm] (+ towards the flange)")
        ax.set_ylabel("phi [m per unit modal coordinate]")
        ax.legend(fontsize=7, ncol=2)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        return fig


def _rigid_area(ws, modes) -> np.ndarray:
    """A_i = S sigma_i(f_i) g_i of the rigid wheelset modes by the radiation model with this wheel's
    geometry (physics/radiation.py: g_i = Phi_i^2, the formula's sigma), the level they have without
    a column."""
    from ..physics.geometry import WheelGeometry
    from ..physics.radiation import ModalRadiation, RadiationParameters
    geo = WheelGeometry.of_profile(modes.profile, modes.material.density)
    params = RadiationParameters(**geo.parameters())
    model = ModalRadiation(ws, params)
    return np.array([params.area * model.sigma([f])[0, i] * model.g[i] for i, f in enumerate(ws.frequency_hz)])


def wheel_base(modes, contact_angle: float = 0.0, damping: DampingModel = DampingModel(),
               wheelset_modes: bool = True, positions=None, radiation=None) -> WheelBase:
    """The ModalBase of ``modes`` at contact angle [rad]: phi at the nominal contact point
    (Y = 0) and tabulated at ``positions`` [m] (default every 5 mm across the tread).

    Rigid-body modes (free bore, 0 Hz) are left out (a ModalBase needs f > 0). With
    ``wheelset_modes`` the shipped base's three 10 Hz rigid-wheelset modes (WS1-WS3, xi = 0.8)
    are added, their phi the same at every position. ``radiation`` (wheel/radiation.ModeRadiation of
    these modes) gives the base's ``radiation_area_m2`` column: the BEM's A_i for the elastic modes,
    and for the rigid wheelset modes the radiation model's own value at f_i (they have no FE shape).
    ``base.at_contact_position(y)`` is the base at one contact position."""
    from ..physics.geometry import WheelGeometry
    from ..physics.modal import ModalBase, default_base

    damping.validate()
    keep = [k for k in range(modes.n_modes) if modes.family[k] != "rigid"]
    y = tread_positions(modes.profile) if positions is None else np.asarray(positions, float)
    if len(y) < 2 or np.any(np.diff(y) <= 0):
        raise ValidationError([f"positions = {[float(v) for v in y]!r} m must be at least two, strictly increasing"],
                              "positions")
    ph0 = phi_at(modes, [0.0], contact_angle)[0][keep]
    pn0 = normal_at(modes, [0.0], contact_angle)[0][keep]
    ntab = normal_at(modes, y, contact_angle)[:, keep]
    tab = phi_at(modes, y, contact_angle)[:, keep]
    names = [modes.names[k] for k in keep]
    freq = np.array(modes.frequency_hz[keep])
    given = {sel for sel, _ in damping.per_mode}
    unknown = sorted(sel for sel in given if sel not in modes.names
                     and not (sel[:1] == "n" and sel[1:].isdigit() and int(sel[1:]) in set(modes.harmonic.tolist())))
    if unknown:
        raise ValidationError([f"damping of {', '.join(unknown)}: no such mode or harmonic in this wheel's modes "
                               f"(names {', '.join(modes.names[:10])}{', ...' if modes.n_modes > 10 else ''}; harmonics "
                               f"n0..n{int(modes.harmonic.max())})"], "damping")
    zeta = np.array([damping.ratio(modes.family[k], modes.names[k], int(modes.harmonic[k])) for k in keep])
    mass = np.array(modes.modal_mass[keep])
    phis = np.array(ph0)
    area = None
    if radiation is not None:
        own = dict(zip(radiation.names, radiation.radiation_area))
        missing = [nm for nm in names if nm not in own]
        if missing:
            raise ValidationError([f"radiation has no value for mode(s) {', '.join(missing[:8])}"], "radiation")
        area = np.array([own[nm] for nm in names])
    if wheelset_modes:
        ws = default_base().select(["WS1", "WS2", "WS3"])
        names = list(ws.names) + names
        freq = np.concatenate([ws.frequency_hz, freq])
        zeta = np.concatenate([ws.damping_ratio, zeta])
        mass = np.concatenate([ws.modal_mass, mass])
        phis = np.concatenate([ws.phi, phis])
        pn0 = np.concatenate([np.zeros(3), pn0])
        ntab = np.hstack([np.zeros((len(y), 3)), ntab])
        tab = np.hstack([np.tile(ws.phi, (len(y), 1)), tab])
        if area is not None:
            area = np.concatenate([_rigid_area(ws, modes), area])
    order = np.argsort(freq, kind="stable")
    prof, mat = modes.profile, modes.material
    source = (f"squeal_model.wheel FE base of {prof.name}: E {mat.youngs_modulus:g} Pa, nu {mat.poisson_ratio:g}, "
              f"rho {mat.density:g} kg/m^3, bore {modes.settings.bore}, harmonics 0..{modes.settings.max_harmonic}, "
              f"f <= {modes.settings.fmax:g} Hz, {modes.n_elements} quadratic elements")
    desc = "\n".join([
        f"source: {source}",
        f"contact_angle_rad: {float(contact_angle)!r}",
        "phi: tangential mode shape at the contact point [m per unit modal coordinate], mass-normalized "
        "(cos member of each n >= 1 pair; the sin member has phi = 0 and is left out); phi@Y: at lateral "
        "position Y [m] from the rolling circle, + towards the flange; phi_normal: along the contact normal "
        "(out of the wheel) at Y = 0, phi_normal@Y at the phi@Y positions, 0 for the wheelset modes",
        f"damping: axial {damping.axial:g}, radial {damping.radial:g}, circumferential {damping.circumferential:g} "
        "(default 1e-4: Table 2's free damping)"
        + ("; per mode " + ", ".join(f"{sel} {xi:g}" for sel, xi in damping.per_mode) if damping.per_mode else ""),
        "wheelset modes WS1-WS3: the shipped base's rigid 10 Hz modes" if wheelset_modes else
        "no rigid wheelset modes"]
        + (["radiation_area_m2: each mode's sound power per mean-square modal velocity over rho0 c0, at its own "
            "frequency [m^2 per unit modal coordinate^2], from its FE shape by the axisymmetric BEM "
            "(wheel/radiation.py, c0 = 343 m/s); the wheelset modes' by the family formula"] if area is not None else []) + WheelGeometry.of_profile(prof, mat.density).to_lines())
    base = ModalBase(numbers=np.arange(1, len(names) + 1), names=[names[i] for i in order],
                     frequency_hz=freq[order], damping_ratio=zeta[order], modal_mass=mass[order], phi=phis[order],
                     description=desc, phi_table_positions=y, phi_table=tab[:, order].T, phi_normal=pn0[order],
                     phi_normal_table=ntab[:, order].T, radiation_area=None if area is None else area[order])
    from ..physics.wheel_model import with_unstable_line
    return WheelBase(with_unstable_line(base), contact_angle, source, modes)   # the FMU's All_unstable_* of it
