<?xml version="1.0"?>
<!-- Epson CX4-A601S, kinematics only. Written for this project from Epson's published joint table
     (see docs/robots.md): origins in metres, relative to the parent link. World = Epson robot coordinates;
     at zero joints the arm extends along +Y and the flange is at (0, 0.4125, 0.610). -->
<robot name="cx4_a601s">
  <link name="base_link"/>
  <link name="link1"/><link name="link2"/><link name="link3"/>
  <link name="link4"/><link name="link5"/><link name="link6"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.160" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159265359" upper="3.14159265359" velocity="7.853982" effort="100"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0.060 0.160" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.70526034" upper="1.16937060" velocity="7.853982" effort="100"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.260" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1.09955743" upper="3.36848546" velocity="8.988446" effort="100"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0 0.0855 0.030" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-4.71238898" upper="4.71238898" velocity="9.756390" effort="100"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0.1945 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.35619449" upper="2.35619449" velocity="9.948377" effort="100"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0.0725 0" rpy="-1.57079632679 -1.57079632679 0"/><axis xyz="0 0 -1"/>
    <limit lower="-9.42477796" upper="9.42477796" velocity="14.870205" effort="100"/>
  </joint>
  <link name="flange"/>
  <joint name="flange_fixed" type="fixed">
    <parent link="link6"/><child link="flange"/><origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
