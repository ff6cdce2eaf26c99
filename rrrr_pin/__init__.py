"""rrrr-pin: position inverse kinematics of the paper's 4-DOF RRRR arm, on Pinocchio.

Radians and metres inside; degrees only at the CLI and in the paper reproduction.
"""

from .dh import PAPER_LINKS, LinkLengths, fk_position, jacobian
from .errors import (
    InvalidInput,
    InvalidLinkLengths,
    InvalidURDF,
    NoSolution,
    NotConverged,
    RrrrPinError,
    UnknownFrame,
    Unreachable,
    ViewerError,
)
from .model import Robot, endpoint_jacobian, endpoint_position, frame_id, load
from .urdf import DEFAULT_URDF, urdf_string

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_URDF",
    "PAPER_LINKS",
    "InvalidInput",
    "InvalidLinkLengths",
    "InvalidURDF",
    "LinkLengths",
    "NoSolution",
    "NotConverged",
    "Robot",
    "RrrrPinError",
    "UnknownFrame",
    "Unreachable",
    "ViewerError",
    "endpoint_jacobian",
    "endpoint_position",
    "fk_position",
    "frame_id",
    "jacobian",
    "load",
    "urdf_string",
]
