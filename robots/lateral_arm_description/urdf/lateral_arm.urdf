<?xml version="1.0" encoding="utf-8"?>
<!-- A 4-DOF teaching arm written for rrrr-pin's tests and README: the base joint turns about -z, the
     shoulder sits 0.03 m ahead of and 0.045 m beside the base axis (a lateral offset of the whole chain),
     the pitch axes point along +y and -y, joint frames carry rpy values written to 4 decimals (1.5708 for
     pi/2), and a wrist roll and a revolute gripper jaw follow the pitch joints. Tool frame: "tool".
     Primitives only; metres, radians. -->
<robot name="lateral_arm">
  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>
  <material name="dark"><color rgba="0.25 0.25 0.25 1"/></material>
  <link name="base_link">
    <visual><origin xyz="0 0 0.02"/><geometry><cylinder radius="0.06" length="0.04"/></geometry><material name="dark"/></visual>
  </link>
  <joint name="base_yaw" type="revolute">
    <parent link="base_link"/><child link="turret"/><origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/><limit lower="-2.8" upper="2.8" effort="5" velocity="2.0"/>
  </joint>
  <link name="turret">
    <visual><origin xyz="0.015 0.0225 0.03"/><geometry><box size="0.05 0.06 0.06"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/><child link="upper_arm"/><origin xyz="0.03 0.045 0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1.6" upper="1.6" effort="5" velocity="2.0"/>
  </joint>
  <link name="upper_arm">
    <visual><origin xyz="0 0 0.11"/><geometry><cylinder radius="0.015" length="0.22"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/><origin xyz="0 0 0.22" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="5" velocity="2.5"/>
  </joint>
  <link name="forearm">
    <visual><origin xyz="0.09 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.18"/></geometry><material name="dark"/></visual>
  </link>
  <joint name="wrist_pitch" type="revolute">
    <parent link="forearm"/><child link="hand"/><origin xyz="0.18 0.0 0.0" rpy="-1.5708 0 0"/>
    <axis xyz="0 -1 0"/><limit lower="-1.8" upper="1.8" effort="2" velocity="3.0"/>
  </joint>
  <link name="hand">
    <visual><origin xyz="0.03 0 0"/><geometry><box size="0.06 0.03 0.03"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="wrist_roll" type="revolute">
    <parent link="hand"/><child link="flange"/><origin xyz="0.06 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-3.0" upper="3.0" effort="1" velocity="4.0"/>
  </joint>
  <link name="flange">
    <visual><origin xyz="0.02 0 0"/><geometry><box size="0.04 0.05 0.02"/></geometry><material name="dark"/></visual>
  </link>
  <joint name="jaw" type="revolute">
    <parent link="flange"/><child link="jaw_link"/><origin xyz="0.04 0.015 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="0.6" effort="1" velocity="2.0"/>
  </joint>
  <link name="jaw_link">
    <visual><origin xyz="0.02 0 0"/><geometry><box size="0.04 0.006 0.015"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="tool_joint" type="fixed"><parent link="flange"/><child link="tool"/><origin xyz="0.05 0 0.0" rpy="0 0 0"/></joint>
  <link name="tool"/>
</robot>
