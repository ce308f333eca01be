<?xml version="1.0"?>
<!-- Synthetic 4-fingertip test hand (tipgrasp tests only): mimic chains with multipliers and offsets,
     a prismatic joint, box/cylinder/sphere/mesh collision shapes, non-trivial origins. Metres, radians. -->
<robot name="four_finger_test_hand">
  <link name="palm"><collision><origin xyz="0 0 0.01"/><geometry><box size="0.1 0.1 0.02"/></geometry></collision></link>
  <joint name="f1_yaw" type="revolute"><origin xyz="0.04 0.04 0.02" rpy="0 0 -2.356194490192"/><parent link="palm"/><child link="f1_base"/><axis xyz="0 0 1"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <link name="f1_base"><collision><origin xyz="0 0 0.01"/><geometry><cylinder radius="0.012" length="0.02"/></geometry></collision></link>
  <joint name="f1_pitch1" type="revolute"><origin xyz="0 0 0.01"/><parent link="f1_base"/><child link="f1_prox"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.5" effort="1" velocity="1"/></joint>
  <link name="f1_prox"><collision><origin xyz="0 0 0.025"/><geometry><box size="0.016 0.016 0.05"/></geometry></collision></link>
  <joint name="f1_pitch2" type="revolute"><origin xyz="0 0 0.05" rpy="0.1 0 0"/><parent link="f1_prox"/><child link="f1_dist"/><axis xyz="0 1 0.2"/><limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
  <link name="f1_dist"><collision><origin xyz="0 0 0.015"/><geometry><mesh filename="cube.stl" scale="0.5 0.5 1.5"/></geometry></collision></link>
  <joint name="f1_pad_joint" type="fixed"><origin xyz="0.01 0 0.015" rpy="0 0.3 0"/><parent link="f1_dist"/><child link="f1_pad"/></joint>
  <link name="f1_pad"/>
  <joint name="f2_yaw" type="revolute"><origin xyz="-0.04 0.04 0.02" rpy="0 0 -0.785398163397"/><parent link="palm"/><child link="f2_base"/><axis xyz="0 0 1"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <link name="f2_base"><collision><origin xyz="0 0 0.01"/><geometry><cylinder radius="0.012" length="0.02"/></geometry></collision></link>
  <joint name="f2_pitch1" type="revolute"><origin xyz="0 0 0.01"/><parent link="f2_base"/><child link="f2_prox"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.5" effort="1" velocity="1"/></joint>
  <link name="f2_prox"><collision><origin xyz="0 0 0.025"/><geometry><box size="0.016 0.016 0.05"/></geometry></collision></link>
  <joint name="f2_slide" type="prismatic"><origin xyz="0 0 0.05"/><parent link="f2_prox"/><child link="f2_slider"/><axis xyz="0 0 1"/><limit lower="0" upper="0.02" effort="1" velocity="1"/></joint>
  <link name="f2_slider"/>
  <joint name="f2_pitch2" type="revolute"><origin xyz="0 0 0.0" rpy="0.1 0 0"/><parent link="f2_slider"/><child link="f2_dist"/><axis xyz="0 1 0.2"/><limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
  <link name="f2_dist"><collision><origin xyz="0 0 0.015"/><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="f2_pad_joint" type="fixed"><origin xyz="0.01 0 0.015" rpy="0 0.3 0"/><parent link="f2_dist"/><child link="f2_pad"/></joint>
  <link name="f2_pad"/>
  <joint name="f3_yaw" type="revolute"><origin xyz="-0.04 -0.04 0.02" rpy="0 0 0.785398163397"/><parent link="palm"/><child link="f3_base"/><axis xyz="0 0 1"/><mimic joint="f1_yaw" multiplier="-1" offset="0"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <link name="f3_base"><collision><origin xyz="0 0 0.01"/><geometry><cylinder radius="0.012" length="0.02"/></geometry></collision></link>
  <joint name="f3_pitch1" type="revolute"><origin xyz="0 0 0.01"/><parent link="f3_base"/><child link="f3_prox"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.5" effort="1" velocity="1"/></joint>
  <link name="f3_prox"><collision><origin xyz="0 0 0.025"/><geometry><box size="0.016 0.016 0.05"/></geometry></collision></link>
  <joint name="f3_pitch2" type="revolute"><origin xyz="0 0 0.05" rpy="0.1 0 0"/><parent link="f3_prox"/><child link="f3_dist"/><axis xyz="0 1 0.2"/><limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
  <link name="f3_dist"><collision><origin xyz="0 0 0.015"/><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="f3_pad_joint" type="fixed"><origin xyz="0.01 0 0.015" rpy="0 0.3 0"/><parent link="f3_dist"/><child link="f3_pad"/></joint>
  <link name="f3_pad"/>
  <joint name="f4_yaw" type="revolute"><origin xyz="0.04 -0.04 0.02" rpy="0 0 2.356194490192"/><parent link="palm"/><child link="f4_base"/><axis xyz="0 0 1"/><mimic joint="f3_yaw" multiplier="0.5" offset="0.05"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <link name="f4_base"><collision><origin xyz="0 0 0.01"/><geometry><cylinder radius="0.012" length="0.02"/></geometry></collision></link>
  <joint name="f4_pitch1" type="revolute"><origin xyz="0 0 0.01"/><parent link="f4_base"/><child link="f4_prox"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.5" effort="1" velocity="1"/></joint>
  <link name="f4_prox"><collision><origin xyz="0 0 0.025"/><geometry><box size="0.016 0.016 0.05"/></geometry></collision></link>
  <joint name="f4_pitch2" type="revolute"><origin xyz="0 0 0.05" rpy="0.1 0 0"/><parent link="f4_prox"/><child link="f4_dist"/><axis xyz="0 1 0.2"/><mimic joint="f4_pitch1" multiplier="0.8" offset="0.1"/><limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
  <link name="f4_dist"><collision><origin xyz="0 0 0.015"/><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="f4_pad_joint" type="fixed"><origin xyz="0.01 0 0.015" rpy="0 0.3 0"/><parent link="f4_dist"/><child link="f4_pad"/></joint>
  <link name="f4_pad"/>
</robot>
