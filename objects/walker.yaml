# The PAM paper's two-wheel folding walker: wheels on the front legs, glides at the back.
# Priors are wide because the real PAM data's force is in uncalibrated load-cell units, so a learned
# "mass" there is not in kg (the authors' posterior means were about 118 for mass and 77 for friction).
name: walker
category: walker
description: Two-wheel folding walker, wheels in front, glides at the back.
footprint: {box: [0.40, 0.60]}
height: 0.84
urdf: walker.urdf              # the same walker as a URDF; the keys below override it
legs:
  - {name: front_left,  at: [0.178, 0.273],  diameter: 0.03, contact: wheel, wheel: {diameter: 0.075, axis_deg: 0}}
  - {name: front_right, at: [0.178, -0.273], diameter: 0.03, contact: wheel, wheel: {diameter: 0.075, axis_deg: 0}}
  - {name: rear_left,   at: [-0.178, 0.273],  diameter: 0.03, contact: glide}
  - {name: rear_right,  at: [-0.178, -0.273], diameter: 0.03, contact: glide}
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
  wheel_angle: {fixed: 0.0}                      # the fixed wheels roll along x
  noise_v:     {half_normal: 0.05}
  noise_w:     {half_normal: 0.2}
# Learn from every 2nd logged row, velocities differenced over the ~0.2 s step. The logged ~10 Hz
# velocities carry timing jitter (object and robot displacements alternate 3 mm / 11 mm per 0.1 s at a
# steady pull), which biases a one-row fit to mass 26 / high friction. 2 was chosen by 3-fold
# cross-validation over the TRAINING trials (bench/walker_cv.sh; BENCHMARKS.md, "Prediction").
learning:
  decimate: 2
