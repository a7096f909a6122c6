<?xml version="1.0"?>
<!-- Quirk: a mattress on the floor and nothing else: no leg can be derived. -->
<robot name="floor_mattress">
  <link name="mattress">
    <visual><origin xyz="0 0 0.1"/><geometry><box size="1.9 0.9 0.2"/></geometry></visual>
  </link>
</robot>
