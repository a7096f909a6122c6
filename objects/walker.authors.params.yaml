# The PAM authors' published parameters for the walker (posterior means of their LUMPED kinematics,
# learned from the shared walker data; /work/shared/design/MODEL.md, "Published parameters for that
# lumped variant"). Force is in uncalibrated load-cell units, so mass and friction are in matching units.
#
# Replay with the lumped kinematics:
#   pamkit predict --object objects/walker.yaml --params objects/walker.authors.params.yaml \
#     --kinematics lumped --data data/walker_test.csv --out DIR
#
# objects/walker.yaml fixes wheel_angle at 0.0; a value given here overrides a fixed parameter's value
# (`--params` documents this), so the authors' alpha = 0.021 is used as published. The noise scales
# (noise_v, noise_w) are left out: they do not affect predictions.
mass: 118.1
inertia: 72.4
com_x: 0.091
com_y: 0.072
mu_x: 77.1
mu_y: 76.7
wheel_angle: 0.021
