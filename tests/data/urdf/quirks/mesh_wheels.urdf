<?xml version="1.0"?>
<!-- Wheels given as meshes on continuous joints (and a mesh frame): the wheels sit at the joint
     origins and their diameter is twice the axle height. -->
<robot name="mesh_cart">
  <link name="frame">
    <visual><origin xyz="0 0 0.3"/><geometry><mesh filename="frame.dae"/></geometry></visual>
    <inertial><origin xyz="0 0 0.3"/><mass value="12"/><inertia ixx="0.5" ixy="0" ixz="0" iyy="0.6" iyz="0" izz="0.9"/></inertial>
  </link>
  <link name="wheel_fl"><visual><geometry><mesh filename="wheel.dae"/></geometry></visual></link>
  <link name="wheel_fr"><visual><geometry><mesh filename="wheel.dae"/></geometry></visual></link>
  <link name="wheel_rl"><visual><geometry><mesh filename="wheel.dae"/></geometry></visual></link>
  <link name="wheel_rr"><visual><geometry><mesh filename="wheel.dae"/></geometry></visual></link>
  <joint name="axle_fl" type="continuous"><parent link="frame"/><child link="wheel_fl"/><origin xyz="0.3 0.2 0.05"/><axis xyz="0 1 0"/></joint>
  <joint name="axle_fr" type="continuous"><parent link="frame"/><child link="wheel_fr"/><origin xyz="0.3 -0.2 0.05"/><axis xyz="0 1 0"/></joint>
  <joint name="axle_rl" type="continuous"><parent link="frame"/><child link="wheel_rl"/><origin xyz="-0.3 0.2 0.05"/><axis xyz="0 1 0"/></joint>
  <joint name="axle_rr" type="continuous"><parent link="frame"/><child link="wheel_rr"/><origin xyz="-0.3 -0.2 0.05"/><axis xyz="0 1 0"/></joint>
</robot>
