# A bedside table on four plastic glides: no wheels, so it slides with friction only.
name: bedside_table
category: table
description: Bedside table on four glides; slides rather than rolls.
footprint: {box: [0.45, 0.40]}
height: 0.75
legs:
  - {name: front_left,  at: [0.20, 0.17],  diameter: 0.035, contact: glide}
  - {name: front_right, at: [0.20, -0.17], diameter: 0.035, contact: glide}
  - {name: rear_left,   at: [-0.20, 0.17],  diameter: 0.035, contact: glide}
  - {name: rear_right,  at: [-0.20, -0.17], diameter: 0.035, contact: glide}
model:
  family: quasi_static
priors:
  com_x:    {mean: 0.0, sd: 0.08}
  com_y:    {mean: 0.0, sd: 0.08}
  mu_x:     {mean: 40.0, sd: 30.0, bounds: [0.1, 300.0]}
  mu_y:     {mean: 40.0, sd: 30.0, bounds: [0.1, 300.0]}
  mu_theta: {mean: 5.0, sd: 5.0, bounds: [0.01, 100.0]}
  noise_v:  {half_normal: 0.05}
  noise_w:  {half_normal: 0.2}
