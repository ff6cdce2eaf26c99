"""Checks of values given at the public boundary: each returns the value in the form the kernels trust.

Every check raises :class:`~rrrr_pin.errors.InvalidInput` naming the bad value and why.
Kernels below the public functions do not check again.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from .errors import InvalidInput

__all__ = ["as_vector", "as_point", "as_points", "as_scalar", "as_xyz", "per_target", "check_stop", "check_damping",
           "check_count", "check_flag", "check_rng", "check_model_data", "target_rows"]


_FLOAT64 = np.dtype(np.float64)
"""The native float64 dtype: a float array's dtype is this object (compared by identity on the hot path)."""


def as_vector(value, *, size: int, what: str) -> np.ndarray:
    """``value`` as a float array whose last axis has ``size`` finite entries.

    Raises :class:`InvalidInput` naming ``what`` for non-numeric, NaN/inf or
    wrongly shaped input. A float64 vector of the right size is returned as it is.
    """
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (size,):
        if all(map(math.isfinite, value.tolist())):  # the hot path: no temporaries
            return value
        raise InvalidInput(what, value, "has NaN or infinite entries")
    _refuse_masked(value, what)
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raise InvalidInput(what, value, "is not numeric") from None
    if raw.dtype.kind not in "iuf":  # None, strings, booleans and objects are not angles or lengths
        if raw.dtype.kind == "O" and _too_big_for_float(raw):
            raise InvalidInput(what, value, "has a number too large for a 64-bit float")
        raise InvalidInput(what, value, "is not numeric")
    try:
        array = raw.astype(float)
    except MemoryError:
        raise InvalidInput(what, f"<array of shape {raw.shape}>", "is too large to hold in memory as floats") from None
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
    if type(value) is np.ndarray and value.dtype is _FLOAT64 and value.shape == (size,) and math.isfinite(
            sum(value.tolist())):  # all finite (finite ones whose sum overflows: as_vector below, the same answer)
        return value  # the hot path of as_vector's, without its second look at the shape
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


def _refuse_masked(value, what: str) -> None:
    """A numpy masked array with masked entries would lose its mask in np.asarray: refuse it."""
    if isinstance(value, np.ma.MaskedArray) and np.ma.getmaskarray(value).any():
        raise InvalidInput(what, value, "is a masked array with masked entries (fill or drop them first)")


def _too_big_for_float(raw: np.ndarray) -> bool:
    """Whether an object array holds Python ints or floats, one of them beyond float64 (10**400)."""
    found = False
    for item in raw.reshape(-1).tolist():
        if isinstance(item, bool) or not isinstance(item, (int, float)):
            return False
        if isinstance(item, int):
            try:
                float(item)
            except OverflowError:
                found = True
    return found


def as_xyz(value, *, what: str = "target") -> tuple[float, float, float]:
    """One point as three finite floats (x, y, z) [m] (InvalidInput naming ``what`` otherwise).

    A fast path for a list or tuple of three Python floats or ints; an int too large for a
    float (10**400), NaN, inf, a masked entry or a wrong shape raise InvalidInput.
    """
    if type(value) in (list, tuple) and len(value) == 3 and all(type(v) in (float, int) for v in value):
        try:
            x, y, z = float(value[0]), float(value[1]), float(value[2])
        except OverflowError:
            raise InvalidInput(what, value, "has a number too large for a 64-bit float") from None
        if math.isfinite(x) and math.isfinite(y) and math.isfinite(z):
            return x, y, z
        raise InvalidInput(what, value, "has NaN or infinite entries")
    x, y, z = as_point(value, size=3, what=what).tolist()
    return x, y, z


def check_flag(value, what: str) -> bool:
    """True or False (a numpy bool too); InvalidInput naming ``what`` for anything else."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidInput(what, value, "must be True or False")
    return bool(value)


def check_rng(rng, what: str = "rng"):
    """``rng`` if it is a numpy.random.Generator or None (InvalidInput naming ``what`` otherwise)."""
    if rng is not None and not isinstance(rng, np.random.Generator):
        raise InvalidInput(what, rng, "must be a numpy.random.Generator (np.random.default_rng(seed))")
    return rng


def check_model_data(model, data) -> None:
    """Refuse a ``data`` that is not a Pinocchio Data of ``model`` (cheap: joint and frame counts).

    Duck-typed, so that this module does not import Pinocchio: ``model`` must have
    ``njoints``/``nframes``, ``data`` ``oMi``/``oMf`` of those lengths. A Data of
    another model would make Pinocchio raise ``boost::bad_get`` (or read out of bounds).
    """
    key = id(data)
    known = _GOOD_DATA.get(key)
    if known is not None and known[0]() is data and known[1]() is model:
        return  # this pair was checked already (the hot path of a solver called in a loop)
    try:
        njoints, nframes = int(model.njoints), int(model.nframes)
    except (AttributeError, TypeError, ValueError):
        raise InvalidInput("model", model, "must be a pinocchio.Model") from None
    try:
        sizes = (len(data.oMi), len(data.oMf))
    except (AttributeError, TypeError):
        raise InvalidInput("data", data, "must be a pinocchio.Data (model.createData())") from None
    if sizes[0] != njoints or sizes[1] != nframes:
        raise InvalidInput("data", f"<Data of {sizes[0]} joints, {sizes[1]} frames>",
                           f"is not a Data of this model ({njoints} joints, {nframes} frames): "
                           "make it with model.createData()")
    try:
        _GOOD_DATA[key] = (weakref.ref(data, lambda _ref, key=key: _GOOD_DATA.pop(key, None)), weakref.ref(model))
    except TypeError:  # not weakly referable: just do not cache
        pass


_GOOD_DATA: dict = {}
"""id(data) -> (weak reference to it, weak reference to its model): pairs already checked, for the hot path."""


def target_rows(value, *, what: str = "targets") -> list:
    """The targets of a batch as a list of rows, each to be checked on its own.

    Refuses what cannot be a list of (3,) targets at all: a non-iterable (5), a string, a
    masked array with masked entries, and an array that is not 2-D (one (3,) target or a
    (2, 2, 3) stack, which would otherwise be flattened or split silently).
    """
    if isinstance(value, (str, bytes)):
        raise InvalidInput(what, value, "must be a sequence of targets (N, 3) [m], not a string")
    if isinstance(value, np.ndarray):
        _refuse_masked(value, what)
        if value.ndim != 2:
            raise InvalidInput(what, value, f"must have shape (N, 3), got {value.shape}")
        return list(value)
    try:
        return list(value)
    except TypeError:
        raise InvalidInput(what, value, "must be a sequence of targets (N, 3) [m]") from None
