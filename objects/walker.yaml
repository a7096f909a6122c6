name: walker
category: walker
description: Two-wheel folding walker, wheels in front, glides at the back (the PAM paper's walker).
footprint: {box: [0.40, 0.60]}
height: 0.84
legs:
  - {name: front_left,  at: [0.178, 0.273],  diameter: 0.03, contact: wheel, wheel: {diameter: 0.075, axis_deg: 0}}
  - {name: front_right, at: [0.178, -0.273], diameter: 0.03, contact: wheel, wheel: {diameter: 0.075, axis_deg: 0}}
  - {name: rear_left,   at: [-0.178, 0.273],  diameter: 0.03, contact: glide}
  - {name: rear_right,  at: [-0.178, -0.273], diameter: 0.03, contact: glide}
model:
  family: point_mass_on_wheel
  kinematics: rigid
priors:
  mass:        {mean: 6.0, sd: 3.0, bounds: [0.5, 20.0]}
  inertia:     {mean: 0.8, sd: 0.8, bounds: [0.01, 10.0]}
  com_x:       {mean: 0.0, sd: 0.1}
  com_y:       {mean: 0.0, sd: 0.1}
  mu_x:        {mean: 5.0, sd: 5.0, bounds: [0.0, 100.0]}
  mu_y:        {mean: 30.0, sd: 20.0, bounds: [0.0, 100.0]}
  wheel_angle: {fixed: 0.0}
  noise_v:     {half_normal: 0.05}
  noise_w:     {half_normal: 0.2}
