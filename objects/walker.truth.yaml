# True parameters of a simulated walker, for `pamkit simulate-trials` (format: model::Truth).
# `params`: the object's parameter names (as under `priors:` in objects/walker.yaml), physical units.
# Parameters fixed in the object file (wheel_angle) may be left out; they take the fixed value.
params:
  mass: 6.0          # kg
  inertia: 0.8       # kg m^2, about the centre of mass
  com_x: 0.02        # m, object frame
  com_y: -0.01       # m
  mu_x: 5.0          # N s/m, along the wheels' rolling direction
  mu_y: 30.0         # N s/m, across it
  wheel_angle: 0.0   # rad
  noise_v: 0.0       # process noise sd added to each linear velocity update (m/s)
  noise_w: 0.0       # process noise sd added to each angular velocity update (rad/s)
noise:               # measurement noise (standard deviations)
  pose: 0.0001       # m, motion capture
  heading: 0.0005    # rad, motion capture
  force: 0.2         # load-cell units
