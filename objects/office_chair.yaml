# An office chair on five swivel casters; the robot grasps the base's arms near the casters.
name: office_chair
category: chair
description: Office chair on a five-caster base (casters 0.33 m from the column).
footprint: {polygon: [[0.0, 0.37], [-0.3519, 0.1143], [-0.2175, -0.2993], [0.2175, -0.2993], [0.3519, 0.1143]]}
height: 1.0
legs:
  - {name: leg1, at: [0.0, 0.33], diameter: 0.04, contact: caster, wheel: {diameter: 0.05, axis_deg: 0}}
  - {name: leg2, at: [-0.3138, 0.102], diameter: 0.04, contact: caster, wheel: {diameter: 0.05, axis_deg: 0}}
  - {name: leg3, at: [-0.194, -0.267], diameter: 0.04, contact: caster, wheel: {diameter: 0.05, axis_deg: 0}}
  - {name: leg4, at: [0.194, -0.267], diameter: 0.04, contact: caster, wheel: {diameter: 0.05, axis_deg: 0}}
  - {name: leg5, at: [0.3138, 0.102], diameter: 0.04, contact: caster, wheel: {diameter: 0.05, axis_deg: 0}}
model:
  family: point_mass_on_wheel
priors:
  mass:        {mean: 12.0, sd: 6.0, bounds: [1.0, 60.0]}
  inertia:     {mean: 0.8, sd: 0.8, bounds: [0.01, 10.0]}
  com_x:       {mean: 0.0, sd: 0.05}
  com_y:       {mean: 0.0, sd: 0.05}
  mu_x:        {mean: 10.0, sd: 10.0, bounds: [0.0, 100.0]}
  mu_y:        {mean: 10.0, sd: 10.0, bounds: [0.0, 100.0]}
  wheel_angle: {fixed: 0.0}
  noise_v:     {half_normal: 0.05}
  noise_w:     {half_normal: 0.2}
