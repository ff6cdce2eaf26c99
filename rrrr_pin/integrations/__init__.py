"""Drop-ins for other projects' kinematics interfaces, on rrrr-pin's closed form.

``rrrr_pin.integrations.lerobot.RobotKinematics``: lerobot's class of that name (the SO-100/101
arms), exact position IK in one call. Imported on first use: ``import rrrr_pin`` stays light.
"""

from __future__ import annotations

from .lerobot import RobotKinematics
from .so_arm import PoseAnswer, RollArm

__all__ = ["RobotKinematics", "RollArm", "PoseAnswer"]
