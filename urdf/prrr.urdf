<?xml version="1.0"?>
<!--
  PRRR planar arm of "Optimal Inverse Kinematics of PRRR Planar Manipulator".

  A carriage slides along the world x axis (joint q0, prismatic); three links turn about
  the world -y axis (joints q1, q2, q3), so the arm moves in the vertical x-z plane and
  gravity acts along -z. Turning about -y makes a positive angle lift the link, so the
  paper's (x, y) is this file's (x, z) with the same joint signs.

  Links are uniform bars 5 cm square: centre of mass at mid-length, inertia of a solid box;
  each moving link collides as its visual box (the collision limit, prrr_pin.step.limits).
  The end-effector frame is the link "ee" at the tip of link3.
-->
<robot name="prrr">
  <material name="rail"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="carriage"><color rgba="0.20 0.45 0.80 1"/></material>
  <material name="link1"><color rgba="0.90 0.50 0.10 1"/></material>
  <material name="link2"><color rgba="0.20 0.65 0.30 1"/></material>
  <material name="link3"><color rgba="0.75 0.20 0.25 1"/></material>
  <material name="ee"><color rgba="0.95 0.85 0.15 1"/></material>

  <link name="world">
    <visual>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><box size="6.0 0.1 0.05"/></geometry>
      <material name="rail"/>
    </visual>
  </link>

  <joint name="q0" type="prismatic">
    <parent link="world"/>
    <child link="carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.0" upper="3.0" velocity="0.5" effort="200"/>
  </joint>

  <link name="carriage">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00833333" ixy="0" ixz="0" iyy="0.0166667" iyz="0" izz="0.0216667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.2 0.1"/></geometry>
      <material name="carriage"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.2 0.1"/></geometry>
    </collision>
  </link>

  <joint name="q1" type="revolute">
    <parent link="carriage"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1" upper="3.1" velocity="1.0" effort="100"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.000833333" ixy="0" ixz="0" iyy="0.167083" iyz="0" izz="0.167083"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.05 0.05"/></geometry>
      <material name="link1"/>
    </visual>
    <collision>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.05 0.05"/></geometry>
    </collision>
  </link>

  <joint name="q2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="1.0" effort="60"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.000625" ixy="0" ixz="0" iyy="0.0803125" iyz="0" izz="0.0803125"/>
    </inertial>
    <visual>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <geometry><box size="0.8 0.05 0.05"/></geometry>
      <material name="link2"/>
    </visual>
    <collision>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <geometry><box size="0.8 0.05 0.05"/></geometry>
    </collision>
  </link>

  <joint name="q3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="1.0" effort="30"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.000416667" ixy="0" ixz="0" iyy="0.0302083" iyz="0" izz="0.0302083"/>
    </inertial>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><box size="0.6 0.05 0.05"/></geometry>
      <material name="link3"/>
    </visual>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><box size="0.6 0.05 0.05"/></geometry>
    </collision>
  </link>

  <joint name="ee_joint" type="fixed">
    <parent link="link3"/>
    <child link="ee"/>
    <origin xyz="0.6 0 0" rpy="0 0 0"/>
  </joint>

  <link name="ee">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="ee"/>
    </visual>
  </link>
</robot>
