params:
  mass: 6.0
noize:
  pose: 0.0001
