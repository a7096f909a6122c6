# The PyMC baseline's model (bench/peers/pymc_walker.py) as a pamkit object, for like-for-like
# learning benchmarks: the same priors, rigid kinematics, wheel angle free. Its footprint is the
# peer's centre-of-mass box (-1, 1)^2 so that the peer's com bounds are legal here.
name: walker_peer
category: walker
footprint: {box: [2.0, 2.0]}
legs:
  - {name: front_left,  at: [0.178, 0.273],  diameter: 0.03, contact: wheel, wheel: {diameter: 0.075, axis_deg: 0}}
  - {name: front_right, at: [0.178, -0.273], diameter: 0.03, contact: wheel, wheel: {diameter: 0.075, axis_deg: 0}}
  - {name: rear_left,   at: [-0.178, 0.273],  diameter: 0.03, contact: glide}
  - {name: rear_right,  at: [-0.178, -0.273], diameter: 0.03, contact: glide}
model: {family: point_mass_on_wheel, kinematics: rigid}
priors:
  mass:        {mean: 5.0, sd: 5.0, bounds: [0.1, 200.0]}
  inertia:     {mean: 2.0, sd: 5.0, bounds: [0.01, 200.0]}
  com_x:       {mean: 0.0, sd: 0.2, bounds: [-1.0, 1.0]}
  com_y:       {mean: 0.0, sd: 0.2, bounds: [-1.0, 1.0]}
  mu_x:        {mean: 10.0, sd: 30.0, bounds: [0.0, 100.0]}
  mu_y:        {mean: 10.0, sd: 30.0, bounds: [0.0, 100.0]}
  wheel_angle: {mean: 0.0, sd: 0.5, bounds: [-1.5707963267948966, 1.5707963267948966]}
  noise_v:     {half_normal: 1.0}
  noise_w:     {half_normal: 1.0}
