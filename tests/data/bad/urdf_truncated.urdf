<robot name="cut">
  <link name="a">
    <visual><geometry><box size="0.1 0.1 0.1"/>
