"""Figures of the paper reproduction (matplotlib, Agg, PNG bytes; no window, no pyplot).

* :func:`convergence_png`: position error [m] vs iteration, log scale, paper's Newton
  against the corrected one, one panel per Table 2 case.
* :func:`configurations_png`: the eight configurations as the paper's Figures 6-13
  (isometric view; links as thick lines, joints as blue dots, the target a red star;
  x, y in [-2, 2] m, z in [0, 4] m as the paper's plots).
* :func:`workspace_png`: the (r, z) half-plane of the workspace [m]: reachable targets the
  paper's geometric branch solves, and those it cannot.

matplotlib is imported inside the functions, so importing this module is cheap.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..errors import InvalidInput
from ..io import write_atomic
from ..kinematics.dh import fk_points
from ..kinematics.workspace import reachable_mask
from .geometric import paper_solvable
from .reproduce import Reproduction

__all__ = ["FIGURES", "convergence_png", "configurations_png", "workspace_png", "write_figures"]

FIGURES = ("convergence.png", "configurations.png", "workspace.png")
"""File names written by :func:`write_figures`."""

ISOMETRIC = (30.0, -127.5)
"""(elevation, azimuth) [deg] of MATLAB's default 3-D view (az = -37.5, el = 30)."""
_FLOOR = 1e-17  # position errors of exactly 0 m drawn here on the log axis


def _new_figure(width: float, height: float, **margins):
    """Make a pyplot-free figure on an Agg canvas; ``margins`` go to ``subplots_adjust`` (fractions)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width, height), dpi=100)
    figure.subplots_adjust(**margins)
    FigureCanvasAgg(figure)
    return figure


def _png(figure) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()


def convergence_png(rep: Reproduction) -> bytes:
    """PNG of |FK(q_k) - P| [m] vs iteration k for the paper's and the corrected Newton."""
    figure = _new_figure(15.0, 8.0, left=0.06, right=0.99, bottom=0.07, top=0.91, wspace=0.08, hspace=0.3)
    axes = figure.subplots(2, 3, sharey=True)
    for ax, case in zip(axes.flat, rep.newton, strict=False):
        paper = np.maximum(case.paper_errors, _FLOOR)
        fixed = np.maximum(case.corrected_errors, _FLOOR)
        ax.plot(
            np.arange(len(paper)),
            paper,
            color="tab:red",
            lw=1.8,
            label=f"paper (deg/rad mix): {case.paper.iterations} it.",
        )
        ax.plot(
            np.arange(len(fixed)),
            fixed,
            color="tab:blue",
            lw=1.8,
            marker="o",
            ms=3,
            label=f"corrected Newton: {case.corrected.iterations} it.",
        )
        ax.set_yscale("log")
        ax.set_xscale("symlog", linthresh=10.0)
        ax.set_xlim(0, max(len(paper), 10) * 1.1)
        ax.grid(True, which="major", alpha=0.4)
        guess = ", ".join(f"{v:g}" for v in case.row.guess_deg)
        ax.set_title(f"{case.name}: guess [{guess}] deg", fontsize=10)
        ax.set_xlabel("iteration (linear to 10, then log)")
        ax.legend(fontsize=8, loc="lower left")
    for ax in axes[:, 0]:
        ax.set_ylabel("position error |FK(q) - P| [m]")
    figure.suptitle("Position error per iteration: the paper's Newton (Table 2) vs the corrected Newton")
    return _png(figure)


def _draw_arm(ax, q_deg, target, title: str, links) -> None:
    points = fk_points(np.radians(q_deg), links)
    ax.plot(points[:, 0], points[:, 1], points[:, 2], "-", color="black", lw=5, solid_capstyle="round")
    ax.plot(
        points[:4, 0],
        points[:4, 1],
        points[:4, 2],
        "o",
        ms=9,
        color="black",
        markerfacecolor="tab:blue",
        linestyle="none",
    )
    ax.plot([target[0]], [target[1]], [target[2]], "*", ms=20, color="red", markeredgecolor="darkred")
    ax.set_xlim(-2, 2)
    ax.set_ylim(-2, 2)
    ax.set_zlim(0, 4)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=ISOMETRIC[0], azim=ISOMETRIC[1])
    ax.set_title(title, fontsize=9)


def configurations_png(rep: Reproduction) -> bytes:
    """PNG of the six Newton and two geometric configurations (paper Figures 6-13), isometric."""
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3-D projection)

    figure = _new_figure(18.0, 11.0, left=0.01, right=0.98, bottom=0.02, top=0.9, wspace=0.05, hspace=0.22)
    panels = [
        (case.paper.q_deg, case.row.target, f"Fig. {6 + i}: {case.name} (Newton)")
        for i, case in enumerate(rep.newton)
    ]
    panels += [
        (case.q_deg, case.row.target, f"Fig. {12 + i}: Test {case.row.test} (geometric)")
        for i, case in enumerate(rep.geometric)
    ]
    for i, (q_deg, target, title) in enumerate(panels):
        ax = figure.add_subplot(2, 4, i + 1, projection="3d")
        q_text = ", ".join(f"{v:.2f}" for v in q_deg)
        _draw_arm(ax, q_deg, target, f"{title}\nq = [{q_text}] deg", rep.links)
    figure.suptitle("The paper's configurations, recomputed on Pinocchio (isometric view, target = red star)")
    return _png(figure)


def workspace_png(rep: Reproduction, *, resolution: int = 500) -> bytes:
    """PNG of the (r, z) half-plane [m]: unreachable / solved by the paper's branch / not solved."""
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or resolution < 10:
        raise InvalidInput("resolution", resolution, "must be a whole number >= 10 pixels")
    from matplotlib.colors import ListedColormap

    links = rep.links
    margin = 1.05 * links.reach
    r = np.linspace(0.0, margin, resolution)
    z = np.linspace(links.a1 - margin, links.a1 + margin, 2 * resolution)
    rr, zz = np.meshgrid(r, z)
    points = np.stack([rr.ravel(), np.zeros(rr.size), zz.ravel()], axis=1)
    reachable = reachable_mask(points, links)
    solvable = paper_solvable(points, links) & reachable
    classes = np.where(solvable, 1, np.where(reachable, 2, 0)).reshape(rr.shape)
    figure = _new_figure(7.5, 10.0, left=0.1, right=0.97, bottom=0.06, top=0.94)
    ax = figure.subplots()
    colours = ListedColormap(["white", "#9ecae1", "#de2d26"])
    ax.imshow(
        classes,
        origin="lower",
        extent=(r[0], r[-1], z[0], z[-1]),
        cmap=colours,
        vmin=-0.5,
        vmax=2.5,
        interpolation="nearest",
    )
    theta = np.linspace(-np.pi / 2, np.pi / 2, 400)
    ax.plot(links.reach * np.cos(theta), links.a1 + links.reach * np.sin(theta), color="black", lw=1)
    for case in rep.geometric:
        x, y, h = case.row.target
        ax.plot(np.hypot(x, y), h, "*", ms=16, color="gold", markeredgecolor="black")
        ax.annotate(
            f"P of Test {case.row.test}", (np.hypot(x, y), h), xytext=(8, 8), textcoords="offset points"
        )
    example = rep.coverage.example
    ax.plot(np.hypot(example[0], example[1]), example[2], "X", ms=12, color="black")
    ax.annotate(
        "unsolvable example",
        (np.hypot(example[0], example[1]), example[2]),
        xytext=(10, -4),
        textcoords="offset points",
    )
    ax.plot([], [], "s", color="#9ecae1", ms=10, label="solved by the paper's geometric branch")
    ax.plot([], [], "s", color="#de2d26", ms=10, label="reachable, but the branch has no solution")
    ax.legend(loc="lower right", fontsize=9)
    ax.set_xlabel("r = sqrt(x^2 + y^2) [m]")
    ax.set_ylabel("z [m]")
    ax.set_aspect("equal")
    share = rep.coverage.share
    ax.set_title(
        f"Workspace in the (r, z) plane: the geometric branch solves {100 * share:.1f}% of the "
        f"volume\n({rep.coverage.samples} uniform samples, seed {rep.coverage.seed})",
        fontsize=10,
    )
    return _png(figure)


def write_figures(rep: Reproduction, folder) -> dict[str, Path]:
    """Write the :data:`FIGURES` into ``folder`` (an existing directory), atomically each."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InvalidInput("figure folder", str(folder), "is not a directory")
    makers = (convergence_png, configurations_png, workspace_png)
    return {name: write_atomic(folder / name, make(rep)) for name, make in zip(FIGURES, makers, strict=True)}
