"""The slow reference of the radiation model's line weights (squeal_model/radiation.py's
module docstring, in numpy), independent of the C core (core/sq_monitor.c) that the library
and the FMU's monitor call."""
import math
import re

import numpy as np

RHO, C, M_W, A_W, A_HUB = 1.21, 343.0, 300.0, 0.43, 0.1


def family(name):
    m = re.match(r"^(\d+)([LRC])(\d+)$", name)
    if m:
        return m.group(2), int(m.group(3))
    return ("WS", 0) if name.upper().startswith("WS") else ("L", 0)


def a_weighting_db(f):
    f2 = np.asarray(f, dtype=float) ** 2
    ra = 12194.0 ** 2 * f2 ** 2 / ((f2 + 20.6 ** 2) * np.sqrt((f2 + 107.7 ** 2) * (f2 + 737.9 ** 2))
                                   * (f2 + 12194.0 ** 2))
    return 20.0 * np.log10(ra) + 2.0


def line_weights(base, n, fs, weighting="A", rho=RHO, c=C, m_w=M_W, a=A_W, hub=A_HUB):
    """w_k of the FMU monitor for an n-sample window at fs [Hz], 50 Hz - 10 kHz bands, with the
    1/sinc^2 block-mean correction."""
    freq = np.fft.rfftfreq(n, 1.0 / fs)
    lo, hi = 1000.0 * 10 ** (-13 / 10) * 10 ** (-1 / 20), 1000.0 * 10 ** (10 / 10) * 10 ** (1 / 20)
    inside = (freq >= lo) & (freq < hi) & (freq > 0)
    w = 2 * np.pi * freq[:, None]
    om = 2 * np.pi * base.frequency_hz
    with np.errstate(divide="ignore", invalid="ignore"):
        H = 1j * w * base.phi / (base.modal_mass * (om ** 2 - w ** 2 + 2j * base.damping_ratio * om * w))
        Y = np.sum(base.phi * H, axis=1)
        sig = np.empty((len(freq), base.n_modes))
        g = np.empty(base.n_modes)
        for i, name in enumerate(base.names):
            kind, nd = family(name)
            fc = (nd + 1) * c / (2 * math.pi * a)
            p = 2 * nd + 4 if kind in ("L", "WS") else 2 * nd + 2
            sig[:, i] = 1.0 / (1.0 + (fc / freq) ** p)
            g[i] = base.phi[i] ** 2 if kind == "WS" else base.modal_mass[i] / m_w
        share = RHO * C * 2 * math.pi * (a * a - hub * hub) * np.sum(sig * g * np.abs(H) ** 2, axis=1) / np.abs(Y) ** 2
    share = np.where(inside & np.isfinite(share), share, 0.0)
    if weighting == "A":
        share = share * np.where(freq > 0, 10.0 ** (a_weighting_db(np.where(freq > 0, freq, 1.0)) / 10.0), 0.0)
    win = np.hanning(n)
    scale = np.full(len(freq), 2.0 / (n * np.sum(win * win)))
    scale[0] /= 2.0
    if n % 2 == 0:
        scale[-1] /= 2.0
    return share * scale / 1e-12 / np.sinc(freq / fs) ** 2
