<?xml version="1.0"?>
<!-- Test data: a two-joint arm whose visuals are meshes in a package:// layout
     (packages/mesh_arm/{urdf,meshes,textures}): an STL base, a Collada link with a texture
     image, an OBJ link with an MTL material whose map names the same texture. -->
<robot name="mesh_arm">
  <link name="base">
    <visual><geometry><mesh filename="package://mesh_arm/meshes/base.stl"/></geometry></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
    <dynamics damping="0.05"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0 0 0.15"/><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="package://mesh_arm/meshes/link1.dae" scale="2 2 2"/></geometry></visual>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <link name="fore">
    <inertial><origin xyz="0 0 0.1"/><mass value="0.5"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
    <visual><geometry><mesh filename="package://mesh_arm/meshes/link2.obj"/></geometry></visual>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="fore"/><child link="tool"/><origin xyz="0 0 0.2"/>
  </joint>
  <link name="tool"/>
</robot>
