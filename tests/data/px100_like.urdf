<?xml version="1.0" encoding="utf-8"?>
<!-- Written for rrrr-pin's tests after the pattern of the Interbotix PincherX-100 description (not a copy; the
     dimensions and limits approximately its published ones): waist (base yaw) 0.0891 m above the base,
     shoulder, elbow, wrist_angle (three parallel pitch joints; the upper arm 0.1 m up and 0.035 m forward,
     the forearm 0.1 m), fixed frames out to ee_gripper_link 0.063 m past the wrist, and two prismatic
     fingers off the chain to ee_gripper_link. No meshes. Metres, radians. -->
<robot name="px100">
  <link name="px100/base_link"/>
  <joint name="waist" type="revolute">
    <axis xyz="0 0 1"/><limit effort="1" lower="-3.14158" upper="3.14158" velocity="3.14"/>
    <origin rpy="0 0 0" xyz="0 0 0.0891"/><parent link="px100/base_link"/><child link="px100/shoulder_link"/>
  </joint>
  <link name="px100/shoulder_link"/>
  <joint name="shoulder" type="revolute">
    <axis xyz="0 1 0"/><limit effort="2" lower="-1.93732" upper="1.86750" velocity="3.14"/>
    <origin rpy="0 0 0" xyz="0 0 0"/><parent link="px100/shoulder_link"/><child link="px100/upper_arm_link"/>
  </joint>
  <link name="px100/upper_arm_link"/>
  <joint name="elbow" type="revolute">
    <axis xyz="0 1 0"/><limit effort="2" lower="-2.11185" upper="1.60570" velocity="3.14"/>
    <origin rpy="0 0 0" xyz="0.035 0 0.1"/><parent link="px100/upper_arm_link"/><child link="px100/forearm_link"/>
  </joint>
  <link name="px100/forearm_link"/>
  <joint name="wrist_angle" type="revolute">
    <axis xyz="0 1 0"/><limit effort="1" lower="-1.74533" upper="2.14675" velocity="3.14"/>
    <origin rpy="0 0 0" xyz="0.1 0 0"/><parent link="px100/forearm_link"/><child link="px100/gripper_link"/>
  </joint>
  <link name="px100/gripper_link"/>
  <joint name="ee_arm" type="fixed">
    <origin rpy="0 0 0" xyz="0.063 0 0"/><parent link="px100/gripper_link"/><child link="px100/ee_arm_link"/>
  </joint>
  <link name="px100/ee_arm_link"/>
  <joint name="ee_bar" type="fixed">
    <origin rpy="0 0 0" xyz="0.001 0 0"/><parent link="px100/ee_arm_link"/><child link="px100/fingers_link"/>
  </joint>
  <link name="px100/fingers_link"/>
  <joint name="left_finger" type="prismatic">
    <axis xyz="0 1 0"/><limit effort="1" lower="0.015" upper="0.037" velocity="1"/>
    <origin rpy="0 0 0" xyz="0 0 0"/><parent link="px100/fingers_link"/><child link="px100/left_finger_link"/>
  </joint>
  <link name="px100/left_finger_link"/>
  <joint name="right_finger" type="prismatic">
    <axis xyz="0 1 0"/><limit effort="1" lower="-0.037" upper="-0.015" velocity="1"/>
    <origin rpy="0 0 0" xyz="0 0 0"/><parent link="px100/fingers_link"/><child link="px100/right_finger_link"/>
  </joint>
  <link name="px100/right_finger_link"/>
  <joint name="ee_gripper" type="fixed">
    <origin rpy="0 0 0" xyz="0.0 0 0"/><parent link="px100/fingers_link"/><child link="px100/ee_gripper_link"/>
  </joint>
  <link name="px100/ee_gripper_link"/>
</robot>
