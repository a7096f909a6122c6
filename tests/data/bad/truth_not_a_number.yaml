params:
  mass: six
  inertia: 0.8
noise:
  pose: 0.0001
