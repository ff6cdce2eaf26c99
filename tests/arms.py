"""Arms of the base-yaw + three-parallel-pitch class as URDF text, for the tests (written independently).

Each joint frame is given by an arbitrary rpy; the joint axis is then written in that
frame so that, in the world, the base axis is vertical (up or down) and the three pitch
axes are parallel to one horizontal direction (each along it or against it). Link vectors
carry offsets in the arm plane and along the pitch axis; joint zeros are wherever the
random frames put them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

ROBOTS = Path(__file__).resolve().parent.parent / "robots"
OPEN_MANIPULATOR_X = ROBOTS / "open_manipulator_x_description" / "urdf" / "open_manipulator_x.urdf"
LATERAL_ARM = ROBOTS / "lateral_arm_description" / "urdf" / "lateral_arm.urdf"


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _fmt(v) -> str:
    return " ".join(repr(float(x)) for x in v)


def random_arm_urdf(rng: np.random.Generator, *, tilt: float = 0.0, with_extras: bool = False) -> tuple[str, str]:
    """(URDF text, tool frame) of a random arm of the class; ``tilt`` [rad] tilts joint 3's axis out of it."""
    base_down = rng.random() < 0.5
    pitch_dir = np.array([math.cos(a := rng.uniform(-math.pi, math.pi)), math.sin(a), 0.0])
    world_axes = [np.array([0.0, 0.0, -1.0 if base_down else 1.0])]
    for k in range(3):
        axis = pitch_dir * (1.0 if rng.random() < 0.5 else -1.0)
        if k == 1 and tilt:
            axis = axis * math.cos(tilt) + np.array([0.0, 0.0, math.sin(tilt)])
        world_axes.append(axis)
    # joint positions in the world at q = 0: base on the z axis; the chain in one vertical plane,
    # offset sideways from the base axis; link vectors of random length and direction in that plane.
    side = np.cross([0.0, 0.0, 1.0], pitch_dir)
    lateral = rng.uniform(-0.05, 0.05)
    positions = [np.array([0.0, 0.0, rng.uniform(0.0, 0.1)])]
    shoulder = positions[0] + np.array([0.0, 0.0, rng.uniform(0.02, 0.2)]) + rng.uniform(-0.05, 0.05) * side \
        + lateral * pitch_dir
    positions.append(shoulder)
    for _ in range(3):  # elbow, wrist, tool
        length, angle = rng.uniform(0.05, 0.4), rng.uniform(-math.pi, math.pi)
        along = rng.uniform(-0.02, 0.02)  # an offset along the pitch axis changes nothing but is allowed
        positions.append(positions[-1] + length * (math.cos(angle) * side + math.sin(angle) * np.array([0, 0, 1.0]))
                         + along * pitch_dir)
    rotations = [rpy_matrix(*rng.uniform(-math.pi, math.pi, 3)) for _ in range(4)]
    limits = []
    for _ in range(4):
        lo = rng.uniform(-math.pi, -0.3)
        limits.append((lo, rng.uniform(0.3, math.pi)))
    lines = ['<?xml version="1.0"?>', '<robot name="random_arm">', '<link name="base"/>']
    parent, parent_pos, parent_rot = "base", np.zeros(3), np.eye(3)
    for k in range(4):
        rel_pos = parent_rot.T @ (positions[k] - parent_pos)
        rel_rot = parent_rot.T @ rotations[k]
        rpy = _rpy(rel_rot)
        axis_local = rotations[k].T @ world_axes[k]
        lines += [f'<link name="l{k + 1}"/>',
                  f'<joint name="j{k + 1}" type="revolute"><parent link="{parent}"/><child link="l{k + 1}"/>'
                  f'<origin xyz="{_fmt(rel_pos)}" rpy="{_fmt(rpy)}"/><axis xyz="{_fmt(axis_local)}"/>'
                  f'<limit lower="{limits[k][0]!r}" upper="{limits[k][1]!r}" effort="1" velocity="1"/></joint>']
        parent, parent_pos, parent_rot = f"l{k + 1}", positions[k], rotations[k]
    tool_parent, tool_rel = parent, parent_rot.T @ (positions[4] - parent_pos)
    if with_extras:  # a wrist roll about the last link (the tool's chain) and a prismatic finger beside it
        roll_axis = tool_rel / np.linalg.norm(tool_rel)
        lines += ['<link name="roll"/>',
                  f'<joint name="roll_joint" type="revolute"><parent link="{parent}"/><child link="roll"/>'
                  f'<origin xyz="{_fmt(tool_rel * 0.5)}" rpy="0 0 0"/>'
                  f'<axis xyz="{_fmt(roll_axis)}"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>',
                  '<link name="finger"/>',
                  f'<joint name="finger_joint" type="prismatic"><parent link="{parent}"/><child link="finger"/>'
                  '<origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>'
                  '<limit lower="0" upper="0.02" effort="1" velocity="1"/></joint>']
        tool_parent, tool_rel = "roll", tool_rel * 0.5
    lines += ['<link name="tool"/>',
              f'<joint name="tool_joint" type="fixed"><parent link="{tool_parent}"/><child link="tool"/>'
              f'<origin xyz="{_fmt(tool_rel)}" rpy="0 0 0"/></joint>', "</robot>"]
    return "\n".join(lines), "tool"


def _rpy(rot: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of a rotation matrix (R = Rz(y) Ry(p) Rx(r))."""
    p = math.asin(max(-1.0, min(1.0, -rot[2, 0])))
    if abs(math.cos(p)) < 1e-9:
        return math.atan2(-rot[1, 2], rot[1, 1]), p, 0.0
    return math.atan2(rot[2, 1], rot[2, 2]), p, math.atan2(rot[1, 0], rot[0, 0])
