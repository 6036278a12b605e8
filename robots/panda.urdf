<?xml version="1.0"?>
<!--
  panda.urdf: Franka Emika Panda, 7 joints, with the Franka Hand rigidly
  attached (fingers fixed, closed), flattened for mrimp (no meshes).

  Sources of the numbers:
   - Kinematics, joint axes, hand mounting (rpy 0 0 -pi/4 on panda_link8),
     flange offset (0.107 m) and TCP offset (0.1034 m along the hand z):
     franka_description (frankaemika/franka_ros, robots/common/franka_arm.xacro,
     franka_hand.xacro, franka_robot.xacro). These match Franka's published
     modified-DH table (a = 0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0;
     d = 0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107).
   - Joint limits: franka_description robots/panda/joint_limits.yaml
     (position, velocity 2.175/2.61 rad/s, torque 87/12 N m).
   - Inertial parameters of panda_link0..7: franka_description
     robots/common/inertial.yaml, which states that they are the identified
     values of C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano,
     A. De Luca, "Dynamic Identification of the Franka Emika Panda Robot With
     Retrieval of Feasible Parameters Using Penalty-Based Optimization",
     IEEE RA-L 4(4), 2019 (not official Franka values). Tensors are about the
     COM in the link frame orientation. panda_link1's large ixx/iyy come from
     that set as published; they do not affect the joint torques (link 1
     only turns about z).
   - Hand (0.73 kg) and fingers (0.015 kg each): franka_description
     inertial.yaml `hand`, `leftfinger`, `rightfinger`. The fingers' prismatic
     joints are made fixed here (closed position, 0.0584 m along the hand z),
     so hand and fingers are one rigid body for the loader to merge into
     panda_link7.

  Tool frames: panda_link8 (flange), panda_hand, panda_hand_tcp.

  Collision primitives (<collision>, for link contacts, docs/scenario.md):
  rough cylinders/boxes around each link, sized from the numbers above and
  the published link geometry by eye; not an accurate hull.
-->
<robot name="panda">

  <!-- fixed root -->
  <link name="panda_link0">
    <inertial>
      <origin xyz="-0.041018 -0.00014 0.049974" rpy="0 0 0"/>
      <mass value="0.629769"/>
      <inertia ixx="0.00315" ixy="8.2904e-07" ixz="0.00015" iyy="0.00388" iyz="8.2299e-06" izz="0.004285"/>
    </inertial>
      <!-- collision (rough cylinders around the published link meshes): base -->
    <collision>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.14"/></geometry>
    </collision>
</link>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>

  <link name="panda_link1">
    <inertial>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/>
    </inertial>
      <!-- collision: shoulder column below joint 2 -->
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
    </collision>
</link>

  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>

  <link name="panda_link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704" izz="0.025995"/>
    </inertial>
      <!-- collision: upper arm, first part (along -y of the link frame) -->
    <collision>
      <origin xyz="0 -0.06 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
</link>

  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>

  <link name="panda_link3">
    <inertial>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805" izz="0.01083"/>
    </inertial>
      <!-- collision: upper arm, second part below joint 3 -->
    <collision>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.15"/></geometry>
    </collision>
</link>

  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>

  <link name="panda_link4">
    <inertial>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641" izz="0.028323"/>
    </inertial>
      <!-- collision: elbow -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
</link>

  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>

  <link name="panda_link5">
    <inertial>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229" izz="0.008627"/>
    </inertial>
      <!-- collision: forearm, from joint 5 back towards the elbow -->
    <collision>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.26"/></geometry>
    </collision>
</link>

  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>

  <link name="panda_link6">
    <inertial>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341" izz="0.005433"/>
    </inertial>
      <!-- collision: wrist -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
</link>

  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>

  <link name="panda_link7">
    <inertial>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741" izz="0.004815"/>
    </inertial>
      <!-- collision: flange -->
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
    </collision>
</link>

  <!-- flange frame, massless -->
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>

  <link name="panda_link8"/>

  <!-- Franka Hand, rigidly mounted on the flange -->
  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>

  <link name="panda_hand">
    <inertial>
      <origin xyz="-0.01 0 0.03" rpy="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.0017"/>
    </inertial>
      <!-- collision: hand -->
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.06 0.2 0.08"/></geometry>
    </collision>
</link>

  <!-- tool centre point between the fingertips -->
  <joint name="panda_hand_tcp_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>

  <link name="panda_hand_tcp"/>

  <!-- fingers: prismatic in franka_description, fixed (closed) here -->
  <joint name="panda_finger_joint1" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
  </joint>

  <link name="panda_leftfinger">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="2.375e-06" ixy="0" ixz="0" iyy="2.375e-06" iyz="0" izz="7.5e-07"/>
    </inertial>
  </link>

  <joint name="panda_finger_joint2" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
  </joint>

  <link name="panda_rightfinger">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="2.375e-06" ixy="0" ixz="0" iyy="2.375e-06" iyz="0" izz="7.5e-07"/>
    </inertial>
  </link>

</robot>
