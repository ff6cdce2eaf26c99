<?xml version="1.0" encoding="utf-8"?>
<!-- A SO-101-like arm written for rrrr-pin (after the pattern of TheRobotStudio's SO-ARM101 URDF, not a copy):
     base yaw (shoulder_pan), three parallel pitch joints (shoulder_lift, elbow_flex, wrist_flex), a wrist roll
     (wrist_roll) about the forearm axis, the gripper body, a fixed gripper_frame_link at the fingertips (the frame
     lerobot solves for) and a jaw joint (gripper). rpy written rounded (1.5708, 3.14159) as upstream files do; the
     meshes it names are not shipped (they are drawn from the joint origins). Metres, radians. -->
<robot name="so101_like">
  <link name="base">
    <visual><geometry><mesh filename="package://so101_like_description/meshes/base.stl"/></geometry></visual>
  </link>
  <joint name="shoulder_pan" type="revolute">
    <parent link="base"/><child link="shoulder"/>
    <origin xyz="0.0388 0 0.0624" rpy="3.14159 0 -3.14159"/>
    <axis xyz="0 0 1"/><limit lower="-1.91986" upper="1.91986" effort="10" velocity="10"/>
  </joint>
  <link name="shoulder">
    <visual><geometry><mesh filename="package://so101_like_description/meshes/shoulder.stl"/></geometry></visual>
  </link>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder"/><child link="upper_arm"/>
    <origin xyz="-0.0304 -0.0183 -0.0542" rpy="-1.5708 -1.5708 0"/>
    <axis xyz="0 0 1"/><limit lower="-1.74533" upper="1.74533" effort="10" velocity="10"/>
  </joint>
  <link name="upper_arm">
    <visual><geometry><mesh filename="package://so101_like_description/meshes/upper_arm.stl"/></geometry></visual>
  </link>
  <joint name="elbow_flex" type="revolute">
    <parent link="upper_arm"/><child link="lower_arm"/>
    <origin xyz="-0.11257 -0.028 0" rpy="0 0 1.5708"/>
    <axis xyz="0 0 1"/><limit lower="-1.69" upper="1.69" effort="10" velocity="10"/>
  </joint>
  <link name="lower_arm">
    <visual><geometry><mesh filename="package://so101_like_description/meshes/lower_arm.stl"/></geometry></visual>
  </link>
  <joint name="wrist_flex" type="revolute">
    <parent link="lower_arm"/><child link="wrist"/>
    <origin xyz="-0.1349 0.0052 0" rpy="0 0 -1.5708"/>
    <axis xyz="0 0 1"/><limit lower="-1.65806" upper="1.65806" effort="10" velocity="10"/>
  </joint>
  <link name="wrist">
    <visual><geometry><mesh filename="package://so101_like_description/meshes/wrist.stl"/></geometry></visual>
  </link>
  <joint name="wrist_roll" type="revolute">
    <parent link="wrist"/><child link="gripper"/>
    <origin xyz="0 -0.0611 0.0181" rpy="1.5708 0.0486795 3.14159"/>
    <axis xyz="0 0 1"/><limit lower="-2.74385" upper="2.84121" effort="10" velocity="10"/>
  </joint>
  <link name="gripper">
    <visual><geometry><mesh filename="package://so101_like_description/meshes/gripper.stl"/></geometry></visual>
  </link>
  <joint name="gripper_frame_joint" type="fixed">
    <parent link="gripper"/><child link="gripper_frame_link"/>
    <origin xyz="-0.0079 -0.000218121 -0.0981274" rpy="0 3.14159 0"/>
  </joint>
  <link name="gripper_frame_link"/>
  <joint name="gripper_joint" type="revolute">
    <parent link="gripper"/><child link="jaw"/>
    <origin xyz="0.0202 0.0188 -0.0234" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-0.174533" upper="1.74533" effort="10" velocity="10"/>
  </joint>
  <link name="jaw">
    <visual><geometry><mesh filename="package://so101_like_description/meshes/jaw.stl"/></geometry></visual>
  </link>
</robot>
