"""The viewer options that ``view`` and ``path`` share: ``--speed FACTOR``.

Cheap to import (the standard library only): the parser and ``--help`` need no numpy.
"""

from __future__ import annotations

import argparse
import math

from .common import finite_float

__all__ = ["SPEED_RANGE", "speed_factor", "add_speed_option"]

SPEED_RANGE = (0.01, 100.0)
"""Smallest and largest ``--speed`` [1] (:data:`rrrr_pin.viz.spec.SPEED_RANGE`)."""


def speed_factor(text: str) -> float:
    """An argparse type: a finite factor [1] in :data:`SPEED_RANGE` (a one-line error naming the text)."""
    value = finite_float(text)
    low, high = SPEED_RANGE
    if not (math.isfinite(value) and low <= value <= high):
        raise argparse.ArgumentTypeError(f"{text!r} must be a factor from {low:g} to {high:g}")
    return value


def add_speed_option(parser) -> None:
    """Add ``--speed FACTOR`` (default 1) to ``parser``."""
    parser.add_argument("--speed", type=speed_factor, default=1.0, metavar="FACTOR",
                        help="play the animation this many times faster (0.5: half speed; a timed path plays "
                             f"in real time at 1), {SPEED_RANGE[0]:g} to {SPEED_RANGE[1]:g} (default 1)")
