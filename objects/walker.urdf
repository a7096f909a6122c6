<?xml version="1.0"?>
<!-- The PAM walker of objects/walker.yaml as a URDF: base frame on the floor at the centre of the four
     legs, x forward. Legs are 0.03 m cylinders; the front legs end on 0.075 m wheels that turn on
     continuous joints about y (so they roll along x); the rear legs end on glides at the floor. -->
<robot name="walker">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.5"/><mass value="6.0"/><inertia ixx="0.5" ixy="0" ixz="0" iyy="0.4" iyz="0" izz="0.8"/></inertial>
    <visual><origin xyz="0 0.273 0.82"/><geometry><box size="0.40 0.03 0.03"/></geometry></visual>
    <visual><origin xyz="0 -0.273 0.82"/><geometry><box size="0.40 0.03 0.03"/></geometry></visual>
    <visual><origin xyz="0.178 0 0.45"/><geometry><box size="0.02 0.546 0.02"/></geometry></visual>
    <visual><origin xyz="0.178 0.273 0.4575"/><geometry><cylinder radius="0.015" length="0.765"/></geometry></visual>
    <visual><origin xyz="0.178 -0.273 0.4575"/><geometry><cylinder radius="0.015" length="0.765"/></geometry></visual>
    <visual><origin xyz="-0.178 0.273 0.42"/><geometry><cylinder radius="0.015" length="0.84"/></geometry></visual>
    <visual><origin xyz="-0.178 -0.273 0.42"/><geometry><cylinder radius="0.015" length="0.84"/></geometry></visual>
  </link>
  <link name="front_left_wheel">
    <inertial><mass value="0.1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
    <visual><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.0375" length="0.02"/></geometry></visual>
    <collision><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.0375" length="0.02"/></geometry></collision>
  </link>
  <joint name="front_left_axle" type="continuous">
    <parent link="base_link"/>
    <child link="front_left_wheel"/>
    <origin xyz="0.178 0.273 0.0375"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="front_right_wheel">
    <inertial><mass value="0.1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
    <visual><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.0375" length="0.02"/></geometry></visual>
    <collision><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.0375" length="0.02"/></geometry></collision>
  </link>
  <joint name="front_right_axle" type="continuous">
    <parent link="base_link"/>
    <child link="front_right_wheel"/>
    <origin xyz="0.178 -0.273 0.0375"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
