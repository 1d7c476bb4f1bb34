<?xml version="1.0"?>
<!-- 2R planar arm of the Robotics 2 exam of 2024-07-08, Exercise 2: equal links l1 = l2 = 1.0 m in the xy-plane, joints about +z, no gravity. The exam is kinematic (it commands joint accelerations); the masses are pinarm's choice: homogeneous bars of 1.0 kg, cross-section 0.05 m x 0.05 m, inertia per MLS Example 4.2, like planar_2r. -->
<robot name="planar_2r_unit">
  <material name="steel"><color rgba="0.62 0.64 0.68 1"/></material>
  <material name="green"><color rgba="0.2 0.6 0.35 1"/></material>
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
      <origin xyz="0.5 0.0 0.0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00041666666666666675" ixy="0.0" ixz="0.0" iyy="0.08354166666666667" iyz="0.0" izz="0.08354166666666667"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="1.0 0.05 0.05"/></geometry>
      <material name="steel"/>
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
      <origin xyz="0.5 0.0 0.0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00041666666666666675" ixy="0.0" ixz="0.0" iyy="0.08354166666666667" iyz="0.0" izz="0.08354166666666667"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="1.0 0.05 0.05"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="tip">
  </link>
</robot>
