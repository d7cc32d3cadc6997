"""The axisymmetric FE wheel against an independent 3-D computation: CalculiX.

A thick free ring (r 0.1 ... 0.2 m, z -0.03 ... 0.03 m, steel), revolved into a 3-D mesh of
4 x 2 x 48 C3D20 hexahedra (tests/ccx_ring.py writes the .inp; mid-side nodes on the exact
arcs) and solved by CalculiX's *FREQUENCY, against the axisymmetric model of the same section
(harmonics 0..12, 16 x 8 quadratic triangles). The n >= 1 modes come in pairs in 3-D: the
axisymmetric list is expanded by multiplicity. Both have the six rigid modes at 0 Hz; the
first 20 elastic frequencies agree within 1 % (measured: within 0.2 %; with 4 x 4 x 48
hexahedra within 0.08 %, bench/results_wheel.md). A free ring avoids the stress singularity
of a clamped edge's corners, which slows both meshes' convergence.

The mode shapes' normalization too: CalculiX's modes are mass-normalized in 3-D; a 3-D mode of
harmonic n >= 1 is some combination c1 cos + c2 sin (c1^2 + c2^2 = 1) of the pair, so its peak
over theta of sqrt(u_r^2 + u_z^2) at the rim's corner (r = 0.2, z = 0.03) is sqrt(U^2 + W^2) of the
axisymmetric mass-normalized cos member there. They agree within 2 % (measured 0.4 %: both
meshes' discretization, plus the peak sampled on 96 nodes around, <= 0.2 % for n <= 6); a wrong
harmonic weight (2 pi for pi) would be off by a factor sqrt(2).
"""
import numpy as np

from ccx_ring import read_mode_shapes, run_ccx, write_ring_inp
from squeal_model.wheel import FESettings, Profile, WheelMaterial, wheel_modes
from squeal_model.wheel.mesh import mesh_rectangle
from tools import require

R0, R1, Z0, Z1 = 0.1, 0.2, -0.03, 0.03


def test_first_20_modes_match_calculix(tmp_path):
    ccx = require("ccx")
    _, _, coords = write_ring_inp(tmp_path / "ring.inp", R0, R1, Z0, Z1, 4, 2, 48, 2.1e11, 0.3, 7800.0, 30,
                                  clamped=False, shapes=True)
    f3 = run_ccx(ccx, tmp_path)
    shapes = read_mode_shapes(tmp_path / "ring.frd")
    assert len(shapes) == 30
    assert len(f3) == 30
    rigid3 = f3[f3 < 1.0]
    assert len(rigid3) == 6
    m = wheel_modes(Profile([R0, R1, R1, R0], [Z0, Z0, Z1, Z1], name="ring"), WheelMaterial(),
                    FESettings(bore="free", max_harmonic=12, fmax=1.2 * f3[-1]), mesh=mesh_rectangle(R0, R1, Z0, Z1, 16, 8))
    f2 = np.sort(np.repeat(m.frequency_hz, m.multiplicity))
    assert int(np.sum(f2 < 1.0)) == 6
    e3, e2 = f3[f3 >= 1.0][:20], f2[f2 >= 1.0][:20]
    assert len(e3) == len(e2) == 20
    np.testing.assert_allclose(e2, e3, rtol=0.01)

    # mass-normalized amplitudes at the rim corner
    corner = [nid for nid, (r, t, z) in coords.items() if abs(r - R1) < 1e-12 and abs(z - Z1) < 1e-12]
    th = np.array([coords[nid][1] for nid in corner])
    val = m.evaluate(np.array([[R1 - 1e-12], [Z1 - 1e-12]]))[:, 0, :]
    amp2 = np.repeat(np.hypot(val[0], val[1]), m.multiplicity)[np.argsort(np.repeat(m.frequency_hz, m.multiplicity),
                                                                           kind="stable")]
    elastic3 = np.flatnonzero(f3 >= 1.0)[:20]
    elastic2 = np.flatnonzero(f2 >= 1.0)[:20]
    amp3 = []
    for j in elastic3:
        u = np.array([shapes[j][nid] for nid in corner])
        ur = u[:, 0] * np.cos(th) + u[:, 1] * np.sin(th)
        amp3.append(np.hypot(ur, u[:, 2]).max())
    amp3, amp2 = np.array(amp3), amp2[elastic2]
    moving = amp2 > 0.01 * amp2.max()            # the torsion mode does not move r, z
    assert moving.sum() >= 15
    np.testing.assert_allclose(amp3[moving], amp2[moving], rtol=0.02)
