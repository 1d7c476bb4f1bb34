<?xml version="1.0"?>
<!-- Spherical pendulum of MLS Example 4.1: point mass m = 1.0 kg on a massless rod l = 1.0 m; joint phi about z then joint theta about the rotated -y axis, so that r = (l s_theta c_phi, l s_theta s_phi, -l c_theta) (eq. 4.6); gravity -z. -->
<robot name="spherical_pendulum">
  <material name="steel"><color rgba="0.62 0.64 0.68 1"/></material>
  <material name="blue"><color rgba="0.15 0.35 0.75 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <link name="base_link">
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="phi" type="revolute">
    <parent link="base_link"/>
    <child link="gimbal"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="200.0" velocity="10.0"/>
  </joint>
  <link name="gimbal">
  </link>
  <joint name="theta" type="revolute">
    <parent link="gimbal"/>
    <child link="bob"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 -1.0 0.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="200.0" velocity="10.0"/>
  </joint>
  <link name="bob">
    <inertial>
      <origin xyz="0.0 0.0 -1.0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.5" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.01" length="1.0"/></geometry>
      <material name="steel"/>
    </visual>
    <visual>
      <origin xyz="0.0 0.0 -1.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="bob"/>
    <child link="tip"/>
    <origin xyz="0.0 0.0 -1.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="tip">
  </link>
</robot>
