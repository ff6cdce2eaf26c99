"""Continuous Cartesian paths: shapes, the point-by-point family solve, the Newton cross-check."""

from __future__ import annotations

from .check import CrossCheck, cross_check
from .shapes import circle_path, line_path, polyline_path
from .solver import BREAK_KINDS, DEFAULT_MAX_JOINT_STEP, PITCH_POLICIES, PathBreak, PathSolution, solve_path

__all__ = [
    "line_path",
    "circle_path",
    "polyline_path",
    "PITCH_POLICIES",
    "BREAK_KINDS",
    "DEFAULT_MAX_JOINT_STEP",
    "PathBreak",
    "PathSolution",
    "solve_path",
    "CrossCheck",
    "cross_check",
]
