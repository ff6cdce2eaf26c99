"""lerobot's RobotKinematics swapped for rrrr-pin's: one import line changed, every call as lerobot makes it.

    # from lerobot.model.kinematics import RobotKinematics      # placo: one QP step per call
    from rrrr_pin.integrations.lerobot import RobotKinematics     # the closed form: exact in one call

Run: ``python scripts/lerobot_swap.py`` (the SO-101-like file in robots/; degrees, metres).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rrrr_pin.integrations.lerobot import RobotKinematics

URDF = Path(__file__).resolve().parent.parent / "robots/so101_like_description/urdf/so101_like.urdf"
MOTORS = ["shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll", "gripper_joint"]


def main() -> None:
    kinematics = RobotKinematics(urdf_path=str(URDF), target_frame_name="gripper_frame_link", joint_names=MOTORS)
    observed = np.array([0.0, -20.0, 30.0, 60.0, 0.0, 25.0])  # the motors now [deg], the gripper last
    t_curr = kinematics.forward_kinematics(observed)          # as lerobot's ForwardKinematicsJointsToEE does
    t_des = t_curr.copy()
    t_des[:3, 3] += [0.02, -0.01, 0.015]                      # a teleoperator's step [m]
    q_target = kinematics.inverse_kinematics(observed, t_des, position_weight=1.0, orientation_weight=0.01)
    reached = kinematics.forward_kinematics(q_target)
    print("joints [deg]   ", np.round(q_target, 4))
    print(f"position error  {np.linalg.norm(reached[:3, 3] - t_des[:3, 3]):.2e} m (one call)")
    print(f"gripper         {q_target[-1]:.1f} deg (passed through)")
    far = t_des.copy()
    far[:3, 3] = [0.6, 0.0, 0.2]                              # out of reach: saturates, logged once
    q_far = kinematics.inverse_kinematics(q_target, far)
    gap = np.linalg.norm(kinematics.forward_kinematics(q_far)[:3, 3] - far[:3, 3])
    print(f"out of reach    held at the nearest reachable point, {gap:.4f} m from the target")


if __name__ == "__main__":
    main()
