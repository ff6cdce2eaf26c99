"""The joint trajectory of a solved path as a figure (:func:`plot_trajectory`).

Re-exported by :mod:`rrrr_pin.path`. The solution is in radians; the figure in degrees.
matplotlib is imported only inside :func:`plot_trajectory`.
"""

from __future__ import annotations

import io
import math

import numpy as np

from ..errors import InvalidInput
from .result import PathSolution
from .timing import point_rates

__all__ = ["plot_trajectory", "PLOT_FORMATS"]

PLOT_FORMATS = ("png", "svg", "pdf")
"""The figure formats :func:`plot_trajectory` writes."""


_KIND_STYLE = {"unreachable": ("tab:red", "-"), "branch": ("tab:purple", "--"), "jump": ("tab:orange", ":"),
               "pitch": ("tab:gray", "-."), "cross-check": ("black", "-"), "limit": ("tab:brown", "-")}


def _draw_limits(ax, limits, count: int) -> None:
    """Joint k's limits (lower (n,), upper (n,) [rad]) as dashed lines in its colour, where narrower than a turn."""
    if limits is None:
        return
    lower, upper = (np.asarray(v, dtype=float) for v in limits)
    for k in range(min(count, len(lower))):
        if upper[k] - lower[k] < 2.0 * math.pi - 1e-12:
            for v in (lower[k], upper[k]):
                ax.axhline(math.degrees(v), color=f"C{k}", ls="--", lw=0.8, alpha=0.8,
                           label=f"q{k + 1} limits" if v == lower[k] else None)


def plot_trajectory(solution: PathSolution, *, fmt: str = "png", timed=None, limits=None) -> bytes:
    """Plot the joint angles [deg] (top) and joint steps [deg] (bottom) against the point index.

    With ``timed`` (a :class:`~rrrr_pin.path.timing.TimedPath`) instead q(t) [deg], qd(t)
    [deg/s] and the finite-difference acceleration [deg/s^2] against time [s], with the
    velocity and acceleration limits dashed. ``limits``: (lower (nq,), upper (nq,)) [rad], the joint
    limits drawn dashed on the joint angles (None: none). The solution's angles
    are radians; the plot shows degrees. Breaks are marked by vertical lines; returns the
    figure's bytes in ``fmt`` (png, svg or pdf).
    """
    if fmt not in PLOT_FORMATS:
        raise InvalidInput("figure format", fmt, f"must be one of {', '.join(PLOT_FORMATS)}")
    from matplotlib.figure import Figure  # no pyplot: the caller's backend is left alone

    if timed is not None:
        return _plot_timed(Figure, solution, timed, fmt, limits)

    index = np.arange(len(solution.targets))
    fig = Figure(figsize=(8.0, 5.5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    shown = solution.q.copy()  # unwrapped over the solved points, so a pass through +-180 deg is not a jump
    ok = solution.reachable
    shown[ok] = np.unwrap(shown[ok], axis=0)
    for k in range(shown.shape[1]):
        top.plot(index, np.degrees(shown[:, k]), lw=1.4, color=f"C{k}", label=f"q{k + 1}")
    _draw_limits(top, limits, shown.shape[1])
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
    return _encoded(fig, fmt)


def _plot_timed(Figure, solution: PathSolution, timed, fmt: str, limits=None) -> bytes:
    """q(t) [deg], qd(t) [deg/s] (with +-vmax) and the acceleration between points [deg/s^2] (with +-amax)."""
    ok = solution.reachable
    t = timed.t[ok]
    q = np.unwrap(solution.q[ok], axis=0)
    fig = Figure(figsize=(8.0, 7.0), layout="constrained")
    top, bottom, third = fig.subplots(3, 1, sharex=True, height_ratios=(3, 2, 2))
    qd = timed.qd[ok]
    mid = 0.5 * (t[1:] + t[:-1])
    with np.errstate(divide="ignore", invalid="ignore"):  # the acceleration between points, as the limits are checked
        qdd = point_rates(q, t)[1]
    for k in range(q.shape[1]):
        colour = f"C{k}"
        top.plot(t, np.degrees(q[:, k]), lw=1.4, color=colour, label=f"q{k + 1}")
        bottom.plot(t, np.degrees(qd[:, k]), lw=1.2, color=colour, label=f"qd{k + 1}")
        if len(t) > 2:
            third.plot(mid[1:] * 0.5 + mid[:-1] * 0.5, np.degrees(qdd[:, k]), lw=1.0, color=colour)
    _draw_limits(top, limits, q.shape[1])
    for ax, bounds in ((bottom, timed.vmax), (third, timed.amax)):
        for v in sorted(set(np.round(np.degrees(bounds), 9))):
            for sign in (-1.0, 1.0):
                ax.axhline(sign * v, color="gray", ls="--", lw=0.8)
    vmax_text = " ".join(f"{v:.4g}" for v in np.degrees(timed.vmax))
    amax_text = " ".join(f"{v:.4g}" for v in np.degrees(timed.amax))
    top.set_title(f"timed trajectory ({solution.policy}, {len(t)} points, {timed.duration:.4g} s; "
                  f"vmax {vmax_text} deg/s, amax {amax_text} deg/s^2)", fontsize=9)
    top.set_ylabel("joint angle [deg], unwrapped")
    top.legend(loc="upper right", fontsize=8, ncols=2)
    top.grid(alpha=0.3)
    bottom.set_ylabel("joint velocity [deg/s]\n(dashed: the limits)")
    bottom.legend(loc="upper right", fontsize=8, ncols=2)
    bottom.grid(alpha=0.3)
    third.set_ylabel("joint acceleration\n[deg/s^2] (between points)")
    third.set_xlabel("time [s]")
    third.grid(alpha=0.3)
    return _encoded(fig, fmt)


def _encoded(fig, fmt: str) -> bytes:
    """The figure as ``fmt`` (png, svg, pdf) bytes at 110 dpi."""
    out = io.BytesIO()
    fig.savefig(out, format=fmt, dpi=110)
    return out.getvalue()
