<?xml version="1.0"?>
<!--
  three_link.urdf: a spatial three-joint test arm (yaw - pitch - pitch).

  Source of the numbers: none published; this is a synthetic test model
  written for mrimp. Masses and lengths are of a small arm (links 0.45 m and
  0.40 m, 1.5 to 3 kg). Inertias are those of simple solids (cylinder, box)
  of the stated mass and size (the turret's is hand-chosen), all checked
  positive definite and satisfying the triangle inequality.

  What it exercises in the loader:
    - a yaw joint about z followed by two pitch joints about y;
    - centres of mass off the joint axes (turret, upper_arm, forearm);
    - a product of inertia (turret, ixz);
    - rotated inertial frames: upper_arm (rpy 0 pi/2 0, cylinder axis turned
      onto the link's x) and forearm (a general rpy), so the loader must
      rotate the tensor into the link frame (I_link = R I R^T);
    - a massless tool frame `ee` on a fixed joint.
    - <collision> primitives (for link contacts): the solids of the
      inertias above (turret and upper-arm cylinders, forearm box).

  Zero configuration: the arm stretches horizontally along +x
  (upper_arm and forearm along x); gravity is expected along -z.
-->
<robot name="three_link">

  <!-- fixed root: solid cylinder r = 0.08 m, h = 0.1 m, 1 kg -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00243" ixy="0" ixz="0" iyy="0.00243" iyz="0" izz="0.0032"/>
    </inertial>
      <!-- collision: the base cylinder (fixed base: never in link contacts) -->
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.1"/></geometry>
    </collision>
</link>

  <joint name="base_yaw" type="revolute">
    <parent link="base_link"/>
    <child link="turret"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="60" velocity="3"/>
  </joint>

  <!-- turret: 2.5 kg, COM off the yaw axis. Hand-chosen tensor (a little
       above a solid cylinder r = 0.05 m, h = 0.2 m) with one product of
       inertia ixz; principal moments 0.01300, 0.01216, 0.00584 (valid). -->
  <link name="turret">
    <inertial>
      <origin xyz="0.02 0 0.08" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.012" ixy="0" ixz="0.001" iyy="0.013" iyz="0" izz="0.006"/>
    </inertial>
      <!-- collision: the turret column up to the shoulder -->
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.15"/></geometry>
    </collision>
</link>

  <joint name="shoulder_pitch" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="80" velocity="3"/>
  </joint>

  <!-- upper arm: 0.45 m, 3 kg. The tensor is a solid cylinder
       (r = 0.04 m, l = 0.45 m) about its own axis z; rpy = (0, pi/2, 0)
       turns that axis onto the link's x. COM slightly above the link axis. -->
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.2 0 0.015" rpy="0 1.5707963267948966 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.051825" ixy="0" ixz="0" iyy="0.051825" iyz="0" izz="0.0024"/>
    </inertial>
      <!-- collision: the 0.45 m tube (r = 0.04 m) of the inertia, axis turned onto x -->
    <collision>
      <origin xyz="0.225 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.45"/></geometry>
    </collision>
</link>

  <joint name="elbow_pitch" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.45 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="40" velocity="3"/>
  </joint>

  <!-- forearm: 0.40 m, 1.5 kg. The tensor is a solid box (0.4 x 0.06 x 0.05 m)
       given in a frame turned by a general rpy against the link frame, so
       the loader must rotate it (the result has products of inertia). -->
  <link name="forearm">
    <inertial>
      <origin xyz="0.18 0.01 -0.005" rpy="0.3 -0.2 0.5"/>
      <mass value="1.5"/>
      <inertia ixx="0.0007625" ixy="0" ixz="0" iyy="0.0203125" iyz="0" izz="0.02045"/>
    </inertial>
      <!-- collision: the 0.4 x 0.06 x 0.05 m box of the inertia, unrotated -->
    <collision>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><box size="0.4 0.06 0.05"/></geometry>
    </collision>
</link>

  <!-- tool frame at the tip of the forearm; massless -->
  <joint name="tool_joint" type="fixed">
    <parent link="forearm"/>
    <child link="ee"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>

  <link name="ee"/>

</robot>
