<?xml version="1.0"?>
<!--
  prismatic_branch.urdf: a tiny synthetic test robot for the URDF loader.

  Source of the numbers: none published; invented for mrimp's tests.
  Inertias are those of small solid boxes/cylinders, so they are valid.

  Tree (moving joints marked *):

    base
     `- slide* (prismatic, x) -> carriage
          |- counterweight_mount (fixed) -> counterweight   [massive: merge into carriage]
          `- spin* (continuous, z) -> palm
               |- camera_mount (fixed) -> camera_frame       [massless frame]
               |- finger_left_joint* (revolute, +x) -> finger_left
               |    `- finger_left_tip_joint (fixed) -> finger_left_tip    [massless tool frame]
               `- finger_right_joint* (revolute, -x) -> finger_right
                    `- finger_right_tip_joint (fixed) -> finger_right_tip  [massless tool frame]

  What it exercises: a prismatic joint; a continuous joint (no position
  limits); a fixed joint with a massive child (counterweight, with an
  offset and a rotated inertial frame: after merging, carriage's COM and
  inertia change); fixed joints with massless children (frames kept as
  operational frames); a branch (two fingers from one palm), each branch
  with its own tool frame.
-->
<robot name="prismatic_branch">

  <!-- fixed root -->
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
  </link>

  <!-- linear axis along x; positions in m, effort in N, velocity in m/s -->
  <joint name="slide" type="prismatic">
    <parent link="base"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.3" effort="200" velocity="0.5"/>
  </joint>

  <!-- carriage: box 0.10 x 0.08 x 0.04 m, 2 kg, COM off the frame origin -->
  <link name="carriage">
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0013333" ixy="0" ixz="0" iyy="0.0019333" iyz="0" izz="0.0027333"/>
    </inertial>
  </link>

  <!-- massive rigidly attached child: must be merged into carriage -->
  <joint name="counterweight_mount" type="fixed">
    <parent link="carriage"/>
    <child link="counterweight"/>
    <origin xyz="-0.06 0 0.01" rpy="0 0 0.7853981633974483"/>
  </joint>

  <!-- counterweight: box 0.04 x 0.02 x 0.03 m, 0.5 kg, inertial frame rotated -->
  <link name="counterweight">
    <inertial>
      <origin xyz="0 0.005 0" rpy="0.4 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0000541667" ixy="0" ixz="0" iyy="0.000104167" iyz="0" izz="0.0000833333"/>
    </inertial>
  </link>

  <!-- unlimited rotation about z -->
  <joint name="spin" type="continuous">
    <parent link="carriage"/>
    <child link="palm"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="20" velocity="6"/>
  </joint>

  <!-- palm: cylinder r = 0.04 m, h = 0.03 m, 0.8 kg, COM off the spin axis -->
  <link name="palm">
    <inertial>
      <origin xyz="0.005 0.003 0.015" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00038" ixy="0" ixz="0" iyy="0.00038" iyz="0" izz="0.00064"/>
    </inertial>
  </link>

  <!-- massless sensor frame on the palm -->
  <joint name="camera_mount" type="fixed">
    <parent link="palm"/>
    <child link="camera_frame"/>
    <origin xyz="0.03 0 0.03" rpy="0 -1.5707963267948966 0"/>
  </joint>

  <link name="camera_frame"/>

  <!-- branch 1: left finger, hinged about x at y = +0.025 -->
  <joint name="finger_left_joint" type="revolute">
    <parent link="palm"/>
    <child link="finger_left"/>
    <origin xyz="0 0.025 0.03" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="1.2" effort="5" velocity="4"/>
  </joint>

  <!-- finger: box 0.015 x 0.015 x 0.06 m, 0.1 kg, COM half way up -->
  <link name="finger_left">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00003188" ixy="0" ixz="0" iyy="0.00003188" iyz="0" izz="0.00000375"/>
    </inertial>
  </link>

  <joint name="finger_left_tip_joint" type="fixed">
    <parent link="finger_left"/>
    <child link="finger_left_tip"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>

  <link name="finger_left_tip"/>

  <!-- branch 2: right finger, hinged about x at y = -0.025, mirrored -->
  <joint name="finger_right_joint" type="revolute">
    <parent link="palm"/>
    <child link="finger_right"/>
    <origin xyz="0 -0.025 0.03" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="1.2" effort="5" velocity="4"/>
  </joint>

  <link name="finger_right">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00003188" ixy="0" ixz="0" iyy="0.00003188" iyz="0" izz="0.00000375"/>
    </inertial>
  </link>

  <joint name="finger_right_tip_joint" type="fixed">
    <parent link="finger_right"/>
    <child link="finger_right_tip"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>

  <link name="finger_right_tip"/>

</robot>
