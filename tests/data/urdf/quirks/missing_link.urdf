<?xml version="1.0"?>
<!-- A joint whose child link is not defined. -->
<robot name="typo">
  <link name="top"><visual><origin xyz="0 0 0.7"/><geometry><box size="0.8 0.8 0.04"/></geometry></visual></link>
  <joint name="leg_joint" type="fixed"><parent link="top"/><child link="leg_one"/></joint>
</robot>
