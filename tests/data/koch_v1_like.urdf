<?xml version="1.0"?>
<!-- Written for rrrr-pin's tests after the pattern of Koch v1.0 (low-cost robot) URDFs (not a copy): every arm
     joint is "continuous" (no position limits; Pinocchio gives each two coordinates, cos and sin), a base yaw,
     three parallel pitch joints, a wrist roll, and a revolute gripper jaw off the chain. No meshes. Metres. -->
<robot name="koch_v1">
  <link name="base_link"/>
  <joint name="shoulder_pan" type="continuous">
    <parent link="base_link"/><child link="shoulder_link"/><origin xyz="0 0 0.0405" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="shoulder_link"/>
  <joint name="shoulder_lift" type="continuous">
    <parent link="shoulder_link"/><child link="upper_arm_link"/><origin xyz="0 0 0.0345" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/><limit effort="1.5" velocity="4"/>
  </joint>
  <link name="upper_arm_link"/>
  <joint name="elbow_flex" type="continuous">
    <parent link="upper_arm_link"/><child link="lower_arm_link"/><origin xyz="0.0 0.108 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="lower_arm_link"/>
  <joint name="wrist_flex" type="continuous">
    <parent link="lower_arm_link"/><child link="wrist_link"/><origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wrist_link"/>
  <joint name="wrist_roll" type="continuous">
    <parent link="wrist_link"/><child link="gripper_static_link"/><origin xyz="0.045 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="gripper_static_link"/>
  <joint name="gripper" type="revolute">
    <parent link="gripper_static_link"/><child link="gripper_moving_link"/><origin xyz="0.01 0.01 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-0.1" upper="1.5" effort="1" velocity="4"/>
  </joint>
  <link name="gripper_moving_link"/>
  <joint name="ee_joint" type="fixed">
    <parent link="gripper_static_link"/><child link="ee_link"/><origin xyz="0.04 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ee_link"/>
</robot>
