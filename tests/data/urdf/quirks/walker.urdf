<?xml version="1.0"?>
<!-- A valid two-wheel walker: front legs end in wheels on continuous joints (diameter 0.075 m),
     rear legs in glides on the floor; tubes 0.025 m. The root frame sits between the rear legs,
     so the importer shifts everything by the centre of the legs (0.178, 0). -->
<robot name="walker">
  <link name="frame">
    <inertial>
      <origin xyz="0.178 0 0.4"/>
      <mass value="5.0"/>
      <inertia ixx="0.4" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.5"/>
    </inertial>
    <!-- rear tubes reach the floor -->
    <visual name="rear_left"><origin xyz="0 0.273 0.42"/><geometry><cylinder radius="0.0125" length="0.84"/></geometry></visual>
    <collision><origin xyz="0 0.273 0.42"/><geometry><cylinder radius="0.0125" length="0.84"/></geometry></collision>
    <visual><origin xyz="0 -0.273 0.42"/><geometry><cylinder radius="0.0125" length="0.84"/></geometry></visual>
    <!-- front tubes end at the wheel forks, 8 cm up -->
    <visual><origin xyz="0.356 0.273 0.46"/><geometry><cylinder radius="0.0125" length="0.76"/></geometry></visual>
    <visual><origin xyz="0.356 -0.273 0.46"/><geometry><cylinder radius="0.0125" length="0.76"/></geometry></visual>
    <!-- side rails and a cross bar -->
    <visual><origin xyz="0.178 0.273 0.82"/><geometry><box size="0.38 0.025 0.025"/></geometry></visual>
    <visual><origin xyz="0.178 -0.273 0.82"/><geometry><box size="0.38 0.025 0.025"/></geometry></visual>
    <visual><origin xyz="0.356 0 0.5" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.0125" length="0.546"/></geometry></visual>
  </link>
  <link name="front_left">
    <inertial><mass value="0.2"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0001"/></inertial>
    <visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.0375" length="0.025"/></geometry></visual>
  </link>
  <link name="front_right">
    <inertial><mass value="0.2"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0001"/></inertial>
    <visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.0375" length="0.025"/></geometry></visual>
  </link>
  <joint name="front_left_axle" type="continuous">
    <parent link="frame"/><child link="front_left"/>
    <origin xyz="0.356 0.273 0.0375"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="front_right_axle" type="continuous">
    <parent link="frame"/><child link="front_right"/>
    <origin xyz="0.356 -0.273 0.0375"/><axis xyz="0 1 0"/>
  </joint>
</robot>
