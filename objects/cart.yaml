# A utility cart: two fixed wheels at the back roll along x, two swivel casters at the front.
name: cart
category: cart
description: Utility cart, two fixed rear wheels and two front casters.
footprint: {box: [0.80, 0.50]}
height: 0.9
legs:
  - {name: front_left,  at: [0.35, 0.22],  diameter: 0.03, contact: caster, wheel: {diameter: 0.10, axis_deg: 0}}
  - {name: front_right, at: [0.35, -0.22], diameter: 0.03, contact: caster, wheel: {diameter: 0.10, axis_deg: 0}}
  - {name: rear_left,   at: [-0.35, 0.22],  diameter: 0.03, contact: wheel, wheel: {diameter: 0.125, axis_deg: 0}}
  - {name: rear_right,  at: [-0.35, -0.22], diameter: 0.03, contact: wheel, wheel: {diameter: 0.125, axis_deg: 0}}
model:
  family: point_mass_on_wheel
priors:
  mass:        {mean: 20.0, sd: 10.0, bounds: [2.0, 100.0]}
  inertia:     {mean: 1.5, sd: 1.5, bounds: [0.05, 20.0]}
  com_x:       {mean: -0.1, sd: 0.15}
  com_y:       {mean: 0.0, sd: 0.1}
  mu_x:        {mean: 5.0, sd: 5.0, bounds: [0.0, 100.0]}
  mu_y:        {mean: 60.0, sd: 40.0, bounds: [0.0, 300.0]}
  wheel_angle: {mean: 0.0, sd: 0.2, bounds: [-0.5, 0.5]}
  noise_v:     {half_normal: 0.05}
  noise_w:     {half_normal: 0.2}
