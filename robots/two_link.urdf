<?xml version="1.0"?>
<!--
  two_link.urdf: the two-link planar elbow arm of the paper (Table 1).

  Source of the numbers: the paper's Table 1 (link parameters)
    l1 = l2 = 1 m, lc1 = lc2 = 0.5 m, m1 = 15 kg, m2 = 6 kg,
    I1 = 5 kg m^2, I2 = 2 kg m^2 (moments of inertia about each link's centre
    of mass, about the joint axis z).
  The drives (Table 2) are in two_link.motors.yaml.

  Both joints turn about z, so the arm moves in the x-y plane; the scenario
  sets gravity along -y. Link frames sit at the joints with x along the link.
  ixx and iyy are not in the paper (they do not enter planar motion); they are
  chosen rod-like (small about the link axis x, iyy = izz) so that the
  triangle inequalities hold: izz <= ixx + iyy, iyy <= ixx + izz.
-->
<robot name="two_link">

  <!-- fixed root; its mass never enters the dynamics -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- effort: the motor's stall torque on the link side, K_m u_max / (R r) = 325 N m
         (two_link.motors.yaml); informational, the plant limits the voltage -->
    <limit lower="-3.14159265" upper="3.14159265" effort="325" velocity="10"/>
  </joint>

  <!-- link 1: m1 = 15 kg, lc1 = 0.5 m, I1 = 5 kg m^2 about the COM -->
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="15"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="5" iyz="0" izz="5"/>
    </inertial>
  </link>

  <!-- l1 = 1 m -->
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- effort: the motor's stall torque on the link side, K_m u_max / (R r) = 325 N m
         (two_link.motors.yaml); informational, the plant limits the voltage -->
    <limit lower="-3.14159265" upper="3.14159265" effort="325" velocity="10"/>
  </joint>

  <!-- link 2: m2 = 6 kg, lc2 = 0.5 m, I2 = 2 kg m^2 about the COM -->
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.04" ixy="0" ixz="0" iyy="2" iyz="0" izz="2"/>
    </inertial>
  </link>

  <!-- tool frame at the tip of link 2 (l2 = 1 m); massless -->
  <joint name="ee_joint" type="fixed">
    <parent link="link2"/>
    <child link="ee"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>

  <link name="ee"/>

</robot>
