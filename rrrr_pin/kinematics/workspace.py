"""The arm's workspace: a spherical shell about the shoulder (joint 2, at (0, 0, a1)).

A target P [m] is reachable exactly when ``r_in <= |P - shoulder| <= reach``, with
``reach = a2 + a3 + a4`` and ``r_in = max(0, 2 max(a2, a3, a4) - reach)`` (the
planar 3R chain reaches every distance between those two; the base yaw turns the
arm plane to the target). Distances on the boundary count as reachable, with a
relative slack of :data:`RELATIVE_SLACK` of the reach for rounding.
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import as_point, as_vector
from ..errors import InvalidInput, Unreachable
from .dh import LinkLengths

__all__ = [
    "RELATIVE_SLACK",
    "shoulder_distance",
    "check_reachable",
    "reachable_xyz",
    "reachable_mask",
    "sample_reachable",
]

RELATIVE_SLACK = 1e-12
"""Boundary slack, as a fraction of the reach (dimensionless)."""


def _bounds(links: LinkLengths) -> tuple[float, float, float, float]:
    """(r_in, reach, lower test bound, upper test bound) [m]."""
    r_in, reach = links.inner_radius, links.reach
    slack = RELATIVE_SLACK * reach
    return r_in, reach, r_in - slack, reach + slack


def shoulder_distance(target, links: LinkLengths) -> float:
    """Distance |P - (0, 0, a1)| [m] of the target P [m] from the shoulder."""
    x, y, z = as_point(target, size=3, what="target").tolist()
    return math.sqrt(x * x + y * y + (z - links.a1) ** 2)


def _xyz(target) -> tuple[float, float, float]:
    """(x, y, z) of one target as floats; a fast path for plain lists and (3,) float arrays."""
    kind = type(target)
    if kind in (list, tuple) and len(target) == 3 and all(type(v) in (float, int) for v in target):
        values = target
    elif kind is np.ndarray and target.shape == (3,) and target.dtype == np.float64:
        values = target.tolist()
    else:
        point = as_vector(target, size=3, what="target")
        if point.shape != (3,):
            raise InvalidInput("target", target, f"must have 3 values, got shape {point.shape}")
        return float(point[0]), float(point[1]), float(point[2])
    x, y, z = float(values[0]), float(values[1]), float(values[2])
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        raise InvalidInput("target", target, "has NaN or infinite entries")
    return x, y, z


def reachable_xyz(target, links: LinkLengths) -> tuple[float, float, float]:
    """Like :func:`check_reachable`, but returns the target as three floats (x, y, z) [m]."""
    x, y, z = _xyz(target)
    distance = math.sqrt(x * x + y * y + (z - links.a1) ** 2)
    r_in, reach, low, high = _bounds(links)
    if not low <= distance <= high:
        raise Unreachable((x, y, z), distance, r_in, reach)
    return x, y, z


def check_reachable(target, links: LinkLengths) -> np.ndarray:
    """The target [m] as a float array (3,); :class:`Unreachable` if outside the workspace.

    Raises :class:`InvalidInput` for a target that is not 3 finite numbers.
    """
    return np.array(reachable_xyz(target, links))


def reachable_mask(targets, links: LinkLengths) -> np.ndarray:
    """Which targets (..., 3) [m] are in the workspace: a bool array (...)."""
    points = as_vector(targets, size=3, what="targets")
    dz = points[..., 2] - links.a1
    distance = np.sqrt(points[..., 0] ** 2 + points[..., 1] ** 2 + dz * dz)
    _, _, low, high = _bounds(links)
    return (distance >= low) & (distance <= high)


def sample_reachable(n: int, links: LinkLengths, *, rng: np.random.Generator) -> np.ndarray:
    """``n`` targets [m], shape (n, 3), uniformly distributed in the workspace volume.

    The distance from the shoulder is drawn with density proportional to r^2 on
    [r_in, reach], the direction uniformly on the sphere.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise InvalidInput("sample count", n, "must be an integer >= 0")
    r_in, reach = links.inner_radius, links.reach
    u = rng.random(n)
    radius = np.cbrt(r_in**3 + u * (reach**3 - r_in**3))
    direction = rng.standard_normal((n, 3))
    norm = np.linalg.norm(direction, axis=1)
    norm[norm == 0.0] = 1.0  # probability zero; keeps the shape without NaN
    points = direction * (radius / norm)[:, None]
    points[:, 2] += links.a1
    return points
