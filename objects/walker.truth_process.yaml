# True parameters of a simulated walker whose data follow the learner's own generative model
# exactly: Gaussian noise on every velocity update (process noise), exact poses, an exact load cell.
# With these data a calibrated posterior must cover the truth at its nominal rate
# (tests/coverage_sim.rs). Compare objects/walker.truth.yaml, which adds motion-capture noise
# instead: velocities differenced from noisy poses at 1.2 kHz are errors-in-variables for the
# one-step regression, and the posterior is then biased.
params:
  mass: 6.0          # kg
  inertia: 0.8       # kg m^2, about the centre of mass
  com_x: 0.02        # m, object frame
  com_y: -0.01       # m
  mu_x: 5.0          # N s/m, along the wheels' rolling direction
  mu_y: 30.0         # N s/m, across it
  wheel_angle: 0.0   # rad
  noise_v: 0.002     # m/s added to each linear velocity update (1.2 kHz)
  noise_w: 0.005     # rad/s added to each angular velocity update
noise:
  pose: 0.0
  heading: 0.0
  force: 0.0
