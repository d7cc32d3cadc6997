"""What a study command prints and draws: the result's PNG (``.plot()``, Agg backend), then its
JSON (``.to_dict()`` with ``out``) or its text ``.summary()``."""
from __future__ import annotations

import json

__all__ = ["check_out", "emit"]


def check_out(out, option: str = "--out") -> None:
    """Before a study runs: ``out`` is a figure file matplotlib can write (a known extension, an
    existing folder); a ValidationError naming ``option`` otherwise."""
    if not out:
        return
    import os

    from matplotlib.backend_bases import FigureCanvasBase

    from ..parameters import ValidationError
    ext = os.path.splitext(str(out))[1].lstrip(".").lower()
    kinds = FigureCanvasBase.get_supported_filetypes()
    p = []
    if ext not in kinds:
        p.append(f"{option} = {str(out)!r}: the figure's format is its extension, one of {', '.join(sorted(kinds))}")
    folder = os.path.dirname(os.path.abspath(str(out)))
    if not os.path.isdir(folder):
        p.append(f"{option} = {str(out)!r}: the folder {folder!r} does not exist")
    elif not os.access(folder, os.W_OK):
        p.append(f"{option} = {str(out)!r}: the folder {folder!r} is not writable")
    if p:
        raise ValidationError(p, "output")


def emit(res, out=None, as_json: bool = False, dpi: int = 120, tight: bool = False) -> None:
    """``tight``: tight_layout before saving (for figures not made with a layout engine)."""
    if out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        res.plot()
        if tight:
            plt.tight_layout()
        plt.savefig(out, dpi=dpi)
        plt.close("all")
    if as_json:
        d = res.to_dict()
        d["out"] = out
        print(json.dumps(d))
    else:
        print(res.summary())
        if out:
            print(f"wrote {out}")
