<?xml version="1.0" encoding="utf-8"?>
<!-- Written for rrrr-pin's tests after the pattern of TheRobotStudio SO-ARM100 "old calibration" URDFs (not a
     copy): base yaw (shoulder_pan), three parallel pitch joints (shoulder_lift, elbow_flex, wrist_flex), a wrist
     roll about the forearm axis, and a jaw joint named "gripper" that hangs from the link also named "gripper"
     (the wrist/gripper body on the arm's chain). rpy values rounded as 1.5708 and 3.14159; the meshes it names
     (package:// and relative .stl) are not shipped. Dimensions about the SO-100's; metres, radians. -->
<robot name="so100">
  <link name="base">
    <visual><geometry><mesh filename="package://so100_description/meshes/Base.stl"/></geometry></visual>
    <collision><geometry><mesh filename="package://so100_description/meshes/Base.stl"/></geometry></collision>
  </link>
  <joint name="shoulder_pan" type="revolute">
    <parent link="base"/><child link="shoulder"/>
    <origin xyz="0 -0.0452 0.0165" rpy="1.5708 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.0" upper="2.0" effort="3.5" velocity="3.0"/>
  </joint>
  <link name="shoulder">
    <visual><geometry><mesh filename="meshes/Rotation_Pitch.stl"/></geometry></visual>
  </link>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder"/><child link="upper_arm"/>
    <origin xyz="0 0.1025 0.0306" rpy="1.5708 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1.8" upper="1.8" effort="3.5" velocity="3.0"/>
  </joint>
  <link name="upper_arm">
    <visual><geometry><mesh filename="meshes/Upper_Arm.stl"/></geometry></visual>
  </link>
  <joint name="elbow_flex" type="revolute">
    <parent link="upper_arm"/><child link="lower_arm"/>
    <origin xyz="0 0.11257 0.028" rpy="-1.5708 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1.7" upper="1.6" effort="3.5" velocity="3.0"/>
  </joint>
  <link name="lower_arm">
    <visual><geometry><mesh filename="meshes/Lower_Arm.stl"/></geometry></visual>
  </link>
  <joint name="wrist_flex" type="revolute">
    <parent link="lower_arm"/><child link="wrist"/>
    <origin xyz="0 0.0052 0.1349" rpy="-1.5708 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1.8" upper="1.8" effort="3.5" velocity="3.0"/>
  </joint>
  <link name="wrist">
    <visual><geometry><mesh filename="meshes/Wrist_Pitch_Roll.stl"/></geometry></visual>
  </link>
  <joint name="wrist_roll" type="revolute">
    <parent link="wrist"/><child link="gripper"/>
    <origin xyz="0 -0.0601 0" rpy="0 3.14159 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.0" upper="2.0" effort="3.5" velocity="3.0"/>
  </joint>
  <link name="gripper">
    <visual><geometry><mesh filename="package://so100_description/meshes/Fixed_Jaw.stl"/></geometry></visual>
  </link>
  <joint name="gripper" type="revolute">
    <parent link="gripper"/><child link="jaw"/>
    <origin xyz="-0.0202 -0.0244 0" rpy="0 3.14159 0"/>
    <axis xyz="0 0 1"/><limit lower="-0.2" upper="2.0" effort="3.5" velocity="3.0"/>
  </joint>
  <link name="jaw">
    <visual><geometry><mesh filename="meshes/Moving_Jaw.stl"/></geometry></visual>
  </link>
</robot>
