<?xml version="1.0"?>
<!-- Quirk: fixed joints with a zero axis (exporters write one): harmless, the axis of a fixed joint is unused. -->
<robot name="stool">
  <link name="seat"><visual><origin xyz="0 0 0.45"/><geometry><cylinder radius="0.17" length="0.03"/></geometry></visual></link>
  <link name="leg_1"><visual><origin xyz="0 0 -0.22"/><geometry><cylinder radius="0.015" length="0.44"/></geometry></visual></link>
  <link name="leg_2"><visual><origin xyz="0 0 -0.22"/><geometry><cylinder radius="0.015" length="0.44"/></geometry></visual></link>
  <link name="leg_3"><visual><origin xyz="0 0 -0.22"/><geometry><cylinder radius="0.015" length="0.44"/></geometry></visual></link>
  <joint name="j1" type="fixed"><parent link="seat"/><child link="leg_1"/><origin xyz="0.15 0 0.44"/><axis xyz="0 0 0"/></joint>
  <joint name="j2" type="fixed"><parent link="seat"/><child link="leg_2"/><origin xyz="-0.075 0.13 0.44"/><axis xyz="0 0 0"/></joint>
  <joint name="j3" type="fixed"><parent link="seat"/><child link="leg_3"/><origin xyz="-0.075 -0.13 0.44"/><axis xyz="0 0 0"/></joint>
</robot>
