<?xml version="1.0"?>
<!-- Quirk: a positive mass with an all-zero inertia tensor: the mass is kept, the inertia is unknown. -->
<robot name="heavy_side_table">
  <link name="body">
    <inertial><origin xyz="0 0 0.3"/><mass value="4.5"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
    <visual><origin xyz="0 0 0.5"/><geometry><box size="0.4 0.4 0.03"/></geometry></visual>
    <visual><origin xyz="0.18 0.18 0.25"/><geometry><box size="0.03 0.03 0.5"/></geometry></visual>
    <visual><origin xyz="-0.18 0.18 0.25"/><geometry><box size="0.03 0.03 0.5"/></geometry></visual>
    <visual><origin xyz="-0.18 -0.18 0.25"/><geometry><box size="0.03 0.03 0.5"/></geometry></visual>
    <visual><origin xyz="0.18 -0.18 0.25"/><geometry><box size="0.03 0.03 0.5"/></geometry></visual>
  </link>
</robot>
