"""Angle wrapping, with one convention for the whole package: (-pi, pi] [rad].

``wrap`` (one float, through atan2) and ``wrap_array`` (any array) give the same value to
an ulp or two (libm's and numpy's sin/cos may round differently); ``difference(a, b)`` is
``wrap(a - b)`` for angles already in (-pi, pi] (one conditional turn, no trigonometry), the
hot path of the searches; ``distance(a, b)`` is ``|wrap(a - b)|`` for any angles (one modulo);
``reduce_in_place`` is the vectorised searches' arithmetic reduction
(no trigonometry, the sign at +-pi left open: for squared differences).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["wrap", "wrap_array", "difference", "difference_array", "distance", "reduce_in_place", "TAU"]

TAU = 2.0 * math.pi
"""A full turn [rad]."""


def wrap(angle: float) -> float:
    """``angle`` [rad] wrapped to (-pi, pi] through atan2 (-pi itself maps to pi)."""
    out = math.atan2(math.sin(angle), math.cos(angle))
    return math.pi if out == -math.pi else out


def wrap_array(angle) -> np.ndarray:
    """:func:`wrap` element-wise: a new float array in (-pi, pi] [rad]."""
    out = np.arctan2(np.sin(angle), np.cos(angle))
    out[out == -np.pi] = np.pi
    return out


def difference(a: float, b: float) -> float:
    """``wrap(a - b)`` [rad] for ``a`` and ``b`` in (-pi, pi] (one conditional turn)."""
    d = a - b
    return d - TAU if d > math.pi else (d + TAU if d <= -math.pi else d)


def distance(a: float, b: float) -> float:
    """|wrap(a - b)| [rad] for any ``a``, ``b`` [rad], without trigonometry (rounding ~1e-16 |a - b|)."""
    d = (a - b) % TAU
    return d if d <= math.pi else TAU - d


def difference_array(a, b) -> np.ndarray:
    """:func:`difference` element-wise, for arrays of angles in (-pi, pi] [rad]."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return d - TAU * (d > np.pi) + TAU * (d <= -np.pi)


_MAGIC = 6755399441055744.0
"""1.5 * 2^52: x + _MAGIC - _MAGIC rounds x to the nearest integer (ties to even)."""


def reduce_in_place(d: np.ndarray) -> np.ndarray:
    """``d`` [rad] reduced to [-pi, pi] by arithmetic, in place (``d`` must be a fresh float array).

    The nearest multiple of 2 pi is found with the 1.5 * 2^52 rounding trick (exact for
    |d| < 2^50 rad; four SIMD array operations, no rint). Either end, -pi or pi, may come out
    for an odd multiple of pi: for objectives of squared differences, not for reported angles.
    """
    r = d * (1.0 / TAU)
    r += _MAGIC
    r -= _MAGIC
    r *= TAU
    d -= r
    return d
