# An IV stand on a five-caster star base. Swivel casters roll every way, so friction is about
# isotropic and the wheel angle is fixed.
name: iv_stand
category: iv_stand
description: IV pole on a five-caster star base (legs 0.30 m from the pole).
footprint: {polygon: [[0.0, 0.34], [-0.3234, 0.1051], [-0.1998, -0.2751], [0.1998, -0.2751], [0.3234, 0.1051]]}
height: 2.0
legs:
  - {name: leg1, at: [0.0, 0.3], diameter: 0.03, contact: caster, wheel: {diameter: 0.05, axis_deg: 0}}
  - {name: leg2, at: [-0.2853, 0.0927], diameter: 0.03, contact: caster, wheel: {diameter: 0.05, axis_deg: 0}}
  - {name: leg3, at: [-0.1763, -0.2427], diameter: 0.03, contact: caster, wheel: {diameter: 0.05, axis_deg: 0}}
  - {name: leg4, at: [0.1763, -0.2427], diameter: 0.03, contact: caster, wheel: {diameter: 0.05, axis_deg: 0}}
  - {name: leg5, at: [0.2853, 0.0927], diameter: 0.03, contact: caster, wheel: {diameter: 0.05, axis_deg: 0}}
model:
  family: point_mass_on_wheel
priors:
  mass:        {mean: 8.0, sd: 5.0, bounds: [0.5, 50.0]}
  inertia:     {mean: 0.5, sd: 0.5, bounds: [0.01, 10.0]}
  com_x:       {mean: 0.0, sd: 0.05}
  com_y:       {mean: 0.0, sd: 0.05}
  mu_x:        {mean: 10.0, sd: 10.0, bounds: [0.0, 100.0]}
  mu_y:        {mean: 10.0, sd: 10.0, bounds: [0.0, 100.0]}
  wheel_angle: {fixed: 0.0}
  noise_v:     {half_normal: 0.05}
  noise_w:     {half_normal: 0.2}
