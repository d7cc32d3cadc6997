"""The wheel's cross-section: a closed polygon in the (r, z) half-plane, r > 0.

    r [m]: distance from the axle's axis;  z [m]: axial (lateral) coordinate.

Convention: z = 0 is the nominal rolling circle (the nominal contact point, r = the rolling
radius there) and z grows towards the flange; the lateral contact position Y [m] of the
contact module is this z. A profile file may shift it with a comment ``# nominal_contact_z_m: Z``.

CSV file: UTF-8, ``#`` comment lines, an optional header ``r,z``, then one vertex per row
(r, z in m), the polygon closed implicitly (the last vertex joins the first; a repeated
first vertex is dropped). Optional comments ``# key: value``: ``nominal_contact_z_m``,
``tread_m: YMIN, YMAX`` (the lateral range of contact positions, m from the rolling circle).

Checks: at least 3 vertices, finite numbers, r > 0 everywhere (the axis r = 0 is not part of
a wheel: it has a bore, and the 1/r terms of the harmonic strains need it), a positive area,
no self-intersection. The bore is the set of edges at the smallest r.

Geometry queries used by the other modules: the outer surface radius r_s(Y) at a lateral
position (the largest r where the line z = Y leaves the section: the tread point), the local
surface slope there, and the mid-line of the section (for each r the middle of the widest
interval of the section's crossing with the circle r = const), along which nodal circles
are counted.
"""
from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass, field

import numpy as np

from ..variables import WHEEL

from ..parameters import ValidationError

__all__ = ["Profile", "load_profile", "read_profile_text", "UNITS"]

_MAX_BYTES = 1024 * 1024
_MAX_VERTICES = 20000
_MAX_SIZE = WHEEL.var("wheel_radius").max   # [m]: the largest rolling radius the FMU accepts


def _segments_cross(p1, p2, p3, p4) -> bool:
    """Proper intersection of segments p1p2 and p3p4 (shared end points do not count)."""
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    d1, d2 = orient(p3, p4, p1), orient(p3, p4, p2)
    d3, d4 = orient(p1, p2, p3), orient(p1, p2, p4)
    return (d1 * d2 < 0) and (d3 * d4 < 0)


@dataclass(frozen=True, eq=False)
class Profile:
    """A wheel cross-section.

    r, z:                polygon vertices [m], counter-clockwise in the (r, z) plane
    nominal_contact_z:   z of the nominal rolling circle [m] (lateral position Y = z - this)
    tread:               (Y_min, Y_max) [m], the lateral range of contact positions
    name:                provenance (file name)
    """
    r: np.ndarray
    z: np.ndarray
    nominal_contact_z: float = 0.0
    tread: tuple | None = None
    name: str = field(default="profile")

    def __post_init__(self):
        r, z = np.asarray(self.r, float).ravel(), np.asarray(self.z, float).ravel()
        if len(r) > 1 and r[0] == r[-1] and z[0] == z[-1]:
            r, z = r[:-1], z[:-1]
        if len(r) >= 3 and len(r) == len(z) and np.all(np.isfinite(r)) and np.all(np.isfinite(z)):
            if self._signed_area(r, z) < 0:
                r, z = r[::-1].copy(), z[::-1].copy()
        for k, v in (("r", r), ("z", z)):
            v.setflags(write=False)
            object.__setattr__(self, k, v)
        self.validate()
        if self.tread is None:
            object.__setattr__(self, "tread", self._default_tread())
        object.__setattr__(self, "tread", (float(self.tread[0]), float(self.tread[1])))

    @staticmethod
    def _signed_area(r, z) -> float:
        return 0.5 * float(np.sum(r * np.roll(z, -1) - np.roll(r, -1) * z))

    def problems(self) -> list[str]:
        p = []
        r, z = self.r, self.z
        if len(r) != len(z):
            return [f"profile {self.name}: {len(r)} r values but {len(z)} z values"]
        if len(r) < 3:
            return [f"profile {self.name}: {len(r)} vertices; a closed polygon needs at least 3"]
        if len(r) > _MAX_VERTICES:
            return [f"profile {self.name}: {len(r)} vertices; at most {_MAX_VERTICES} allowed"]
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(z))):
            bad = int(np.flatnonzero(~(np.isfinite(r) & np.isfinite(z)))[0])
            return [f"profile {self.name}: vertex {bad + 1} = ({float(r[bad])!r}, {float(z[bad])!r}) is not finite"]
        if float(r.min()) <= 0:
            i = int(np.argmin(r))
            p.append(f"profile {self.name}: r = {float(r[i])!r} m at vertex {i + 1} is outside the allowed range "
                     f"(0, inf) m: the section must not reach the axis (a wheel has a bore)")
        extent = max(float(r.max()), float(z.max() - z.min()))
        if extent > _MAX_SIZE:   # before any meshing: a section in mm would take minutes, then fail elsewhere
            radial = float(r.max()) >= float(z.max() - z.min())
            i = int(np.argmax(r)) if radial else int(np.argmax(np.abs(z - z.mean())))
            what = (f"is {extent:.4g} m from the axis" if radial else f"makes the section {extent:.4g} m wide")
            p.append(f"profile {self.name}: vertex {i + 1} = ({float(r[i])!r}, {float(z[i])!r}) m {what}; allowed "
                     f"at most {_MAX_SIZE:g} m (the wheel_radius range of the variable table): coordinates are in m "
                     f"(a profile in mm? the wheel command reads one with --units mm)")
        seen = {}
        for i, key in enumerate(zip(r.tolist(), z.tolist())):   # a repeated vertex makes a zero-length edge
            if key in seen:
                p.append(f"profile {self.name}: vertex {i + 1} = ({key[0]!r}, {key[1]!r}) m repeats vertex "
                         f"{seen[key] + 1}; every vertex once (the polygon closes by itself)")
                return p
            seen[key] = i
        if True:
            n = len(r)
            pts = np.column_stack([r, z])
            for i in range(n):
                for j in range(i + 2, n):
                    if i == 0 and j == n - 1:
                        continue
                    if _segments_cross(pts[i], pts[(i + 1) % n], pts[j], pts[(j + 1) % n]):
                        p.append(f"profile {self.name}: edges {i + 1} and {j + 1} cross; the polygon must "
                                 "not intersect itself")
                        return p
        if abs(self._signed_area(r, z)) <= 1e-12:
            p.append(f"profile {self.name}: the polygon has zero area")
        if self.tread is not None:
            t0, t1 = self.tread
            if not (math.isfinite(t0) and math.isfinite(t1) and t0 < t1):
                p.append(f"profile {self.name}: tread = {self.tread!r} m must be two finite numbers, min < max")
        return p

    def validate(self) -> "Profile":
        p = self.problems()
        if p:
            raise ValidationError(p, "wheel profile")
        return self

    # -- geometry -----------------------------------------------------------------------
    @property
    def r_min(self) -> float:
        """Bore radius [m]."""
        return float(self.r.min())

    @property
    def bore_vertices(self) -> np.ndarray:
        """Indices of the vertices on the bore, r <= r_min (1 + 1e-9): two or more along an edge of a
        bore that can be clamped, one for a section that touches its smallest radius at a point."""
        return np.flatnonzero(self.r <= self.r_min + 1e-9 * max(1.0, self.r_max))

    @property
    def r_max(self) -> float:
        return float(self.r.max())

    @property
    def area(self) -> float:
        """Section area [m^2]."""
        return abs(self._signed_area(self.r, self.z))

    def volume(self) -> float:
        """Volume of the solid of revolution [m^3] (Pappus: 2 pi r_centroid A)."""
        r, z = self.r, self.z
        rn, zn = np.roll(r, -1), np.roll(z, -1)
        cross = r * zn - rn * z
        a = 0.5 * cross.sum()
        rc = ((r + rn) * cross).sum() / (6 * a)
        return 2 * math.pi * rc * abs(a)

    def _crossings(self, values, other, c):
        """Sorted coordinates (along ``other``) where the boundary crosses values = c."""
        v0, v1 = values, np.roll(values, -1)
        o0, o1 = other, np.roll(other, -1)
        hit = ((v0 - c) * (v1 - c) < 0) | ((v0 == c) & (v1 != c))
        t = (c - v0[hit]) / (v1[hit] - v0[hit])
        return np.sort(o0[hit] + t * (o1[hit] - o0[hit]))

    def surface_radius(self, y: float) -> float:
        """r_s(Y) [m]: the outer surface at lateral position Y [m] (the tread point)."""
        zc = self.nominal_contact_z + float(y)
        rs = self._crossings(self.z, self.r, zc)
        if len(rs) == 0:
            raise ValidationError([f"contact position = {y!r} m is outside the section's axial extent "
                                   f"[{self.z.min() - self.nominal_contact_z:g}, "
                                   f"{self.z.max() - self.nominal_contact_z:g}] m"], "contact position")
        return float(rs[-1])

    @property
    def rolling_radius(self) -> float:
        """r_s(0) [m]: the rolling radius at the nominal contact point."""
        return self.surface_radius(0.0)

    def surface_slope(self, y: float, dy: float = 1e-4) -> float:
        """atan(d r_s / d Y) [rad] at lateral position Y: the tread's inclination."""
        return math.atan((self.surface_radius(y + dy) - self.surface_radius(y - dy)) / (2 * dy))

    def _default_tread(self):
        """The interval around Y = 0 where r_s stays within 10 mm of the rolling radius."""
        zc = self.nominal_contact_z
        z0, z1 = float(self.z.min()) - zc, float(self.z.max()) - zc
        try:
            r0 = self.rolling_radius
        except ValidationError:
            return (z0, z1)
        ys = np.linspace(z0, z1, 801)[1:-1]
        ok = np.array([abs(self.surface_radius(y) - r0) <= 0.01 for y in ys])
        i0 = int(np.argmin(np.abs(ys)))
        lo = hi = i0
        while lo > 0 and ok[lo - 1]:
            lo -= 1
        while hi < len(ys) - 1 and ok[hi + 1]:
            hi += 1
        return (float(ys[lo]), float(ys[hi]))

    def midline(self, n: int = 200) -> np.ndarray:
        """(n, 2) points (r, z) [m] along the section from the bore to the outer radius: at each
        r the middle of the widest interval of material."""
        rs = np.linspace(self.r_min, self.r_max, n + 2)[1:-1]
        pts = []
        for rr in rs:
            zs = self._crossings(self.r, self.z, rr)
            if len(zs) < 2:
                continue
            iv = zs.reshape(-1, 2) if len(zs) % 2 == 0 else zs[:len(zs) // 2 * 2].reshape(-1, 2)
            k = int(np.argmax(iv[:, 1] - iv[:, 0]))
            pts.append((rr, 0.5 * (iv[k, 0] + iv[k, 1])))
        return np.array(pts)

    def to_csv_text(self) -> str:
        out = io.StringIO()
        out.write(f"# wheel cross-section {self.name}: r, z in m; z = 0 at the nominal rolling circle\n")
        out.write(f"# nominal_contact_z_m: {self.nominal_contact_z!r}\n")
        out.write(f"# tread_m: {self.tread[0]!r}, {self.tread[1]!r}\n")
        out.write("r,z\n")
        for a, b in zip(self.r, self.z):
            out.write(f"{float(a)!r},{float(b)!r}\n")
        return out.getvalue()


UNITS = {"m": 1.0, "mm": 1e-3}


def read_profile_text(text: str, source: str = "<text>", units: str = "m") -> Profile:
    """Parse the profile CSV format of the module docstring; ``units``: of the vertices, m or mm (the
    comments' values keep their own unit, m)."""
    if units not in UNITS:
        raise ValidationError([f"units = {units!r} is not one of {', '.join(UNITS)}"], "wheel profile")
    scale, unit = UNITS[units], units
    meta, rows, p = {}, [], []
    body = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            if ":" in s:
                k, v = s[1:].split(":", 1)
                meta[k.strip()] = v.strip()
            continue
        body.append((lineno, s))
    data = [(n, s) for n, s in body if s.replace(" ", "").replace("\t", "").lower() not in ("r,z", "r;z", "rz")]
    if data and not any("," in s for _, s in data):
        n, s = data[0]   # not comma-separated at all: one message, not one a line
        sep = "';'" if ";" in s else "tabs" if "\t" in s else "spaces" if " " in s.strip() else "nothing"
        raise ValidationError([f"{source}: the values are separated by {sep} (line {n}: {s!r}); the profile is "
                               "comma-separated: one vertex 'r,z' in m a line"], "wheel profile")
    seen, repeats = {}, []
    for lineno, s in body:
        cells = next(csv.reader(io.StringIO(s)))
        if [c.strip().lower() for c in cells] == ["r", "z"]:
            continue
        if len(cells) != 2:
            p.append(f"{source} line {lineno}: {len(cells)} fields, expected 2 (r, z in {unit})")
            continue
        try:
            row = (float(cells[0]) * scale, float(cells[1]) * scale)
        except ValueError:
            p.append(f"{source} line {lineno}: {s!r} is not two numbers (r, z in {unit})")
            continue
        if row in seen:
            repeats.append((lineno, s, seen[row], len(rows)))
        seen.setdefault(row, lineno)
        rows.append(row)
    for lineno, s, first, index in repeats:   # a last vertex that closes the polygon on the first is allowed
        if not (index == len(rows) - 1 and rows[index] == rows[0]):
            p.append(f"{source} line {lineno}: vertex {s!r} repeats line {first}; every vertex once (the "
                     "polygon closes by itself)")
    kw = {}
    for key, conv in (("nominal_contact_z_m", lambda v: float(v)),
                      ("tread_m", lambda v: tuple(float(x) for x in v.split(",")))):
        if key in meta:
            try:
                kw[key] = conv(meta[key])
                if key == "tread_m" and len(kw[key]) != 2:
                    raise ValueError
            except ValueError:
                p.append(f"{source}: comment {key} = {meta[key]!r} is not "
                         f"{'a number' if key == 'nominal_contact_z_m' else 'two numbers YMIN, YMAX'}")
    if p:
        raise ValidationError(p[:20], "wheel profile")
    arr = np.array(rows, float).reshape(-1, 2)
    return Profile(arr[:, 0], arr[:, 1], nominal_contact_z=kw.get("nominal_contact_z_m", 0.0),
                   tread=kw.get("tread_m"), name=source)


def load_profile(path, units: str = "m") -> Profile:
    """Read a profile CSV file (text only; directories, binary or >1 MB files are refused), its vertices in
    ``units`` (m or mm)."""
    where = os.fspath(path)
    if not os.path.isfile(where):
        raise ValidationError([f"profile = {where!r}: no such file"], "wheel profile")
    if os.path.getsize(where) > _MAX_BYTES:
        raise ValidationError([f"profile = {where!r}: larger than {_MAX_BYTES} bytes"], "wheel profile")
    with open(where, "rb") as fh:
        raw = fh.read()
    if b"\x00" in raw:
        raise ValidationError([f"profile = {where!r} is binary, not a CSV text file"], "wheel profile")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ValidationError([f"profile = {where!r} is not UTF-8 text"], "wheel profile") from None
    return read_profile_text(text, source=os.path.basename(where), units=units)
