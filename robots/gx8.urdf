<?xml version="1.0"?>
<!-- Epson GX8-C452S SCARA, kinematics only. Written for this project from Epson's published joint table
     (see docs/robots.md). World = Epson robot coordinates: Z = 0 at the top of the J3 stroke, arm along +X at
     zero joints (X = 0.450). J3 is prismatic along +Z, 0 = top, negative = down. -->
<robot name="gx8_c452s">
  <link name="world"/>
  <link name="base_link"/>
  <link name="link1"/><link name="link2"/><link name="link3"/><link name="link4"/>
  <joint name="base_fixed" type="fixed">
    <parent link="world"/><child link="base_link"/><origin xyz="0 0 -0.299" rpy="0 0 0"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.318" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.08210414" upper="4.22369679" velocity="10.053096" effort="100"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.200 0 0.057" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.57086999" upper="2.57086999" velocity="11.728613" effort="100"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.250 0 -0.076" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.200" upper="0.0" velocity="2.387" effort="100"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" velocity="49.375365" effort="100"/>
  </joint>
  <link name="quill"/>
  <joint name="quill_fixed" type="fixed">
    <parent link="link4"/><child link="quill"/><origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
