name: PAM
base:
  driver: create2
  port: /dev/ttyUSB0
  baud: 115200
  wheel_base: 0.235
  wheel_diameter: 0.072
  counts_per_rev: 508.8
  max_wheel_speed: 0.5
  radius: 0.17
  oi_mode: safe
gripper:
  port: /dev/ttyACM0
  baud: 115200
  offset: 0.26
  leg_diameter: [0.030, 0.050]
  fingers: 3
force_sensor:
  axis: heading
  capacity: 220.0
  scale: 1.0
limits:
  max_force: 60.0
  max_speed: 0.3
planning:
  regrasp_cost: 10.0
  travel_weight: 10.0
tracker:
  natnet: {multicast: 239.255.42.99, port: 1511, robot_body: 1, object_body: 2}
safety:
  feed_timeout_ms: 200
  command_timeout_ms: 300
