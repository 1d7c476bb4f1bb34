<?xml version="1.0"?>
<!-- Three-link elbow manipulator of MLS Example 4.3: twists as printed (xi1 about z through the origin, xi2 and xi3 about -x through (0, 0, l0) and (0, l1, l0)); link frames at the CoM, aligned with the base frame at theta = 0; gravity -z. -->
<robot name="elbow_3r">
  <material name="steel"><color rgba="0.62 0.64 0.68 1"/></material>
  <material name="blue"><color rgba="0.15 0.35 0.75 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <link name="base_link">
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.06" length="0.04"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="200.0" velocity="10.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.0 0.25" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.02" ixy="0.0" ixz="0.0" iyy="0.02" iyz="0.0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.25" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.05" length="0.5"/></geometry>
      <material name="steel"/>
    </visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.0 0.0 0.5" rpy="0.0 0.0 0.0"/>
    <axis xyz="-1.0 0.0 0.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="200.0" velocity="10.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.0 0.3 0.0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.06" ixy="0.0" ixz="0.0" iyy="0.004" iyz="0.0" izz="0.06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.04" length="0.12"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.0 0.3 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.03" length="0.6"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.0 0.6 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="-1.0 0.0 0.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="200.0" velocity="10.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.0 0.2 0.0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.015" ixy="0.0" ixz="0.0" iyy="0.002" iyz="0.0" izz="0.015"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.035" length="0.1"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.0 0.2 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.025" length="0.4"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="link3"/>
    <child link="tip"/>
    <origin xyz="0.0 0.4 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="tip">
  </link>
</robot>
