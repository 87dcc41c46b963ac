<?xml version="1.0"?>
<!--
  AdeptOne SCARA arm with a JR3 force/torque sensor and the three-fixel plate.

  Kinematics: joints 1 and 2 are direct-drive revolute joints about the vertical
  z axis with link lengths 0.425 m (inner link) and 0.375 m (outer link); joint 3
  is the prismatic quill along z (locked for the planar task), joint 4 rotates the
  tool flange about the quill axis.  The planar task frame is base_link; the
  frames jr3 (sensing point of the force sensor) and fixture (fixel plate
  origin, the corner point of the fixel geometry) are rigidly attached after
  joint 4 and share the quill axis in the x-y plane.

  Inertial parameters are ESTIMATES: Adept does not publish link masses.  They
  are chosen to be plausible for the arm (about 16 kg inner link carrying the
  elbow motor stator, 9 kg outer link carrying the joint 3/4 drives, the quill
  housing, and 1.6 kg turning with joint 4: spline shaft, drive output, flange), a JR3 sensor of about 0.25 kg, and a 6.35 mm (1/4 in)
  aluminium plate of 0.12 m x 0.16 m with three steel bolts.  Motor rotor
  inertias are not here: they belong to the drive model of the plant
  (configs/plant.yaml).  All values SI (m, kg, kg m^2).
-->
<robot name="adeptone">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.35" rpy="0 0 0"/>
      <mass value="60.0"/>
      <inertia ixx="3.0" ixy="0" ixz="0" iyy="3.0" iyz="0" izz="1.2"/>
    </inertial>
  </link>

  <link name="link1">
    <inertial>
      <origin xyz="0.23 0 0" rpy="0 0 0"/>
      <mass value="16.0"/>
      <inertia ixx="0.06" ixy="0" ixz="0" iyy="0.32" iyz="0" izz="0.36"/>
    </inertial>
  </link>

  <link name="link2">
    <inertial>
      <origin xyz="0.20 0 0" rpy="0 0 0"/>
      <mass value="9.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.14" iyz="0" izz="0.15"/>
    </inertial>
  </link>

  <link name="quill">
    <inertial>
      <origin xyz="0 0 -0.10" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.0004"/>
    </inertial>
  </link>

  <!-- everything that turns with joint 4 on the arm side of the JR3: the spline
       shaft of the quill, the joint 4 drive output and the tool flange -->
  <link name="flange">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.0075"/>
    </inertial>
  </link>

  <link name="jr3">
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0002"/>
    </inertial>
  </link>

  <link name="fixture">
    <inertial>
      <origin xyz="-0.01 0.03 -0.003" rpy="0 0 0"/>
      <mass value="0.40"/>
      <inertia ixx="0.0009" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0013"/>
    </inertial>
  </link>

  <!-- shoulder: direct drive, about z -->
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.877" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6878" upper="2.6878" effort="200.0" velocity="6.0"/>
  </joint>

  <!-- elbow: direct drive, about z, 0.425 m from the shoulder -->
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6354" upper="2.6354" effort="100.0" velocity="8.0"/>
  </joint>

  <!-- quill: prismatic along z, 0.375 m from the elbow; locked in the planar task -->
  <joint name="joint3" type="prismatic">
    <parent link="link2"/>
    <child link="quill"/>
    <origin xyz="0.375 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.195" upper="0.0" effort="300.0" velocity="0.5"/>
  </joint>

  <!-- wrist roll about the quill axis -->
  <joint name="joint4" type="revolute">
    <parent link="quill"/>
    <child link="flange"/>
    <origin xyz="0 0 -0.20" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71" upper="4.71" effort="20.0" velocity="10.0"/>
  </joint>

  <joint name="flange_to_jr3" type="fixed">
    <parent link="flange"/>
    <child link="jr3"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
  </joint>

  <joint name="jr3_to_fixture" type="fixed">
    <parent link="jr3"/>
    <child link="fixture"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
  </joint>
</robot>
