params:
  mass: 6.0
noise:
  pose: -0.0001
