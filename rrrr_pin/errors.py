"""The exception tree of rrrr-pin.

Every error the package raises on purpose derives from :class:`RrrrPinError`, so a
caller (and the CLI) can catch one class. Each specific error carries the data it
complains about as attributes and names it in its message.
"""

from __future__ import annotations

import re

__all__ = [
    "RrrrPinError",
    "InvalidInput",
    "InvalidLinkLengths",
    "InvalidURDF",
    "OutsideArmClass",
    "UnknownFrame",
    "Unreachable",
    "NoSolution",
    "NotConverged",
    "ViewerError",
]

_NUMBERISH = re.compile(r"[-+0-9.eE_ ]+")
"""A value given as text that looks like a number (a file name or a path is never shortened)."""

TEXT_LIMIT = 40
"""Characters of a value given as text (a number on the command line, a CSV cell) echoed in a message."""


def shorten(text: str, limit: int = TEXT_LIMIT) -> str:
    """``text`` cut to about ``limit`` characters with an ellipsis (a 5,000-digit number is not echoed whole)."""
    text = str(text)
    if len(text) <= limit:
        return text
    head = max(limit - 12, 1)
    return f"{text[:head]}...{text[-8:]} ({len(text)} characters)"


def _rebuilt(cls: type, args: tuple, state: dict) -> RrrrPinError:
    """An error of class ``cls`` with ``args`` and attributes ``state``, without calling its ``__init__``."""
    exc = cls.__new__(cls, *args)
    exc.args = args
    exc.__dict__.update(state)
    return exc


class RrrrPinError(Exception):
    """Base class of every error raised by rrrr-pin.

    Every one pickles (to a process pool and back) with its type, message and attributes: the
    constructors take the data, not the message, so unpickling restores them instead of calling ``__init__``.
    """

    def __reduce__(self):
        return _rebuilt, (type(self), self.args, dict(self.__dict__))


class InvalidInput(RrrrPinError, ValueError):
    """A value given by the caller is malformed: NaN, inf, wrong shape, out of range."""

    def __init__(self, what: str, value: object, why: str) -> None:
        self.what = what
        self.value = value
        self.why = why
        if isinstance(value, str) and len(value) > TEXT_LIMIT and _NUMBERISH.fullmatch(value):  # 5,000 digits
            shown = repr(shorten(value))
        else:
            shown = " ".join(repr(value).split())
        if len(shown) > 120:  # a whole array would drown the one-line message
            shown = shown[:100] + " ... " + shown[-15:]
        super().__init__(f"{what} {shown} {why}")


class InvalidLinkLengths(InvalidInput):
    """A link length is not a finite, positive number of metres."""


class InvalidURDF(RrrrPinError):
    """A URDF cannot be read, or does not describe an RRRR arm with an ``endpoint`` frame."""

    def __init__(self, source: str, why: str) -> None:
        self.source = source
        self.why = why
        super().__init__(f"URDF {source}: {why}")


class OutsideArmClass(RrrrPinError):
    """A chain that is not a base-yaw + three-parallel-pitch arm, so the closed forms do not apply.

    Attributes:
        test: the structural test that failed (e.g. "parallel pitch axes"); why: what was found.

    The numeric solvers (``newton``) still work on such a chain.
    """

    def __init__(self, test: str, why: str) -> None:
        self.test = test
        self.why = why
        super().__init__(f"not a base-yaw + three-parallel-pitch arm ({test}): {why}")


class UnknownFrame(RrrrPinError, KeyError):
    """A frame name that the model does not have."""

    def __init__(self, name: str, available: list[str]) -> None:
        self.name = name
        self.available = available
        shown = ", ".join(available[:12]) + (" ..." if len(available) > 12 else "")
        super().__init__(f"unknown frame {name!r}; the model has: {shown}")

    def __str__(self) -> str:  # KeyError would quote the whole message
        return self.args[0]


class Unreachable(RrrrPinError):
    """A target outside the arm's workspace.

    Attributes:
        target: the target position [m].
        distance: distance from the shoulder (joint 2) to the target [m].
        r_min, r_max: the workspace's inner and outer radius about the shoulder [m].
    """

    def __init__(self, target, distance: float, r_min: float, r_max: float) -> None:
        self.target = tuple(float(v) + 0.0 for v in target)  # + 0.0: no -0.0 in the message
        self.distance = float(distance)
        self.r_min = float(r_min)
        self.r_max = float(r_max)
        where = "beyond the outer radius" if distance > r_max else "inside the inner hole"
        # A coordinate near 1e308 makes the distance overflow: say so instead of "inf m".
        shown = f"{self.distance:.6g} m" if self.distance < float("inf") else "beyond any reach (too large to compute)"
        super().__init__(
            f"target {list(self.target)} is unreachable: its distance from the shoulder is "
            f"{shown}, {where}; reachable distances are "
            f"[{self.r_min:.6g}, {self.r_max:.6g}] m"
        )


class NoSolution(RrrrPinError):
    """A closed-form branch (or pitch) has no solution for a reachable target."""

    def __init__(self, message: str, *, target=None, pitch: float | None = None) -> None:
        self.target = None if target is None else tuple(float(v) for v in target)
        self.pitch = pitch
        super().__init__(message)


class NotConverged(RrrrPinError):
    """An iterative solver stopped without meeting its tolerance (raised only on request)."""

    def __init__(self, message: str, *, result=None) -> None:
        self.result = result
        super().__init__(message)


class ViewerError(RrrrPinError):
    """The meshcat viewer could not start, bind its port, or export its scene."""
