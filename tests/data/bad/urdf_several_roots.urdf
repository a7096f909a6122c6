<?xml version="1.0"?>
<!-- Quirk: two links and no joint between them: two roots. -->
<robot name="two_pieces">
  <link name="table_top"><visual><origin xyz="0 0 0.7"/><geometry><box size="0.8 0.8 0.04"/></geometry></visual></link>
  <link name="pedestal"><visual><origin xyz="0 0 0.35"/><geometry><cylinder radius="0.05" length="0.7"/></geometry></visual></link>
</robot>
