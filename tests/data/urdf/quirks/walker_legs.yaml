# The YAML's legs and footprint override the URDF's.
name: walker_own_legs
urdf: walker.urdf
footprint: {box: [0.4, 0.6]}
legs:
  - {name: a, at: [0.178, 0.273], diameter: 0.03, contact: wheel, wheel: {diameter: 0.08}}
  - {name: b, at: [0.178, -0.273], diameter: 0.03, contact: wheel, wheel: {diameter: 0.08}}
  - {name: c, at: [-0.178, 0.273], diameter: 0.03, contact: glide}
