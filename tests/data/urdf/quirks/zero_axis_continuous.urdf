<?xml version="1.0"?>
<!-- A continuous joint with a zero axis is not a usable wheel: the importer names the joint. -->
<robot name="bad_wheel">
  <link name="base"><visual><origin xyz="0 0 0.2"/><geometry><box size="0.4 0.4 0.05"/></geometry></visual></link>
  <link name="wheel"><visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.03"/></geometry></visual></link>
  <joint name="wheel_joint" type="continuous"><parent link="base"/><child link="wheel"/><origin xyz="0 0 0.05"/><axis xyz="0 0 0"/></joint>
</robot>
