<?xml version="1.0" encoding="utf-8"?>
<!-- Written for rrrr-pin's tests after the pattern of the Interbotix WidowX-250 description (not a copy):
     waist (base yaw), shoulder, elbow, wrist_angle (three parallel pitch joints), wrist_rotate (a roll about the
     forearm axis), fixed frames out to ee_gripper_link on the roll axis, a continuous "gripper" joint (the
     servo horn) and two prismatic fingers, the right one a mimic of the left, all off the chain to
     ee_gripper_link. The package:// meshes it names are not shipped. Metres, radians. -->
<robot name="wx250">
  <link name="wx250/base_link">
    <visual><geometry><mesh filename="package://interbotix_xsarm_descriptions/meshes/wx250_meshes/wx250_1_base.stl" scale="0.001 0.001 0.001"/></geometry></visual>
  </link>
  <joint name="waist" type="revolute">
    <axis xyz="0 0 1"/><limit effort="10" lower="-3.14158" upper="3.14158" velocity="3.14"/>
    <origin rpy="0 0 0" xyz="0 0 0.072"/><parent link="wx250/base_link"/><child link="wx250/shoulder_link"/>
  </joint>
  <link name="wx250/shoulder_link">
    <visual><geometry><mesh filename="package://interbotix_xsarm_descriptions/meshes/wx250_meshes/wx250_2_shoulder.stl" scale="0.001 0.001 0.001"/></geometry></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <axis xyz="0 1 0"/><limit effort="20" lower="-1.88496" upper="1.98968" velocity="3.14"/>
    <origin rpy="0 0 0" xyz="0 0 0.03865"/><parent link="wx250/shoulder_link"/><child link="wx250/upper_arm_link"/>
  </joint>
  <link name="wx250/upper_arm_link"/>
  <joint name="elbow" type="revolute">
    <axis xyz="0 1 0"/><limit effort="15" lower="-2.14675" upper="1.60570" velocity="3.14"/>
    <origin rpy="0 0 0" xyz="0.04975 0 0.25"/><parent link="wx250/upper_arm_link"/><child link="wx250/forearm_link"/>
  </joint>
  <link name="wx250/forearm_link"/>
  <joint name="wrist_angle" type="revolute">
    <axis xyz="0 1 0"/><limit effort="5" lower="-1.74533" upper="2.14675" velocity="3.14"/>
    <origin rpy="0 0 0" xyz="0.25 0 0"/><parent link="wx250/forearm_link"/><child link="wx250/wrist_link"/>
  </joint>
  <link name="wx250/wrist_link"/>
  <joint name="wrist_rotate" type="revolute">
    <axis xyz="1 0 0"/><limit effort="1" lower="-3.14158" upper="3.14158" velocity="3.14"/>
    <origin rpy="0 0 0" xyz="0.065 0 0"/><parent link="wx250/wrist_link"/><child link="wx250/gripper_link"/>
  </joint>
  <link name="wx250/gripper_link"/>
  <joint name="ee_arm" type="fixed">
    <origin rpy="0 0 0" xyz="0.043 0 0"/><parent link="wx250/gripper_link"/><child link="wx250/ee_arm_link"/>
  </joint>
  <link name="wx250/ee_arm_link"/>
  <joint name="gripper" type="continuous">
    <axis xyz="1 0 0"/><limit effort="1" velocity="3.14"/>
    <origin rpy="0 0 0" xyz="0.0055 0 0"/><parent link="wx250/ee_arm_link"/><child link="wx250/gripper_prop_link"/>
  </joint>
  <link name="wx250/gripper_prop_link"/>
  <joint name="gripper_bar" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0"/><parent link="wx250/ee_arm_link"/><child link="wx250/gripper_bar_link"/>
  </joint>
  <link name="wx250/gripper_bar_link"/>
  <joint name="ee_bar" type="fixed">
    <origin rpy="0 0 0" xyz="0.023 0 0"/><parent link="wx250/gripper_bar_link"/><child link="wx250/fingers_link"/>
  </joint>
  <link name="wx250/fingers_link"/>
  <joint name="left_finger" type="prismatic">
    <axis xyz="0 1 0"/><limit effort="5" lower="0.015" upper="0.037" velocity="1"/>
    <origin rpy="0 0 0" xyz="0 0 0"/><parent link="wx250/fingers_link"/><child link="wx250/left_finger_link"/>
  </joint>
  <link name="wx250/left_finger_link"/>
  <joint name="right_finger" type="prismatic">
    <axis xyz="0 1 0"/><limit effort="5" lower="-0.037" upper="-0.015" velocity="1"/>
    <origin rpy="0 0 0" xyz="0 0 0"/><parent link="wx250/fingers_link"/><child link="wx250/right_finger_link"/>
    <mimic joint="left_finger" multiplier="-1" offset="0"/>
  </joint>
  <link name="wx250/right_finger_link"/>
  <joint name="ee_gripper" type="fixed">
    <origin rpy="0 0 0" xyz="0.027575 0 0"/><parent link="wx250/fingers_link"/><child link="wx250/ee_gripper_link"/>
  </joint>
  <link name="wx250/ee_gripper_link"/>
</robot>
