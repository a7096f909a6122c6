<?xml version="1.0"?>
<!-- Quirk: casters and wheels on FIXED joints (a common simulation shortcut): ball casters at the
     front, fixed cylinder wheels at the back; the plate is 8 cm up. -->
<robot name="cart">
  <link name="plate">
    <visual><origin xyz="0 0 0.1"/><geometry><box size="0.6 0.4 0.04"/></geometry></visual>
    <inertial><origin xyz="0 0 0.1"/><mass value="8"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="0.35"/></inertial>
  </link>
  <link name="front_left_ball"><visual><geometry><sphere radius="0.025"/></geometry></visual></link>
  <link name="front_right_ball"><visual><geometry><sphere radius="0.025"/></geometry></visual></link>
  <link name="rear_left_wheel"><collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.04" length="0.03"/></geometry></collision></link>
  <link name="rear_right_wheel"><collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.04" length="0.03"/></geometry></collision></link>
  <joint name="front_left_caster_joint" type="fixed"><parent link="plate"/><child link="front_left_ball"/><origin xyz="0.25 0.15 0.025"/></joint>
  <joint name="front_right_caster_joint" type="fixed"><parent link="plate"/><child link="front_right_ball"/><origin xyz="0.25 -0.15 0.025"/></joint>
  <joint name="rear_left_wheel_joint" type="fixed"><parent link="plate"/><child link="rear_left_wheel"/><origin xyz="-0.25 0.15 0.04"/></joint>
  <joint name="rear_right_wheel_joint" type="fixed"><parent link="plate"/><child link="rear_right_wheel"/><origin xyz="-0.25 -0.15 0.04"/></joint>
</robot>
