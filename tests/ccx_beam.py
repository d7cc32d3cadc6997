"""The CalculiX model of the import tests: a steel cantilever beam, clamped at z = 0, length
L = 1 m along z, section b = 0.04 m (x) by h = 0.02 m (y), 10 C3D20 elements, *FREQUENCY of
the first 4 modes (y bending 1, x bending 1, y bending 2, x bending 2).

Its modes are known (Euler-Bernoulli, mass-normalized): f_n = (beta_n L)^2 / (2 pi L^2)
sqrt(E I / (rho A)), beta_1 L = 1.87510, beta_2 L = 4.69409, and the tip amplitude of every
mass-normalized cantilever mode is |phi_n(L)| = 2 / sqrt(rho A L). tests/data/beam_modes.frd and
.dat were written by ``ccx`` (CalculiX 2.20, Debian's calculix-ccx) from ``beam_input()``.
"""
import math

L, B, H, NE = 1.0, 0.04, 0.02, 10
E, NU, RHO = 2.1e11, 0.3, 7850.0


def node_id(i, j, k):
    """Node at cross-section grid (i, j) in 0..2 (x, y) and level k in 0..2 NE (z)."""
    return k * 9 + j * 3 + i + 1


def beam_input() -> str:
    nodes = {}
    for k in range(2 * NE + 1):
        for j in range(3):
            for i in range(3):
                if (i == 1 and j == 1) or (k % 2 == 1 and (i == 1 or j == 1)):
                    continue
                nodes[node_id(i, j, k)] = (-B / 2 + i * B / 2, -H / 2 + j * H / 2, k * L / (2 * NE))
    out = ["*HEADING", "cantilever beam for squeal_model import tests", "*NODE, NSET=NALL"]
    out += [f"{n}, {x!r}, {y!r}, {z!r}" for n, (x, y, z) in sorted(nodes.items())]
    out.append("*ELEMENT, TYPE=C3D20, ELSET=EALL")
    for e in range(NE):
        k0, k1, k2 = 2 * e, 2 * e + 1, 2 * e + 2
        c = node_id
        el = [c(0, 0, k0), c(2, 0, k0), c(2, 2, k0), c(0, 2, k0), c(0, 0, k2), c(2, 0, k2), c(2, 2, k2), c(0, 2, k2),
              c(1, 0, k0), c(2, 1, k0), c(1, 2, k0), c(0, 1, k0), c(1, 0, k2), c(2, 1, k2), c(1, 2, k2), c(0, 1, k2),
              c(0, 0, k1), c(2, 0, k1), c(2, 2, k1), c(0, 2, k1)]
        out.append(f"{e + 1}, " + ", ".join(map(str, el[:15])) + ",")
        out.append(", ".join(map(str, el[15:])))
    out.append("*NSET, NSET=FIX")
    out += [f"{n}," for n, p in sorted(nodes.items()) if p[2] == 0.0]
    out += ["*BOUNDARY", "FIX, 1, 3", "*MATERIAL, NAME=STEEL", "*ELASTIC", f"{E:g}, {NU}", "*DENSITY", f"{RHO}",
            "*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL", "*STEP", "*FREQUENCY", "4", "*NODE FILE", "U", "*END STEP"]
    return "\n".join(out) + "\n"


def euler_bernoulli_hz():
    """[(bending axis, f [Hz])] of the first four modes, in frequency order."""
    area = B * H
    out = []
    for bl in (1.87510407, 4.69409113):
        for name, inertia in (("y", B * H ** 3 / 12), ("x", H * B ** 3 / 12)):
            out.append((name, bl ** 2 / (2 * math.pi * L ** 2) * math.sqrt(E * inertia / (RHO * area))))
    return sorted(out, key=lambda p: p[1])


TIP_AMPLITUDE = 2.0 / math.sqrt(RHO * B * H * L)   # |phi_n(L)| [kg^-1/2]
