<?xml version="1.0"?>
<!-- Quirk: wheel axes that are not normalised ("0 2 0") or tilted ("0.3 1 0.1"), and a swivel
     caster whose vertical axis is "0 0 3". -->
<robot name="trolley">
  <link name="base">
    <visual><origin xyz="0.2 0 0.3"/><geometry><box size="0.5 0.4 0.05"/></geometry></visual>
  </link>
  <link name="left_wheel"><visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.03"/></geometry></visual></link>
  <link name="right_wheel"><visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.03"/></geometry></visual></link>
  <link name="swivel"><visual><origin xyz="0 0 -0.1"/><geometry><box size="0.03 0.03 0.1"/></geometry></visual></link>
  <link name="caster_wheel"><visual><origin rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.02"/></geometry></visual></link>
  <joint name="left_wheel_joint" type="continuous"><parent link="base"/><child link="left_wheel"/><origin xyz="0 0.2 0.05"/><axis xyz="0 2 0"/></joint>
  <joint name="right_wheel_joint" type="continuous"><parent link="base"/><child link="right_wheel"/><origin xyz="0 -0.2 0.05"/><axis xyz="0.3 1 0.1"/></joint>
  <joint name="swivel_joint" type="continuous"><parent link="base"/><child link="swivel"/><origin xyz="0.4 0 0.2"/><axis xyz="0 0 3"/></joint>
  <joint name="caster_axle" type="continuous"><parent link="swivel"/><child link="caster_wheel"/><origin xyz="-0.03 0 -0.17"/><axis xyz="1 0 0"/></joint>
</robot>
