"""rrrr-pin: position inverse kinematics of 4-DOF RRRR arms on Pinocchio, validated by the closed-form family.

The one import a user needs::

    import rrrr_pin
    robot = rrrr_pin.load()                       # the paper's arm (links 2, 1, 1, 0.5 m)
    result = rrrr_pin.solve(robot, [1.5, -1.0, 2.5])
    result.q, result.status, result.validated     # radians; Status.CONVERGED; True

Radians and metres inside; degrees only at the CLI and in the paper reproduction.
The names below are imported on first use, so ``import rrrr_pin`` (and the CLI's start)
costs little more than ``import pinocchio`` does.
"""

from __future__ import annotations

import importlib

from .errors import (
    InvalidInput,
    InvalidLinkLengths,
    InvalidURDF,
    NoSolution,
    NotConverged,
    OutsideArmClass,
    RrrrPinError,
    UnknownFrame,
    Unreachable,
    ViewerError,
)

__version__ = "0.2.0"

_LAZY = {
    "load": "robot.model",
    "Robot": "robot.model",
    "DEFAULT_URDF": "robot.urdf",
    "urdf_string": "robot.urdf",
    "LinkLengths": "kinematics.dh",
    "PAPER_LINKS": "kinematics.dh",
    "solve": "methods",
    "solve_all": "methods",
    "METHODS": "methods",
    "FamilyOptions": "methods",
    "IKResult": "ik.result",
    "IKBatchResult": "ik.result",
    "Status": "ik.result",
    "NewtonOptions": "ik.newton",
    "PaperOptions": "paper.newton",
}
"""Name -> module (under rrrr_pin) that defines it, imported when the name is first used."""

__all__ = [
    "InvalidInput",
    "InvalidLinkLengths",
    "InvalidURDF",
    "NoSolution",
    "NotConverged",
    "OutsideArmClass",
    "RrrrPinError",
    "UnknownFrame",
    "Unreachable",
    "ViewerError",
    "__version__",
    *_LAZY,
]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'rrrr_pin' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
