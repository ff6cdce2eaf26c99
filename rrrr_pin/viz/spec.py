"""What a viewer scene shows: :class:`Arm` (one configuration) and :class:`Scene` (the whole picture), checked.

Pure data (numpy only): drawing is :mod:`rrrr_pin.viz.scene`. Radians, metres and seconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..checks import as_point, as_vector
from ..errors import InvalidInput

__all__ = [
    "Arm",
    "Scene",
    "thin",
    "MAX_FRAMES",
    "GHOST_COLOURS",
    "GHOST_OPACITY",
    "TARGET_COLOUR",
    "TRAIL_COLOUR",
    "PATH_COLOUR",
    "UNREACHABLE_COLOUR",
    "UNREACHABLE_SIZE",
    "GHOST_THINNING",
    "TARGET_SHARE",
    "SPEED_RANGE",
]

MAX_FRAMES = 100
"""Most animation steps drawn for a solve; longer iterate lists are thinned evenly."""
GHOST_OPACITY = 0.3
"""Opacity [0..1] of a ghost (the solid arm is opaque: 1)."""
GHOST_THINNING = 0.6
"""A ghost's round parts (cylinders, spheres, capsules) have this share of the solid arm's radius."""
TARGET_SHARE = 0.02
"""The target sphere's radius as a share of the arm's reach (a little wider than the tool tip)."""
SPEED_RANGE = (0.01, 100.0)
"""Smallest and largest :attr:`Scene.speed` [1]."""
GHOST_COLOURS = (
    (0.00, 0.75, 0.80),
    (0.85, 0.25, 0.65),
    (0.55, 0.45, 0.25),
    (0.45, 0.50, 0.65),
    (0.30, 0.80, 0.50),
    (0.95, 0.55, 0.45),
)
"""RGB tints of the ghosts, in order; chosen apart from :data:`rrrr_pin.robot.urdf.LINK_COLOURS`."""
TARGET_COLOUR = (0.10, 0.85, 0.10)
TRAIL_COLOUR = (0.95, 0.30, 0.00)
PATH_COLOUR = (0x30 / 255, 0x70 / 255, 0xD0 / 255)
"""RGB of a planned path's polyline (the default colour of :attr:`Scene.paths`)."""
UNREACHABLE_COLOUR = (0xE0 / 255, 0x20 / 255, 0x20 / 255)
"""RGB of the unreachable points (:attr:`Scene.unreachable`)."""
UNREACHABLE_SIZE = 0.05
"""Size [m] of an unreachable point."""


@dataclass(frozen=True)
class Arm:
    """One configuration to draw: the robot's joint angles ``q`` (nq,) [rad] and a short label."""

    q: np.ndarray
    label: str = ""

    def __post_init__(self) -> None:
        q = np.asarray(self.q) if not isinstance(self.q, (str, bytes)) else self.q
        object.__setattr__(self, "q", as_point(q, size=max(np.shape(q)[-1:] or (1,)), what="q"))
        object.__setattr__(self, "label", str(self.label))


@dataclass(frozen=True)
class Scene:
    """What to show.

    Attributes:
        chosen: the solution drawn solid, in the link colours.
        target: the target position (3,) [m] marked by a green sphere, or None.
        ghosts: other solutions, drawn semi-transparent and labelled (at most 6).
        iterates: (k, nq) joint angles [rad] of a solve (or the solved points of a path),
            played as an animation of the chosen arm (thinned to ``max_frames``) with the
            endpoint's trail; or None.
        max_frames: most animation steps (>= 2).
        title: the heading of the on-screen panel (e.g. the method).
        paths: polylines to draw, each ``(points, colour)``: points (n >= 2, 3) [m] and an
            RGB colour [0..1] (e.g. :data:`PATH_COLOUR`).
        unreachable: (m, 3) positions [m] drawn as red points (:data:`UNREACHABLE_COLOUR`),
            or None; an empty array is the same as None.
        times: (k,) time [s] of each iterate, strictly increasing: the animation plays them
            in real time. None: an even pace lasting ``duration``.
        duration: seconds [s] the untimed iterates take (> 0); None: 0.5 s a step, 2 to 4 s.
        holds: pause at each iterate (a solve) rather than move on (a path).
        loop: play the animation over and over (else once, then stay on the last frame).
        panel: rows ``(name, value)`` of the on-screen panel (e.g. ``("q [deg]", "...")``).
        step: what one iterate is called on the panel ("iterate", "point").
        step_targets: (k, 3) target [m] of each iterate (a path's points), or None: ``target``.
        speed: [1] how many times faster the animation plays than its own pace (real time for a
            timed path), in :data:`SPEED_RANGE`; the holds at start and end are not scaled.

    """

    chosen: Arm
    target: np.ndarray | None = None
    ghosts: tuple[Arm, ...] = ()
    iterates: np.ndarray | None = None
    max_frames: int = MAX_FRAMES
    title: str = ""
    paths: tuple[tuple[np.ndarray, tuple[float, float, float]], ...] = ()
    unreachable: np.ndarray | None = None
    times: np.ndarray | None = None
    duration: float | None = None
    holds: bool = True
    loop: bool = True
    panel: tuple[tuple[str, str], ...] = ()
    step: str = "iterate"
    step_targets: np.ndarray | None = None
    speed: float = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.chosen, Arm):
            object.__setattr__(self, "chosen", Arm(self.chosen))
        if self.target is not None:
            object.__setattr__(self, "target", as_vector(self.target, size=3, what="target"))
        ghosts = tuple(g if isinstance(g, Arm) else Arm(g) for g in self.ghosts)
        if len(ghosts) > len(GHOST_COLOURS):
            raise InvalidInput("ghosts", len(ghosts), f"are too many; at most {len(GHOST_COLOURS)}")
        object.__setattr__(self, "ghosts", ghosts)
        if not isinstance(self.max_frames, int) or self.max_frames < 2:
            raise InvalidInput("max_frames", self.max_frames, "must be a whole number >= 2")
        if self.iterates is not None:
            self._check_iterates()
        elif self.times is not None or self.step_targets is not None:
            raise InvalidInput("times", "given", "need iterates to time")
        if self.duration is not None and not (np.isfinite(self.duration) and self.duration > 0):
            raise InvalidInput("duration", self.duration, "must be a finite number of seconds > 0")
        low, high = SPEED_RANGE
        try:
            speed = float(self.speed)
        except (TypeError, ValueError):
            raise InvalidInput("speed", self.speed, f"must be a number in [{low:g}, {high:g}]") from None
        if not (np.isfinite(speed) and low <= speed <= high):
            raise InvalidInput("speed", self.speed, f"must be a finite number in [{low:g}, {high:g}]")
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "paths", tuple(_polyline(entry) for entry in self.paths))
        if self.unreachable is not None:
            points = _points(self.unreachable, "unreachable", minimum=0)
            object.__setattr__(self, "unreachable", points if len(points) else None)
        object.__setattr__(self, "panel", tuple((str(name), str(value)) for name, value in self.panel))

    def _check_iterates(self) -> None:
        its = np.asarray(self.iterates, dtype=float)
        if its.ndim != 2 or its.shape[1] != len(self.chosen.q) or its.shape[0] < 1:
            raise InvalidInput("iterates", its.shape, f"must be a (k, {len(self.chosen.q)}) array of angles "
                               "[rad], k >= 1")
        if not np.all(np.isfinite(its)):
            raise InvalidInput("iterates", "array", "contain NaN or inf")
        object.__setattr__(self, "iterates", its)
        if self.times is not None:
            times = np.asarray(self.times, dtype=float)
            if times.shape != (len(its),) or not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
                raise InvalidInput("times", times.shape, f"must be {len(its)} finite, strictly increasing "
                                   "seconds (one per iterate)")
            object.__setattr__(self, "times", times)
        if self.step_targets is not None:
            targets = _points(self.step_targets, "step_targets", minimum=len(its))
            if len(targets) != len(its):
                raise InvalidInput("step_targets", targets.shape, f"must have {len(its)} rows (one per iterate)")
            object.__setattr__(self, "step_targets", targets)


def _points(value, what: str, *, minimum: int) -> np.ndarray:
    """``value`` as a finite (n, 3) float array [m], n >= ``minimum``; :class:`InvalidInput` otherwise."""
    try:
        points = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(what, value, "must be an (n, 3) array of positions [m]") from None
    if points.size == 0 and minimum == 0:
        return np.zeros((0, 3))
    if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < minimum:
        raise InvalidInput(what, points.shape, f"must be an (n, 3) array of positions [m], n >= {minimum}")
    if not np.all(np.isfinite(points)):
        raise InvalidInput(what, "array", "contains NaN or inf")
    return points


def _polyline(entry) -> tuple[np.ndarray, tuple[float, float, float]]:
    """One :attr:`Scene.paths` entry checked: ((n >= 2, 3) points [m], RGB colour [0..1])."""
    try:
        points, colour = entry
    except (TypeError, ValueError):
        raise InvalidInput("path", type(entry).__name__, "must be a pair (points (n, 3) [m], RGB colour)") from None
    try:
        rgb = tuple(float(c) for c in colour)
    except (TypeError, ValueError):
        raise InvalidInput("path colour", colour, "must be three numbers in [0, 1] (RGB)") from None
    if len(rgb) != 3 or not all(0.0 <= c <= 1.0 for c in rgb):
        raise InvalidInput("path colour", colour, "must be three numbers in [0, 1] (RGB)")
    return _points(points, "path", minimum=2), rgb


def thin(count: int, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """Indices of at most ``max_frames`` evenly spread items of ``count``, first and last kept."""
    if count <= max_frames:
        return np.arange(count)
    return np.unique(np.round(np.linspace(0, count - 1, max_frames)).astype(int))
