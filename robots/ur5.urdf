<?xml version="1.0"?>
<!--
  ur5.urdf: Universal Robots UR5 (CB3), flattened for mrimp (no meshes).

  Collision primitives (<collision>, for link contacts, docs/scenario.md):
  rough cylinders around each link (upper arm and forearm tubes along the
  DH a2/a3 segments, wrist housings), sized by eye from the published
  dimensions; not an accurate hull.

  Sources of the numbers:
   - Kinematics: UR5 DH parameters (Universal Robots, "DH parameters for
     calculations of kinematics and dynamics"; also in ur_description
     config/ur5/default_kinematics.yaml):
       d1 = 0.089159, a2 = -0.425, a3 = -0.39225,
       d4 = 0.10915,  d5 = 0.09465, d6 = 0.0823,
       alpha = [pi/2, 0, 0, pi/2, -pi/2, 0].
     Frames follow ur_description (ROS 2 Universal_Robots_ROS2_Description
     and ROS 1 ros-industrial/universal_robot melodic ur_macro.xacro): every
     joint turns about its frame's z axis, link frames are the DH frames.
     The calibration residues of about 1e-11 m in that yaml are dropped and
     pi/2 is written to full double precision (the yaml has 1.570796327).
   - Masses: 3.7, 8.393, 2.275, 1.219, 1.219, 0.1879 kg (ur_description
     ur5.urdf.xacro and config/ur5/physical_parameters.yaml; base 4.0 kg,
     marked there "might be incorrect"; it is on the fixed base and never
     enters the dynamics).
     Note: the latest UR DH page and ROS 2 physical_parameters.yaml list
     2.33 kg for the forearm; 2.275 kg is the older ur_description value and
     the one the published cylinder tensor below was generated with.
   - Centres of mass and inertia tensors: ROS 2 Universal_Robots_ROS2_Description
     config/ur5/physical_parameters.yaml (COMs from UR's published model,
     re-expressed in these link frames; tensors from the cylinder
     approximation, with the upper-arm and forearm cylinders turned onto the
     link's x axis by the inertial rpy = (0, pi/2, 0)).
   - Limits: ur_description config/ur5/joint_limits.yaml: +-2 pi on every
     joint except the elbow, which ur_description limits to +-pi (the arm
     itself cannot turn it further); velocity pi rad/s on all joints;
     effort 150/150/150/28/28/28 N m.

  Tool frames: flange (ROS-Industrial flange frame) and tool0 (all-zeros TCP
  of the UR controller; it coincides with wrist_3_link). `base` is the UR
  controller's Base frame (base_link turned by pi about z).
-->
<robot name="ur5">

  <!-- REP-103 root frame, no mass -->
  <link name="base_link"/>

  <!-- base_link_inertia: the controller's internal base frame (x backwards);
       massive fixed child of the root. Cylinder r = 0.06 m, l = 0.05 m. -->
  <joint name="base_link-base_link_inertia" type="fixed">
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>

  <link name="base_link_inertia">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0044333316" ixy="0" ixz="0" iyy="0.0044333316" iyz="0" izz="0.0072"/>
    </inertial>
      <!-- collision (rough, from the published UR5 dimensions): base -->
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.08"/></geometry>
    </collision>
</link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link_inertia"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
  </joint>

  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 -0.02561" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.014972358333333331" ixy="0" ixz="0" iyy="0.014972358333333331" iyz="0" izz="0.01040625"/>
    </inertial>
      <!-- collision: shoulder housing about the pan axis -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.135"/></geometry>
    </collision>
</link>

  <!-- alpha1 = pi/2 -->
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
  </joint>

  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 1.570796326794897 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.13388583541666665" ixy="0" ixz="0" iyy="0.13388583541666665" iyz="0" izz="0.0151074"/>
    </inertial>
      <!-- collision: upper arm tube, 0.425 m, offset 0.136 m along the lift axis -->
    <collision>
      <origin xyz="-0.2125 0 0.136" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.054" length="0.425"/></geometry>
    </collision>
</link>

  <!-- a2 = -0.425 -->
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150.0" velocity="3.141592653589793"/>
  </joint>

  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.24225 0 0.0265" rpy="0 1.570796326794897 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.031216803515624995" ixy="0" ixz="0" iyy="0.031216803515624995" iyz="0" izz="0.004095"/>
    </inertial>
      <!-- collision: forearm tube, 0.39225 m -->
    <collision>
      <origin xyz="-0.196125 0 0.02" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.39225"/></geometry>
    </collision>
</link>

  <!-- a3 = -0.39225, d4 = 0.10915 -->
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0.10915" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>

  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 -0.0018" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.002013889583333333" ixy="0" ixz="0" iyy="0.002013889583333333" iyz="0" izz="0.0021942"/>
    </inertial>
      <!-- collision: wrist 1 housing -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
</link>

  <!-- alpha4 = pi/2, d5 = 0.09465 (Rx(pi/2) applied to (0, 0, d5) gives (0, -d5, 0)) -->
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.09465 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>

  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 -0.0018" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0018310395833333333" ixy="0" ixz="0" iyy="0.0018310395833333333" iyz="0" izz="0.0021942"/>
    </inertial>
      <!-- collision: wrist 2 housing -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
</link>

  <!-- alpha5 = -pi/2, d6 = 0.0823; rpy (pi/2, pi, pi) as published, which is
       the same rotation as Rx(-pi/2) -->
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0823 0" rpy="1.5707963267948966 3.141592653589793 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>

  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 -0.001159" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.062475833333332e-05" ixy="0" ixz="0" iyy="8.062475833333332e-05" iyz="0" izz="0.0001321171875"/>
    </inertial>
      <!-- collision: wrist 3 and flange -->
    <collision>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.04"/></geometry>
    </collision>
</link>

  <!-- ROS-Industrial flange frame: x out of the flange -->
  <joint name="wrist_3-flange" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
  </joint>

  <link name="flange"/>

  <!-- tool0: all-zeros tool frame of the UR controller (z out of the flange);
       it coincides with wrist_3_link -->
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
  </joint>

  <link name="tool0"/>

  <!-- UR controller Base frame -->
  <joint name="base_link-base_fixed_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>

  <link name="base"/>

</robot>
