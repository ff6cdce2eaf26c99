"""The joint trajectory of a solved path as a figure (:func:`plot_trajectory`).

Re-exported by :mod:`rrrr_pin.path`. The solution is in radians; the figure in degrees.
matplotlib is imported only inside :func:`plot_trajectory`.
"""

from __future__ import annotations

import io
import math

import numpy as np

from ..errors import InvalidInput
from .solver import PathSolution

__all__ = ["plot_trajectory", "PLOT_FORMATS"]

PLOT_FORMATS = ("png", "svg", "pdf")
"""The figure formats :func:`plot_trajectory` writes."""


_KIND_STYLE = {"unreachable": ("tab:red", "-"), "branch": ("tab:purple", "--"), "jump": ("tab:orange", ":"),
               "pitch": ("tab:gray", "-."), "cross-check": ("black", "-")}


def plot_trajectory(solution: PathSolution, *, fmt: str = "png") -> bytes:
    """Plot the joint angles [deg] (top) and joint steps [deg] (bottom) against the point index.

    The solution's angles are radians; the plot shows degrees. Breaks are marked by
    vertical lines; returns the figure's bytes in ``fmt`` (png, svg or pdf).
    """
    if fmt not in PLOT_FORMATS:
        raise InvalidInput("figure format", fmt, f"must be one of {', '.join(PLOT_FORMATS)}")
    from matplotlib.figure import Figure  # no pyplot: the caller's backend is left alone

    index = np.arange(len(solution.targets))
    fig = Figure(figsize=(8.0, 5.5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    shown = solution.q.copy()  # unwrapped over the solved points, so a pass through +-180 deg is not a jump
    ok = solution.reachable
    shown[ok] = np.unwrap(shown[ok], axis=0)
    for k in range(shown.shape[1]):
        top.plot(index, np.degrees(shown[:, k]), lw=1.4, label=f"q{k + 1}")
    bottom.plot(index, np.degrees(solution.joint_step), color="tab:blue", lw=1.0)
    bottom.axhline(math.degrees(solution.max_joint_step), color="tab:blue", lw=0.6, ls=":")
    seen = set()
    for b in solution.breaks:
        colour, style = _KIND_STYLE.get(b.kind, ("black", "-"))
        for ax in (top, bottom):
            ax.axvline(b.index, color=colour, ls=style, lw=0.9, label=None if b.kind in seen or ax is bottom
                       else b.kind)
        seen.add(b.kind)
    top.set_ylabel("joint angle [deg], unwrapped")
    top.set_title(f"joint angles along the path ({solution.policy}, {len(index)} points, "
                  f"{len(solution.breaks)} breaks)")
    top.legend(loc="upper right", fontsize=8, ncols=2)
    top.grid(alpha=0.3)
    bottom.set_ylabel("joint step [deg]")
    bottom.set_xlabel("point index")
    bottom.grid(alpha=0.3)
    out = io.BytesIO()
    fig.savefig(out, format=fmt, dpi=110)
    return out.getvalue()
