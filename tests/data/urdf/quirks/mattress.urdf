<?xml version="1.0"?>
<!-- Quirk: a floor bed whose mattress box touches the floor; only the four corner feet are legs. -->
<robot name="floor_bed">
  <link name="mattress">
    <visual><origin xyz="0 0 0.11"/><geometry><box size="1.9 0.9 0.2"/></geometry></visual>
    <collision><origin xyz="0 0 0.11"/><geometry><box size="1.9 0.9 0.2"/></geometry></collision>
    <inertial><mass value="20"/><inertia ixx="1" ixy="0" ixz="0" iyy="6" iyz="0" izz="7"/></inertial>
  </link>
  <link name="foot_fl"><collision><geometry><box size="0.06 0.06 0.02"/></geometry></collision></link>
  <link name="foot_fr"><collision><geometry><box size="0.06 0.06 0.02"/></geometry></collision></link>
  <link name="foot_rl"><collision><geometry><box size="0.06 0.06 0.02"/></geometry></collision></link>
  <link name="foot_rr"><collision><geometry><box size="0.06 0.06 0.02"/></geometry></collision></link>
  <joint name="j_fl" type="fixed"><parent link="mattress"/><child link="foot_fl"/><origin xyz="0.9 0.4 0.01"/></joint>
  <joint name="j_fr" type="fixed"><parent link="mattress"/><child link="foot_fr"/><origin xyz="0.9 -0.4 0.01"/></joint>
  <joint name="j_rl" type="fixed"><parent link="mattress"/><child link="foot_rl"/><origin xyz="-0.9 0.4 0.01"/></joint>
  <joint name="j_rr" type="fixed"><parent link="mattress"/><child link="foot_rr"/><origin xyz="-0.9 -0.4 0.01"/></joint>
</robot>
