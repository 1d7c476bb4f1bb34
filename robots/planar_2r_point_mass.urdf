<?xml version="1.0"?>
<!-- 2-DOF planar arm of the notes (sections 1-22): massless links L1 = 1.0 m, L2 = 0.8 m, point masses m1 = 2.0 kg at the elbow and m2 = 1.5 kg at the tip, zero rotational inertia; xy-plane, joints about +z. -->
<robot name="planar_2r_point_mass">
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
      <origin xyz="1.0 0.0 0.0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.015" length="1.0"/></geometry>
      <material name="steel"/>
    </visual>
    <visual>
      <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="200.0" velocity="10.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.8 0.0 0.0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0.4 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.015" length="0.8"/></geometry>
      <material name="steel"/>
    </visual>
    <visual>
      <origin xyz="0.8 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0.8 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="tip">
  </link>
</robot>
