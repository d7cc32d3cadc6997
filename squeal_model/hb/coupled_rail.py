"""The rail under the coupled contact's harmonic balance (hb/coupled.py, "On a rail" in its docstring and in
docs/mode_coupling.md): the rail's two directions and the monodromy matrix with their states.

The contact frame of physics/track_coupling.py, t = (cos b, -sin b), n = (-sin b, -cos b) in (lateral y,
vertical z up); the rail takes p = -(F t + P n). Each direction d has its fitted, dc-free blocks
(track/blocks.py) as one state space x_d' = A_d x_d + b_d p_d, v_d = c_d x_d + d_d p_d, u_d = cu_d x_d
(RailBlocks.state_space), and the track's static point receptance R_d(0) [m/N] for the balance's mean.
The variational system along a cycle, X = (q, q', x_y, x_z):

    de = phi_n dq - sum_d n_d cu_d x_d,   dP = -N_e de,
    dw = phi_t dq' - sum_d t_d (c_d x_d + d_d dp_d),   dp_d = -(t_d dF + n_d dP),
    dF = F_w dw + F_N N_e de  ->  dF (1 - F_w sum t_d^2 d_d) = F_w (phi_t dq' - sum t_d c_d x_d + sum t_d n_d d_d dP) + F_N N_e de,
    M dq'' = -C dq' - K dq + phi_t dF + phi_n dP,   x_d' = A_d x_d + b_d dp_d,

integrated over one period by scipy's DOP853 from X(0) = I (as hb/monodromy.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["CoupledRail", "coupled_rail", "multipliers_on_rail"]


@dataclass(frozen=True, eq=False)
class CoupledRail:
    """The rail under the coupled contact (module doc): ``lateral``, ``vertical`` its fitted blocks (track/blocks.py's
    RailBlocks; None: rigid in that direction), ``static`` (lateral, vertical) its static point receptances [m/N]
    (the mean's), ``label``."""
    lateral: object
    vertical: object
    static: tuple
    label: str


def coupled_rail(track, position: str = "mid_span") -> CoupledRail | None:
    """The CoupledRail of ``track`` (a preset's name, a track file, a Track; "rigid" or None: None) at ``position``:
    both directions fitted (track/fit.py, dc_free; a preset's the shipped blocks, track/blocks.py's
    preset_blocks), the static receptances by the track's model at 0.2 Hz."""
    if track is None or (isinstance(track, str) and track == "rigid"):
        return None
    from ..track.blocks import track_blocks
    from ..track.parameters import Track, load_track
    from ..track.presets import PRESETS, preset
    from ..track.receptance import receptance
    lat = track_blocks(track, position)
    vert = track_blocks(track, position, "vertical")
    tr = track if isinstance(track, Track) else preset(track) if track in PRESETS else load_track(track)
    r = receptance(tr, [0.2], directions=("lateral", "vertical"))
    static = tuple(float(r.point[d][position][0].real) for d in ("lateral", "vertical"))
    name = lat.label.split(" lateral")[0]
    return CoupledRail(lat, vert, static, f"{name} lateral and vertical {position}")


def multipliers_on_rail(cycle, prob, max_step: float):
    """The monodromy matrix with the rail's states (module doc): X = (q, q', x_y, x_z), the relative
    dw = phi_t dq' - sum t_d (c_d x_d + d_d dp_d), de = phi_n dq - sum n_d cu_d x_d, dp_d = -(t_d dF + n_d dP),
    the feedthroughs' loop closed in dF."""
    from .monodromy import integrate_monodromy, modal_block
    n = len(prob.m)
    pt, pn, m = prob.pt, prob.pn, prob.m
    ss = [None if r is None else r.state_space() for r in (prob.rail.lateral, prob.rail.vertical)]
    sizes = [0 if x is None else x.n_states for x in ss]
    N = 2 * n + sum(sizes)
    off = [2 * n, 2 * n + sizes[0]]
    A0 = modal_block(m, prob.c, prob.k, N)
    de_row, wq_row = np.zeros(N), np.zeros(N)   # de and the relative dw's state part
    de_row[:n], wq_row[n:2 * n] = pn, pt
    Dtt = Dtn = 0.0
    inputs = []   # per rail direction: (its states' slice, b_d, t_d, n_d)
    for j, x in enumerate(ss):
        if x is None:
            continue
        o = slice(off[j], off[j] + sizes[j])
        A0[o, o] = x.a
        de_row[o] -= prob.n_r[j] * x.cu
        wq_row[o] -= prob.t_r[j] * x.c
        Dtt += prob.t_r[j] ** 2 * x.d
        Dtn += prob.t_r[j] * prob.n_r[j] * x.d
        inputs.append((o, x.b, prob.t_r[j], prob.n_r[j]))

    def rhs(t, y):
        w, e = cycle.state_at(t)
        X = y.reshape(N, N)
        out = A0 @ X
        tg = prob.tangents(w, e)
        if tg is not None:
            ne, fw, fn = tg
            de = de_row @ X
            dP = -ne * de
            dF = (fw * (wq_row @ X + Dtn * dP) + fn * ne * de) / (1.0 - fw * Dtt)
            out[n:2 * n] += np.outer(pt / m, dF) + np.outer(pn / m, dP)
            for o, b, td, nd in inputs:   # each direction's states take p_d = -(t_d dF + n_d dP)
                out[o] += np.outer(b, -(td * dF + nd * dP))
        return out.ravel()

    return integrate_monodromy(rhs, N, 2 * math.pi / cycle.omega, max_step)
