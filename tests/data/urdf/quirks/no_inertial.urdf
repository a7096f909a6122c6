<?xml version="1.0"?>
<!-- Quirk: no <inertial> anywhere (urdf-rs then reports mass 0): mass and inertia are unknown. -->
<robot name="side_table">
  <link name="body">
    <visual><origin xyz="0 0 0.5"/><geometry><box size="0.4 0.4 0.03"/></geometry></visual>
    <visual><origin xyz="0.18 0.18 0.25"/><geometry><box size="0.03 0.03 0.5"/></geometry></visual>
    <visual><origin xyz="-0.18 0.18 0.25"/><geometry><box size="0.03 0.03 0.5"/></geometry></visual>
    <visual><origin xyz="-0.18 -0.18 0.25"/><geometry><box size="0.03 0.03 0.5"/></geometry></visual>
    <visual><origin xyz="0.18 -0.18 0.25"/><geometry><box size="0.03 0.03 0.5"/></geometry></visual>
  </link>
</robot>
