<?xml version='1.0' encoding='utf-8'?>
<robot name="rrrr">
  <link name="base_link">
    <visual name="base_visual">
      <geometry>
        <cylinder radius="0.2" length="0.01"/>
      </geometry>
      <origin xyz="0.0 0.0 0.005" rpy="0.0 -0.0 0.0"/>
      <material name="base">
        <color rgba="0.25 0.25 0.25 1.0"/>
      </material>
    </visual>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.0 1.0" rpy="0.0 -0.0 0.0"/>
      <mass value="15.707963267949"/>
      <inertia ixx="5.245805233025" ixy="0.0" ixz="0.0" iyy="5.245805233025" iyz="0.0" izz="0.019634954085"/>
    </inertial>
    <visual name="link1_visual">
      <geometry>
        <cylinder radius="0.05" length="2.0"/>
      </geometry>
      <origin xyz="0.0 0.0 1.0" rpy="0.0 -0.0 0.0"/>
      <material name="link1">
        <color rgba="0.85 0.33 0.1 1.0"/>
      </material>
    </visual>
    <visual name="link1_joint_visual">
      <geometry>
        <sphere radius="0.08"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="joint">
        <color rgba="0.93 0.69 0.13 1.0"/>
      </material>
    </visual>
    <collision name="link1_collision">
      <geometry>
        <cylinder radius="0.05" length="2.0"/>
      </geometry>
      <origin xyz="0.0 0.0 1.0" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="7.853981633974"/>
      <inertia ixx="0.009817477042" ixy="0.0" ixz="0.0" iyy="0.659407208019" iyz="0.0" izz="0.659407208019"/>
    </inertial>
    <visual name="link2_visual">
      <geometry>
        <cylinder radius="0.05" length="1.0"/>
      </geometry>
      <origin xyz="0.5 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="link2">
        <color rgba="0.0 0.45 0.74 1.0"/>
      </material>
    </visual>
    <visual name="link2_joint_visual">
      <geometry>
        <sphere radius="0.08"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="joint">
        <color rgba="0.93 0.69 0.13 1.0"/>
      </material>
    </visual>
    <collision name="link2_collision">
      <geometry>
        <cylinder radius="0.05" length="1.0"/>
      </geometry>
      <origin xyz="0.5 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
    </collision>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="7.853981633974"/>
      <inertia ixx="0.009817477042" ixy="0.0" ixz="0.0" iyy="0.659407208019" iyz="0.0" izz="0.659407208019"/>
    </inertial>
    <visual name="link3_visual">
      <geometry>
        <cylinder radius="0.05" length="1.0"/>
      </geometry>
      <origin xyz="0.5 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="link3">
        <color rgba="0.47 0.67 0.19 1.0"/>
      </material>
    </visual>
    <visual name="link3_joint_visual">
      <geometry>
        <sphere radius="0.08"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="joint">
        <color rgba="0.93 0.69 0.13 1.0"/>
      </material>
    </visual>
    <collision name="link3_collision">
      <geometry>
        <cylinder radius="0.05" length="1.0"/>
      </geometry>
      <origin xyz="0.5 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
    </collision>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0.25 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="3.926990816987"/>
      <inertia ixx="0.004908738521" ixy="0.0" ixz="0.0" iyy="0.084266677948" iyz="0.0" izz="0.084266677948"/>
    </inertial>
    <visual name="link4_visual">
      <geometry>
        <cylinder radius="0.05" length="0.5"/>
      </geometry>
      <origin xyz="0.25 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="link4">
        <color rgba="0.49 0.18 0.56 1.0"/>
      </material>
    </visual>
    <visual name="link4_joint_visual">
      <geometry>
        <sphere radius="0.08"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="joint">
        <color rgba="0.93 0.69 0.13 1.0"/>
      </material>
    </visual>
    <collision name="link4_collision">
      <geometry>
        <cylinder radius="0.05" length="0.5"/>
      </geometry>
      <origin xyz="0.25 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
    </collision>
  </link>
  <link name="endpoint">
    <visual name="endpoint_visual">
      <geometry>
        <sphere radius="0.065"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="endpoint">
        <color rgba="0.9 0.1 0.1 1.0"/>
      </material>
    </visual>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="50.0" velocity="6.283185307179586" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.0 0.0 2.0" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="50.0" velocity="6.283185307179586" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="1.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="50.0" velocity="6.283185307179586" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="1.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="50.0" velocity="6.283185307179586" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="endpoint_joint" type="fixed">
    <parent link="link4"/>
    <child link="endpoint"/>
    <origin xyz="0.5 0.0 0.0" rpy="0.0 -0.0 0.0"/>
  </joint>
  <material name="base">
    <color rgba="0.25 0.25 0.25 1.0"/>
  </material>
  <material name="link1">
    <color rgba="0.85 0.33 0.1 1.0"/>
  </material>
  <material name="link2">
    <color rgba="0.0 0.45 0.74 1.0"/>
  </material>
  <material name="link3">
    <color rgba="0.47 0.67 0.19 1.0"/>
  </material>
  <material name="link4">
    <color rgba="0.49 0.18 0.56 1.0"/>
  </material>
  <material name="joint">
    <color rgba="0.93 0.69 0.13 1.0"/>
  </material>
  <material name="endpoint">
    <color rgba="0.9 0.1 0.1 1.0"/>
  </material>
</robot>
