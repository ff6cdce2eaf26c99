<?xml version="1.0" encoding="utf-8"?>
<!-- OpenMANIPULATOR-X (ROBOTIS), written for rrrr-pin from its published kinematics: joint origins,
     axes and limits as ROBOTIS publishes them; the geometry is primitives (no meshes). Metres, radians.
     joint1 (base yaw) 0.012 m ahead of and 0.017 m above the base; joint2 0.0595 m above joint1;
     joint3 at (0.024, 0.128) m from joint2; joint4 0.124 m on; the tool frame 0.126 m past joint4.
     The gripper's two fingers are prismatic joints beside the tool chain. -->
<robot name="open_manipulator_x">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="blue"><color rgba="0.1 0.35 0.75 1"/></material>
  <link name="world"/>
  <joint name="world_fixed" type="fixed"><parent link="world"/><child link="link1"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="link1">
    <visual><origin xyz="0 0 0.0085" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.017"/></geometry><material name="grey"/></visual>
    <inertial><origin xyz="0 0 0.0085"/><mass value="0.08"/><inertia ixx="2.6e-5" ixy="0" ixz="0" iyy="2.6e-5" iyz="0" izz="4.8e-5"/></inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="link1"/><child link="link2"/><origin xyz="0.012 0.0 0.017" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit velocity="4.8" effort="1" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <link name="link2">
    <visual><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><cylinder radius="0.015" length="0.0595"/></geometry><material name="blue"/></visual>
    <inertial><origin xyz="0 0 0.03"/><mass value="0.1"/><inertia ixx="3.5e-5" ixy="0" ixz="0" iyy="3.5e-5" iyz="0" izz="1.1e-5"/></inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link2"/><child link="link3"/><origin xyz="0.0 0.0 0.0595" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit velocity="4.8" effort="1" lower="-1.5" upper="1.5"/>
  </joint>
  <link name="link3">
    <visual><origin xyz="0.012 0 0.064" rpy="0 -0.18546 0"/><geometry><cylinder radius="0.012" length="0.13023"/></geometry><material name="grey"/></visual>
    <inertial><origin xyz="0.012 0 0.064"/><mass value="0.14"/><inertia ixx="2.0e-4" ixy="0" ixz="0" iyy="2.0e-4" iyz="0" izz="1.0e-5"/></inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link3"/><child link="link4"/><origin xyz="0.024 0 0.128" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit velocity="4.8" effort="1" lower="-1.5" upper="1.4"/>
  </joint>
  <link name="link4">
    <visual><origin xyz="0.062 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.012" length="0.124"/></geometry><material name="blue"/></visual>
    <inertial><origin xyz="0.062 0 0"/><mass value="0.13"/><inertia ixx="1.0e-5" ixy="0" ixz="0" iyy="1.7e-4" iyz="0" izz="1.7e-4"/></inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link4"/><child link="link5"/><origin xyz="0.124 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit velocity="4.8" effort="1" lower="-1.7" upper="1.97"/>
  </joint>
  <link name="link5">
    <visual><origin xyz="0.04 0 0" rpy="0 0 0"/><geometry><box size="0.08 0.05 0.03"/></geometry><material name="grey"/></visual>
    <inertial><origin xyz="0.04 0 0"/><mass value="0.14"/><inertia ixx="4.0e-5" ixy="0" ixz="0" iyy="8.5e-5" iyz="0" izz="1.0e-4"/></inertial>
  </link>
  <joint name="gripper" type="prismatic">
    <parent link="link5"/><child link="gripper_link"/><origin xyz="0.0817 0.021 0.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit velocity="4.8" effort="1" lower="-0.010" upper="0.019"/>
  </joint>
  <link name="gripper_link">
    <visual><origin xyz="0.02 0 0" rpy="0 0 0"/><geometry><box size="0.04 0.004 0.02"/></geometry><material name="blue"/></visual>
    <inertial><origin xyz="0.02 0 0"/><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="gripper_sub" type="prismatic">
    <parent link="link5"/><child link="gripper_link_sub"/><origin xyz="0.0817 -0.021 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/><limit velocity="4.8" effort="1" lower="-0.010" upper="0.019"/>
    <mimic joint="gripper" multiplier="1"/>
  </joint>
  <link name="gripper_link_sub">
    <visual><origin xyz="0.02 0 0" rpy="0 0 0"/><geometry><box size="0.04 0.004 0.02"/></geometry><material name="blue"/></visual>
    <inertial><origin xyz="0.02 0 0"/><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="end_effector_joint" type="fixed"><parent link="link5"/><child link="end_effector_link"/><origin xyz="0.126 0.0 0.0" rpy="0 0 0"/></joint>
  <link name="end_effector_link">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.006"/></geometry><material name="grey"/></visual>
  </link>
</robot>
