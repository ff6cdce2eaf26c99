"""Cartesian paths as arrays of targets: a line, a circle, a polyline (metres)."""

from __future__ import annotations

import math

import numpy as np

from ..checks import as_vector
from ..errors import InvalidInput

__all__ = ["line_path", "circle_path", "polyline_path"]

_TWO_PI = 2.0 * math.pi

MAX_PATH_STEPS = 10_000_000
"""The most points a path may have (``steps``): more would not fit in memory once solved."""


def _steps(steps) -> int:
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 2:
        raise InvalidInput("steps", steps, "must be a whole number >= 2 (points on the path)")
    if steps > MAX_PATH_STEPS:
        raise InvalidInput("steps", int(steps), f"is over the cap of {MAX_PATH_STEPS:,} points on the path")
    return int(steps)


def _point(value, what: str) -> np.ndarray:
    point = as_vector(value, size=3, what=what)
    if point.shape != (3,):
        raise InvalidInput(what, value, f"must be 3 numbers, got shape {point.shape}")
    return point


def line_path(start, end, *, steps: int) -> np.ndarray:
    """``steps`` evenly spaced points (steps, 3) [m] from ``start`` to ``end`` [m], both included."""
    a, b, n = _point(start, "line start"), _point(end, "line end"), _steps(steps)
    if np.array_equal(a, b):
        raise InvalidInput("line end", b.tolist(), "is the same point as the start")
    t = np.linspace(0.0, 1.0, n)[:, None]
    return a + t * (b - a)


def circle_path(centre, radius: float, *, normal=(0.0, 0.0, 1.0), steps: int) -> np.ndarray:
    """A closed circle of ``steps`` points (steps, 3) [m], the last equal to the first.

    Centre [m], radius [m] > 0, ``normal`` the plane's normal (any length > 0). It starts
    at centre + radius * u, u = normalise(e x normal) with e = y (or x when the normal is
    near y), and turns counter-clockwise about the normal.
    """
    c, n_steps = _point(centre, "circle centre"), _steps(steps)
    r = float(as_vector([radius], size=1, what="circle radius")[0])
    if r <= 0.0:
        raise InvalidInput("circle radius", radius, "must be > 0 m")
    n = _point(normal, "circle normal")
    scale = float(np.max(np.abs(n)))
    if scale == 0.0 or float(np.linalg.norm(n / scale)) * scale < 1e-12:
        raise InvalidInput("circle normal", n.tolist(), "must be a non-zero vector")
    n = n / scale  # first by the largest entry: a normal of 1e308 does not overflow
    n = n / float(np.linalg.norm(n))
    e = np.array([0.0, 1.0, 0.0]) if abs(n[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(e, n)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    angle = np.linspace(0.0, _TWO_PI, n_steps)[:, None]
    points = c + r * (np.cos(angle) * u + np.sin(angle) * v)
    points[-1] = points[0]
    return points


def polyline_path(vertices, *, spacing: float) -> np.ndarray:
    """Points (M, 3) [m] along the polyline through ``vertices`` (K >= 2, 3) [m].

    Each segment is cut evenly into pieces no longer than ``spacing`` [m]; vertices included.
    """
    points = as_vector(vertices, size=3, what="polyline vertices")
    if points.ndim != 2 or len(points) < 2:
        raise InvalidInput("polyline vertices", points.shape, "must have shape (K, 3) with K >= 2")
    h = float(as_vector([spacing], size=1, what="polyline spacing")[0])
    if h <= 0.0:
        raise InvalidInput("polyline spacing", spacing, "must be > 0 m")
    pieces_f = [float(np.linalg.norm(b - a)) / h for a, b in zip(points[:-1], points[1:], strict=False)]
    if not all(math.isfinite(p) for p in pieces_f) or 1 + sum(max(1.0, p) for p in pieces_f) > MAX_PATH_STEPS:
        raise InvalidInput("polyline spacing", spacing, f"gives over the cap of {MAX_PATH_STEPS:,} points on the path")
    counts = [max(1, math.ceil(p)) for p in pieces_f]
    out = [points[:1]]
    for a, b, pieces in zip(points[:-1], points[1:], counts, strict=True):
        out.append(a + np.linspace(0.0, 1.0, pieces + 1)[1:, None] * (b - a))
    return np.vstack(out)
