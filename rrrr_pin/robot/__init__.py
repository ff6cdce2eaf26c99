"""The arm as a robot description: URDF generation, Pinocchio loading, example-robot-data arms."""

from __future__ import annotations

from .erd import ARMS, Arm, load_arm, robots_dir
from .model import Robot, check_rrrr, endpoint_jacobian, endpoint_position, frame_id, links_from_model, load
from .urdf import DEFAULT_URDF, ENDPOINT_FRAME, JOINT_NAMES, LINK_COLOURS, build_robot, urdf_string

__all__ = [
    "DEFAULT_URDF",
    "ENDPOINT_FRAME",
    "JOINT_NAMES",
    "LINK_COLOURS",
    "build_robot",
    "urdf_string",
    "Robot",
    "load",
    "frame_id",
    "check_rrrr",
    "endpoint_position",
    "endpoint_jacobian",
    "links_from_model",
    "ARMS",
    "robots_dir",
    "load_arm",
    "Arm",
]
