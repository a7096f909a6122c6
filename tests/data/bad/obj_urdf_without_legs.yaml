# The PAM paper's two-wheel folding walker: wheels on the front legs, glides at the back.
# Priors are wide because the real PAM data's force is in uncalibrated load-cell units, so a learned
# "mass" there is not in kg (the authors' posterior means were about 118 for mass and 77 for friction).
name: walker
category: walker
description: Two-wheel folding walker, wheels in front, glides at the back.
urdf: urdf_mesh_only.urdf
height: 0.84
model:
  family: point_mass_on_wheel
  kinematics: rigid
priors:
  mass:        {mean: 60.0, sd: 60.0, bounds: [0.5, 300.0]}
  inertia:     {mean: 30.0, sd: 40.0, bounds: [0.01, 200.0]}
  com_x:       {mean: 0.0, sd: 0.1}
  com_y:       {mean: 0.0, sd: 0.1}
  mu_x:        {mean: 30.0, sd: 40.0, bounds: [0.0, 300.0]}
  mu_y:        {mean: 40.0, sd: 40.0, bounds: [0.0, 300.0]}
  wheel_angle: {mean: 0.0, sd: 0.5, bounds: [-1.5708, 1.5708]}
  noise_v:     {half_normal: 0.05}
  noise_w:     {half_normal: 0.2}
