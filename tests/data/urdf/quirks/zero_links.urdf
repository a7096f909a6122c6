<?xml version="1.0"?>
<!-- Quirk: a robot element with no link at all. -->
<robot name="nothing">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
</robot>
