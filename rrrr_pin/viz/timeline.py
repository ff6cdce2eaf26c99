"""The animation of a scene's iterates: when each step is reached [s], and the keyframes between them.

Between two steps the arm moves in joint space (keyframes at :data:`SUB_RATE` per second, angles
interpolated the short way round), so it stays one rigid chain while three.js interpolates. A solve
lasts 2 to 4 s (0.5 s a step) and pauses at each iterate; a timed path plays in real time, or, when
it lasts longer than :data:`MAX_PLAY` s, faster so that it plays in :data:`MAX_PLAY` s;
:attr:`Scene.speed` then scales the pace (``--speed``), not the holds. The keyframes between steps
are at most :data:`MAX_KEYS` (fewer per second on a long animation), so the page stays small
whatever the duration. The animation holds the first pose :data:`START_HOLD` s and the last
:data:`END_HOLD` s, so a looping animation can be read. Seconds throughout; nothing here draws.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .spec import Scene, thin

__all__ = ["Timeline", "timeline", "FRAME_RATE", "SUB_RATE", "START_HOLD", "END_HOLD", "STEP_TIME",
           "SOLVE_TIME", "MAX_PLAY", "MAX_KEYS", "speedup"]

FRAME_RATE = 1000
"""meshcat animation frames per second: frame numbers are milliseconds."""
SUB_RATE = 30.0
"""Joint-space keyframes per second [1/s] between two steps."""
START_HOLD = 0.5
"""Seconds [s] the first pose is held."""
END_HOLD = 1.0
"""Seconds [s] the last pose is held."""
STEP_TIME = 0.5
"""Seconds [s] per step of an untimed animation, before it is fitted into :data:`SOLVE_TIME`."""
SOLVE_TIME = (2.0, 4.0)
"""Shortest and longest [s] an untimed animation takes (start and end holds excluded)."""
HOLD_SHARE = 0.35
"""Share of each step's time the arm rests at the step (when :attr:`Scene.holds`)."""
MAX_PLAY = 60.0
"""Longest [s] an animation plays (start and end holds excluded); a longer timed path plays faster."""
MAX_KEYS = 3000
"""Most joint-space keyframes between the steps of an animation."""


def speedup(span: float) -> float:
    """How many times faster than real time [1] an animation of ``span`` [s] plays (1 up to :data:`MAX_PLAY`)."""
    return max(1.0, float(span) / MAX_PLAY)


@dataclass(frozen=True)
class Timeline:
    """The animation of a scene.

    Attributes:
        steps: (n, nq) the poses of the steps [rad] (thinned iterates, then the chosen q).
        indices: (n,) index of each step into ``scene.iterates`` (-1: the chosen q, appended).
        arrivals: (n,) time [s] the arm reaches each step.
        times: (n,) the scene's own time [s] of each step (its ``times``), or None.
        keys: (m,) keyframe times [s], strictly increasing, on whole milliseconds.
        poses: (m, nq) the arm's joint angles [rad] at each keyframe.
        speedup: [1] how many times faster than the scene's own ``times`` it plays (1: real time),
            :attr:`Scene.speed` included.

    """

    steps: np.ndarray
    indices: np.ndarray
    arrivals: np.ndarray
    times: np.ndarray | None
    keys: np.ndarray
    poses: np.ndarray
    speedup: float = 1.0

    @property
    def duration(self) -> float:
        """The animation's length [s]."""
        return float(self.keys[-1])


def timeline(scene: Scene, between: Callable[[np.ndarray, np.ndarray, float], np.ndarray]) -> Timeline:
    """The :class:`Timeline` of ``scene.iterates`` (which must not be None).

    ``between(q0, q1, s)`` is the pose [rad] a share ``s`` (0..1) of the way from ``q0`` to ``q1``.
    """
    indices = thin(len(scene.iterates), scene.max_frames - 1)
    steps = scene.iterates[indices]
    times = None if scene.times is None else scene.times[indices]
    if not np.allclose(steps[-1], scene.chosen.q, atol=1e-12):
        steps = np.vstack([steps, scene.chosen.q])
        indices = np.append(indices, -1)
        if times is not None:
            times = np.append(times, times[-1] + STEP_TIME)
    count = len(steps)
    fast = scene.speed
    if times is not None:
        fast = speedup(times[-1] - times[0]) * scene.speed
        arrivals = START_HOLD + (times - times[0]) / fast
    elif count == 1:
        arrivals = np.array([START_HOLD])
    else:
        total = scene.duration if scene.duration is not None else float(np.clip(STEP_TIME * (count - 1),
                                                                                 *SOLVE_TIME))
        arrivals = START_HOLD + total / scene.speed / (count - 1) * np.arange(count)
    span = arrivals[-1] - arrivals[0]
    rate = SUB_RATE if span <= 0.0 else min(SUB_RATE, max(0, MAX_KEYS - 2 * count) / span)  # keyframes [1/s]
    keys, poses = [0.0], [steps[0]]
    for k in range(count):
        _key(keys, poses, arrivals[k], steps[k])
        if k == count - 1:
            break
        gap = arrivals[k + 1] - arrivals[k]
        depart = arrivals[k] + (HOLD_SHARE * gap if scene.holds else 0.0)
        _key(keys, poses, depart, steps[k])
        moves = int(np.floor((arrivals[k + 1] - depart) * rate))
        for s in range(1, moves):
            share = s / moves
            _key(keys, poses, depart + (arrivals[k + 1] - depart) * share, between(steps[k], steps[k + 1], share))
    _key(keys, poses, arrivals[-1] + END_HOLD, steps[-1])
    return Timeline(steps, np.asarray(indices), arrivals, times, np.array(keys), np.array(poses), fast)


def _key(keys: list, poses: list, time: float, q) -> None:
    """Append a keyframe at ``time`` [s] rounded to 1 ms, unless it is not after the last one."""
    time = round(float(time) * FRAME_RATE) / FRAME_RATE
    if time > keys[-1]:
        keys.append(time)
        poses.append(np.asarray(q, dtype=float))
