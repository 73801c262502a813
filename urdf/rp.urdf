<?xml version="1.0"?>
<!--
  The RP arm of the paper's section 12 (Bajodah, "Asymptotic robot manipulator generalized
  inverse dynamics"), so that Pinocchio reproduces (116)-(118) exactly.

  The arm moves in the vertical x-z plane of the world (gravity -z).  Joint "theta" turns about
  -y, so theta = 0 points along +x (horizontal) and theta > 0 raises the arm: theta is measured
  from the horizontal.  Joint "d" slides along the arm, d being the distance from O to c2.
  l1 = 1 m (O to c1), m1 = 10.5 kg, m2 = 7 kg.  The paper's I_zz (axis normal to the plane of
  motion) is the y moment here: I_zz1 = 30 kg m^2, I_zz2 = 15 kg m^2.  The other two principal
  moments are chosen so that each is at most the sum of the other two (a physically valid rod).
-->
<robot name="rp_arm">
  <material name="blue"><color rgba="0.15 0.35 0.85 1"/></material>
  <material name="orange"><color rgba="0.95 0.5 0.1 1"/></material>

  <link name="world"/>

  <joint name="theta" type="revolute">
    <parent link="world"/>
    <child link="arm1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="1000" velocity="10"/>
  </joint>

  <link name="arm1">
    <inertial>
      <origin xyz="1 0 0" rpy="0 0 0"/>
      <mass value="10.5"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="30" iyz="0" izz="30"/>
    </inertial>
    <visual>
      <origin xyz="1.75 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.12 0.12 3.5"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.12" length="0.2"/></geometry>
      <material name="blue"/>
    </visual>
  </link>

  <joint name="d" type="prismatic">
    <parent link="arm1"/>
    <child link="arm2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="3.5" effort="1000" velocity="10"/>
  </joint>

  <link name="arm2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="7"/>
      <inertia ixx="0.5" ixy="0" ixz="0" iyy="15" iyz="0" izz="15"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.5 0.3 0.3"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
</robot>
