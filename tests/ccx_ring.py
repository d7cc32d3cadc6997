"""An independent 3-D computation for the wheel tests: a ring section revolved into a 3-D mesh of
20-node hexahedra (C3D20, mid-side nodes on the exact arcs), its natural frequencies by
CalculiX (``ccx``, *FREQUENCY, Lanczos). Used by tests/test_wheel_ccx.py and bench/bench_wheel.py."""
from __future__ import annotations

import math
import re
import subprocess
from pathlib import Path

import numpy as np

# C3D20 node order as lattice offsets (xi = r, eta = theta, zeta = z), Abaqus/CalculiX convention
_C3D20 = [(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0), (0, 0, 2), (2, 0, 2), (2, 2, 2), (0, 2, 2),
          (1, 0, 0), (2, 1, 0), (1, 2, 0), (0, 1, 0), (1, 0, 2), (2, 1, 2), (1, 2, 2), (0, 1, 2),
          (0, 0, 1), (2, 0, 1), (2, 2, 1), (0, 2, 1)]


def write_ring_inp(path, r0, r1, z0, z1, nr, nz, nt, E, nu, rho, n_modes, clamped=True, shapes=False):
    """Write the .inp of the ring [r0, r1] x [z0, z1] [m] revolved (nr x nz x nt elements);
    with ``shapes`` the mode shapes go to the .frd file (*NODE FILE, U). Returns (nodes, elements)
    and, with ``shapes``, also {node id: (r, theta, z)}."""
    ir, jt, kz = 2 * nr + 1, 2 * nt, 2 * nz + 1
    r = np.linspace(r0, r1, ir)
    t = np.arange(jt) * (2 * math.pi / jt)
    z = np.linspace(z0, z1, kz)
    ids = {}
    elems = []
    for a in range(nr):
        for b in range(nt):
            for c in range(nz):
                conn = []
                for di, dj, dk in _C3D20:
                    key = (2 * a + di, (2 * b + dj) % jt, 2 * c + dk)
                    if key not in ids:
                        ids[key] = len(ids) + 1
                    conn.append(ids[key])
                elems.append(conn)
    lines = ["*HEADING", "ring revolved, squeal_model wheel test", "*NODE"]
    for (i, j, k), nid in sorted(ids.items(), key=lambda kv: kv[1]):
        lines.append(f"{nid}, {r[i] * math.cos(t[j]):.12e}, {r[i] * math.sin(t[j]):.12e}, {z[k]:.12e}")
    lines.append("*ELEMENT, TYPE=C3D20, ELSET=EALL")
    for e, conn in enumerate(elems, start=1):
        s = [str(e)] + [str(c) for c in conn]
        lines.append(", ".join(s[:16]) + ",")
        lines.append(", ".join(s[16:]))
    if clamped:
        bore = sorted(nid for (i, j, k), nid in ids.items() if i == 0)
        lines.append("*NSET, NSET=BORE")
        lines += [", ".join(str(x) for x in bore[q:q + 16]) for q in range(0, len(bore), 16)]
        lines += ["*BOUNDARY", "BORE, 1, 3"]
    lines += ["*MATERIAL, NAME=STEEL", "*ELASTIC", f"{E:.10e}, {nu}", "*DENSITY", f"{rho}",
              "*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL", "*STEP", "*FREQUENCY", f"{n_modes}"]
    lines += (["*NODE FILE", "U"] if shapes else []) + ["*END STEP"]
    Path(path).write_text("\n".join(lines) + "\n")
    if shapes:
        return len(ids), len(elems), {nid: (r[i], t[j], z[k]) for (i, j, k), nid in ids.items()}
    return len(ids), len(elems)


def read_mode_shapes(frd_path) -> list:
    """The DISP blocks of a CalculiX .frd file: one {node id: (ux, uy, uz)} per mode, in order."""
    modes, cur = [], None
    for line in Path(frd_path).read_text().splitlines():
        if line.startswith(" -4  DISP"):
            cur = {}
            modes.append(cur)
        elif cur is not None and line.startswith(" -1"):
            nid = int(line[3:13])
            cur[nid] = tuple(float(line[13 + 12 * q:25 + 12 * q]) for q in range(3))
        elif cur is not None and line.startswith(" -3"):
            cur = None
    return modes


def read_frequencies(dat_path) -> np.ndarray:
    """The CYCLES/TIME column of the eigenvalue table of a CalculiX .dat file [Hz]."""
    text = Path(dat_path).read_text()
    block = text.split("E I G E N V A L U E   O U T P U T", 1)[1]
    out = []
    for line in block.splitlines():
        m = re.match(r"\s*(\d+)\s+([-+0-9.Ee]+)\s+([-+0-9.Ee]+)\s+([-+0-9.Ee]+)\s+([-+0-9.Ee]+)\s*$", line)
        if m:
            out.append(float(m.group(4)))
        elif out and not line.strip():
            break
    return np.array(out)


def run_ccx(ccx, workdir, job="ring", timeout=600) -> np.ndarray:
    subprocess.run([ccx, "-i", job], cwd=workdir, check=True, capture_output=True, timeout=timeout,
                   env={"OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"})
    return read_frequencies(Path(workdir) / f"{job}.dat")
