"""Position tolerances that scale with the arm: exactly 1e-10 m for metre-scale arms.

:func:`default_tol` gives 1e-10 m for an arm of size 1-10 m (the paper's arm: exactly as
before), 1e-10 of the size below 1 m and 1e-11 of it above 10 m, never below
:data:`FLOOR_ULPS` ulp of the size (floating-point resolution). :func:`arm_size` is an upper
bound of a chain's reach, computed once per model and frame. Metres.
"""

from __future__ import annotations

import math
import weakref

import numpy as np
import pinocchio as pin

from ..errors import InvalidInput

__all__ = ["DEFAULT_TOL", "TOL_BAND", "FLOOR_ULPS", "arm_size", "arm_tolerances", "default_tol", "effective_tol",
           "check_tol_for"]

DEFAULT_TOL = 1e-10
"""Default position tolerance [m] of an arm of size 1-10 m (see :func:`default_tol`)."""
TOL_BAND = (1.0, 10.0)
"""m: arm sizes whose default tolerance is DEFAULT_TOL exactly; below, 1e-10 * size; above, 1e-11 * size."""
FLOOR_ULPS = 16
"""No tolerance is below FLOOR_ULPS ulp of the arm's size (FK itself is only that exact)."""

_SIZES: dict = {}
"""id(model) -> (weak reference to the model, {frame: (size, default tol, floor) [m]}): the cache."""


def _size_of(model: pin.Model, frame: int) -> float:
    total = float(np.linalg.norm(model.frames[frame].placement.translation))
    joint = int(model.frames[frame].parentJoint)
    while joint > 0:
        total += float(np.linalg.norm(model.jointPlacements[joint].translation))
        jm = model.joints[joint]
        if jm.nq == 1 and jm.shortname().startswith(("JointModelP", "JointModelPrismatic")):
            lo, hi = float(model.lowerPositionLimit[jm.idx_q]), float(model.upperPositionLimit[jm.idx_q])
            travel = max(abs(lo), abs(hi))
            total += travel if math.isfinite(travel) else 0.0
        joint = int(model.parents[joint])
    return total


def arm_tolerances(model: pin.Model, frame: int) -> tuple[float, float, float]:
    """(size [m], default tolerance [m], floor [m]) of the chain to ``frame``, cached (see :func:`arm_size`)."""
    entry = _SIZES.get(id(model))
    if entry is not None and entry[0]() is model:
        found = entry[1].get(frame)
        if found is not None:
            return found
    else:
        key = id(model)
        entry = (weakref.ref(model, lambda _ref, key=key: _SIZES.pop(key, None)), {})
        _SIZES[key] = entry
    size = _size_of(model, frame)
    found = (size, effective_tol(None, size), effective_tol(0.0, size))
    entry[1][frame] = found
    return found


def arm_size(model: pin.Model, frame: int) -> float:
    """The size of the chain to ``frame`` [m]: an upper bound of the frame's distance from the base.

    The sum of the joint-placement translation norms along the chain, plus the frame's
    offset and the travel of prismatic joints (the paper's arm: a1 + a2 + a3 + a4 = 4.5 m).
    Computed once per model and frame and cached on the model's identity, checked by a
    weak reference (a model edited in place after its first solve keeps its old size).
    """
    return arm_tolerances(model, frame)[0]


def default_tol(size: float) -> float:
    """The default position tolerance [m] of an arm of ``size`` [m] (see :data:`TOL_BAND`).

    1e-10 m for sizes 1-10 m; 1e-10 * size below (a 1e-5 relative error of a micro-arm is not
    "converged"); 1e-11 * size above (a 1e6 m arm cannot resolve 1e-10 m). Continuous in size.
    """
    low, high = TOL_BAND
    if size <= 0.0:
        return DEFAULT_TOL
    return DEFAULT_TOL * min(size / low, 1.0) * max(1.0, size / high)


def effective_tol(tol: float | None, size: float) -> float:
    """The tolerance [m] a solve uses: ``tol`` (None: :func:`default_tol`), at least FLOOR_ULPS ulp of ``size``."""
    base = default_tol(size) if tol is None else tol
    return max(base, FLOOR_ULPS * math.ulp(max(size, 1e-300)))


def check_tol_for(tol: float | None, size: float) -> None:
    """Refuse a tolerance larger than the arm's size [m]: every configuration would be "converged"."""
    if tol is not None and size > 0.0 and tol > size:
        raise InvalidInput("tolerance", tol, f"m is larger than the arm's size ({size:.6g} m): every configuration "
                           "would count as converged; give a tolerance well below it (default: 1e-10 of it)")


