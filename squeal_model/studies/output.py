"""What a study command prints and draws: the result's PNG (``.plot()``, Agg backend), then its
JSON (``.to_dict()`` with ``out``) or its text ``.summary()``."""
from __future__ import annotations

import json

__all__ = ["emit"]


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
