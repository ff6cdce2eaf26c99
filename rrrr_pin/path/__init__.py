"""Continuous Cartesian paths: shapes, the point-by-point family solve, the Newton cross-check, CSV and plot."""

from __future__ import annotations

from .check import AGREEMENT_SLACK, FIRST_POINT_SLACK, CrossCheck, all_breaks, cross_check
from .export import trajectory_csv
from .on_robot import solve_robot_path
from .plot import PLOT_FORMATS, plot_trajectory
from .shapes import circle_path, line_path, polyline_path
from .solver import BREAK_KINDS, DEFAULT_MAX_JOINT_STEP, PITCH_POLICIES, BreakKind, PathBreak, PathSolution, solve_path

__all__ = [
    "solve_robot_path",
    "line_path",
    "circle_path",
    "polyline_path",
    "PITCH_POLICIES",
    "BreakKind",
    "BREAK_KINDS",
    "DEFAULT_MAX_JOINT_STEP",
    "PathBreak",
    "PathSolution",
    "solve_path",
    "CrossCheck",
    "cross_check",
    "all_breaks",
    "AGREEMENT_SLACK",
    "FIRST_POINT_SLACK",
    "trajectory_csv",
    "plot_trajectory",
    "PLOT_FORMATS",
]
