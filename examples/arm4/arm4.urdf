<?xml version="1.0"?>
<!-- The manipulator paper's second example (Watanabe, Fig. 4): joints 1-3 at the base (links 1
     and 2 of length 0), links 3 and 4 of 0.1 m and 0.051 kg with the centre of mass at the middle,
     base at (-0.1, 0, 0). The figure is missing from the text; our reading of the axes:
     j1 about z, j2 about x, j3 and j4 about y, the links along x. -->
<robot name="arm4">
  <link name="world"/>
  <link name="base"/>
  <joint name="base_mount" type="fixed">
    <parent link="world"/><child link="base"/>
    <origin xyz="-0.1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3">
    <inertial>
      <origin xyz="0.05 0 0"/><mass value="0.051"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="4.25e-5" iyz="0" izz="4.25e-5"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0.05 0 0"/><mass value="0.051"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="4.25e-5" iyz="0" izz="4.25e-5"/>
    </inertial>
  </link>
  <link name="tip_link"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="10"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/><origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="10"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link2"/><child link="link3"/><origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="10"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link3"/><child link="link4"/><origin xyz="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link4"/><child link="tip_link"/><origin xyz="0.1 0 0"/>
  </joint>
</robot>
