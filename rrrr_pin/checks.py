"""Checks of values given at the public boundary: each returns the value in the form the kernels trust.

Every check raises :class:`~rrrr_pin.errors.InvalidInput` naming the bad value and why.
Kernels below the public functions do not check again.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import InvalidInput

__all__ = ["as_vector", "as_point", "as_points", "as_scalar", "per_target", "check_stop", "check_damping", "check_count"]


def as_vector(value, *, size: int, what: str) -> np.ndarray:
    """``value`` as a float array whose last axis has ``size`` finite entries.

    Raises :class:`InvalidInput` naming ``what`` for non-numeric, NaN/inf or
    wrongly shaped input. A float64 vector of the right size is returned as it is.
    """
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (size,):
        if all(map(math.isfinite, value.tolist())):  # the hot path: no temporaries
            return value
        raise InvalidInput(what, value, "has NaN or infinite entries")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raise InvalidInput(what, value, "is not numeric") from None
    if raw.dtype.kind not in "iuf":  # None, strings, booleans and objects are not angles or lengths
        raise InvalidInput(what, value, "is not numeric")
    array = raw.astype(float)
    if array.ndim == 0 or array.shape[-1] != size:
        raise InvalidInput(what, value, f"must have {size} values, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise InvalidInput(what, value, "has NaN or infinite entries")
    return array


def check_stop(tol, max_iter, *, unit: str) -> None:
    """Validate an iterative solver's stop: ``tol`` finite > 0 [unit], ``max_iter`` a whole number > 0.

    Raises :class:`InvalidInput` naming the bad value.
    """
    if isinstance(tol, bool) or not isinstance(tol, (int, float, np.floating)) or not (math.isfinite(tol) and tol > 0):
        raise InvalidInput("tolerance", tol, f"must be a finite number > 0 {unit}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter <= 0:
        raise InvalidInput("iteration cap", max_iter, "must be a whole number > 0")


def check_damping(damping) -> float:
    """A damping factor: a finite number >= 0 (InvalidInput naming it otherwise)."""
    if (
        isinstance(damping, bool)
        or not isinstance(damping, (int, float, np.integer, np.floating))
        or not (math.isfinite(damping) and damping >= 0)
    ):
        raise InvalidInput("damping", damping, "must be a finite number >= 0")
    return float(damping)


def check_count(value, what: str, *, minimum: int = 0) -> int:
    """A whole number >= ``minimum`` (InvalidInput naming ``what`` otherwise)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InvalidInput(what, value, f"must be a whole number >= {minimum}")
    return int(value)


def as_point(value, *, size: int, what: str) -> np.ndarray:
    """One vector of ``size`` finite numbers, shape (size,) (InvalidInput otherwise)."""
    array = as_vector(value, size=size, what=what)
    if array.shape != (size,):
        raise InvalidInput(what, value, f"must be one vector of {size} values, got shape {array.shape}")
    return array


def as_points(value, *, what: str = "targets") -> np.ndarray:
    """Targets as a float array of shape (N, 3) [m] (InvalidInput naming ``what`` otherwise)."""
    points = as_vector(value, size=3, what=what)
    if points.ndim != 2:
        raise InvalidInput(what, value, f"must have shape (N, 3), got {points.shape}")
    return points


def per_target(value, n: int, size: int | None, what: str) -> np.ndarray:
    """A scalar or (size,) value broadcast to (n,) or (n, size), validated finite (InvalidInput otherwise)."""
    if size is None:
        array = as_vector(np.reshape(np.asarray(value), (-1, 1)), size=1, what=what)[:, 0]
        if array.shape not in ((1,), (n,)):
            raise InvalidInput(what, value, f"must be a scalar or have shape ({n},), got {array.shape}")
        return np.broadcast_to(array, (n,))
    array = as_vector(value, size=size, what=what)
    if array.shape not in ((size,), (n, size)):
        raise InvalidInput(what, value, f"must have shape ({size},) or ({n}, {size}), got {array.shape}")
    return np.broadcast_to(array, (n, size))


def as_scalar(value, *, what: str) -> float:
    """One finite number as a float (InvalidInput naming ``what`` otherwise)."""
    if type(value) is float and math.isfinite(value):
        return value
    return float(as_vector([value], size=1, what=what)[0])
