<robot name="broken">
  <link name="a">
    <visual><geometry><box size="0.1 0.1"/></geometry></visual>
  </link>
</robot>
