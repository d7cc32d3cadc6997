"""The wheel's modes from its cross-section: every harmonic n = 0..N solved, classified, named.

For each harmonic n (``assembly``: K(n) = c_n (K0 + n K1 + n^2 K2), M = c_n M1), the
eigenproblem K(n) x = omega^2 M x (``solve``, x^T M x = 1) gives the modes with n nodal
diameters; ``classify`` names them (``0L2``: 0 nodal circles, axial, 2 nodal diameters).
Each n >= 1 mode is one of a pair (cos n theta and its twin sin n theta) of equal frequency;
the result lists the cos member (the one that moves the contact point at theta = 0), with
``multiplicity`` 2, and n = 0 modes with multiplicity 1.

The matrices are assembled once per mesh (the n-dependence is a sparse sum), each harmonic
factorized once; BLAS runs single-threaded in the eigen-solver (ARPACK's small dense
steps are slower with threads on a shared machine: 7x, bench/results_wheel.md).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .assembly import HarmonicMatrices, assemble
from .classify import family_of, ranked_circles, section_energies, unique_names
from .profile import Profile
from .settings import FESettings, WheelMaterial

__all__ = ["WheelModes", "wheel_modes", "default_element_size", "bore_dofs"]


def default_element_size(profile: Profile) -> float:
    """Default target element size [m]: 1/60 of the section's larger extent (6.05 mm for the
    generic wheel, graded at its singular corners: its first 30 modes converged to 0.1 %,
    bench/results_wheel.md)."""
    return max(profile.r_max - profile.r_min, float(np.ptp(profile.z))) / 60.0


def bore_dofs(mats: HarmonicMatrices, profile: Profile) -> np.ndarray:
    """The DOFs on the bore (r = r_min), all three components."""
    tol = 1e-9 * max(1.0, profile.r_max)
    return mats.basis.get_dofs(lambda x: x[0] <= profile.r_min + tol).all()


@dataclass(frozen=True, eq=False)
class WheelModes:
    """Modes of a wheel (the cos members of each harmonic), in increasing frequency.

    harmonic:      n, nodal diameters [-]
    frequency_hz:  f [Hz]
    circles:       nodal circles [-]
    family:        "L" axial, "R" radial, "C" circumferential, "rigid"
    names:         the paper's names (``0L2``), unique
    modal_mass:    x^T M x [kg] of the 3-D mode (1: mass-normalized)
    multiplicity:  1 (n = 0) or 2 (n >= 1: the cos/sin pair)
    vectors:       (ndof, m) amplitudes U, W, V [m per unit modal coordinate] (skfem layout)
    """
    profile: Profile
    material: WheelMaterial
    settings: FESettings
    matrices: HarmonicMatrices
    harmonic: np.ndarray
    frequency_hz: np.ndarray
    circles: np.ndarray
    family: tuple
    names: tuple
    modal_mass: np.ndarray
    vectors: np.ndarray
    seconds: float = 0.0
    energies: np.ndarray = field(default=None, repr=False)   # (3, m) T_U, T_W, T_V (classify.section_energies)

    @property
    def n_modes(self) -> int:
        return len(self.frequency_hz)

    @property
    def multiplicity(self) -> np.ndarray:
        return np.where(self.harmonic == 0, 1, 2)

    @property
    def n_elements(self) -> int:
        return int(self.matrices.basis.mesh.t.shape[1])

    @property
    def n_dofs(self) -> int:
        return int(self.matrices.ndofs)

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"mode {name!r} not found; modes: {', '.join(self.names)}") from None

    def _scalar_basis(self):
        from skfem import Basis, ElementQuad2, ElementTriP2, MeshQuad
        mesh = self.matrices.basis.mesh
        return Basis(mesh, ElementQuad2() if isinstance(mesh, MeshQuad) else ElementTriP2(), intorder=2)

    def components(self, i=None) -> np.ndarray:
        """(3, nnodes, m) nodal amplitudes U, W, V [m] of modes i (all by default) at
        ``node_coordinates`` (the quadratic element's nodes)."""
        idx = self.matrices.basis.split_indices()
        X = self.vectors if i is None else self.vectors[:, np.atleast_1d(i)]
        return np.stack([X[idx[c]] for c in range(3)])

    @property
    def node_coordinates(self) -> np.ndarray:
        """(2, nnodes) r, z [m] of the nodes of ``components``."""
        return self.matrices.basis.doflocs[:, self.matrices.basis.split_indices()[0]]

    def evaluate(self, points: np.ndarray, i=None) -> np.ndarray:
        """(3, npoints, m) amplitudes U, W, V [m] at points (2, npoints) (r, z) [m] inside the section."""
        pts = np.asarray(points, float).reshape(2, -1)
        P = self._scalar_basis().probes(pts)
        comp = self.components(i)
        return np.stack([P @ comp[c] for c in range(3)])

    def table(self) -> str:
        rows = [f"{'#':>3} {'name':>8} {'n':>3} {'circ':>4} {'fam':>5} {'f [Hz]':>10} {'mult':>4}"]
        for k in range(self.n_modes):
            rows.append(f"{k + 1:>3} {self.names[k]:>8} {int(self.harmonic[k]):>3} {int(self.circles[k]):>4} "
                        f"{self.family[k]:>5} {self.frequency_hz[k]:>10.2f} {int(self.multiplicity[k]):>4}")
        return "\n".join(rows)

    def plot(self, modes=None, scale: float = 0.08, ncols: int = 4, fig=None):
        """Mode shapes on the cross-section: the deformed section (U, W, scaled to ``scale`` x the
        section's size) over the undeformed one, coloured by |V| (circumferential). ``modes``:
        names or positions (default: the first 12 elastic modes)."""
        import matplotlib.pyplot as plt
        from matplotlib.collections import PolyCollection

        if modes is None:
            modes = [k for k in range(self.n_modes) if self.family[k] != "rigid"][:12]
        idx = [self.index(m) if isinstance(m, str) else int(m) for m in modes]
        nrows = max(1, math.ceil(len(idx) / ncols))
        if fig is None:
            fig = plt.figure(figsize=(3.0 * min(ncols, len(idx)), 3.6 * nrows))
        mesh = self.matrices.basis.mesh
        corners = mesh.t[:3] if mesh.t.shape[0] == 3 else mesh.t[:4]
        size = max(self.profile.r_max - self.profile.r_min, float(np.ptp(self.profile.z)))
        # nodal amplitudes at the mesh vertices (the first nnodes DOFs of the scalar layout)
        comp = self.components(idx)[:, :mesh.p.shape[1]]
        for j, k in enumerate(idx):
            ax = fig.add_subplot(nrows, min(ncols, len(idx)), j + 1)
            U, W, V = comp[0][:, j], comp[1][:, j], comp[2][:, j]
            amp = max(np.abs(U).max(), np.abs(W).max(), np.abs(V).max(), 1e-300)
            s = scale * size / amp
            ax.fill(self.profile.z, self.profile.r, facecolor="none", edgecolor="0.6", lw=0.8, ls="--")
            zz, rr = mesh.p[1] + s * W, mesh.p[0] + s * U
            polys = np.stack([np.column_stack([zz[c], rr[c]]) for c in corners.T])
            pc = PolyCollection(polys, array=np.abs(V)[corners].mean(axis=0), cmap="viridis",
                                edgecolors="k", linewidths=0.1)
            ax.add_collection(pc)
            ax.set_aspect("equal")
            ax.autoscale_view()
            ax.set_title(f"{self.names[k]}  {self.frequency_hz[k]:.1f} Hz", fontsize=9)
            ax.set_xlabel("z [m]", fontsize=7)
            ax.set_ylabel("r [m]", fontsize=7)
            ax.tick_params(labelsize=6)
        fig.suptitle(f"{self.profile.name}: mode shapes (deformed over undeformed, colour |u_theta|)", fontsize=9)
        fig.tight_layout()
        return fig

    def to_dict(self) -> dict:
        return {"modes": [{"name": self.names[k], "n": int(self.harmonic[k]), "circles": int(self.circles[k]),
                           "family": self.family[k], "frequency_hz": float(self.frequency_hz[k]),
                           "modal_mass_kg": float(self.modal_mass[k])} for k in range(self.n_modes)],
                "n_elements": self.n_elements, "n_dofs": self.n_dofs, "seconds": self.seconds}


def wheel_modes(profile: Profile, material: WheelMaterial = WheelMaterial(),
                settings: FESettings = FESettings(), mesh=None) -> WheelModes:
    """All modes of harmonics 0..settings.max_harmonic up to settings.fmax [Hz]."""
    from threadpoolctl import threadpool_limits

    from .mesh import mesh_profile
    from .solve import solve_harmonic

    material.validate()
    settings.validate()
    t0 = time.perf_counter()
    if mesh is None:
        h = settings.element_size or default_element_size(profile)
        mesh = mesh_profile(profile, h, quads=settings.quads)
    mats = assemble(mesh, material.youngs_modulus, material.poisson_ratio, material.density)
    ndof = mats.ndofs
    fixed = bore_dofs(mats, profile) if settings.bore == "clamped" else np.zeros(0, dtype=np.int64)
    free = np.setdiff1d(np.arange(ndof), fixed)
    H, F, X = [], [], []
    with threadpool_limits(limits=1, user_api="blas"):
        k0 = 8
        for n in range(settings.max_harmonic + 1):
            f, x = solve_harmonic(mats.stiffness(n), mats.mass(n), free, settings.fmax, k0=k0)
            k0 = max(6, len(f) + 3)     # the next harmonic has about as many modes below fmax
            H.append(np.full(len(f), n))
            F.append(f)
            X.append(x)
    harmonic = np.concatenate(H).astype(int)
    freq = np.concatenate(F)
    vecs = np.hstack(X) if X else np.zeros((ndof, 0))
    order = np.lexsort((harmonic, freq))
    harmonic, freq, vecs = harmonic[order], freq[order], vecs[:, order]
    energies = section_energies(mats, vecs)
    fam = family_of(energies)
    fmax_n = {n: freq[harmonic == n].max() for n in np.unique(harmonic)}
    for k in range(len(freq)):
        if freq[k] < 1e-3 * fmax_n[harmonic[k]]:
            fam[k] = "rigid"
    circles = ranked_circles(fam, harmonic, freq)
    names = [f"RB{harmonic[k]}" if fam[k] == "rigid" else f"{circles[k]}{fam[k]}{harmonic[k]}"
             for k in range(len(freq))]
    modal_mass = np.einsum("ij,ij->j", vecs, np.column_stack(
        [mats.mass(int(n)) @ vecs[:, k] for k, n in enumerate(harmonic)]) if len(freq) else vecs)
    return WheelModes(profile, material, settings, mats, harmonic, freq, circles, tuple(fam),
                      tuple(unique_names(names)), modal_mass, vecs, time.perf_counter() - t0, energies)
