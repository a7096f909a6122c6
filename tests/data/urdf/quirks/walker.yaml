# An object file over a URDF: legs and footprint from walker.urdf, priors from here.
name: walker_from_urdf
category: walker
urdf: walker.urdf
model: {family: point_mass_on_wheel}
priors:
  mass: {mean: 6.0, sd: 3.0, bounds: [0.5, 20.0]}
