<?xml version="1.0"?>
<!-- tipgrasp copy of the project reference model sdh.urdf (unchanged below this line); every number's origin is in
     the comments below and in PROVENANCE.md beside this file. Fingertip contact frames: sdh.hand.json. -->
<!-- Schunk SDH, plain URDF (no xacro, no meshes).
     Kinematics, limits, mimic, inertials: VERBATIM from ipa320/schunk_modular_robotics
       schunk_description/urdf/sdh/sdh.urdf.xacro (HEAD b2d73bdd333eceda0e91b4f8d4e8881433dc243a), name="sdh". License Apache-2.0.
     Collision/visual boxes: ESTIMATED = axis-aligned bounding boxes of that repo's STL meshes
       (palm_collision.stl, knuckle_collision.stl, finger.stl, finger_tip.stl), computed by us.
     *_pad_link frames: ESTIMATED from finger_tip.stl geometry (flat inner face at x=+14.85 mm, z=18.9..33.3 mm); contact normal = +x.
     *_tip_link frames: z = 0.0685 = l2 "distal joint to fingertip" from SDHLibrary-CPP sdh/sdh.cpp (l2 = 68.5 mm), also = max z of finger_tip.stl.
     SDH axis index mapping (schunk_sdh/ros/src/sdh.cpp): 0=sdh_knuckle_joint, 1=sdh_finger_22_joint, 2=sdh_finger_23_joint,
       3=sdh_thumb_2_joint, 4=sdh_thumb_3_joint, 5=sdh_finger_12_joint, 6=sdh_finger_13_joint (deg on the wire, rad here, no sign flip).
     The root is sdh_palm_link (in the xacro, sdh_palm_joint attaches it to ${parent} with a caller-supplied origin). -->
<robot name="schunk_sdh">
  <!-- palm: box = palm_collision.stl bbox above z=6.3mm; cylinder r=34mm z=-2.9..6.3mm = mounting flange part of palm_collision.stl -->
  <link name="sdh_palm_link">
    <inertial><mass value="1.0288"/><origin xyz="0 0 0.0386"/><inertia ixx="0.0011896" ixy="0.0" ixz="0.0" iyy="0.0011889" iyz="0.0" izz="0.0015636"/></inertial>
    <collision>
      <origin xyz="-0.01003 0.00019 0.0403" rpy="0 0 0"/>
      <geometry><box size="0.11384 0.12344 0.068"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.01003 0.00019 0.0403" rpy="0 0 0"/>
      <geometry><box size="0.11384 0.12344 0.068"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.0017" rpy="0 0 0"/>
      <geometry><cylinder radius="0.034" length="0.0092"/></geometry>
    </collision>
  </link>

  <!-- virtual frames from xacro -->
  <joint name="sdh_grasp_joint" type="fixed">
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <parent link="sdh_palm_link"/>
    <child link="sdh_grasp_link"/>
  </joint>

  <link name="sdh_grasp_link"/>

  <!--  -->
  <joint name="sdh_tip_joint" type="fixed">
    <origin xyz="0 0 0.22" rpy="0 0 0"/>
    <parent link="sdh_palm_link"/>
    <child link="sdh_tip_link"/>
  </joint>

  <link name="sdh_tip_link"/>

  <!-- finger 1 (SDHLib finger 2, axes 0,5,6) -->
  <joint name="sdh_knuckle_joint" type="revolute">
    <origin xyz="0.01905 0.033 0.0745" rpy="0 0 3.14159265"/>
    <parent link="sdh_palm_link"/>
    <child link="sdh_finger_11_link"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="1"/>
    <limit effort="100" lower="0" upper="1.570796327" velocity="5"/>
  </joint>

  <!-- knuckle -->
  <link name="sdh_finger_11_link">
    <inertial><mass value="0.047"/><origin xyz="0.0 2.2105e-03 1.2155e-02"/><inertia ixx="1.5889e-05" ixy="0.0" ixz="0.0" iyy="6.9350e-06" iyz="-4.7500e-07" izz="1.4915e-05"/></inertial>
    <collision>
      <origin xyz="0 0.002035 0.01532" rpy="0 0 0"/>
      <geometry><box size="0.04492 0.04899 0.03026"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.002035 0.01532" rpy="0 0 0"/>
      <geometry><box size="0.04492 0.04899 0.03026"/></geometry>
    </visual>
  </link>

  <!-- proximal -->
  <joint name="sdh_finger_12_joint" type="revolute">
    <origin xyz="0 0 0.0165" rpy="0 0 0"/>
    <parent link="sdh_finger_11_link"/>
    <child link="sdh_finger_12_link"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="1"/>
    <limit effort="100" lower="-1.570796327" upper="1.570796327" velocity="5"/>
  </joint>

  <!-- proximal phalanx (inner tactile face at x=+15.29mm, z=18.8..67.8mm) -->
  <link name="sdh_finger_12_link">
    <inertial><mass value="0.167"/><origin xyz="0.0007467 -0.0000378 0.0430192"/><inertia ixx="1.5920e-04" ixy="0.0" ixz="-2.3750e-08" iyy="1.5903e-04" iyz="9.3100e-06" izz="1.9142e-05"/></inertial>
    <collision>
      <origin xyz="0.000645 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02929 0.0278 0.11422"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.000645 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02929 0.0278 0.11422"/></geometry>
    </visual>
  </link>

  <!-- distal -->
  <joint name="sdh_finger_13_joint" type="revolute">
    <origin xyz="0 0 0.0865" rpy="0 0 0"/>
    <parent link="sdh_finger_12_link"/>
    <child link="sdh_finger_13_link"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="1"/>
    <limit effort="100" lower="-1.570796327" upper="1.570796327" velocity="5"/>
  </joint>

  <!-- distal phalanx -->
  <link name="sdh_finger_13_link">
    <inertial><mass value="0.0929"/><origin xyz="0.0007467 -0.0000378 0.0430192"/><inertia ixx="4.2323e-05" ixy="1.9000e-07" ixz="-5.2250e-07" iyy="3.9734e-05" iyz="5.7950e-06" izz="1.1210e-05"/></inertial>
    <collision>
      <origin xyz="0.00044 0.001775 0.012" rpy="0 0 0"/>
      <geometry><box size="0.02882 0.03135 0.052"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.00044 0.001775 0.012" rpy="0 0 0"/>
      <geometry><box size="0.02882 0.03135 0.052"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0003 0 0.05325" rpy="0 0 0"/>
      <geometry><box size="0.02854 0.0278 0.0305"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0003 0 0.05325" rpy="0 0 0"/>
      <geometry><box size="0.02854 0.0278 0.0305"/></geometry>
    </visual>
  </link>

  <!-- ESTIMATED contact point: centre of flat distal pad, normal +x -->
  <joint name="sdh_finger_13_pad_joint" type="fixed">
    <origin xyz="0.01485 0 0.026" rpy="0 0 0"/>
    <parent link="sdh_finger_13_link"/>
    <child link="sdh_finger_13_pad_link"/>
  </joint>

  <link name="sdh_finger_13_pad_link"/>

  <!-- SDHLibrary fingertip point (l2=68.5mm) -->
  <joint name="sdh_finger_13_tip_joint" type="fixed">
    <origin xyz="0 0 0.0685" rpy="0 0 0"/>
    <parent link="sdh_finger_13_link"/>
    <child link="sdh_finger_13_tip_link"/>
  </joint>

  <link name="sdh_finger_13_tip_link"/>

  <!-- finger 2 (SDHLib finger 0, axes 0,1,2); mimics knuckle with axis -z => opposite rotation -->
  <joint name="sdh_finger_21_joint" type="revolute">
    <mimic joint="sdh_knuckle_joint" multiplier="1" offset="0"/>
    <origin xyz="0.01905 -0.033 0.0745" rpy="0 0 3.14159265"/>
    <parent link="sdh_palm_link"/>
    <child link="sdh_finger_21_link"/>
    <axis xyz="0 0 -1"/>
    <dynamics damping="1"/>
    <limit effort="100" lower="0" upper="1.570796327" velocity="5"/>
  </joint>

  <!-- knuckle -->
  <link name="sdh_finger_21_link">
    <inertial><mass value="0.047"/><origin xyz="0.0 2.2105e-03 1.2155e-02"/><inertia ixx="1.5889e-05" ixy="0.0" ixz="0.0" iyy="6.9350e-06" iyz="-4.7500e-07" izz="1.4915e-05"/></inertial>
    <collision>
      <origin xyz="0 0.002035 0.01532" rpy="0 0 0"/>
      <geometry><box size="0.04492 0.04899 0.03026"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.002035 0.01532" rpy="0 0 0"/>
      <geometry><box size="0.04492 0.04899 0.03026"/></geometry>
    </visual>
  </link>

  <!-- proximal -->
  <joint name="sdh_finger_22_joint" type="revolute">
    <origin xyz="0 0 0.0165" rpy="0 0 0"/>
    <parent link="sdh_finger_21_link"/>
    <child link="sdh_finger_22_link"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="1"/>
    <limit effort="100" lower="-1.570796327" upper="1.570796327" velocity="5"/>
  </joint>

  <!-- proximal phalanx (inner tactile face at x=+15.29mm, z=18.8..67.8mm) -->
  <link name="sdh_finger_22_link">
    <inertial><mass value="0.167"/><origin xyz="0.0007467 -0.0000378 0.0430192"/><inertia ixx="1.5920e-04" ixy="0.0" ixz="-2.3750e-08" iyy="1.5903e-04" iyz="9.3100e-06" izz="1.9142e-05"/></inertial>
    <collision>
      <origin xyz="0.000645 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02929 0.0278 0.11422"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.000645 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02929 0.0278 0.11422"/></geometry>
    </visual>
  </link>

  <!-- distal -->
  <joint name="sdh_finger_23_joint" type="revolute">
    <origin xyz="0 0 0.0865" rpy="0 0 0"/>
    <parent link="sdh_finger_22_link"/>
    <child link="sdh_finger_23_link"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="1"/>
    <limit effort="100" lower="-1.570796327" upper="1.570796327" velocity="5"/>
  </joint>

  <!-- distal phalanx -->
  <link name="sdh_finger_23_link">
    <inertial><mass value="0.0929"/><origin xyz="0.0007467 -0.0000378 0.0430192"/><inertia ixx="4.2323e-05" ixy="1.9000e-07" ixz="-5.2250e-07" iyy="3.9734e-05" iyz="5.7950e-06" izz="1.1210e-05"/></inertial>
    <collision>
      <origin xyz="0.00044 0.001775 0.012" rpy="0 0 0"/>
      <geometry><box size="0.02882 0.03135 0.052"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.00044 0.001775 0.012" rpy="0 0 0"/>
      <geometry><box size="0.02882 0.03135 0.052"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0003 0 0.05325" rpy="0 0 0"/>
      <geometry><box size="0.02854 0.0278 0.0305"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0003 0 0.05325" rpy="0 0 0"/>
      <geometry><box size="0.02854 0.0278 0.0305"/></geometry>
    </visual>
  </link>

  <!-- ESTIMATED contact point: centre of flat distal pad, normal +x -->
  <joint name="sdh_finger_23_pad_joint" type="fixed">
    <origin xyz="0.01485 0 0.026" rpy="0 0 0"/>
    <parent link="sdh_finger_23_link"/>
    <child link="sdh_finger_23_pad_link"/>
  </joint>

  <link name="sdh_finger_23_pad_link"/>

  <!-- SDHLibrary fingertip point (l2=68.5mm) -->
  <joint name="sdh_finger_23_tip_joint" type="fixed">
    <origin xyz="0 0 0.0685" rpy="0 0 0"/>
    <parent link="sdh_finger_23_link"/>
    <child link="sdh_finger_23_tip_link"/>
  </joint>

  <link name="sdh_finger_23_tip_link"/>

  <!-- thumb base is FIXED in the xacro (SDHLib finger 1, axes 3,4; virtual base axis) -->
  <joint name="sdh_thumb_1_joint" type="fixed">
    <origin xyz="-0.03811 0 0.0745" rpy="0 0 0"/>
    <parent link="sdh_palm_link"/>
    <child link="sdh_thumb_1_link"/>
  </joint>

  <!-- thumb knuckle -->
  <link name="sdh_thumb_1_link">
    <inertial><mass value="0.047"/><origin xyz="0.0 2.2105e-03 1.2155e-02"/><inertia ixx="1.5889e-05" ixy="0.0" ixz="0.0" iyy="6.9350e-06" iyz="-4.7500e-07" izz="1.4915e-05"/></inertial>
    <collision>
      <origin xyz="0 0.002035 0.01532" rpy="0 0 0"/>
      <geometry><box size="0.04492 0.04899 0.03026"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.002035 0.01532" rpy="0 0 0"/>
      <geometry><box size="0.04492 0.04899 0.03026"/></geometry>
    </visual>
  </link>

  <!-- thumb proximal -->
  <joint name="sdh_thumb_2_joint" type="revolute">
    <origin xyz="0 0 0.0165" rpy="0 0 0"/>
    <parent link="sdh_thumb_1_link"/>
    <child link="sdh_thumb_2_link"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="1"/>
    <limit effort="100" lower="-1.570796327" upper="1.570796327" velocity="5"/>
  </joint>

  <!-- thumb proximal -->
  <link name="sdh_thumb_2_link">
    <inertial><mass value="0.167"/><origin xyz="0.0007467 -0.0000378 0.0430192"/><inertia ixx="1.5920e-04" ixy="0.0" ixz="-2.3750e-08" iyy="1.5903e-04" iyz="9.3100e-06" izz="1.9142e-05"/></inertial>
    <collision>
      <origin xyz="0.000645 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02929 0.0278 0.11422"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.000645 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02929 0.0278 0.11422"/></geometry>
    </visual>
  </link>

  <!-- thumb distal -->
  <joint name="sdh_thumb_3_joint" type="revolute">
    <origin xyz="0 0 0.0865" rpy="0 0 0"/>
    <parent link="sdh_thumb_2_link"/>
    <child link="sdh_thumb_3_link"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="1"/>
    <limit effort="100" lower="-1.570796327" upper="1.570796327" velocity="5"/>
  </joint>

  <!-- thumb distal -->
  <link name="sdh_thumb_3_link">
    <inertial><mass value="0.0929"/><origin xyz="0.0007467 -0.0000378 0.0430192"/><inertia ixx="4.2323e-05" ixy="1.9000e-07" ixz="-5.2250e-07" iyy="3.9734e-05" iyz="5.7950e-06" izz="1.1210e-05"/></inertial>
    <collision>
      <origin xyz="0.00044 0.001775 0.012" rpy="0 0 0"/>
      <geometry><box size="0.02882 0.03135 0.052"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.00044 0.001775 0.012" rpy="0 0 0"/>
      <geometry><box size="0.02882 0.03135 0.052"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0003 0 0.05325" rpy="0 0 0"/>
      <geometry><box size="0.02854 0.0278 0.0305"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0003 0 0.05325" rpy="0 0 0"/>
      <geometry><box size="0.02854 0.0278 0.0305"/></geometry>
    </visual>
  </link>

  <!-- ESTIMATED contact point, normal +x -->
  <joint name="sdh_thumb_3_pad_joint" type="fixed">
    <origin xyz="0.01485 0 0.026" rpy="0 0 0"/>
    <parent link="sdh_thumb_3_link"/>
    <child link="sdh_thumb_3_pad_link"/>
  </joint>

  <link name="sdh_thumb_3_pad_link"/>

  <!-- SDHLibrary fingertip point -->
  <joint name="sdh_thumb_3_tip_joint" type="fixed">
    <origin xyz="0 0 0.0685" rpy="0 0 0"/>
    <parent link="sdh_thumb_3_link"/>
    <child link="sdh_thumb_3_tip_link"/>
  </joint>

  <link name="sdh_thumb_3_tip_link"/>

</robot>
