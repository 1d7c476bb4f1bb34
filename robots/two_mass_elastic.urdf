<?xml version="1.0"?>
<!-- Elastic two-mass system of the Robotics 2 exam (2024-07-08), Exercise 3: theta moves mass B horizontally (no gravity on it), q moves mass M, positive downward, under gravity -z; spring, damper and friction are force elements in robots.toml. -->
<robot name="two_mass_elastic">
  <material name="steel"><color rgba="0.62 0.64 0.68 1"/></material>
  <material name="blue"><color rgba="0.15 0.35 0.75 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <link name="base_link">
    <visual>
      <origin xyz="0.6 0.0 0.05" rpy="1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.05" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="B_theta" type="prismatic">
    <parent link="base_link"/>
    <child link="mass_B"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-2.0" upper="2.0" effort="500.0" velocity="5.0"/>
  </joint>
  <link name="mass_B">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001666666666666667" ixy="0.0" ixz="0.0" iyy="0.001666666666666667" iyz="0.0" izz="0.001666666666666667"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="M_q" type="prismatic">
    <parent link="base_link"/>
    <child link="mass_M"/>
    <origin xyz="0.6 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 -1.0"/>
    <limit lower="-2.0" upper="2.0" effort="500.0" velocity="5.0"/>
  </joint>
  <link name="mass_M">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.003333333333333334" ixy="0.0" ixz="0.0" iyy="0.003333333333333334" iyz="0.0" izz="0.003333333333333334"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
</robot>
