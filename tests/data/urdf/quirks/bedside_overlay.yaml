# A mesh-only URDF (no derivable leg) completed by a YAML overlay: legs and footprint from here,
# the mass (6.5 kg) from the URDF.
name: bedside_overlay
urdf: ../cob_table_bedside/table_bedside.urdf
footprint: {box: [0.45, 0.45]}
legs:
  - {name: fl, at: [0.2, 0.2], diameter: 0.03, contact: glide}
  - {name: fr, at: [0.2, -0.2], diameter: 0.03, contact: glide}
  - {name: rl, at: [-0.2, 0.2], diameter: 0.03, contact: glide}
  - {name: rr, at: [-0.2, -0.2], diameter: 0.03, contact: glide}
