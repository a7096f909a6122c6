<?xml version="1.0"?>
<!-- Quirk: two legs stop 1 and 2 cm above the floor (modelling slack); a shelf 6 cm up is no leg. -->
<robot name="uneven_table">
  <link name="top">
    <visual><origin xyz="0 0 0.72"/><geometry><box size="0.8 0.6 0.04"/></geometry></visual>
    <!-- shelf: 0.06 m above the floor, beyond the 0.03 m tolerance -->
    <visual><origin xyz="0 0 0.07"/><geometry><box size="0.6 0.4 0.02"/></geometry></visual>
  </link>
  <link name="leg_a"><visual><origin xyz="0 0 -0.35"/><geometry><cylinder radius="0.02" length="0.7"/></geometry></visual></link>
  <link name="leg_b"><visual><origin xyz="0 0 -0.34"/><geometry><cylinder radius="0.02" length="0.68"/></geometry></visual></link>
  <link name="leg_c"><visual><origin xyz="0 0 -0.345"/><geometry><cylinder radius="0.02" length="0.69"/></geometry></visual></link>
  <link name="leg_d"><visual><origin xyz="0 0 -0.35"/><geometry><cylinder radius="0.02" length="0.7"/></geometry></visual></link>
  <joint name="ja" type="fixed"><parent link="top"/><child link="leg_a"/><origin xyz="0.35 0.25 0.7"/></joint>
  <joint name="jb" type="fixed"><parent link="top"/><child link="leg_b"/><origin xyz="-0.35 0.25 0.7"/></joint>
  <joint name="jc" type="fixed"><parent link="top"/><child link="leg_c"/><origin xyz="-0.35 -0.25 0.7"/></joint>
  <joint name="jd" type="fixed"><parent link="top"/><child link="leg_d"/><origin xyz="0.35 -0.25 0.7"/></joint>
</robot>
